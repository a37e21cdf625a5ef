"""NVIDIA SASS of CUDA C++ through NVIDIA's own compilers from PyPI, no GPU needed.

NVRTC (nvidia-cuda-nvrtc-cu12, called through ctypes) makes PTX with --use_fast_math
(what GLSL's precision rules let a driver do), ptxas (nvidia-cuda-nvcc-cu12) a cubin
for one sm, nvdisasm (nvidia-cuda-nvdisasm) prints its SASS, split per function here.
"""
from __future__ import annotations

import ctypes
import functools
import glob
import importlib.util
import os
import re
import shutil
import subprocess
import tempfile

TARGETS = ("sm_75", "sm_86", "sm_89", "sm_90")


class ToolMissing(Exception):
    """A compiler is not installed; the message says which package provides it."""


def _nvidia_dirs():
    spec = importlib.util.find_spec("nvidia")
    return list(spec.submodule_search_locations) if spec else []


def _find(patterns, what, package):
    for d in _nvidia_dirs():
        for pat in patterns:
            hits = sorted(glob.glob(os.path.join(d, pat)))
            if hits:
                return hits[-1]
    exe = shutil.which(os.path.basename(patterns[0]))
    if exe:
        return exe
    raise ToolMissing(f"{what} not found (pip install {package}, or the extra "
                      "brdfexplorer_export[isa])")


@functools.cache
def tools() -> dict:
    """Paths of libnvrtc, ptxas and nvdisasm; ToolMissing names the missing wheel."""
    return {
        "nvrtc": _find(["cuda_nvrtc/lib/libnvrtc.so*"], "NVRTC", "nvidia-cuda-nvrtc-cu12"),
        "ptxas": _find(["cuda_nvcc/bin/ptxas"], "ptxas", "nvidia-cuda-nvcc-cu12"),
        "nvdisasm": _find(["cuda_nvdisasm/bin/nvdisasm", "*/bin/nvdisasm"], "nvdisasm",
                          "nvidia-cuda-nvdisasm"),
    }


@functools.cache
def _nvrtc():
    lib = ctypes.CDLL(tools()["nvrtc"])
    p = ctypes.c_void_p
    lib.nvrtcCreateProgram.argtypes = [ctypes.POINTER(p), ctypes.c_char_p, ctypes.c_char_p,
                                       ctypes.c_int, p, p]
    lib.nvrtcCompileProgram.argtypes = [p, ctypes.c_int, ctypes.POINTER(ctypes.c_char_p)]
    for f in ("nvrtcGetPTXSize", "nvrtcGetProgramLogSize"):
        getattr(lib, f).argtypes = [p, ctypes.POINTER(ctypes.c_size_t)]
    for f in ("nvrtcGetPTX", "nvrtcGetProgramLog"):
        getattr(lib, f).argtypes = [p, ctypes.c_char_p]
    lib.nvrtcDestroyProgram.argtypes = [ctypes.POINTER(p)]
    return lib


@functools.cache
def compiler_version() -> str:
    lib = _nvrtc()
    major, minor = ctypes.c_int(), ctypes.c_int()
    lib.nvrtcVersion(ctypes.byref(major), ctypes.byref(minor))
    out = subprocess.run([tools()["ptxas"], "--version"], capture_output=True, text=True)
    ptxas = re.search(r"V(\d+\.\d+\.\d+)", out.stdout)
    return (f"NVRTC {major.value}.{minor.value} --use_fast_math, ptxas "
            f"{ptxas.group(1) if ptxas else '?'} -O3")


class CompileError(Exception):
    """The CUDA C++ did not compile: the message carries the compiler's log."""


def ptx(source: str, sm: str) -> str:
    """PTX of source for sm ('sm_90'), through NVRTC with fast math."""
    lib = _nvrtc()
    prog = ctypes.c_void_p()
    if lib.nvrtcCreateProgram(ctypes.byref(prog), source.encode(), b"brdfx.cu", 0,
                              None, None):
        raise CompileError("nvrtcCreateProgram failed")
    try:
        # whole-program mode, as a driver builds a shader: constant tables sit in the
        # constant bank at offsets known to ptxas (c[0x3][R + imm]); relocatable code
        # (-rdc=true, ptxas -c) would load each table's address as a relocation (a MOV
        # and a LEA per table) and add a BSSY/BSYNC pair. A __noinline__ function
        # stays out of line here too, as a subroutine after its kernel's EXIT.
        opts = [f"--gpu-architecture=compute_{sm[3:]}", "--use_fast_math", "-std=c++17"]
        arr = (ctypes.c_char_p * len(opts))(*[o.encode() for o in opts])
        status = lib.nvrtcCompileProgram(prog, len(opts), arr)
        size = ctypes.c_size_t()
        lib.nvrtcGetProgramLogSize(prog, ctypes.byref(size))
        log = ctypes.create_string_buffer(size.value)
        lib.nvrtcGetProgramLog(prog, log)
        if status:
            raise CompileError(log.value.decode(errors="replace"))
        lib.nvrtcGetPTXSize(prog, ctypes.byref(size))
        buf = ctypes.create_string_buffer(size.value)
        lib.nvrtcGetPTX(prog, buf)
        return buf.value.decode()
    finally:
        lib.nvrtcDestroyProgram(ctypes.byref(prog))


def sass(source: str, sm: str):
    """({function: [(opcode, text), ...]}, {function: registers}) of the SASS that
    ptxas makes of source for sm."""
    t = tools()
    text = ptx(source, sm)
    with tempfile.TemporaryDirectory(prefix="brdfx-sass-") as d:
        src, cubin = os.path.join(d, "x.ptx"), os.path.join(d, "x.cubin")
        with open(src, "w") as f:
            f.write(text)
        r = subprocess.run([t["ptxas"], f"-arch={sm}", "-O3", "-v", src, "-o", cubin],
                           capture_output=True, text=True)
        if r.returncode:
            raise CompileError(r.stderr)
        regs = _registers(r.stderr)
        r = subprocess.run([t["nvdisasm"], "-c", cubin], capture_output=True, text=True)
        if r.returncode:
            raise CompileError(r.stderr)
    return _split(r.stdout), regs


_FUNC = re.compile(r"^\s*\.text\.([A-Za-z_$][\w$]*):", re.M)
# a subroutine inside its kernel's section, `$kernel$function:` (whole-program mode)
_SUB = re.compile(r"^\s*\$[A-Za-z_]\w*\$([A-Za-z_]\w*):")
_INSN = re.compile(r"/\*[0-9a-f]{4,}\*/\s+(.*?)\s*;")


def _split(disasm: str) -> dict:
    out, cur = {}, None
    for line in disasm.splitlines():
        m = _FUNC.match(line) or _SUB.match(line)
        if m:
            cur = out.setdefault(m.group(1), [])
            continue
        m = _INSN.search(line)
        if m and cur is not None:
            text = m.group(1)
            words = text.split()
            # a predicate guard (@P0, @!PT) comes before the opcode
            op = words[1] if words[0].startswith("@") and len(words) > 1 else words[0]
            cur.append((op, text))
    return out


def _registers(log: str) -> dict:
    """Registers per function from ptxas -v ('Used N registers')."""
    out, cur = {}, None
    for line in log.splitlines():
        m = re.search(r"Compiling entry function '(\w+)'|Function properties for (\w+)",
                      line)
        if m:
            cur = m.group(1) or m.group(2)
        m = re.search(r"Used (\d+) registers", line)
        if m and cur:
            out[cur] = int(m.group(1))
    return out
