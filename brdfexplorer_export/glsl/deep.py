"""Run a recursive stage on a deeply nested shader without Python's recursion limit.

The stages (parser, resolver, folder, compiler, the compiled closures, op counter)
recurse once per nesting level of the shader; binary-operator chains, statement lists
and initializer lists are loops, so only real nesting costs stack. Python stops at
sys.getrecursionlimit() frames (1000 by default), which a shader nested a hundred
levels deep can reach. run(fn, *args) calls fn in place; if that runs out of
recursion, it calls fn again, once, in a worker thread with a large stack and a
recursion limit sized for parser.MAX_NESTING levels. The stages are pure functions
of their inputs (a fresh parse, a fresh compiler, a fresh evaluation), so the second
call gives what the first would have. The recursion limit is the interpreter's, so it
is raised only while the worker runs, and put back after it has stopped: an interrupt
(Ctrl-C) in the waiting thread is raised in the worker too, which unwinds, and then the
interrupt goes on (putting the limit back under a worker still 100,000 frames deep
would end the interpreter with a fatal stack-overflow error).
"""
from __future__ import annotations

import ctypes
import sys
import threading

from .errors import GLSLError
from .parser import MAX_NESTING

FRAMES_PER_LEVEL = 40          # Python frames per nesting level, all stages, with room
STACK_BYTES = 1 << 30          # the worker's C stack (address space; used as touched)
_LOCK = threading.Lock()


def run(fn, *args):
    """fn(*args), with all the recursion MAX_NESTING levels need (see the module doc)."""
    try:
        return fn(*args)
    except RecursionError:
        pass
    return _in_worker(fn, args)


def _in_worker(fn, args):
    box = {}

    def work():
        try:
            box["value"] = fn(*args)
        except RecursionError:
            box["error"] = GLSLError("the shader is nested too deeply for the evaluator "
                                     f"(it takes {MAX_NESTING} levels)", None)
        except BaseException as exc:   # handed to the calling thread below
            box["error"] = exc
        finally:
            done.set()                 # its frames are unwound: the limit may go back

    # after an interrupt inside Thread.join(), is_alive() was seen to say False while the
    # worker still ran (CPython 3.11): the worker's own last step is what counts
    done = threading.Event()

    with _LOCK:
        old_limit = sys.getrecursionlimit()
        old_stack = threading.stack_size()
        sys.setrecursionlimit(max(old_limit, MAX_NESTING * FRAMES_PER_LEVEL))
        worker = None
        try:
            threading.stack_size(STACK_BYTES)
            try:
                worker = threading.Thread(target=work, name="brdfx-deep", daemon=True)
                worker.done = done
                worker.start()
            finally:
                threading.stack_size(old_stack)
            _join(worker)
        finally:
            # an interrupt may land anywhere here, even before _join: the worker stops
            # before the limit goes back, whatever raised
            if worker is not None and not done.is_set():
                _stop(worker)
            sys.setrecursionlimit(old_limit)
    if "error" in box:
        raise box["error"]
    return box["value"]


def _join(worker):
    """Wait for the worker; an interrupt meanwhile stops the worker first, then goes on."""
    try:
        worker.done.wait()
    except BaseException:     # Ctrl-C or SIGTERM in this thread
        _stop(worker)
        raise


def _stop(worker):
    """KeyboardInterrupt raised in the worker at its next step; wait until it unwound."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(worker.ident),
                                               ctypes.py_object(KeyboardInterrupt))
    while not worker.done.is_set():
        try:
            worker.done.wait()
        except BaseException:  # a second interrupt: the worker must unwind first
            continue
