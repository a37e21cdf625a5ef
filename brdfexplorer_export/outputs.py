"""The one output policy: every file any brdfx command writes goes through here.

- Regular files only: a path that exists and is not a regular file (a folder, a device,
  a FIFO, a socket) is refused; `-` means standard output where a command allows it.
- A symlink is followed and its target replaced atomically; the link itself stays.
- A file that brdfx did not write is never overwritten without `force` (--force).
  "Written by brdfx" means the marker MARK appears in the file's first or last
  4 KiB: .brdf files and text tables carry it in their header line, JSON in its
  "generator" field (the first key), PNG and SVG in their metadata (near the start),
  PDF in its Info dictionary (near the end).
- Atomic writes: a temporary file beside the target, then a rename, so a reader never
  sees half a file and a failure leaves the old file intact.
- `Plan` checks every path of a command before any work (with --force, that check
  approves replacing those files later in the same command), creates its folders, and
  on failure removes the folders it created that are still empty.
- JSON: one encoder (`to_json`); NaN and infinities, which JSON has no literal for, are
  written as the strings "NaN", "Infinity" and "-Infinity" (what Python's float() and
  JavaScript's Number() read back); NumPy scalars and arrays become plain numbers and
  lists.
"""
from __future__ import annotations

import json
import math
import os
import stat
import sys
import tempfile

import numpy as np

from .version import __version__
from .errors import BrdfxError

MARK = "brdfexplorer_export"
GENERATOR = f"{MARK} {__version__}"
_PROBE = 4096
STDOUT = "-"
_APPROVED: set[str] = set()   # real paths a Plan checked with force: this process may replace them


def written_by_brdfx(path) -> bool:
    """True when the file at path carries MARK in its first or last 4 KiB."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(_PROBE)
            size = fh.seek(0, os.SEEK_END)
            fh.seek(max(0, size - _PROBE))
            tail = fh.read()
    except OSError:
        return False
    mark = MARK.encode()
    return mark in head or mark in tail


def resolve(path, force: bool = False) -> str:
    """The real file to write for `path` (symlinks followed), checked against the
    policy; BrdfxError (exit 2) naming the path otherwise."""
    path = os.fspath(path)
    if path == STDOUT:
        return path
    if os.path.islink(path) and not os.path.exists(path):
        raise BrdfxError("is a symlink to a missing file; brdfx does not create link "
                         "targets", path)
    real = os.path.realpath(path)
    try:
        st = os.stat(real)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise BrdfxError(f"cannot write: {exc.strerror}", path) from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise BrdfxError("is a folder, not a file", path)
        if not stat.S_ISREG(st.st_mode):
            raise BrdfxError("exists and is not a regular file (a device, FIFO or "
                             "socket); brdfx writes regular files only", path)
        if not force and real not in _APPROVED and not written_by_brdfx(real):
            raise BrdfxError("exists and was not written by brdfx; use --force to "
                             "overwrite it", path)
    folder = os.path.dirname(real)
    if not os.path.isdir(folder):
        raise BrdfxError("cannot write: the folder does not exist", path)
    if not os.access(folder, os.W_OK):
        raise BrdfxError("cannot write: the folder is not writable", path)
    return real


def write(path, content, force: bool = False, suffix: str = "") -> str:
    """Write content to path under the policy; returns path.

    content: text (UTF-8, "\\n" line ends), bytes, or a function that writes to the
    binary file object it is given (a matplotlib figure's savefig).
    """
    path = os.fspath(path)
    real = resolve(path, force)
    if real == STDOUT:
        return _to_stdout(content)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".brdfx-", suffix=suffix,
                                   dir=os.path.dirname(real))
    except OSError as exc:
        raise BrdfxError(f"cannot write: {exc.strerror}", path) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            if callable(content):
                content(fh)
            else:
                fh.write(content.encode("utf-8") if isinstance(content, str) else content)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, real)
    except BaseException as exc:   # interrupts included: never leave the temporary file
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise BrdfxError(f"cannot write: {exc.strerror}", path) from None
        raise
    return path


def _to_stdout(content) -> str:
    if callable(content):
        content(sys.stdout.buffer)
    elif isinstance(content, bytes):
        sys.stdout.buffer.write(content)
    else:
        sys.stdout.write(content)
    sys.stdout.flush()
    return STDOUT


class Plan:
    """The outputs of one command: checked together before any work is done, folders
    created on demand, and on failure the folders this plan created removed again if
    they are still empty (a failed command leaves nothing behind)."""

    def __init__(self, force: bool = False):
        self.force = force
        self.created: list[str] = []

    def folder(self, path) -> str:
        path = os.fspath(path)
        missing = []
        probe = os.path.abspath(path)
        while not os.path.exists(probe):
            missing.append(probe)
            probe = os.path.dirname(probe)
        if not os.path.isdir(probe):
            raise BrdfxError("cannot create the output folder: a parent is a file", path)
        for p in reversed(missing):
            try:
                os.mkdir(p)
            except OSError as exc:
                raise BrdfxError(f"cannot create output folder: {exc.strerror}",
                                 path) from None
            self.created.append(p)
        if not os.path.isdir(path):
            raise BrdfxError("is not a folder", path)
        return path

    def check(self, *paths) -> None:
        for p in paths:
            if p is not None:
                real = resolve(p, self.force)
                if self.force:
                    _APPROVED.add(real)

    def write(self, path, content, suffix: str = "") -> str:
        return write(path, content, self.force, suffix)

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is not None:
            for p in reversed(self.created):
                try:
                    os.rmdir(p)
                except OSError:
                    pass
        return False


# ---------------------------------------------------------------- JSON

def plain(x):
    """x with NumPy types made plain and non-finite floats as their string names."""
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        if math.isfinite(x):
            return x
        return "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")
    return x


def to_json(data, indent: int | None = 1) -> str:
    """The one JSON form of every brdfx output (see the module docstring)."""
    if isinstance(data, dict) and "generator" not in data:
        data = {"generator": GENERATOR, **data}
    return json.dumps(plain(data), indent=indent, allow_nan=False) + "\n"
