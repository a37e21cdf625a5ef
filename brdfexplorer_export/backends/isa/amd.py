"""AMD GPU assembly of a .brdf file's own GLSL: glslang to SPIR-V, Mesa RADV (ACO) to ISA.

The file's shader text is compiled unchanged inside a compute wrapper: the parameters
in a std140 uniform block (glslang lays a block's bool out as a 32-bit uint, SPIR-V has
no externally visible bool), L, V, N, X and Y read per lane from a storage buffer (a
renderer's frame varies per pixel), BRDF called and its result stored. RADV runs on
its null device with RADV_FORCE_FAMILY, one worker process per family (radv.py).
"""
from __future__ import annotations

import functools
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile

from .. import identity

# the project's target names -> Mesa 22.3's RADV_FORCE_FAMILY names
FAMILIES = {"gfx1100": "gfx1100", "gfx1030": "navi21", "gfx1010": "navi10", "gfx900": "vega10"}
TARGETS = tuple(FAMILIES)
ICD = "/usr/share/vulkan/icd.d/radeon_icd.x86_64.json"
_UNIFORM_TYPES = {"float": "float", "bool": "bool", "color": "vec3"}


class ToolMissing(Exception):
    """glslang, RADV or the Vulkan binding is not installed (the message says which)."""


class CompileError(Exception):
    """glslang or RADV refused the shader: the message carries the log."""


@functools.cache
def missing() -> str | None:
    """None when the AMD targets can run, else why not."""
    if shutil.which("glslangValidator") is None:
        return "glslangValidator not found (Debian: apt-get install glslang-tools)"
    if not os.path.exists(os.environ.get("BRDFX_RADV_ICD", ICD)):
        return f"RADV not found at {ICD} (Debian: apt-get install mesa-vulkan-drivers)"
    if importlib.util.find_spec("vulkan") is None:
        return "the Vulkan binding is missing (pip install vulkan, or the extra [isa])"
    return None


_HEAD = """#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer brdfx_inputs { float brdfx_in[]; };
layout(std430, binding = 2) writeonly buffer brdfx_outputs { float brdfx_out[]; };
"""


def _block(params) -> str:
    """The uniform block of (name, kind) parameters; empty when there are none."""
    if not params:
        return ""
    members = "".join(f"    {_UNIFORM_TYPES[k]} {n};\n" for n, k in params)
    return f"layout(std140, binding = 0) uniform brdfx_parameters {{\n{members}}};\n"


def file_glsl(parameters, shader: str) -> str:
    """The compute shader of a whole .brdf file (BrdfFile.parameters, .shader)."""
    read = ", ".join(f"brdfx_v(brdfx_i + {3 * k}u)" for k in range(5))
    return (_HEAD + _block([(p.name, p.kind) for p in parameters]) + "#line 1\n" + shader
            + "\nvec3 brdfx_v(uint k) { return vec3(brdfx_in[k], brdfx_in[k + 1u], "
              "brdfx_in[k + 2u]); }\n"
              "void main()\n{\n    uint brdfx_i = 15u * gl_GlobalInvocationID.x;\n"
              f"    vec3 brdfx_r = BRDF({read});\n"
              "    uint brdfx_o = 3u * gl_GlobalInvocationID.x;\n"
              "    brdfx_out[brdfx_o] = brdfx_r.x;\n    brdfx_out[brdfx_o + 1u] = brdfx_r.y;\n"
              "    brdfx_out[brdfx_o + 2u] = brdfx_r.z;\n}\n")


def lobe_glsl(code: str, function: str, n_mode: str) -> str:
    """The compute shader of one lobe function `float F(float c, float n)` alone: c per
    lane, n from a uniform block ("uniform", as from a slider) or per lane ("lane")."""
    if n_mode == "uniform":
        head, n = _block([("n", "float")]), "n"
        c = "brdfx_in[gl_GlobalInvocationID.x]"
    else:
        head, n = "", "brdfx_in[2u * gl_GlobalInvocationID.x + 1u]"
        c = "brdfx_in[2u * gl_GlobalInvocationID.x]"
    return (_HEAD + head + "#line 1\n" + code
            + f"\nvoid main()\n{{\n    brdfx_out[gl_GlobalInvocationID.x] = {function}({c}, {n});\n}}\n")


def spirv(glsl: str) -> bytes:
    """SPIR-V of a compute shader through glslangValidator -V (-R when the snippet
    declares its own loose uniforms: glslang then gathers them into a block)."""
    with tempfile.TemporaryDirectory(prefix="brdfx-spv-") as d:
        src, out = os.path.join(d, "x.comp"), os.path.join(d, "x.spv")
        with open(src, "w") as f:
            f.write(glsl)
        cmd = ["glslangValidator", "-V", "-R", "--sdub", "brdfx_defaults", "0", "3", src, "-o", out]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode:
            raise CompileError(r.stdout + r.stderr)
        with open(out, "rb") as f:
            return f.read()


def radv_environment(target: str, runtime_dir: str) -> dict:
    env = dict(os.environ)
    env.update({"VK_ICD_FILENAMES": os.environ.get("BRDFX_RADV_ICD", ICD),
                "RADV_FORCE_FAMILY": FAMILIES[target], "XDG_RUNTIME_DIR": runtime_dir,
                "MESA_SHADER_CACHE_DISABLE": "true"})
    return env


def compile_many(spirvs: list[bytes], target: str) -> list[dict]:
    """RADV statistics and assembly of each SPIR-V module for target, in one worker."""
    why = missing()
    if why:
        raise ToolMissing(why)
    with tempfile.TemporaryDirectory(prefix="brdfx-radv-") as d:
        runtime = os.path.join(d, "xdg")
        os.mkdir(runtime, 0o700)
        paths = []
        for k, code in enumerate(spirvs):
            paths.append(os.path.join(d, f"{k}.spv"))
            with open(paths[-1], "wb") as f:
                f.write(code)
        r = subprocess.run([sys.executable, "-m", f"{__package__}.radv", *paths],
                           capture_output=True, text=True, env=radv_environment(target, runtime))
    if r.returncode:
        raise CompileError(f"RADV ({target}) failed: {r.stderr.strip()[-2000:]}")
    results = json.loads(r.stdout)
    want = f"(RADV {FAMILIES[target].upper()})"
    for res in results:   # the null device names the family it was forced to
        if want not in res["device"]:
            raise CompileError(f"RADV gave {res['device']!r}, not the {target} family")
    return results


# set by radv_environment itself: the user's values of these change nothing
_OWN_VARIABLES = ("VK_ICD_FILENAMES", "RADV_FORCE_FAMILY", "MESA_SHADER_CACHE_DISABLE")


def compiler_version() -> str:
    """The compilers' versions, as reports name them, with the variables that steer
    Mesa where any is set (ACO_DEBUG=noopt counts other code)."""
    env = identity.environment(identity.MESA_PREFIXES, _OWN_VARIABLES)
    return _versions(os.environ.get("BRDFX_RADV_ICD", ICD)) + (f" with {env}" if env else "")


def compiler_identity() -> str:
    """What RADV's output depends on besides the shader (the result cache's key): the
    versions, the files of glslang, the ICD and its driver (SHA-256), and the
    variables that steer Mesa."""
    icd = os.environ.get("BRDFX_RADV_ICD", ICD)
    files = identity.files(shutil.which("glslangValidator"), icd, _driver(icd))
    return f"{compiler_version()} {files}"


@functools.cache
def _versions(icd: str) -> str:
    out = subprocess.run(["glslangValidator", "--version"], capture_output=True, text=True)
    glslang = out.stdout.splitlines()[0].split(":", 1)[-1].strip() if out.stdout else "?"
    return f"glslang {glslang} + Mesa RADV/ACO {_mesa_version(icd)} (null device)"


def _driver(icd: str) -> str | None:
    """The driver library the ICD file names (None: unreadable)."""
    try:
        with open(icd) as f:
            path = json.load(f)["ICD"]["library_path"]
    except (OSError, KeyError, ValueError, TypeError):
        return None
    return path if os.path.isabs(path) else os.path.join(os.path.dirname(icd), path)


def _mesa_version(icd: str) -> str:
    path = _driver(icd)
    if path is None:
        return "?"
    r = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "mesa-vulkan-drivers"],
                       capture_output=True, text=True) if shutil.which("dpkg-query") else None
    return r.stdout.strip() if r is not None and r.returncode == 0 else os.path.basename(path)
