"""Printers from the evaluator's resolved GLSL tree to other shading dialects.

    base.py      the shared printer: statements, operators, names (Printer, EmitError)
    cuda.py      CUDA C++ for NVRTC (or, host=True, plain C++17), types and built-ins
                 in cuda_header.py
    glsles.py    GLSL ES 3.00 for WebGL2 (brdfx view)
    hlsl.py      HLSL with a compute entry brdfx_eval (glslang -D compiles it)
    wgsl.py      WGSL with the same entry (wgpu's naga reads it)

    text = translate("x.brdf", "cuda", host=True)   # what `brdfx translate` writes
"""
from __future__ import annotations

import os

from ...brdf.file import BrdfFile
from ...errors import BrdfxError
from .. import program
from . import cuda, glsles, hlsl, wgsl

DIALECTS = ("cuda", "glsles", "hlsl", "wgsl")


def translate(path_or_loaded_file, to: str, host: bool = False) -> str:
    """The self-contained source of a .brdf file (a path, a brdf.file.BrdfFile or a
    loaded glsl.program.BRDF) in dialect `to`:
    - "cuda": the CUDA device header, the file's code and a kernel
      `brdfx_eval(count, dirs, out)`; with host=True plain C++17 ending with
      `extern "C" void brdfx_eval(int count, const float *dirs, const float *params,
      float *out)` (cuda.CudaPrinter.host_entry);
    - "glsles": GLSL ES 3.00 (what `brdfx view` compiles in the browser): the
      parameters' uniforms, the file's code and brdfx_init();
    - "hlsl": HLSL, the file's code and a compute entry brdfx_eval (hlsl.py: set 0,
      binding 0 the directions, 1 the parameters, 2 the colours out);
    - "wgsl": WGSL with the same entry and bindings (wgsl.py)."""
    if to not in DIALECTS:
        raise BrdfxError(f"unknown dialect {to!r} (known: {', '.join(DIALECTS)})")
    if host and to != "cuda":
        raise BrdfxError("host=True is for the cuda dialect (plain C++17)")
    src = path_or_loaded_file
    if isinstance(src, BrdfFile):
        brdf = program.from_file(src)
    elif isinstance(src, program.BRDF):
        brdf = src
    else:
        brdf = program.load(os.fspath(src))
    if to == "cuda":
        return cuda.translate(brdf, host=host, entry="brdfx_eval")
    if to == "hlsl":
        return hlsl.translate(brdf)
    if to == "wgsl":
        return wgsl.translate(brdf)
    return glsles.source(brdf)
