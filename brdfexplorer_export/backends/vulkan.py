"""A .brdf file on Vulkan: its own GLSL, unchanged inside a compute wrapper, compiled by
glslang to SPIR-V and run by wgpu (the `engines` extra) on the first Vulkan adapter,
Mesa's lavapipe on a machine without a GPU.

    prog = VulkanProgram(load_file("x.brdf"))
    prog.evaluate(L, V, N, X, Y, params)      # (..., 3) float32, as GLProgram's
    prog.device                               # "llvmpipe (LLVM 15.0.6, 256 bits)"
    TranslationProgram(bf, "hlsl")            # its HLSL or WGSL translation, the same way

The wrapper is the AMD compiler's (isa/amd.py: the parameters in a std140 uniform block
at binding 0, a bool as a 32-bit uint; L, V, N, X, Y per lane in a storage buffer at
binding 1, 15 floats; the colour out at binding 2; a snippet's own loose uniforms
gathered by glslang -R into a block at binding 3, zero as BRDF Explorer leaves them),
so what runs here is what RADV counts. wgpu reads SPIR-V through naga, which refuses
some of it (a write-only buffer, some GLSL extended instructions): such a file is a
BrdfxError naming naga's reason. A loop whose trip count is only known as it runs is
run by the evaluator first, as on GL (a GPU cannot be stopped inside a dispatch).
"""
from __future__ import annotations

import functools
import importlib.util
import os
import re
import struct
import tempfile

import numpy as np

from ..brdf.file import BrdfFile
from ..errors import BrdfxError
from ..glsl import work
from ..glsl.program import check_work

LOCAL_SIZE = 64
CHUNK = 1 << 20            # lanes per dispatch (a dispatch has at most 65535 groups)
INSTALL = "pip install wgpu, or the extra .[engines]"


class VulkanUnavailable(BrdfxError):
    """No wgpu, glslang or Vulkan adapter here (the message says which)."""


@functools.cache
def missing() -> str | None:
    """None when a file can run on Vulkan here, else why not."""
    import shutil
    if importlib.util.find_spec("wgpu") is None:
        return f"wgpu is not installed ({INSTALL})"
    if shutil.which("glslangValidator") is None:
        return "glslangValidator not found (Debian: apt-get install glslang-tools)"
    return None


def device():
    """(wgpu device, adapter description) of the first Vulkan adapter, one per process
    (a forked worker must not use its parent's)."""
    return _device(os.getpid())


@functools.cache
def _device(pid: int):
    why = missing()
    if why:
        raise VulkanUnavailable(why)
    if not os.environ.get("XDG_RUNTIME_DIR"):   # Mesa's WSI complains on every call
        os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="brdfx-xdg-")
    import logging
    import wgpu
    logging.getLogger("wgpu").setLevel(logging.ERROR)   # naga's notes on each module
    try:
        adapter = wgpu.gpu.request_adapter_sync(power_preference="high-performance")
    except Exception as exc:              # wgpu raises its own kinds
        raise VulkanUnavailable(f"no Vulkan adapter: {str(exc).splitlines()[0][:160]} "
                                "(Debian: apt-get install mesa-vulkan-drivers)") from None
    if adapter is None:
        raise VulkanUnavailable("no Vulkan adapter (Debian: apt-get install "
                                "mesa-vulkan-drivers)")
    info = adapter.info
    return adapter.request_device_sync(), f"{info['device']} ({info['backend_type']})"


def _std140(parameters, values: dict) -> bytes:
    """The parameter block as isa/amd._block declares it, in std140."""
    out = bytearray()
    for p in parameters:
        v = values[p.name]
        if p.kind == "color":
            out += b"\0" * (-len(out) % 16) + struct.pack("<3f", *v)
        elif p.kind == "bool":
            out += b"\0" * (-len(out) % 4) + struct.pack("<I", 1 if v else 0)
        else:
            out += b"\0" * (-len(out) % 4) + struct.pack("<f", v)
    return bytes(out) + b"\0" * (-len(out) % 16)


def _readable(exc) -> str:
    """wgpu's multi-line report as one line: naga's own reason, without its drawing."""
    text = str(exc)
    reasons = [ln.strip(" =") for ln in text.splitlines() if ln.strip().startswith("=")]
    text = reasons[-1] if reasons else " ".join(re.sub("[\u2500-\u257f]", " ", text).split())
    return text[:200]


_GLSLANG = re.compile(r"^ERROR: [^:]*:(\d+): (.*)$")


def _glslang_error(log: str, bf: BrdfFile) -> BrdfxError:
    """glslang's first error, at the file's line (the snippet follows `#line 1`)."""
    for ln in log.splitlines():
        m = _GLSLANG.match(ln)
        if m:
            return BrdfxError("glslang refuses it for Vulkan: " + m.group(2).strip(),
                              bf.path, bf.file_line(int(m.group(1))))
    return BrdfxError("glslang refuses it for Vulkan: " + " ".join(log.split())[:200],
                      bf.path)


class Kernel:
    """A compute pipeline of SPIR-V (bytes) or WGSL (str): bindings 0, 1 ... of set 0
    the buffers of `kinds` ("uniform", "read", "write"), run over lanes of 64."""

    def __init__(self, code, kinds, entry: str, what: str, path):
        import wgpu
        self.dev, self.device = device()
        self.kinds = kinds
        types = {"uniform": wgpu.BufferBindingType.uniform,
                 "read": wgpu.BufferBindingType.read_only_storage,
                 "write": wgpu.BufferBindingType.storage}
        try:
            module = self.dev.create_shader_module(code=code)
            self.layout = self.dev.create_bind_group_layout(entries=[
                {"binding": k, "visibility": wgpu.ShaderStage.COMPUTE,
                 "buffer": {"type": types[t]}} for k, t in enumerate(kinds)])
            self.pipeline = self.dev.create_compute_pipeline(
                layout=self.dev.create_pipeline_layout(bind_group_layouts=[self.layout]),
                compute={"module": module, "entry_point": entry})
        except Exception as exc:          # naga or wgpu refuses the module
            raise BrdfxError(f"wgpu refuses {what}: {_readable(exc)}", path) from None

    def run(self, rows: np.ndarray, fixed: dict) -> np.ndarray:
        """(count, 3) float32 out of (count, 15) direction rows, chunk by chunk; fixed:
        {binding: bytes} of the other inputs; the "write" binding gets the colours."""
        out = np.empty((len(rows), 3), np.float32)
        for start in range(0, len(rows), CHUNK):
            stop = min(len(rows), start + CHUNK)
            out[start:stop] = self._dispatch(rows[start:stop], fixed)
        return out

    def _dispatch(self, rows: np.ndarray, fixed: dict) -> np.ndarray:
        import wgpu
        n = len(rows)
        groups = -(-n // LOCAL_SIZE)
        lanes = groups * LOCAL_SIZE       # every lane of the last group in bounds
        usage = wgpu.BufferUsage
        bufs = []
        for k, kind in enumerate(self.kinds):
            if kind == "write":
                bufs.append(self.dev.create_buffer(size=lanes * 12,
                                                   usage=usage.STORAGE | usage.COPY_SRC))
                continue
            data = fixed.get(k)
            if data is None:              # the directions, padded to whole groups
                padded = np.zeros((lanes, 15), np.float32)
                padded[:n] = rows
                data = padded.tobytes()
            flag = usage.UNIFORM if kind == "uniform" else usage.STORAGE
            bufs.append(self.dev.create_buffer_with_data(data=data.ljust(256, b"\0"),
                                                         usage=flag))
        group = self.dev.create_bind_group(layout=self.layout, entries=[
            {"binding": k, "resource": {"buffer": b, "offset": 0, "size": b.size}}
            for k, b in enumerate(bufs)])
        enc = self.dev.create_command_encoder()
        pass_ = enc.begin_compute_pass()
        pass_.set_pipeline(self.pipeline)
        pass_.set_bind_group(0, group)
        pass_.dispatch_workgroups(groups, 1, 1)
        pass_.end()
        self.dev.queue.submit([enc.finish()])
        wrote = self.kinds.index("write")
        got = np.frombuffer(self.dev.queue.read_buffer(bufs[wrote]), np.float32)
        return got.reshape(lanes, 3)[:n]


class _OnVulkan:
    """What the Vulkan programs share: the file's parameters, and float32 lanes."""
    backend = "vulkan"

    @property
    def parameters(self):
        return self.file.parameters

    def _lanes(self, precision, L, V, N, X, Y):
        """gl.lanes(L, V, N, X, Y): the arrays, their lane shape, the (count, 15) rows."""
        from .gl import lanes
        if precision != "float32":
            raise BrdfxError(f"the {self.backend} backend computes in float32 only, "
                             f"not {precision}")
        return lanes(L, V, N, X, Y)


class VulkanProgram(_OnVulkan):
    """A compiled .brdf file with evaluate(L, V, N, X, Y, params) on Vulkan."""

    def __init__(self, bf: BrdfFile, max_work: int | None = None):
        from .gl import uniform_values
        from .isa import amd
        self.file, self.max_work = bf, max_work
        self._uniforms = uniform_values
        counted = []
        check_work(bf, max_work, counted)
        self._counted = counted[0] if counted else None
        self.source = amd.file_glsl(bf.parameters, bf.shader).replace("writeonly buffer",
                                                                      "buffer")
        try:
            code = amd.spirv(self.source)
        except amd.CompileError as exc:
            raise _glslang_error(str(exc), bf) from None
        # amd's wrapper: the parameters' block, the directions, the colours, and the
        # snippet's own loose uniforms (glslang -R), zero as BRDF Explorer leaves them
        self.kernel = Kernel(code, ["uniform", "read", "write", "uniform"], "main",
                             "its SPIR-V", bf.path)
        self.device = self.kernel.device

    def evaluate(self, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0), params=None,
                 precision="float32"):
        """BRDF(L, V, N, X, Y) for broadcast (..., 3) inputs, float32, shape (..., 3)."""
        arrays, shape, data = self._lanes(precision, L, V, N, X, Y)
        values = self._uniforms(self.file, params)
        if self._counted is not None:
            self._counted.evaluate(*arrays, params=params,
                                   max_work=work.current(self.max_work))
        block = _std140(self.parameters, values)
        return self.kernel.run(data, {0: block, 3: bytes(4096)}).reshape(*shape, 3)


LANGUAGES = ("hlsl", "wgsl")


def hlsl_spirv(text: str) -> bytes:
    """SPIR-V of an HLSL translation: glslangValidator -D -V -S comp -e brdfx_eval."""
    import subprocess
    with tempfile.TemporaryDirectory(prefix="brdfx-hlsl-") as d:
        src, out = os.path.join(d, "x.hlsl"), os.path.join(d, "x.spv")
        with open(src, "w") as f:
            f.write(text)
        r = subprocess.run(["glslangValidator", "-D", "-V", "-S", "comp", "-e", "brdfx_eval",
                            src, "-o", out], capture_output=True, text=True)
        if r.returncode:
            errors = [ln for ln in (r.stdout + r.stderr).splitlines() if "ERROR" in ln]
            raise BrdfxError("glslang refuses the HLSL translation: "
                             + (errors[0] if errors else r.stdout.strip()[-200:]))
        with open(out, "rb") as f:
            return f.read()


class TranslationProgram(_OnVulkan):
    """A .brdf file's HLSL or WGSL translation (glsl/emit: what `brdfx translate`
    writes, with its compute entry brdfx_eval), run on Vulkan: HLSL through glslang's
    HLSL front end to SPIR-V, WGSL as it is (wgpu's naga reads both), with
    evaluate(L, V, N, X, Y, params) as the other backends'. The translation's own loop
    cap stands in for the evaluator's: a lane whose loops were cut gives NaN."""

    def __init__(self, bf: BrdfFile, language: str):
        from ..glsl import emit, program
        if language not in LANGUAGES:
            raise BrdfxError(f"unknown language {language!r} (known: {', '.join(LANGUAGES)})")
        why = missing()
        if why:
            raise VulkanUnavailable(why)
        self.file, self.language, self.backend = bf, language, language
        self.source = emit.translate(program.from_file(bf), language)
        code = self.source
        if language == "hlsl":
            try:
                code = hlsl_spirv(self.source)
            except BrdfxError as exc:
                raise BrdfxError(exc.message, bf.path) from None
        self.kernel = Kernel(code, ["read", "read", "write"], "brdfx_eval",
                             f"the {language.upper()} translation", bf.path)
        self.device = self.kernel.device

    def evaluate(self, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0), params=None,
                 precision="float32"):
        """BRDF(L, V, N, X, Y) for broadcast (..., 3) inputs, float32, shape (..., 3)."""
        from . import host
        _, shape, rows = self._lanes(precision, L, V, N, X, Y)
        values = host.parameter_values(self.parameters, params)
        return self.kernel.run(rows, {1: values.tobytes()}).reshape(*shape, 3)
