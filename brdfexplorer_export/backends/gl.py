"""A real GLSL compiler: run a .brdf snippet in Mesa (llvmpipe) or a GPU via moderngl/EGL.

The snippet is pasted into a `#version 410` vertex shader built like BRDF Explorer's
templates (one uniform per parameter: floats, then bools, then colours) and run with
transform feedback, one vertex per sample, so the compiler sees exactly what BRDF
Explorer's views give it. Compile errors are mapped back to lines of the .brdf file.
"""
from __future__ import annotations

import functools
import os
import re

import numpy as np

from ..brdf.file import BrdfFile, load_file
from ..errors import BrdfxError


class GLUnavailable(RuntimeError):
    """No OpenGL 4.1+ context could be created (no EGL, no Mesa, no moderngl)."""


@functools.lru_cache(maxsize=1)
def _create_context():
    try:
        import moderngl
    except ImportError as exc:
        raise GLUnavailable(f"moderngl is not installed ({exc})") from None
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=410)
    except Exception as exc:  # moderngl raises plain Exception for EGL failures
        raise GLUnavailable(f"no EGL OpenGL context: {exc}") from None
    # a standalone EGL context has no default framebuffer, and a draw call (even one
    # with rasterizer discard, as transform feedback uses) fails without one
    ctx.brdfx_framebuffer = ctx.simple_framebuffer((1, 1))
    ctx.brdfx_framebuffer.use()
    return ctx


def context():
    """The shared standalone context (EGL; llvmpipe here, a GPU where one is present),
    made current and with its framebuffer bound: creating another context (the bench
    probes EGL devices) makes that one current, and other code may bind another
    framebuffer or none in between."""
    ctx = _create_context()
    ctx.__enter__()  # eglMakeCurrent; moderngl keeps no stack that needs unwinding
    ctx.brdfx_framebuffer.use()
    return ctx


def renderer() -> str:
    info = context().info
    return f"{info['GL_RENDERER']} / {info['GL_VERSION']}"


_WRAPPER_HEAD = "#version 410\n"
_WRAPPER_TAIL = """
in vec3 brdfx_in_L;
in vec3 brdfx_in_V;
in vec3 brdfx_in_N;
in vec3 brdfx_in_X;
in vec3 brdfx_in_Y;
out vec3 brdfx_out;
void main()
{
    brdfx_out = BRDF(brdfx_in_L, brdfx_in_V, brdfx_in_N, brdfx_in_X, brdfx_in_Y);
    gl_Position = vec4(0.0);
}
"""


def wrapper_source(bf: BrdfFile) -> tuple[str, int]:
    """(vertex shader text, line number in it where the snippet starts)."""
    head = _WRAPPER_HEAD + bf.uniform_declarations()
    return head + bf.shader + _WRAPPER_TAIL, head.count("\n") + 1


_MESA_LINE = re.compile(r"^\s*\d+:(\d+)\((\d+)\):\s*(.*)$")


def _compile_error(bf: BrdfFile, log: str, first_line: int) -> BrdfxError:
    """The first compiler message, located in the .brdf file where possible."""
    for raw in log.splitlines():
        m = _MESA_LINE.match(raw)
        if m:
            line, col, msg = int(m.group(1)), int(m.group(2)), m.group(3)
            file_line = bf.file_line(line - first_line + 1)
            return BrdfxError(f"GLSL compiler: {msg}", bf.path, file_line,
                              col if file_line else None)
    first = log.strip().splitlines()[0] if log.strip() else "unknown error"
    return BrdfxError(f"GLSL compiler: {first}", bf.path)


class GLProgram:
    """A compiled .brdf snippet with evaluate(L, V, N, X, Y, params) on the GL device."""

    def __init__(self, bf: BrdfFile):
        self.file = bf
        ctx = context()
        source, first_line = wrapper_source(bf)
        try:
            self.program = ctx.program(vertex_shader=source, varyings=["brdfx_out"])
        except Exception as exc:
            raise _compile_error(bf, str(exc), first_line) from None
        self.source = source

    @property
    def parameters(self):
        return self.file.parameters

    def set_params(self, params: dict | None = None) -> None:
        params = dict(params or {})
        for p in self.file.parameters:
            value = params.pop(p.name, p.default)
            if p.name not in self.program:
                continue  # declared but unused: the compiler removed the uniform
            if p.kind == "bool":
                self.program[p.name].value = bool(value)
            elif p.kind == "color":
                self.program[p.name].value = tuple(float(v) for v in value)
            else:
                self.program[p.name].value = float(value)
        if params:
            raise BrdfxError(f"unknown parameter(s): {', '.join(sorted(params))}",
                             self.file.path)

    def evaluate(self, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0), params=None,
                 precision="float32"):
        """BRDF(L, V, N, X, Y) for broadcast (..., 3) inputs, float32, shape (..., 3)."""
        if precision != "float32":
            raise BrdfxError(f"the GL backend computes in float32 only, not {precision}")
        ctx = context()
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float32)
                                       for a in (L, V, N, X, Y)))
        shape = arrays[0].shape[:-1]
        count = int(np.prod(shape)) if shape else 1
        self.set_params(params)
        data = np.concatenate([a.reshape(count, 3) for a in arrays], axis=1)
        vbo = ctx.buffer(np.ascontiguousarray(data, dtype=np.float32).tobytes())
        out = ctx.buffer(reserve=count * 12)
        names = [f"brdfx_in_{k}" for k in "LVNXY"]
        present = [n for n in names if n in self.program]
        fmt = " ".join("3f" if n in present else "12x" for n in names)
        # a snippet that reads none of L, V, N, X, Y has no active inputs, and moderngl
        # refuses a buffer binding without attributes: bind nothing then
        vao = ctx.vertex_array(self.program, [(vbo, fmt, *present)] if present else [])
        try:
            vao.transform(out, vertices=count)
            result = np.frombuffer(out.read(), dtype=np.float32).reshape(*shape, 3)
        finally:
            vao.release()
            vbo.release()
            out.release()
        return result.copy()


def compile_file(path_or_file) -> GLProgram:
    bf = path_or_file if isinstance(path_or_file, BrdfFile) else load_file(path_or_file)
    return GLProgram(bf)


def gl_required() -> bool:
    """CI sets BRDFX_REQUIRE_GL=1 so that a missing GL context fails instead of skipping."""
    return os.environ.get("BRDFX_REQUIRE_GL", "") not in ("", "0")


@functools.lru_cache(maxsize=64)
def _lobe_program(method_name: str, delivery):
    from .. import lobes
    m = lobes.get(method_name)
    g = m.glsl(m, delivery)
    source = ("#version 410\nuniform float brdfx_n;\n"
              + g.source
              + "in float brdfx_c;\nout float brdfx_out;\nvoid main()\n{\n"
              f"    brdfx_out = {m.function_name}(brdfx_c, brdfx_n);\n"
              "    gl_Position = vec4(0.0);\n}\n")
    try:
        return context().program(vertex_shader=source, varyings=["brdfx_out"])
    except Exception as exc:
        raise RuntimeError(f"registry GLSL for {method_name} does not compile: {exc}") from None


def lobe_values(method_name: str, delivery, c, n: float) -> np.ndarray:
    """The registry's GLSL lobe function, compiled and run on the GL device.

    c is rounded to float32 first (what the shader receives); returns float32 values,
    so errors can be taken against the float64 reference at the very same c.
    """
    ctx = context()
    prog = _lobe_program(method_name, delivery)
    c32 = np.ascontiguousarray(np.asarray(c, dtype=np.float32).ravel())
    if "brdfx_n" in prog:
        prog["brdfx_n"].value = float(n)
    vbo = ctx.buffer(c32.tobytes())
    out = ctx.buffer(reserve=max(c32.size, 1) * 4)
    vao = ctx.vertex_array(prog, [(vbo, "f", "brdfx_c")])
    try:
        vao.transform(out, vertices=c32.size)
        values = np.frombuffer(out.read(), dtype=np.float32)[:c32.size].copy()
    finally:
        vao.release()
        vbo.release()
        out.release()
    return values.reshape(np.shape(c))
