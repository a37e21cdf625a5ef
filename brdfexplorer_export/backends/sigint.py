"""Ctrl-C while a C library holds the interpreter (Mesa compiling a shader).

moderngl calls the GL compiler without releasing the GIL, so Python's SIGINT handler
(KeyboardInterrupt) would run only when the compile ends, which for a huge shader is
minutes or never. Inside `ends_process()` SIGINT goes to a C-level handler that ends
the process at once with the CLI's line for an interrupt and status 130; the Python
handler is put back after. Outside the main thread, or with SIGINT ignored, nothing
changes.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import threading

_MESSAGE = b"brdfx: interrupted\n"
_HANDLER_TYPE = ctypes.CFUNCTYPE(None, ctypes.c_int)


def _on_sigint(signum):
    os.write(2, _MESSAGE)
    os._exit(130)


_HANDLER = _HANDLER_TYPE(_on_sigint)   # kept alive: the C library holds its address


@contextlib.contextmanager
def ends_process():
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) in (signal.SIG_IGN, None):
        yield
        return
    libc = ctypes.CDLL(None)
    libc.signal.restype = ctypes.c_void_p
    libc.signal.argtypes = (ctypes.c_int, _HANDLER_TYPE)
    previous = signal.getsignal(signal.SIGINT)
    libc.signal(signal.SIGINT, _HANDLER)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)   # Python's own C handler again
