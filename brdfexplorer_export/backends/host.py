"""The host C++ build of a .brdf file's CUDA translation, called from NumPy.

    lib = host.build([source])                    # one shared object, cached by hash
    out = host.call(lib, "brdfx_eval", dirs, params)   # (count, 15) -> (count, 3)
    out = host.evaluate("x.brdf", L, V)           # like program.BRDF.evaluate

The source is what `brdfx translate FILE --to cuda --host` writes
(glsl/emit/cuda.py, host=True): plain C++17 that ends with `extern "C" void
brdfx_eval(int count, const float *dirs, const float *params, float *out)`.
It is compiled with clang++ or g++ so that float32 math stays float32 as the
evaluator computes it: no -ffast-math, -ffp-contract=off (no fused a * b + c the
evaluator does not fuse), -fwrapv (int arithmetic wraps, as GLSL's does). Several
sources compile in parallel into one shared object (give each its own entry name).

Trust: compiled code is machine code run as the user, so it is built and kept only in
a folder the user alone owns (`host/` in the result cache's folder, 0700; its owner,
mode and kind are checked on every use, and a folder another user could write is
refused), and a kept object is loaded only when its SHA-256 is the one this brdfx
recorded when it built it (in the result cache; without one it is built again). It
never runs inside brdfx: each call runs in a child process (host_run.py, ctypes only),
so a crash of the translated code is an error that names the signal, not the end of
brdfx.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .. import cache
from ..errors import BrdfxError
from ..glsl import emit, program

FLAGS = ("-std=c++17", "-O2", "-ffp-contract=off", "-fno-fast-math", "-fwrapv", "-fPIC",
         "-w")
COMPILERS = ("clang++", "g++")
DIGEST = "host-object"   # the result cache's kind for the objects' SHA-256


class CompileError(BrdfxError):
    """The C++ compiler refused a translation (its first line of output)."""


class Crashed(BrdfxError):
    """The translated code died in its child process (a signal, or no result)."""


@dataclass(frozen=True)
class Library:
    """A built shared object: its path in the private folder and its SHA-256."""
    path: str
    digest: str


def compiler() -> str | None:
    """The C++ compiler used here (BRDFX_CXX, else clang++, else g++), or None."""
    chosen = os.environ.get("BRDFX_CXX")
    if chosen:
        return shutil.which(chosen)
    return next((shutil.which(c) for c in COMPILERS if shutil.which(c)), None)


def private_folder() -> str:
    """`host/` under the result cache's folder, made 0700, or BrdfxError when it (or
    the folder holding it) is not the user's alone: a symbolic link, another owner,
    or writable by others."""
    parent = os.path.abspath(cache.directory())
    folder = os.path.join(parent, "host")
    try:
        os.makedirs(parent, mode=0o700, exist_ok=True)
        os.mkdir(folder, 0o700)
    except FileExistsError:
        pass
    except OSError as exc:
        raise BrdfxError(f"cannot make the folder for compiled code: {exc.strerror}",
                         folder) from None
    st = os.lstat(folder)
    up = os.stat(parent)
    why = None
    if not stat.S_ISDIR(st.st_mode):
        why = "it is not a plain folder (a symbolic link, or a file)"
    elif st.st_uid != os.getuid():
        why = f"it belongs to user {st.st_uid}, not to you ({os.getuid()})"
    elif st.st_mode & 0o077:
        why = f"its mode is {stat.S_IMODE(st.st_mode):o}, not 700"
    elif up.st_mode & 0o022 and not up.st_mode & stat.S_ISVTX:
        why = "other users can write the folder that holds it (and replace it)"
    if why:
        raise BrdfxError(f"refusing to build or load compiled code there: {why} (remove "
                         "it, or set BRDFX_CACHE_DIR to a folder of your own)", folder)
    return folder


def _sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def build(sources, jobs: int | None = None) -> Library:
    """One shared object of the C++ sources (each its own translation unit)."""
    cxx = compiler()
    if cxx is None:
        raise BrdfxError("no C++ compiler found (install clang or g++, or set BRDFX_CXX)")
    sources = list(sources)
    key = hashlib.sha256("\0".join([cxx, *FLAGS, *sources]).encode()).hexdigest()[:32]
    folder = private_folder()
    so = os.path.join(folder, key + ".so")
    store = cache.store()
    recorded = store.get(DIGEST, (key,))
    if recorded is not None and os.path.isfile(so) and _sha256(so) == recorded:
        return Library(so, recorded)
    with tempfile.TemporaryDirectory(dir=folder) as work:
        objs = []
        for i, text in enumerate(sources):
            path = os.path.join(work, f"u{i}.cpp")
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
            objs.append(path[:-4] + ".o")
        cmds = [[cxx, *FLAGS, "-c", o[:-2] + ".cpp", "-o", o] for o in objs]
        with ThreadPoolExecutor(jobs or min(len(cmds), os.cpu_count() or 1)) as pool:
            for r in pool.map(lambda c: subprocess.run(c, capture_output=True,
                                                       text=True), cmds):
                if r.returncode:
                    raise CompileError(f"{os.path.basename(cxx)} refused the translation: "
                                       f"{_first_error(r.stderr)}")
        tmp = os.path.join(work, "out.so")
        r = subprocess.run([cxx, "-shared", "-o", tmp, *objs], capture_output=True,
                           text=True)
        if r.returncode:
            raise CompileError(f"linking failed: {_first_error(r.stderr)}")
        digest = _sha256(tmp)
        os.replace(tmp, so)
    store.put(DIGEST, (key,), digest)
    return Library(so, digest)


def _first_error(log: str) -> str:
    """The compiler's first error line, shortened: one line, never its whole log."""
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    line = next((ln for ln in lines if "error" in ln), lines[0] if lines else "no output")
    line = line.split(": error: ", 1)[-1] if ": error: " in line else line
    return line[:200] + ("..." if len(line) > 200 else "")


def call(lib: Library, symbol: str, dirs, params) -> np.ndarray:
    """Run `symbol(count, dirs, params, out)` on (count, 15) float32 directions and the
    flat float32 parameter list, in a child process; returns (count, 3) float32.
    Crashed when the code dies there (its signal named)."""
    dirs = np.ascontiguousarray(dirs, dtype=np.float32).reshape(-1, 15)
    params = np.ascontiguousarray(np.asarray(params, dtype=np.float32).reshape(-1))
    if params.size == 0:
        params = np.zeros(1, np.float32)
    count = dirs.shape[0]
    r = subprocess.run([sys.executable, "-I", "-S", os.path.join(
        os.path.dirname(__file__), "host_run.py"), lib.path, lib.digest, symbol,
        str(count), str(params.size)], input=dirs.tobytes() + params.tobytes(),
        capture_output=True)
    if r.returncode < 0:
        try:
            name = signal.Signals(-r.returncode).name
        except ValueError:
            name = f"signal {-r.returncode}"
        raise Crashed(f"the C++ translation crashed: {name}")
    if r.returncode:
        why = r.stderr.decode("utf-8", "replace").strip().splitlines()
        raise Crashed(f"the C++ translation did not run: "
                      f"{why[-1] if why else f'exit status {r.returncode}'}")
    if len(r.stdout) != count * 12:
        raise Crashed("the C++ translation gave no complete result")
    return np.frombuffer(r.stdout, np.float32).reshape(count, 3).copy()


def parameter_values(parameters, params=None) -> np.ndarray:
    """The flat float list brdfx_eval takes: the file's parameters in file order
    (defaults, overridden by params {name: value}); a colour is three floats."""
    params = dict(params or {})
    out = []
    for p in parameters:
        v = params.pop(p.name, p.default)
        out += list(np.asarray(v, dtype=np.float64).reshape(-1)) if p.kind == "color" \
            else [float(v)]
    if params:
        raise BrdfxError(f"unknown parameter(s): {', '.join(sorted(params))}")
    return np.array(out, np.float32)


def directions(L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0)) -> np.ndarray:
    """(count, 15) float32: L, V, N, X, Y broadcast against each other."""
    arrs = np.broadcast_arrays(*(np.asarray(a, dtype=np.float32) for a in (L, V, N, X, Y)))
    return np.concatenate([a.reshape(-1, 3) for a in arrs], axis=1)


def evaluate(path_or_loaded_file, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0),
             params=None) -> np.ndarray:
    """BRDF(L, V, N, X, Y) of the host build, shaped like program.BRDF.evaluate's."""
    brdf = path_or_loaded_file
    if not isinstance(brdf, program.BRDF):
        brdf = program.from_file(brdf) if not isinstance(brdf, (str, os.PathLike)) \
            else program.load(brdf)
    lib = build([emit.translate(brdf, "cuda", host=True)])
    shape = np.broadcast_shapes(*(np.shape(a) for a in (L, V, N, X, Y)))
    out = call(lib, "brdfx_eval", directions(L, V, N, X, Y),
               parameter_values(brdf.parameters, params))
    return out.reshape(shape)
