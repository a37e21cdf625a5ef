"""`brdfx translate FILE --to cuda|glsles|hlsl|wgsl`: a .brdf file's GLSL as source for
other code."""
from __future__ import annotations

import os

from .. import outputs
from ..errors import BrdfxError, one_line_name
from ..glsl import emit


def add_commands(sub) -> None:
    p = sub.add_parser(
        "translate", help="the file's GLSL as CUDA C++, host C++17, GLSL ES 3.00, HLSL or WGSL "
        "source",
        description="Print the self-contained source that `brdfx isa` (CUDA, sm_*) and "
        "`brdfx view` (GLSL ES 3.00) compile, from the evaluator's own tree of the "
        "file's GLSL, with GLSL's meaning kept (order of writing operands, out/inout "
        "copies, swizzle writes). With --to cuda --host: plain C++17 (no CUDA header) "
        "ending with extern \"C\" void brdfx_eval(int count, const float *dirs, const "
        "float *params, float *out): dirs 15 floats per sample (L, V, N, X, Y), params "
        "the file's parameters in file order (a float or bool one float, a colour "
        "three), out 3 floats per sample. With --to hlsl or --to wgsl: a compute entry "
        "brdfx_eval (64 a group) with the same three buffers at bindings 0, 1, 2 of set "
        "0; `glslangValidator -D -V -S comp -e brdfx_eval` compiles the HLSL, WebGPU the "
        "WGSL, and `brdfx eval --backend hlsl|wgsl` runs them on Vulkan.")
    p.add_argument("file", metavar="FILE", help="an analytic .brdf file")
    p.add_argument("--to", required=True, choices=emit.DIALECTS,
                   help="cuda (CUDA C++; with --host plain C++17), glsles (WebGL2), hlsl "
                   "(Unreal, Unity, DXC, glslang) or wgsl (WebGPU)")
    p.add_argument("--host", action="store_true",
                   help="with --to cuda: plain C++17 for a CPU compiler, with brdfx_eval")
    p.add_argument("-o", "--output", default=outputs.STDOUT, metavar="OUT",
                   help="the file to write (default: standard output)")
    p.add_argument("--force", action="store_true",
                   help="overwrite OUT even if brdfx did not write it")
    p.set_defaults(func=run_translate)


def run_translate(args) -> int:
    if args.host and args.to != "cuda":
        raise BrdfxError("--host is for --to cuda (plain C++17)")
    outputs.resolve(args.output, args.force)      # before the work
    text = emit.translate(args.file, args.to, host=args.host)
    # the name escaped to one line: a newline in it would end the comment
    mark = (f"// {outputs.SEALED} brdfx translate {one_line_name(os.path.basename(args.file))} "
            f"--to {args.to}{' --host' if args.host else ''}\n")
    if args.to == "glsles":   # `#version` must stay the first line
        first, rest = text.split("\n", 1)
        text = f"{first}\n{mark}{rest}"
    else:
        text = mark + text
    text = outputs.seal(text)
    outputs.write(args.output, text, args.force)
    return 0
