"""The one door to a real GLSL compiler: Mesa (llvmpipe) or a GPU via moderngl/EGL.

Everything the project runs on GL goes through here: the context and the device choice
(`context`, `device`), one compiler of compute shaders with located errors
(`compute_shader`) and one runner (`run`: float32 storage buffers in, one float32
buffer out). On top of it: `GLProgram`, a .brdf file's BRDF() in a GLSL 4.30 compute
shader (one uniform per parameter, declared as BRDF Explorer's templates declare them:
floats, then bools, then colours), and `lobe_values`, a lobe function f(c, n) alone.
The bench's timing harness compiles with `compute_shader` and dispatches the same
programs; compile errors are mapped back to lines of the .brdf file.
"""
from __future__ import annotations

import functools
import re

import numpy as np

from ..brdf.file import BrdfFile
from ..errors import BrdfxError
from ..glsl import work
from ..glsl.program import check_work
from . import sigint

LOCAL_SIZE = 64
SOFTWARE = ("llvmpipe", "softpipe", "swrast", "lavapipe")
KINDS = ("llvmpipe", "gpu")


class GLUnavailable(RuntimeError):
    """No OpenGL 4.3+ context could be created (no EGL, no Mesa, no moderngl)."""


def _standalone(**kw):
    try:
        import moderngl
    except ImportError as exc:
        raise GLUnavailable(f"moderngl is not installed ({exc})") from None
    try:
        return moderngl.create_standalone_context(backend="egl", require=430, **kw)
    except Exception as exc:  # moderngl raises plain Exception for EGL failures
        raise GLUnavailable(f"no EGL OpenGL 4.3 context: {exc}") from None


@functools.lru_cache(maxsize=1)
def _create_context():
    return _standalone()


def context():
    """The shared standalone context (EGL; llvmpipe here, a GPU where one is present),
    made current: creating another context (device() probes EGL devices) makes that
    one current."""
    ctx = _create_context()
    ctx.__enter__()  # eglMakeCurrent; moderngl keeps no stack that needs unwinding
    return ctx


def renderer(ctx=None) -> str:
    info = (ctx or context()).info
    return f"{info['GL_RENDERER']} / {info['GL_VERSION']}"


def is_software(renderer_name: str) -> bool:
    return any(s in renderer_name.lower() for s in SOFTWARE)


def kind_of(ctx) -> str:
    return "llvmpipe" if is_software(ctx.info["GL_RENDERER"]) else "gpu"


_OTHER: dict[str, object] = {}
_WHY: dict[str, str] = {}


def device(kind: str = "llvmpipe"):
    """A GL 4.3+ context of the asked kind: llvmpipe (software) or a GPU: the shared
    context when it is of that kind, else the first EGL device that is (tried once per
    process). BrdfxError when none fits."""
    if kind not in KINDS:
        raise BrdfxError(f"no GL device of kind {kind!r} (choose from {', '.join(KINDS)})")
    try:
        ctx = context()
    except GLUnavailable as exc:
        raise BrdfxError(f"{kind}: {exc}") from None
    if kind_of(ctx) == kind:
        return ctx
    if kind not in _OTHER:
        _OTHER[kind], tried = None, []
        for index in range(8):
            try:
                other = _standalone(device_index=index)
            except GLUnavailable as exc:   # kept for the message; the next may serve
                tried.append(f"device {index}: {exc}")
                continue
            if kind_of(other) == kind:
                _OTHER[kind] = other
                break
            tried.append(f"device {index}: {other.info['GL_RENDERER']}")
            other.release()
        _WHY[kind] = "; ".join(tried[:2])
    if _OTHER[kind] is None:
        raise BrdfxError(f"{kind}: no such EGL device here (the default context is "
                         f"{ctx.info['GL_RENDERER']}; {_WHY[kind]})")
    _OTHER[kind].__enter__()
    return _OTHER[kind]


# ---------------------------------------------------------------- compile and run

_MESA_LINE = re.compile(r"^\s*\d+:(\d+)\((\d+)\):\s*(.*)$")


def _compile_error(log: str, what: str, bf: BrdfFile | None, first_line: int) -> BrdfxError:
    """The first compiler message, located in the .brdf file where possible."""
    for raw in log.splitlines():
        m = _MESA_LINE.match(raw)
        if m and bf is not None:
            line, col, msg = int(m.group(1)), int(m.group(2)), m.group(3)
            file_line = bf.file_line(line - first_line + 1)
            return BrdfxError(f"GLSL compiler: {msg}", bf.path, file_line,
                              col if file_line else None)
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    errs = [ln for ln in lines if "error" in ln.lower()] or lines[:3]
    text = " ".join(errs[:2])[:300] if errs else "unknown error"
    return BrdfxError(f"GLSL compiler ({what}): {text}", bf.path if bf else None)


def compute_shader(ctx, source: str, what: str, bf: BrdfFile | None = None,
                   first_line: int = 0):
    """source compiled as a compute shader on ctx; a compile error is a BrdfxError
    (located in bf when the snippet starts at first_line of source)."""
    try:
        with sigint.ends_process():     # Ctrl-C ends the process while Mesa compiles
            return ctx.compute_shader(source)
    except Exception as exc:  # moderngl reports compile errors as plain Exception
        raise _compile_error(str(exc), what, bf, first_line) from None


def set_uniforms(shader, values: dict) -> None:
    """Set the uniforms the compiler kept (an unused one is removed: skipped)."""
    for name, value in values.items():
        if name in shader:
            shader[name].value = value


def run(ctx, shader, count: int, inputs=(), out_per_item: int = 1,
        uniforms: dict | None = None) -> np.ndarray:
    """Dispatch shader over count items: inputs (float32 arrays) bound to storage
    buffers 0, 1, ..., the output (count x out_per_item float32) to the next binding,
    `brdfx_count` set to count. Returns the output, shape (count, out_per_item)."""
    ctx.__enter__()   # current: another context (device(), context()) may be since
    bufs = [ctx.buffer(np.ascontiguousarray(a, dtype=np.float32).tobytes())
            for a in inputs]
    out = ctx.buffer(reserve=max(count * out_per_item, 1) * 4)
    try:
        for i, b in enumerate(bufs):
            b.bind_to_storage_buffer(i)
        out.bind_to_storage_buffer(len(bufs))
        set_uniforms(shader, {**(uniforms or {}), "brdfx_count": count})
        shader.run((count + LOCAL_SIZE - 1) // LOCAL_SIZE)
        res = np.frombuffer(out.read(), dtype=np.float32)[:count * out_per_item].copy()
    finally:
        for b in bufs:
            b.release()
        out.release()
    return res.reshape(count, out_per_item)


# ---------------------------------------------------------------- a .brdf file

_FILE_HEAD = f"""#version 430
layout(local_size_x = {LOCAL_SIZE}) in;
layout(std430, binding = 0) readonly buffer BrdfxIn {{ float brdfx_in[]; }};
layout(std430, binding = 1) writeonly buffer BrdfxOut {{ float brdfx_out[]; }};
uniform uint brdfx_count;
"""
_FILE_TAIL = """
vec3 brdfx_vec(uint i, uint k)
{
    return vec3(brdfx_in[15u * i + 3u * k], brdfx_in[15u * i + 3u * k + 1u],
                brdfx_in[15u * i + 3u * k + 2u]);
}
void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= brdfx_count)
        return;
    vec3 f = BRDF(brdfx_vec(i, 0u), brdfx_vec(i, 1u), brdfx_vec(i, 2u), brdfx_vec(i, 3u),
                  brdfx_vec(i, 4u));
    brdfx_out[3u * i] = f.x;
    brdfx_out[3u * i + 1u] = f.y;
    brdfx_out[3u * i + 2u] = f.z;
}
"""


def wrapper_source(bf: BrdfFile) -> tuple[str, int]:
    """(compute shader text, line number in it where the snippet starts)."""
    head = _FILE_HEAD + bf.uniform_declarations()
    return head + bf.shader + _FILE_TAIL, head.count("\n") + 1


def uniform_values(bf: BrdfFile, params: dict | None = None) -> dict:
    """{parameter: uniform value} of a file: its defaults, overridden by params."""
    params = dict(params or {})
    out = {}
    for p in bf.parameters:
        value = params.pop(p.name, p.default)
        out[p.name] = (bool(value) if p.kind == "bool" else
                       tuple(float(v) for v in value) if p.kind == "color"
                       else float(value))
    if params:
        raise BrdfxError(f"unknown parameter(s): {', '.join(sorted(params))}", bf.path)
    return out


def lanes(L, V, N, X, Y):
    """(the five broadcast float32 arrays, their lane shape, (count, 15) rows L V N X Y)."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float32) for a in (L, V, N, X, Y)))
    shape = arrays[0].shape[:-1]
    count = int(np.prod(shape)) if shape else 1
    return arrays, shape, np.concatenate([a.reshape(count, 3) for a in arrays], axis=1)


class GLProgram:
    """A compiled .brdf file with evaluate(L, V, N, X, Y, params) on the GL device."""

    def __init__(self, bf: BrdfFile, max_work: int | None = None):
        self.file = bf
        self.max_work = max_work
        counted = []
        check_work(bf, max_work, counted)   # Mesa cannot be stopped once it compiles
        # a loop whose trip count is known only as it runs (`while (true)`, a bound
        # from a slider): llvmpipe would stop it at a cap of its own and give that
        # value; the evaluator runs it first on the same samples and refuses what
        # it refuses, so GL never answers with a capped value
        self._counted = counted[0] if counted else None
        self.source, first_line = wrapper_source(bf)
        self.shader = compute_shader(context(), self.source, "BRDF", bf, first_line)

    @property
    def parameters(self):
        return self.file.parameters

    def uniforms(self, params: dict | None = None) -> dict:
        return uniform_values(self.file, params)

    def evaluate(self, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0), params=None,
                 precision="float32"):
        """BRDF(L, V, N, X, Y) for broadcast (..., 3) inputs, float32, shape (..., 3)."""
        if precision != "float32":
            raise BrdfxError(f"the GL backend computes in float32 only, not {precision}")
        arrays, shape, data = lanes(L, V, N, X, Y)
        count = len(data)
        uniforms = self.uniforms(params)
        if self._counted is not None:
            self._counted.evaluate(*arrays, params=params,
                                   max_work=work.current(self.max_work))
        out = run(context(), self.shader, count, [data], 3, uniforms)
        return out.reshape(*shape, 3)


# ---------------------------------------------------------------- a lobe alone

_LOBE = f"""#version 430
layout(local_size_x = {LOCAL_SIZE}) in;
layout(std430, binding = 0) readonly buffer BrdfxIn {{ float brdfx_cn[]; }};
layout(std430, binding = 1) writeonly buffer BrdfxOut {{ float brdfx_f[]; }};
uniform uint brdfx_count;
%(lobe)s
void main()
{{
    uint i = gl_GlobalInvocationID.x;
    if (i < brdfx_count)
        brdfx_f[i] = %(call)s(brdfx_cn[2u * i], brdfx_cn[2u * i + 1u]);
}}
"""

_LOBES: dict[tuple, object] = {}


def lobe_run(ctx, glsl: str, function_name: str, c, n) -> np.ndarray:
    """f(c, n) of a lobe's GLSL (`float function_name(float c, float n)` and its
    helpers) on ctx, c and n rounded to float32; float32 values shaped like c."""
    key = (id(ctx), glsl, function_name)
    if key not in _LOBES:
        _LOBES[key] = compute_shader(ctx, _LOBE % {"lobe": glsl, "call": function_name},
                                     function_name)
    c32 = np.asarray(c, dtype=np.float32).ravel()
    n32 = np.broadcast_to(np.asarray(n, dtype=np.float32), np.shape(c)).ravel()
    if c32.size == 0:
        return np.zeros(np.shape(c), dtype=np.float32)
    out = run(ctx, _LOBES[key], c32.size, [np.stack([c32, n32], axis=1)])
    return out.reshape(np.shape(c))


def lobe_values(method_name: str, delivery, c, n) -> np.ndarray:
    """The registry's GLSL lobe function (as exported) run on the shared context."""
    from .. import lobes
    m = lobes.get(method_name)
    g = m.glsl(m, delivery)
    return lobe_run(context(), g.source, m.function_name, c, n)
