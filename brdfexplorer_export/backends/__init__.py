"""Running a .brdf file: the NumPy GLSL evaluator, a real GLSL compiler (gl.py, the
one GL door) or Vulkan (vulkan.py: glslang's SPIR-V run by wgpu); isa/ counts GPU
compilers' instructions.

Both backends return an object with `.file` (the loaded brdf.file.BrdfFile: the file
is read once and travels with its program), `.parameters` (its Parameter list, file
order) and `.evaluate(L, V, N, X, Y, params=None, precision="float32")` -> (..., 3).
Views, checks and error tables call open_brdf() so they can run on either; a backend
that is not available here is a BrdfxError naming the file (exit status 2), never a
silent switch to the other one.
"""
from __future__ import annotations

import functools
import os

from ..brdf.file import BrdfFile, load_file
from ..errors import BrdfxError

BACKENDS = ("numpy", "gl", "vulkan", "hlsl", "wgsl")
BACKEND_HELP = ("numpy (the NumPy GLSL evaluator, default), gl (a real GLSL compiler: "
                "Mesa llvmpipe or a GPU, float32 only) or vulkan (the GLSL through glslang "
                "to SPIR-V, run by wgpu: lavapipe or a GPU, float32 only), hlsl or wgsl (the "
                "file's HLSL or WGSL translation, run the same way)")


class BackendUnavailable(BrdfxError):
    """The asked backend cannot run here (no EGL context, no moderngl): an
    environment problem, not a property of the file."""


def open_brdf(source, backend: str = "numpy"):
    """source: a path or a BrdfFile. backend: "numpy" (the evaluator) or "gl" (Mesa/GPU)."""
    if backend not in BACKENDS:
        raise BrdfxError(f"unknown backend {backend!r} (choose from {', '.join(BACKENDS)})")
    if backend == "numpy":
        from ..glsl.program import from_file, load
        return from_file(source) if isinstance(source, BrdfFile) else load(os.fspath(source))
    bf = source if isinstance(source, BrdfFile) else load_file(source)
    if backend in ("vulkan", "hlsl", "wgsl"):
        from .vulkan import TranslationProgram, VulkanProgram, VulkanUnavailable
        try:
            return VulkanProgram(bf) if backend == "vulkan" else TranslationProgram(bf, backend)
        except VulkanUnavailable as exc:
            raise BackendUnavailable(f"the {backend} backend is not available: {exc.message}",
                                     bf.path) from None
    from .gl import GLProgram, GLUnavailable
    try:
        return GLProgram(bf)
    except GLUnavailable as exc:
        raise BackendUnavailable(f"the gl backend is not available: {exc}; try "
                                 "--backend numpy",
                                 bf.path if isinstance(source, BrdfFile)
                                 else os.fspath(source)) from None


@functools.lru_cache(maxsize=64)
def _open_cached(path: str, mtime: float, backend: str):
    return open_brdf(path, backend=backend)


def open_program(path, backend: str = "numpy"):
    """open_brdf(path, backend), cached per (path, modification time, backend)."""
    path = os.fspath(path)
    try:
        mtime = os.stat(path).st_mtime
    except OSError as exc:
        raise BrdfxError(f"cannot read: {exc.strerror}", path) from None
    return _open_cached(os.path.abspath(path), mtime, backend)
