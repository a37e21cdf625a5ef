"""Work counted, not timed: the calls (Python and C functions) a piece of loader work
makes, through sys.setprofile. CPU time is no bound a test can keep: loads that take
0.65-0.76 s of CPU on a quiet 2-core box took 2.04-2.29 s in CI, with every core busy.
A count is the same on every machine and every load; tools/bench_loader.py measures the
time."""
from __future__ import annotations

import sys
import threading
import time

BACKSTOP_CPU_S = 30.0   # catches work hidden inside one C call; minutes-long runs failed before


def calls(fn, *args, **kwargs):
    """(what fn returned or the exception it raised, calls made), counting the calls
    of any thread fn starts too (glsl/deep.py loads deep text in a worker thread)."""
    n = [0]

    def count(frame, event, arg):
        if event in ("call", "c_call"):
            n[0] += 1
    t = time.process_time()
    threading.setprofile(count)
    sys.setprofile(count)
    try:
        out = fn(*args, **kwargs)
    except Exception as e:   # the caller asserts which
        out = e
    finally:
        sys.setprofile(None)
        threading.setprofile(None)
    assert time.process_time() - t < BACKSTOP_CPU_S
    return out, n[0]
