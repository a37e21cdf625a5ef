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
sources compile in parallel into one shared object (give each its own entry name);
the object is kept in a temporary folder under the sources' hash, so a second build
of the same text costs nothing.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..errors import BrdfxError
from ..glsl import emit, program

FLAGS = ("-std=c++17", "-O2", "-ffp-contract=off", "-fno-fast-math", "-fwrapv", "-fPIC",
         "-w")
COMPILERS = ("clang++", "g++")
_LOADED: dict = {}


class CompileError(BrdfxError):
    """The C++ compiler refused a translation (its first lines of output)."""


def compiler() -> str | None:
    """The C++ compiler used here (BRDFX_CXX, else clang++, else g++), or None."""
    chosen = os.environ.get("BRDFX_CXX")
    if chosen:
        return shutil.which(chosen)
    return next((shutil.which(c) for c in COMPILERS if shutil.which(c)), None)


def _cache_dir() -> str:
    d = os.path.join(tempfile.gettempdir(), f"brdfx-host-{os.getuid()}")
    os.makedirs(d, mode=0o700, exist_ok=True)
    return d


def build(sources, jobs: int | None = None) -> ctypes.CDLL:
    """One shared object of the C++ sources (each its own translation unit)."""
    cxx = compiler()
    if cxx is None:
        raise BrdfxError("no C++ compiler found (install clang or g++, or set BRDFX_CXX)")
    sources = list(sources)
    key = hashlib.sha256("\0".join([cxx, *FLAGS, *sources]).encode()).hexdigest()[:24]
    if key in _LOADED:
        return _LOADED[key]
    folder = _cache_dir()
    so = os.path.join(folder, key + ".so")
    if not os.path.exists(so):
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
                        raise CompileError(f"{os.path.basename(cxx)} refused the "
                                           f"translation: {r.stderr.strip()[:2000]}")
            tmp = os.path.join(work, "out.so")
            r = subprocess.run([cxx, "-shared", "-o", tmp, *objs], capture_output=True,
                               text=True)
            if r.returncode:
                raise CompileError(f"linking failed: {r.stderr.strip()[:2000]}")
            os.replace(tmp, so)
    _LOADED[key] = ctypes.CDLL(so)
    return _LOADED[key]


def call(lib, symbol: str, dirs, params) -> np.ndarray:
    """Run `symbol(count, dirs, params, out)` on (count, 15) float32 directions and the
    flat float32 parameter list; returns (count, 3) float32."""
    dirs = np.ascontiguousarray(dirs, dtype=np.float32).reshape(-1, 15)
    params = np.ascontiguousarray(np.asarray(params, dtype=np.float32).reshape(-1))
    if params.size == 0:
        params = np.zeros(1, np.float32)
    out = np.empty((dirs.shape[0], 3), np.float32)
    fn = getattr(lib, symbol)
    fn.restype = None
    fn.argtypes = [ctypes.c_int] + [ctypes.c_void_p] * 3
    fn(dirs.shape[0], dirs.ctypes.data, params.ctypes.data, out.ctypes.data)
    return out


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
