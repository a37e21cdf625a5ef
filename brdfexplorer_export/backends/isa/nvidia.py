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
import struct
import subprocess
import tempfile

from .. import identity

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


def compiler_identity() -> str:
    """What the SASS depends on besides the source (the result cache's key): the
    versions, the files of NVRTC, ptxas and nvdisasm (SHA-256), and the variables
    those tools read."""
    t = tools()
    env = identity.environment(identity.NVIDIA_PREFIXES)
    return (f"{compiler_version()} {identity.files(t['nvrtc'], t['ptxas'], t['nvdisasm'])}"
            + (f" with {env}" if env else ""))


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


def cubin(source: str, sm: str) -> tuple[bytes, dict]:
    """(cubin, {function: registers}) that ptxas makes of source for sm."""
    text = ptx(source, sm)
    with tempfile.TemporaryDirectory(prefix="brdfx-sass-") as d:
        src, out = os.path.join(d, "x.ptx"), os.path.join(d, "x.cubin")
        with open(src, "w") as f:
            f.write(text)
        r = subprocess.run([tools()["ptxas"], f"-arch={sm}", "-O3", "-v", src, "-o", out],
                           capture_output=True, text=True)
        if r.returncode:
            raise CompileError(r.stderr)
        with open(out, "rb") as f:
            return f.read(), _registers(r.stderr)


def sass(source: str, sm: str):
    """({function: [(opcode, text), ...]}, {function: registers}) of the SASS that
    ptxas makes of source for sm."""
    code, regs = cubin(source, sm)
    return disassemble([code], sm)[0], regs


def disassemble(cubins: list[bytes], sm: str) -> list[dict]:
    """{function: [(opcode, text), ...]} of each cubin, by one nvdisasm run.

    nvdisasm spends about a second starting (1.3 s of CPU on the 2-core box, whatever
    the input), so the code sections of every cubin go end to end into one raw
    instruction binary (`--binary SM90`), and each function is the address range its
    ELF symbol gives: a kernel up to its first subroutine, a subroutine
    (`$kernel$function`, after the kernel's EXIT in whole-program mode) to the next or
    to its section's end, padding included. The instructions are those of nvdisasm's
    ELF mode, and so are the targets: a function's start by its name, any other
    address by a label `.L_x_k` (numbered in address order in its cubin), whose line
    goes before its instruction's text, as AMD listings put their BBn: lines."""
    blob, ranges = bytearray(), []
    for data in cubins:
        code, functions = _code(data)
        ranges.append((len(blob), {name: (len(blob) + lo, len(blob) + hi)
                                   for name, lo, hi in functions}))
        blob += code
    with tempfile.TemporaryDirectory(prefix="brdfx-sass-") as d:
        path = os.path.join(d, "code.bin")
        with open(path, "wb") as f:
            f.write(blob)
        r = subprocess.run([tools()["nvdisasm"], "--binary", "SM" + sm[3:], path],
                           capture_output=True, text=True)
    if r.returncode:
        raise CompileError(r.stderr)
    at = {}
    for line in r.stdout.splitlines():
        m = _INSN.search(line)
        if m:
            text = m.group(2)
            words = text.split()
            # a predicate guard (@P0, @!PT) comes before the opcode
            op = words[1] if words[0].startswith("@") and len(words) > 1 else words[0]
            at[int(m.group(1), 16)] = (op, text)
    return [_labelled(at, functions) for _, functions in ranges]


def _labelled(at: dict, functions: dict) -> dict:
    """One cubin's {function: [(opcode, text), ...]}, its targets named (see
    disassemble). Addresses are the blob's, in at (address: instruction), in functions'
    ranges and in the targets nvdisasm prints."""
    starts = {lo: name for name, (lo, _) in functions.items()}
    targets = sorted({int(m.group(1), 16)
                      for lo, hi in functions.values() for a in range(lo, hi, _INSN_BYTES)
                      if a in at and at[a][0].split(".")[0] in _TARGETED
                      for m in [_TARGET.search(at[a][1])] if m} - set(starts))
    names = {**starts, **{a: f".L_x_{k}" for k, a in enumerate(targets)}}

    def named(a):
        op, text = at[a]
        if op.split(".")[0] in _TARGETED:
            text = _TARGET.sub(lambda m: f"`({names[int(m.group(1), 16)]})", text)
        if a in names and a not in starts:
            text = f"{names[a]}:\n{text}"
        return op, text
    return {name: [named(a) for a in range(lo, hi, _INSN_BYTES) if a in at]
            for name, (lo, hi) in functions.items()}


_TARGETED = {"BRA", "BRX", "JMP", "JMX", "CALL", "RET", "BSSY"}
_TARGET = re.compile(r"\b0x([0-9a-f]+)$")
_INSN = re.compile(r"/\*([0-9a-f]{4,})\*/\s+(.*?)\s*;")
_INSN_BYTES = 16          # every instruction of sm_70 and later


def _elf_sections(data: bytes) -> list[tuple[str, int, bytes, tuple]]:
    """(name, type, contents, header) of each section of an ELF64 little-endian file."""
    shoff, = struct.unpack_from("<Q", data, 0x28)
    entsize, count, names = struct.unpack_from("<HHH", data, 0x3A)
    heads = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * entsize)
             for i in range(count)]
    strings = heads[names][4]

    def name(off):
        return data[strings + off:data.index(b"\0", strings + off)].decode()
    return [(name(h[0]), h[1], data[h[4]:h[4] + h[5]], h) for h in heads]


def _code(data: bytes) -> tuple[bytes, list[tuple[str, int, int]]]:
    """(the code sections laid end to end, [(function, start, end)] byte offsets in it)."""
    sections = _elf_sections(data)
    base, code = {}, bytearray()
    for i, (name, _, body, _) in enumerate(sections):
        if name.startswith(".text."):
            base[i] = len(code)
            code += body
    starts = {}                                        # section -> [(value, name)]
    for name, kind, body, head in sections:
        if kind != 2:                                  # SHT_SYMTAB
            continue
        strtab = sections[head[6]][3][4]
        for k in range(len(body) // 24):
            off, info, _, shndx, value, _ = struct.unpack_from("<IBBHQQ", body, 24 * k)
            if info & 0xF == 2 and shndx in base:      # STT_FUNC in a code section
                sym = data[strtab + off:data.index(b"\0", strtab + off)].decode()
                starts.setdefault(shndx, []).append((value, sym.split("$")[-1]))
    functions = []
    for shndx, found in starts.items():
        found.sort()
        ends = [v for v, _ in found[1:]] + [len(sections[shndx][2])]
        functions += [(name, base[shndx] + value, base[shndx] + end)
                      for (value, name), end in zip(found, ends)]
    return bytes(code), functions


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
