"""What `brdfx` does to its own process: signals, and matplotlib's config folder.

- Ctrl-C (SIGINT) raises KeyboardInterrupt and SIGTERM raises `Terminated`, in the
  main thread, so that every clean-up runs (a write removes its temporary file). The
  first of them makes both ignored for the rest of the run: a second Ctrl-C a few
  milliseconds later cannot interrupt that clean-up or the one line main() prints
  (exit 130 for Ctrl-C, 143 = 128 + SIGTERM). While the command's modules are
  imported, the interrupt waits for the imports to end (deferred()).
- matplotlib keeps its config and font cache under HOME and, where it cannot write
  there, warns (six lines) on every import. Then MPLCONFIGDIR is pointed at a
  temporary folder for the run, so every command keeps its one-line promise.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading


class Terminated(BaseException):
    """SIGTERM, unwinding like KeyboardInterrupt (not an Exception: nothing swallows it)."""


class _Held:
    """While imports run (deferred()), a signal is noted, not raised."""
    on = False
    signum: int | None = None


def _raise_signal(signum, frame):
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)     # one interrupt per run: clean-up is not cut
    if _Held.on:
        _Held.signum = signum
        return
    raise _exception(signum)


def _exception(signum) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated()


@contextlib.contextmanager
def deferred():
    """The command's imports with an interrupt held back until they end: raised inside
    an extension module's import it comes out as another error (NumPy's ImportError,
    seen under load), not as the interrupt it was."""
    _Held.on, _Held.signum = True, None
    try:
        yield
    finally:
        _Held.on = False
    if _Held.signum is not None:
        signum, _Held.signum = _Held.signum, None
        raise _exception(signum)


@contextlib.contextmanager
def guarded():
    """Signal handlers and matplotlib's config folder for one run of main()."""
    main_thread = threading.current_thread() is threading.main_thread()
    old = {}
    if main_thread:    # signal handlers can be set only there (main() may run in a thread)
        for s in (signal.SIGINT, signal.SIGTERM):
            old[s] = signal.signal(s, _raise_signal)
    mpl = _matplotlib_folder()
    try:
        yield
    finally:
        if mpl is not None:
            os.environ.pop("MPLCONFIGDIR", None)
            shutil.rmtree(mpl, ignore_errors=True)
        for s, handler in old.items():
            if signal.getsignal(s) is _raise_signal:   # not interrupted: restore
                signal.signal(s, handler)


def _writable(path: str) -> bool:
    """Whether matplotlib could create or write the folder path."""
    while not os.path.exists(path):
        parent = os.path.dirname(path)
        if parent == path:
            return False
        path = parent
    return os.path.isdir(path) and os.access(path, os.W_OK)


def _matplotlib_folder() -> str | None:
    """A temporary MPLCONFIGDIR (returned) when matplotlib's own folders under HOME
    are not writable; None when they are or MPLCONFIGDIR is set."""
    if os.environ.get("MPLCONFIGDIR"):
        return None
    home = os.path.expanduser("~")
    config = os.environ.get("XDG_CONFIG_HOME") or os.path.join(home, ".config")
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(home, ".cache")
    if all(_writable(os.path.join(d, "matplotlib")) for d in (config, cache)):
        return None
    try:
        folder = tempfile.mkdtemp(prefix="brdfx-matplotlib-")
    except OSError:    # no writable temporary folder either: matplotlib says so itself
        return None
    os.environ["MPLCONFIGDIR"] = folder
    return folder
