"""Work done side by side: the external compilers (glslang, RADV's worker, NVRTC,
ptxas, nvdisasm) run in threads, since each call waits on a process or a C library
that releases the GIL. `--jobs N` sets how many; results come back in input order."""
from __future__ import annotations

import os
import pickle
import signal
import tempfile
import time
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


def forked_map(fn, items) -> list:
    """[fn(x) for x in items], each in a forked child process, up to jobs() at once, for
    CPU-bound Python (matplotlib drawing) that threads cannot share out. Results come
    back pickled, in input order; the first item's exception is raised after all end.

    A child must not use a GL context the parent holds (callers fork only pure NumPy
    and matplotlib work); the result cache's SQLite connection is the parent's alone
    (cache.py drops it in a child, which opens its own). A child leaves by os._exit,
    so no exit handler of the parent's (a GL context's teardown) runs twice."""
    items = list(items)
    n = min(jobs(), len(items))
    if n <= 1 or not hasattr(os, "fork"):
        return [fn(x) for x in items]
    results, errors = [None] * len(items), {}
    pending, running = list(enumerate(items)), {}     # pid: (index, result file)
    try:
        while pending or running:
            while pending and len(running) < n:
                i, x = pending.pop(0)
                fd, path = tempfile.mkstemp(prefix="brdfx-job-")
                pid = os.fork()
                if pid == 0:                      # the child: one job, no more forks
                    set_jobs(1)
                    code = 0
                    try:
                        try:
                            out = (True, fn(x))
                        except KeyboardInterrupt:
                            os._exit(130)
                        except BaseException as exc:     # noqa: BLE001 - sent back
                            out, code = (False, exc), 1
                        try:
                            data = pickle.dumps(out)
                        except Exception as exc:          # an unpicklable error
                            data, code = pickle.dumps((False, RuntimeError(repr(exc)))), 1
                        with os.fdopen(fd, "wb") as fh:
                            fh.write(data)
                    finally:
                        os._exit(code)
                os.close(fd)
                running[pid] = (i, path)
            pid, status = _first_done(running)
            i, path = running.pop(pid)
            try:
                with open(path, "rb") as fh:
                    data = fh.read()
            finally:
                os.unlink(path)
            if data:
                ok, value = pickle.loads(data)
                if ok:
                    results[i] = value
                else:
                    errors[i] = value
            else:
                code = os.waitstatus_to_exitcode(status)
                if code == 130 or code == -signal.SIGINT:
                    raise KeyboardInterrupt
                errors[i] = RuntimeError(f"a forked process ended with status {code}")
    finally:
        # interrupted: stop them as Ctrl-C would (a child then removes its half-written
        # output, outputs.write), then for good after 5 s; reap them
        for sig in (signal.SIGINT, signal.SIGKILL):
            for pid in running:
                try:
                    os.kill(pid, sig)
                except OSError:
                    pass
            deadline = time.monotonic() + 5.0
            while running:
                done = _first_done(running, deadline)
                if done is None:
                    break
                _, path = running.pop(done[0])
                try:
                    os.unlink(path)
                except OSError:
                    pass
    if errors:
        raise errors[min(errors)]
    return results


def _first_done(pids, deadline: float | None = None):
    """(pid, wait status) of the first of pids to end, or None at the deadline
    (time.monotonic). Polled: waiting for any child (os.wait) could reap a process of
    someone else's (a subprocess.Popen)."""
    while deadline is None or time.monotonic() < deadline:
        for pid in pids:
            try:
                got, status = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:          # reaped already: nothing to wait for
                return pid, 0
            if got == pid:
                return pid, status
        time.sleep(0.01)
    return None
