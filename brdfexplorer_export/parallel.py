"""Work done side by side: the external compilers (glslang, RADV's worker, NVRTC,
ptxas, nvdisasm) run in threads, since each call waits on a process or a C library
that releases the GIL. `--jobs N` sets how many; results come back in input order."""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

_JOBS: int | None = None


def jobs() -> int:
    """How many at once: --jobs, else $BRDFX_JOBS, else the CPUs this process may use."""
    if _JOBS:
        return _JOBS
    env = os.environ.get("BRDFX_JOBS", "")
    if env.isdigit() and int(env) > 0:
        return int(env)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:      # not on Linux
        return os.cpu_count() or 1


def set_jobs(n: int | None) -> None:
    global _JOBS
    _JOBS = n


def map_ordered(fn, items) -> list:
    """[fn(x) for x in items], up to jobs() at once; the first exception is raised."""
    items = list(items)
    n = min(jobs(), len(items))
    if n <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=n) as pool:
        return list(pool.map(fn, items))


def chunks(items: list, n: int) -> list[list]:
    """items split into at most n runs of consecutive items, as even as can be."""
    n = max(1, min(n, len(items)))
    size, extra = divmod(len(items), n)
    out, i = [], 0
    for k in range(n):
        j = i + size + (k < extra)
        out.append(items[i:j])
        i = j
    return [c for c in out if c]
