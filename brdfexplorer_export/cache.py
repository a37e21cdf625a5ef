"""The result cache: measured results that are pure functions of their inputs, kept
between runs in one SQLite file.

    value = cache.get_or_compute("isa", (target, text, compiler), compute)

The key is a SHA-256 of the kind, the parts (everything the result depends on: the
program text as compiled, the target, the compiler's identity and version, the sample
plan and precision) and the package version, so a new release or compiler misses.
Values are counts, error figures and fitted coefficients: JSON with tuples and NumPy
arrays tagged, so a hit returns exactly what the miss computed. Timings (kind
"timing") are written but read back only with `--reuse-timings`: they belong to a
machine and a moment.

Where: $BRDFX_CACHE_DIR, else $XDG_CACHE_HOME/brdfexplorer_export, else
~/.cache/brdfexplorer_export. SQLite in WAL mode with a busy timeout: two brdfx
processes at once both write, neither loses an entry. A cache that cannot be used
(corrupt, unreadable, read-only, disk full) is said once on stderr and bypassed; a
value that does not decode is a miss. brdfx opens only a file it made (its header
carries APPLICATION_ID) and never changes or removes another. Every run also keeps
its results in memory, so the stages of one run (bench, select, fit in the demo)
share them without decoding.
"""
from __future__ import annotations

import base64
import errno
import hashlib
import json
import os
import sqlite3
import stat
import sys
import tempfile
import threading
import urllib.parse

from .version import __version__

SCHEMA = 2   # 2: files carry APPLICATION_ID
FILE = "results.sqlite"
TIMING = "timing"
_TABLE = ("CREATE TABLE IF NOT EXISTS results (key TEXT PRIMARY KEY, kind TEXT NOT NULL, "
          "value TEXT NOT NULL)")


def directory() -> str:
    d = os.environ.get("BRDFX_CACHE_DIR")
    if d:
        return d
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "brdfexplorer_export")


# ------------------------------------------------------------------ values
# JSON, with tuples and NumPy arrays as one-key objects under a tag that no result's
# own dict key starts with ("\u0000")
_TUPLE, _ARRAY = "\u0000t", "\u0000a"


def encode(value) -> str:
    return json.dumps(_tag(value), separators=(",", ":"), allow_nan=True)


def decode(text: str):
    return json.loads(text, object_hook=_untag)


def _tag(x):
    if isinstance(x, tuple):
        return {_TUPLE: [_tag(v) for v in x]}
    if isinstance(x, list):
        return [_tag(v) for v in x]
    if isinstance(x, dict):
        if not all(isinstance(k, str) and not k.startswith("\u0000") for k in x):
            raise TypeError("cache values' dict keys are strings")
        return {k: _tag(v) for k, v in x.items()}
    if isinstance(x, (bool, int, float, str)) or x is None:
        return x
    import numpy as np
    if isinstance(x, np.ndarray):
        a = np.ascontiguousarray(x)
        return {_ARRAY: [a.dtype.str, list(a.shape), base64.b64encode(a.tobytes()).decode()]}
    if isinstance(x, np.generic):
        return _tag(x.item())
    raise TypeError(f"cannot cache a {type(x).__name__}")


def _untag(d: dict):
    if len(d) == 1:
        if _TUPLE in d:
            return tuple(d[_TUPLE])
        if _ARRAY in d:
            import numpy as np
            dtype, shape, data = d[_ARRAY]
            return np.frombuffer(base64.b64decode(data), dtype=dtype).reshape(shape).copy()
    return d


_CODE: list[str] = []


def code_identity() -> str:
    """The package version and a digest of its source: a changed working copy (an
    editable install between releases) computes afresh, never reads an old result."""
    if not _CODE:
        h = hashlib.sha256()
        root = os.path.dirname(os.path.abspath(__file__))
        for folder, _, files in sorted(os.walk(root)):
            for name in sorted(files):
                if name.endswith((".py", ".js", ".html", ".frag")):
                    path = os.path.join(folder, name)
                    h.update(os.path.relpath(path, root).encode() + b"\0")
                    with open(path, "rb") as f:
                        h.update(f.read())
        _CODE.append(f"{__version__}+{h.hexdigest()[:16]}")
    return _CODE[0]


def key(kind: str, parts) -> str:
    text = json.dumps([SCHEMA, code_identity(), kind, _tag(parts)], separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


# ------------------------------------------------------------------ the store
# brdfx's own SQLite files carry this number in their header (PRAGMA application_id,
# bytes 68-71): a file without it is not brdfx's, and brdfx neither opens, changes
# nor removes it.
APPLICATION_ID = 0x62726478     # "brdx"


class Unusable(Exception):
    """The cache cannot be used as it stands: one true sentence says why."""


def _ours(path: str) -> bool | None:
    """True: a file brdfx made (its header says so, whatever the rest holds); False:
    another file; None: no file there. Read through SQLite itself: opening and closing
    the file with a descriptor of our own would drop every POSIX lock this process
    holds on it (SQLite's locks of a connection still open), and another process could
    then write under them and corrupt the file."""
    if not os.path.lexists(path):
        return None
    try:
        db = sqlite3.connect(f"file:{urllib.parse.quote(path)}?mode=ro", uri=True,
                             timeout=30.0)
        try:
            return db.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
        finally:
            db.close()
    except sqlite3.DatabaseError:
        pass
    # SQLite cannot read it (another kind of file, or brdfx's own damaged beyond its
    # header): its header's bytes decide, read directly (no live connection is lost:
    # a file SQLite cannot read has none)
    try:
        with open(path, "rb") as f:
            head = f.read(100)
    except OSError:
        return False
    return (len(head) == 100 and head[:16] == b"SQLite format 3\0"
            and int.from_bytes(head[68:72], "big") == APPLICATION_ID)


def _unmarked_cache(path: str) -> bool:
    """Whether an unmarked file has the schema of brdfx's first caches (read-only look:
    it is not brdfx's to open for writing)."""
    try:
        db = sqlite3.connect(f"file:{urllib.parse.quote(path)}?mode=ro", uri=True)
        try:
            version = db.execute("PRAGMA user_version").fetchone()[0]
            tables = db.execute("SELECT sql FROM sqlite_master").fetchall()
        finally:
            db.close()
    except sqlite3.Error:
        return False
    return version == 1 and tables[:1] == [(_TABLE.replace(" IF NOT EXISTS", ""),)]


def _state(folder: str, path: str) -> None:
    """Unusable when the folder or the file is not what a cache can be."""
    if os.path.lexists(folder) and not os.path.isdir(folder):
        raise Unusable(f"{folder} is a file, not a folder (BRDFX_CACHE_DIR names the "
                       "cache's folder)")
    if os.path.lexists(path) and not os.path.isfile(path):
        raise Unusable(f"{path} is not a regular file; left alone")
    if os.path.exists(path):
        ours = _ours(path)
        if not ours and _unmarked_cache(path):
            raise Unusable(f"{path} looks like the cache of an earlier brdfx (made before "
                           "brdfx marked its files); left alone: remove it to start afresh")
        if not ours:
            raise Unusable(f"{path} is not a brdfx cache (no brdfx mark in its header); "
                           "left alone: move it away, or set BRDFX_CACHE_DIR to another "
                           "folder")
        if not os.access(path, os.W_OK) or not os.stat(path).st_mode & stat.S_IWUSR:
            raise Unusable(f"{path} is read-only; results are computed and not kept "
                           "(make it writable, or set BRDFX_CACHE_DIR)")


def _create(folder: str, path: str) -> None:
    """A new cache file, made whole under another name and linked into place, so no
    process ever sees a file without brdfx's mark; if another process linked its own
    first, that one is used."""
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=FILE + ".new-", dir=folder)
    os.close(fd)
    try:
        db = sqlite3.connect(tmp, isolation_level=None)
        try:
            db.execute(f"PRAGMA application_id={APPLICATION_ID}")
            db.execute(f"PRAGMA user_version={SCHEMA}")
            db.execute(_TABLE)
            db.execute("PRAGMA journal_mode=WAL")
        finally:
            db.close()
        try:
            os.link(tmp, path)
        except FileExistsError:
            pass
        except OSError:          # a file system without hard links: rename, unless taken
            if not os.path.exists(path):
                os.replace(tmp, path)
    finally:
        for suffix in ("", "-wal", "-shm"):
            try:
                os.remove(tmp + suffix)
            except FileNotFoundError:
                pass


def _sentence(exc) -> str:
    """What an SQLite or OS failure means for the cache, in one sentence."""
    text = str(exc)
    if isinstance(exc, Unusable):
        return text
    if "disk is full" in text or getattr(exc, "errno", None) == errno.ENOSPC:
        return "the disk is full; results are computed and not kept"
    if "readonly" in text or isinstance(exc, PermissionError):
        return "it cannot be written; results are computed and not kept"
    if isinstance(exc, sqlite3.DatabaseError):
        return (f"it is damaged ({text}); results are computed and not kept "
                "(`brdfx cache clear` removes it)")
    return f"{text}; results are computed and not kept"


class Store:
    """One cache folder. Every failure of the file turns the store off (said once)."""

    def __init__(self, folder: str | None = None, *, enabled: bool = True,
                 reuse_timings: bool = False, stream=None):
        self.folder = folder or directory()
        self.path = os.path.join(self.folder, FILE)
        self.enabled = enabled
        self.reuse_timings = reuse_timings
        self.stream = stream
        self.quiet = False       # a forked child: its parent says what is wrong
        self.hits = self.misses = 0
        self.broken: str | None = None
        self._db = None
        self._memory: dict[str, str] = {}     # key -> encoded value, this run's
        self._lock = threading.Lock()

    # --- failures
    def _off(self, exc) -> None:
        if self.broken is None:
            self.broken = _sentence(exc)
            if not self.quiet:
                print(f"brdfx: warning: result cache {self.path} not used: {self.broken}",
                      file=self.stream or sys.stderr)
        self._close()

    def _close(self) -> None:
        if self._db is not None:
            try:
                self._db.close()
            except sqlite3.Error:   # closing a broken file: nothing left to save
                pass
            self._db = None

    def _connect(self):
        if self._db is None:
            _state(self.folder, self.path)
            if not os.path.exists(self.path):
                _create(self.folder, self.path)
                _state(self.folder, self.path)
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None,
                                 check_same_thread=False)
            try:
                if db.execute("PRAGMA application_id").fetchone()[0] != APPLICATION_ID:
                    raise Unusable(f"{self.path} is not a brdfx cache; left alone")
                db.execute("PRAGMA journal_mode=WAL")
                db.execute("PRAGMA synchronous=NORMAL")
                if db.execute("PRAGMA user_version").fetchone()[0] != SCHEMA:
                    # brdfx's own file of another schema (an older brdfx): its entries
                    # mean other things; start this schema's table afresh. Asked again
                    # under the write lock: a second process that saw it too must not
                    # drop the table the first has made and begun to fill
                    db.execute("BEGIN IMMEDIATE")
                    if db.execute("PRAGMA user_version").fetchone()[0] != SCHEMA:
                        db.execute("DROP TABLE IF EXISTS results")
                        db.execute(_TABLE)
                        db.execute(f"PRAGMA user_version={SCHEMA}")
                    db.execute("COMMIT")
                db.execute("SELECT count(*) FROM results").fetchone()
            except BaseException:
                db.close()
                raise
            self._db = db
        return self._db

    def _usable(self) -> bool:
        return self.enabled and self.broken is None

    # --- entries
    def get(self, kind: str, parts, default=None):
        """The cached value, or default on a miss (timings: only with reuse_timings)."""
        k = key(kind, parts)
        with self._lock:
            text = self._memory.get(k)
            # a timing of an earlier run is read only when asked; this run's always
            if text is None and self._usable() and (kind != TIMING or self.reuse_timings):
                try:
                    row = self._connect().execute(
                        "SELECT value FROM results WHERE key = ?", (k,)).fetchone()
                except (sqlite3.Error, OSError, Unusable) as exc:
                    self._off(exc)
                    row = None
                text = row[0] if row is not None and isinstance(row[0], str) else None
            if text is not None:
                try:
                    value = decode(text)     # a fresh copy: callers may change it
                except (ValueError, TypeError, KeyError):
                    pass                     # an entry that does not decode: a miss
                else:
                    self._memory[k] = text
                    self.hits += 1
                    return value
            self.misses += 1
            return default

    def put(self, kind: str, parts, value) -> None:
        k = key(kind, parts)
        text = encode(value)          # a value that cannot be encoded is a bug: raise
        with self._lock:
            self._memory[k] = text
            if not self._usable():
                return
            try:
                self._connect().execute(
                    "INSERT OR REPLACE INTO results (key, kind, value) VALUES (?, ?, ?)",
                    (k, kind, text))
            except (sqlite3.Error, OSError, Unusable) as exc:
                self._off(exc)

    # --- brdfx cache info / clear
    def info(self) -> dict:
        """Where, how big, how many entries of each kind; Unusable (its sentence) when
        the file is not brdfx's, damaged or read-only."""
        out = {"path": self.path, "exists": os.path.exists(self.path), "entries": 0,
               "bytes": 0, "kinds": {}}
        _state(self.folder, self.path)
        for suffix in ("", "-wal", "-shm"):
            try:
                out["bytes"] += os.path.getsize(self.path + suffix)
            except OSError:     # no WAL or shared-memory file: nothing to add
                pass
        if out["exists"]:
            try:
                db = self._connect()
                out["kinds"] = dict(db.execute(
                    "SELECT kind, count(*) FROM results GROUP BY kind ORDER BY kind"))
            except (sqlite3.Error, OSError) as exc:
                self._close()
                raise Unusable(f"{self.path}: {_sentence(exc)}") from None
            out["entries"] = sum(out["kinds"].values())
        return out

    def clear(self) -> int | None:
        """Remove every entry; returns how many there were (None: brdfx's file was
        damaged and is removed). Unusable, touching nothing, for a file that is not
        brdfx's or that cannot be written."""
        self._memory.clear()
        _state(self.folder, self.path)
        if not os.path.exists(self.path):
            return 0
        try:
            db = self._connect()
            n = db.execute("SELECT count(*) FROM results").fetchone()[0]
            db.execute("DELETE FROM results")
            db.execute("VACUUM")
            return n
        except sqlite3.DatabaseError as exc:
            self._close()
            if "disk is full" in str(exc) or "readonly" in str(exc):
                raise Unusable(f"{self.path}: {_sentence(exc)}") from None
            # damaged, and brdfx's own (its header says so): the file itself goes
            for suffix in ("", "-wal", "-shm"):
                if os.path.exists(self.path + suffix):
                    os.remove(self.path + suffix)
            return None


_STORE: Store | None = None


def store() -> Store:
    global _STORE
    if _STORE is None:
        _STORE = Store()
    return _STORE


_INHERITED: list = []


def _in_child() -> None:
    """After a fork: the parent's SQLite connection is not the child's to use (SQLite
    forbids it) nor to close (so it is held, never freed); the child opens its own
    when it needs one."""
    if _STORE is not None:
        _INHERITED.append(_STORE._db)
        _STORE._db = None
        _STORE._lock = threading.Lock()
        _STORE.quiet = True      # what is wrong with the cache is the parent's to say


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_in_child)


def configure(*, enabled: bool = True, reuse_timings: bool = False) -> Store:
    """The process's store from the command's options (--no-cache, --reuse-timings).
    With $BRDFX_CACHE_STATS set, the hit counts are said on stderr at exit (for
    tools/bench_cli.py)."""
    global _STORE
    if _STORE is not None:      # one connection a process: the last run's is done
        _STORE._close()
    _STORE = Store(enabled=enabled, reuse_timings=reuse_timings)
    if os.environ.get("BRDFX_CACHE_STATS") and not _SAID:
        import atexit
        atexit.register(_say_stats)
        _SAID.append(True)
    return _STORE


_SAID: list = []


def _say_stats() -> None:
    s = store()
    print(f"brdfx: cache: {s.hits} hits, {s.misses} misses"
          f"{'' if s._usable() else ' (cache off)'}", file=sys.stderr)


def get_or_compute(kind: str, parts, compute):
    """The cached value of (kind, parts), or compute() stored under it."""
    s = store()
    missing = object()
    value = s.get(kind, parts, missing)
    if value is missing:
        value = compute()
        s.put(kind, parts, value)
    return value


def stats() -> dict:
    s = store()
    return {"hits": s.hits, "misses": s.misses, "path": s.path,
            "enabled": s._usable()}
