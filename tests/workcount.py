"""Work counted, not timed: the calls (Python and C functions) a piece of loader work
makes, through sys.setprofile. CPU time is no bound a test can keep: one load's CPU time
tripled in CI when every hyperthread of the box was busy. A count is the same on every
machine and every load; tools/bench_loader.py measures the time."""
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
