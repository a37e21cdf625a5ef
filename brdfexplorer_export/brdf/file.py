"""The .brdf data model: a reader with BRDF Explorer's loader semantics and a writer.

Loader facts (shared/BRDF_EXPLORER.md, checked against BRDF Explorer's BRDFBase.cpp):
line 1 up to its first space must be `analytic`; every later line whose trimmed form is
blank or starts with `#` is dropped, inside the shader too; `::begin X` / `::end X`
open and close sections, which do not nest; parameter lines are `float NAME MIN MAX
DEFAULT`, `bool NAME 0|1`, `color NAME R G B`. Where BRDF Explorer would silently
accept garbage (an unreadable number), this reader refuses with file, line and column.
"""
from __future__ import annotations

import math
import os
import re
import stat
import warnings
from dataclasses import dataclass, field

from ..errors import BrdfxError

# Tokens per shader: a 1 MB table of numbers is about 200000; denser text (`n+n+...`)
# is refused by the GLSL tokenizer (glsl/tokens.py), which keeps every load or refusal
# within a stated time; export refuses up front a table that would exceed it.
MAX_TOKENS = 400000
# Bytes of any file brdfx reads as input: checked before reading (a regular file's
# size), or read up to it and refused (a FIFO, /dev/zero); 16 MiB is 16x the largest
# table the exporter writes within MAX_TOKENS.
MAX_BYTES = 16 << 20

# Names BRDF Explorer's shader templates already declare (uniforms, inputs/outputs,
# globals and functions, read from its src/shaderTemplates): a parameter with one of
# these names would be declared twice and the view would fail to compile.
TEMPLATE_NAMES = frozenset("""
aspect brightness exposure gamma incidentPhi incidentTheta nearPlane_dist phiD phiV
renderWithIBL sampleMultOn showChroma thetaD thetaH thickness useBRDFImportance
useIBLImportance useLogPlot useMIS useNDotL useThetaHSquared nSamples passNumber
samplingMode stepSize totalSamples normalMatrix envRotMatrix envRotMatrixInverse
modelViewMatrix projectionMatrix Sampler imageSlice marginalProbTex probTex resultTex
measuredData measuredDataAniso envCube CellOffset CellSize RenderOrigin RenderSize
texDims viewport_size TextColor colorMask drawColor incidentVector
MITER_LIMIT M_PI PI_ antialias RGB2L texCoord v_texCoord vtx_position vtx_texCoord
albedoData eyeSpaceVert v_albedoData worldSpaceVert fragColor
BlinnPDF BlinnSample CosinePDF CosineSample MISPowerHeuristic PolarPDF PolarSample
Sqr UniformPDF UniformSample hammersleySample modifyLog rand PhiDiff2Index
PhiIn2Index ThetaIn2Index ThetaOut2Index phi_diff_index theta_diff_index
theta_half_index BRDF computeWithAreaLight computeWithDirectionalLight
computeWithPointLight rotate rotate_vector main
""".split())

# GLSL 4.10 keywords, reserved words and the built-in functions a snippet may call:
# a uniform with one of these names is a compile error or hides the built-in.
GLSL_RESERVED = frozenset("""
attribute const uniform varying layout centroid flat smooth noperspective patch sample
break continue do for while switch case default if else subroutine in out inout
float double int void bool true false invariant discard return mat2 mat3 mat4 dmat2
dmat3 dmat4 mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 vec2 vec3
vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 dvec2 dvec3 dvec4 uint uvec2 uvec3 uvec4
lowp mediump highp precision sampler1D sampler2D sampler3D samplerCube struct
common partition active asm class union enum typedef template this goto inline noinline
volatile public static extern external interface long short half fixed unsigned
superp input output hvec2 hvec3 hvec4 fvec2 fvec3 fvec4 sizeof cast namespace using
radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log
exp2 log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf
min max clamp mix step smoothstep isnan isinf floatBitsToInt intBitsToFloat fma frexp
ldexp length distance dot cross normalize faceforward reflect refract matrixCompMult
outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
greaterThanEqual equal notEqual any all not texture
""".split())

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
KINDS = ("float", "bool", "color")


@dataclass(frozen=True)
class Parameter:
    """One slider, check box or colour: `default` is float, bool or an (r, g, b) tuple."""
    kind: str
    name: str
    default: object
    min: float | None = None
    max: float | None = None
    line: int | None = None  # where it was read, for messages; not part of equality
    __hash__ = None

    def __eq__(self, other):
        return (isinstance(other, Parameter) and
                (self.kind, self.name, self.default, self.min, self.max) ==
                (other.kind, other.name, other.default, other.min, other.max))


@dataclass
class BrdfFile:
    parameters: list[Parameter] = field(default_factory=list)
    shader: str = ""                   # shader lines, each followed by "\n"
    shader_lines: list[int] = field(default_factory=list)  # file line of each
    comments: list[str] = field(default_factory=list)      # header comment lines
    is_func: str | None = None
    path: str | None = None

    def uniform_declarations(self) -> str:
        """The uniforms BRDF Explorer inserts: floats, then bools, then colours."""
        glsl_type = {"float": "float", "bool": "bool", "color": "vec3"}
        out = []
        for kind in KINDS:
            out += [f"uniform {glsl_type[kind]} {p.name};\n"
                    for p in self.parameters if p.kind == kind]
        return "".join(out)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def file_line(self, shader_line: int) -> int | None:
        """File line number of a 1-based line of `shader`."""
        if 1 <= shader_line <= len(self.shader_lines):
            return self.shader_lines[shader_line - 1]
        return None


# ---------------------------------------------------------------- reading

# what C++'s `>>` reads whole as a float (Python's float() also takes `1_0` as 10);
# inf and nan pass here to be refused as not finite
_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity|nan)\Z",
                     re.I)


def _float_token(tok: str, what: str, path, line_no: int, col: int) -> float:
    if not _NUMBER.match(tok):
        raise BrdfxError(f"{what}: syntax error: {tok!r} is not a number", path, line_no,
                         col)
    value = float(tok)
    if not math.isfinite(value):
        raise BrdfxError(f"{what}: {tok!r} is not finite", path, line_no, col)
    if abs(value) > 3.4028234663852886e38:    # BRDF Explorer's float slider holds inf
        raise BrdfxError(f"{what}: {tok!r} does not fit in a float32", path, line_no, col)
    return value


def _parse_parameter(raw: str, path, line_no: int) -> Parameter:
    tokens = [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", raw)]
    kind, kcol = tokens[0]
    counts = {"float": 5, "bool": 3, "color": 5}
    if kind not in counts:
        raise BrdfxError(f"unknown parameter type {kind!r} (expected float, bool or color)",
                         path, line_no, kcol)
    if len(tokens) < counts[kind]:
        raise BrdfxError(f"{kind} parameter needs {counts[kind] - 1} fields after "
                         f"'{kind}', found {len(tokens) - 1}", path, line_no,
                         len(raw.rstrip()) + 1)
    if len(tokens) > counts[kind]:
        raise BrdfxError(f"unexpected text {tokens[counts[kind]][0]!r} after {kind} "
                         "parameter", path, line_no, tokens[counts[kind]][1])
    name, ncol = tokens[1]
    problem = name_problem(name)
    if problem:
        raise BrdfxError(problem, path, line_no, ncol)
    if kind == "bool":
        tok, col = tokens[2]
        if tok not in ("0", "1"):
            raise BrdfxError(f"bool {name}: default must be 0 or 1, got {tok!r}",
                             path, line_no, col)
        return Parameter("bool", name, tok == "1", line=line_no)
    values = [_float_token(t, f"{kind} {name}", path, line_no, c) for t, c in tokens[2:]]
    if kind == "color":
        return Parameter("color", name, tuple(values), line=line_no)
    lo, hi, default = values
    if lo > hi:
        raise BrdfxError(f"float {name}: minimum {tokens[2][0]} is above maximum "
                         f"{tokens[3][0]} (no slider has that range)", path, line_no,
                         tokens[2][1])
    if not lo <= default <= hi:
        message = (f"{path or '<input>'}:{line_no}:{tokens[4][1]}: float {name}: default "
                   f"{tokens[4][0]} is outside [{tokens[2][0]}, {tokens[3][0]}]; BRDF "
                   "Explorer's slider clamps it")
        if message not in _WARNED:   # once, however often the file is read
            _WARNED.add(message)
            warnings.warn(message, OutOfRangeDefault, stacklevel=2)
    return Parameter("float", name, default, lo, hi, line=line_no)


_WARNED: set[str] = set()


class OutOfRangeDefault(UserWarning):
    """A float parameter's default lies outside its slider's range (loaded, said once)."""


def name_problem(name: str) -> str | None:
    """Why name cannot be a parameter (BRDF Explorer declares one uniform per
    parameter in its templates), or None."""
    if not _IDENT.match(name or ""):
        return f"parameter name {name!r} is not a GLSL identifier"
    if name in TEMPLATE_NAMES:
        return (f"parameter name {name!r} collides with a name BRDF Explorer's shader "
                "templates declare")
    if name in GLSL_RESERVED or name.startswith("gl_") or "__" in name:
        return f"parameter name {name!r} is reserved in GLSL"
    return None


def loads_file(text: str, path: str | None = None) -> BrdfFile:
    """Parse .brdf text into a BrdfFile (raises BrdfxError with file/line/column)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    first = lines[0].strip() if lines else ""
    kind = first.split(" ")[0]
    if kind == "bparam":
        raise BrdfxError("a bparam file names measured data; only analytic .brdf files "
                         "can be evaluated", path, 1, 1)
    if kind != "analytic":
        raise BrdfxError("line 1 must be 'analytic' (BRDF Explorer refuses the file "
                         f"otherwise), found {first[:40]!r}", path, 1, 1)
    out = BrdfFile(path=path)
    section = ""
    seen_section = False
    shader, shader_lines, is_func = [], [], []
    names: dict[str, int] = {}
    for line_no, line in enumerate(lines[1:], start=2):
        line = line.rstrip("\r")
        trimmed = line.strip()
        if not trimmed:
            continue
        if trimmed.startswith("#"):
            if not seen_section:
                out.comments.append(trimmed[1:].removeprefix(" "))
            continue
        indent = len(line) - len(line.lstrip())
        tokens = trimmed.split()
        if tokens[0] in ("::begin", "::end"):
            seen_section = True
            target = tokens[1] if len(tokens) > 1 else ""
            if tokens[0] == "::begin":
                if section:
                    raise BrdfxError(f"'::begin {target}' inside section {section!r} "
                                     "(sections do not nest)", path, line_no, indent + 1)
                section = target
            else:
                if target != section:
                    raise BrdfxError(f"'::end {target}' does not close the open section "
                                     f"{section or '(none)'!r}", path, line_no, indent + 1)
                section = ""
            continue
        if section == "parameters":
            p = _parse_parameter(line, path, line_no)
            if p.name in names:
                raise BrdfxError(f"parameter {p.name!r} is declared twice (first on line "
                                 f"{names[p.name]})", path, line_no, indent + 1)
            names[p.name] = line_no
            out.parameters.append(p)
        elif section == "shader":
            shader.append(line)
            shader_lines.append(line_no)
        elif section == "isFunc":
            is_func.append(line)
        # lines outside any section, or in unknown sections, are ignored like BRDF
        # Explorer does (it only prints a warning for an unknown section)
    out.shader = "".join(s + "\n" for s in shader)
    out.shader_lines = shader_lines
    out.is_func = "".join(s + "\n" for s in is_func) if is_func else None
    return out


def read_bytes(path, limit: int = MAX_BYTES) -> bytes:
    """A file's bytes, at most limit: a larger regular file is refused before it is
    read, anything else (a FIFO, a device) when its limit + 1st byte arrives."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            st = os.fstat(fh.fileno())
            if stat.S_ISDIR(st.st_mode):
                raise BrdfxError("is a folder, not a file", path)
            if stat.S_ISREG(st.st_mode) and st.st_size > limit:
                raise BrdfxError(f"is {st.st_size / 2 ** 20:.1f} MiB; brdfx reads input "
                                 f"files of at most {limit / 2 ** 20:g} MiB", path)
            data = fh.read(limit + 1)
    except IsADirectoryError:
        raise BrdfxError("is a folder, not a file", path) from None
    except OSError as exc:
        raise BrdfxError(f"cannot read: {exc.strerror}", path) from None
    if len(data) > limit:
        raise BrdfxError(f"gives more than {limit / 2 ** 20:g} MiB, the most brdfx reads "
                         "of an input file", path)
    return data


def load_file(path) -> BrdfFile:
    path = os.fspath(path)
    data = read_bytes(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BrdfxError(f"not a UTF-8 text file ({exc.reason})", path) from None
    # universal newlines, as text-mode reading gives them
    return loads_file(text.replace("\r\n", "\n").replace("\r", "\n"), path)


# ---------------------------------------------------------------- writing

def format_number(x: float) -> str:
    """Shortest text that reads back as the same float (C++ >> reads it too)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def validate_parameter(p: Parameter) -> None:
    if p.kind not in KINDS:
        raise BrdfxError(f"parameter {p.name!r}: unknown kind {p.kind!r}")
    problem = name_problem(p.name)
    if problem:
        raise BrdfxError(problem)
    if p.kind == "float":
        vals = (p.min, p.max, p.default)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            raise BrdfxError(f"float {p.name}: min, max and default must be finite "
                             f"numbers, got {vals}")
        if p.min > p.max:
            raise BrdfxError(f"float {p.name}: inverted slider range {p.min} > {p.max}")
        if not p.min <= p.default <= p.max:
            raise BrdfxError(f"float {p.name}: default {p.default} outside "
                             f"[{p.min}, {p.max}]")
    elif p.kind == "color":
        if len(p.default) != 3 or not all(math.isfinite(v) for v in p.default):
            raise BrdfxError(f"color {p.name}: needs three finite components")
    elif not isinstance(p.default, bool):
        raise BrdfxError(f"bool {p.name}: default must be True or False")


def format_file(bf: BrdfFile) -> str:
    """The text of a .brdf file; refuses what BRDF Explorer would read differently."""
    seen = set()
    for p in bf.parameters:
        validate_parameter(p)
        if p.name in seen:
            raise BrdfxError(f"parameter {p.name!r} is declared twice")
        seen.add(p.name)
    out = ["analytic\n"]
    for c in bf.comments:
        if "\n" in c:
            raise BrdfxError("a comment line may not contain a newline")
        out.append(f"# {c}\n" if c else "#\n")
    out.append("::begin parameters\n")
    for p in bf.parameters:
        if p.kind == "float":
            nums = (p.min, p.max, p.default)
        elif p.kind == "color":
            nums = p.default
        else:
            nums = (int(p.default),)
        out.append(" ".join([p.kind, p.name, *map(format_number, nums)]) + "\n")
    out.append("::end parameters\n")
    for section, body in (("shader", bf.shader), ("isFunc", bf.is_func)):
        if body is None:
            continue
        out.append(f"::begin {section}\n")
        for i, line in enumerate(body.split("\n"), start=1):
            trimmed = line.strip()
            if not trimmed:
                continue  # the loader drops blank lines; writing them would not round-trip
            if trimmed.startswith("#"):
                raise BrdfxError(f"{section} line {i} starts with '#': BRDF Explorer drops "
                                 f"such lines silently ({trimmed[:40]!r})")
            if trimmed.startswith("::"):
                raise BrdfxError(f"{section} line {i} starts with '::', which the loader "
                                 f"reads as a section marker ({trimmed[:40]!r})")
            out.append(line + "\n")
        out.append(f"::end {section}\n")
    return "".join(out)
