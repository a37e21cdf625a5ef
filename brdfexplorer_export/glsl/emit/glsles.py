"""GLSL ES 3.00 (what WebGL2 compiles) printed from the resolved syntax tree.

    es = emit(load("x.brdf"))      # program.BRDF -> Emitted
    es.uniform_block               # `uniform float u0_n;` ... one per parameter
    es.source                      # globals, the file's functions, brdfx_init()
    es.uniforms["n"]               # the printed name of parameter n
    es.entry                       # the printed name of BRDF

The tree is the evaluator's own (parser.py, annotated by resolve.py), so the printed
code is the file's code: nothing is rewritten from its text. The printer is base.py's
(statements, operators with C's precedence) with GLSL ES hooks. What GLSL ES needs
that GLSL 4.10 does not, and how the printer provides it:
- no implicit int -> float conversion: the resolver's Convert nodes are printed as
  constructors (`float(i)`, `vec3(iv)`);
- a shader may not redefine a built-in (BRDF Explorer's files define `reflect`), and a
  local may take the name of its function: every name is printed with a prefix that
  says what it is and a number that makes it unique (f0_reflect, u1_n, g4_table,
  l2_phi), so no printed name can meet a built-in, a keyword or another symbol;
- a global initialiser must be a constant expression: a global whose initialiser reads
  a uniform is assigned in brdfx_init(), which the view calls before BRDF, as the
  evaluator initialises globals before each run; a `uniform` the snippet declares
  itself (never set by BRDF Explorer, so 0 or its initialiser) becomes a plain global;
- fma, frexp and ldexp are not built-ins of GLSL ES 3.00: small brdfx_* functions give
  the evaluator's results (fma as a * b + c, which a GPU may or may not fuse);
- uninitialised variables are zero, as in the evaluator (GLSL leaves them undefined);
- every loop counts its iterations in one counter per invocation (brdfx_steps): past
  loop_cap all loops break, so an endless loop cannot hang the GPU; the view reports
  `looped(es)` as the evaluator reports its loop cap;
- where GLSL leaves a result undefined, what the GPU computes is its own: the first
  operand of each such operation (pow, log, log2, sqrt, inversesqrt, asin, acos,
  atan(y, x), normalize; the divisor of `/`, the left operand of `%`) passes through a
  brdfx_c_* function that returns it unchanged after it records, in brdfx_site, the
  first site whose operands leave GLSL's domain (x <= 0 for log, a zero divisor ...;
  NaN operands do not count: NaN is a gap, not undefined). The operation itself is
  printed as it was, so its value is the same (a compiler may treat a constant operand
  specially, as the evaluator does pow(2.0, y): an operation whose checked operand is a
  constant is not checked, nor one whose other operand would be printed twice and has
  side effects). `es.sites[k - 1]` says where and what site k is, in the words of the
  domain tracking of `check --portability` (glsl/track.py).
Precision: highp float and int, the float32 of BRDF Explorer's GPU shaders.
"""
from __future__ import annotations

import functools
import re
import shutil
import subprocess
from dataclasses import dataclass, field

import numpy as np

from .. import ast
from ...errors import BrdfxError
from ..compile import LOOP_CAP
from ..errors import GLSLError
from ..types import Type
from .base import P_ASSIGN, P_POSTFIX, P_SEQ, PREC, EmitError, Printer, fresh_run, indent

HEADER = "#version 300 es\nprecision highp float;\nprecision highp int;\n"
STEPS = "brdfx_steps"
SITE = "brdfx_site"       # the first undefined site of this invocation, 0 for none
INIT = "brdfx_init"
_POLYFILLED = ("fma", "frexp", "ldexp")


@dataclass
class Emitted:
    uniform_block: str                # one `uniform` line per parameter
    source: str                       # globals, functions, brdfx_init()
    entry: str                        # printed name of vec3 BRDF(vec3 x5)
    uniforms: dict = field(default_factory=dict)   # parameter name -> printed name
    loop_cap: int = LOOP_CAP
    sites: list = field(default_factory=list)      # site k: sites[k - 1] = (line, col, what)

    def looped(self) -> str:
        """A GLSL bool expression: true when a loop was cut at loop_cap."""
        return f"({STEPS} > {self.loop_cap})"


def _clean(name: str) -> str:
    # GLSL ES reserves names containing "__"; the prefix keeps names unique anyway
    return re.sub(r"_+", "_", name).strip("_") or "x"


def type_name(t: Type) -> str:
    """The GLSL name of a non-array type (the element type of an array)."""
    return str(Type(t.base, t.shape))


def declaration(t: Type, name: str) -> str:
    return f"{type_name(t)} {name}" + (f"[{t.array}]" if t.array is not None else "")


def zero(t: Type) -> str:
    """A constant expression for the zero value of t."""
    scalar = {"float": "0.0", "int": "0", "bool": "false"}[t.base]
    one = scalar if not t.shape else f"{type_name(t)}({scalar})"
    if t.array is None:
        return one
    return f"{type_name(t)}[{t.array}](" + ", ".join([one] * t.array) + ")"


def float_literal(value: float) -> str:
    """The shortest text that a float32 parser reads back as float32(value)."""
    with np.errstate(over="ignore"):
        v = np.float32(value)
    if not np.isfinite(v):    # a literal beyond float32's range is inf on a GPU
        return "intBitsToFloat(0x7f800000)"
    text = str(v)
    return text if any(c in text for c in ".en") else text + ".0"


SPLIT = 100       # ANGLE refuses expression trees deeper than 256 (see GlslesPrinter)


# A checked operation: what is undefined (in track.DOMAINS' words) and when, on the
# scalar operands {a} (the one checked and returned) and {b} (the other, if any).
CHECKED = {
    "pow": ("pow of a negative number, or of 0 to a power <= 0",
            "{a} < 0.0 || ({a} == 0.0 && {b} <= 0.0)"),
    "log": ("log of a number <= 0", "{a} <= 0.0"),
    "log2": ("log2 of a number <= 0", "{a} <= 0.0"),
    "sqrt": ("sqrt of a negative number", "{a} < 0.0"),
    "inversesqrt": ("inversesqrt of a number <= 0", "{a} <= 0.0"),
    "asin": ("asin outside [-1, 1]", "abs({a}) > 1.0"),
    "acos": ("acos outside [-1, 1]", "abs({a}) > 1.0"),
    "atan": ("atan(y, x) with y = x = 0", "{a} == 0.0 && {b} == 0.0"),
    "normalize": ("normalize of a zero vector", None),
    "div": ("division by zero", "{a} == 0.0"),
    "idiv": ("int division by zero", "{a} == 0"),
    "mod": ("int % by zero or of a negative operand", "{b} == 0 || {a} < 0 || {b} < 0"),
}


def _check_function(name: str, types: tuple) -> str:
    """GLSL of brdfx_c_<name>(operands..., int site) (overloaded by operand types): its
    first operand, unchanged, after it records site where the operands leave the
    domain (componentwise for vectors)."""
    ts = [type_name(t) for t in types]
    params = ", ".join(f"{t} {v}" for t, v in zip(ts, "xy")) + ", int s"
    head = f"{ts[0]} brdfx_c_{name}({params}) {{\n"
    tail = "    return x;\n}\n"
    if name == "normalize":
        zero = "x == 0.0" if not types[0].shape else f"all(equal(x, {ts[0]}(0.0)))"
        return head + f"    if ({zero}) brdfx_undefined(s);\n" + tail
    n = max(t.shape[0] if t.shape else 1 for t in types)
    at = (lambda v, t: f"{v}[i]" if t.shape else v)      # noqa: E731
    cond = CHECKED[name][1].format(a=at("x", types[0]),
                                   b=at("y", types[-1]) if len(types) > 1 else "")
    if n == 1:
        return head + f"    if ({cond}) brdfx_undefined(s);\n" + tail
    return head + f"    for (int i = 0; i < {n}; i++) if ({cond}) brdfx_undefined(s);\n" + tail


def _children(n):
    for f in n.fields:
        v = getattr(n, f, None)
        if isinstance(v, list):
            yield from (x for x in v if isinstance(x, ast.Node))
        elif isinstance(v, ast.Node):
            yield v


def int_literal(value: int) -> str:
    # the grammar keeps a hex literal >= 2^31 as its signed value: print its bits
    return str(value) if value >= 0 else hex(value & 0xFFFFFFFF)


class GlslesPrinter(Printer):
    """The base printer (base.py) with GLSL ES's names, literals, conversions, loop
    guard and polyfilled built-ins."""

    def __init__(self, items, program, loop_cap=LOOP_CAP):
        self.loop_cap = loop_cap
        self.polyfills: set = set()
        self.deferred: list[str] = []
        self._nfuncs = 0
        self._hoisted: list[str] | None = None   # the statement's temporaries
        self._no_hoist = False                    # a for loop's header: no room
        self._depth: dict = {}
        self._ntemps = 0
        self.checked: set = set()     # (name, operand types) of the brdfx_c_* used
        self.sites: list = []         # site k: sites[k - 1] = (pos, what)
        super().__init__(items, program)

    # ------------------------------------------------------------ ANGLE's depth
    # ANGLE (Chromium's WebGL) refuses an expression whose tree is deeper than 256
    # ("Expression too complex"), whatever the GLSL ES spec allows. A statement's
    # side-effect-free subexpressions whose depth is a multiple of SPLIT are printed
    # into temporaries declared just before it, so no printed expression is deeper
    # than 2 x SPLIT. The operations, their operands and their order stay the
    # same (a left-to-right sum stays left to right), so the rounding does too.
    def stmt(self, s, depth: int) -> str:
        if type(s) not in (ast.ExprStmt, ast.Decl, ast.Return) or self._hoisted is not None \
                or self._no_hoist:
            return super().stmt(s, depth)
        self._hoisted = []
        try:
            text = super().stmt(s, depth)
            pad = indent(self.indent_unit, depth)
            return "".join(pad + ln for h in self._hoisted
                           for ln in h.splitlines(keepends=True)) + text
        finally:
            self._hoisted = None

    def _for(self, s, init, depth):
        self._no_hoist = True        # the header's init and condition stay whole
        try:
            pad = indent(self.indent_unit, depth)
            init = (self.stmt(init, 0).strip() if init is not None else "") or ";"
            cond = self.expr(s.cond) if s.cond is not None else ""
            step = self.expr(s.step) if s.step is not None else ""
        finally:
            self._no_hoist = False
        return f"{pad}for ({init} {cond}; {step}) {self._sub(s.body, depth, True)}\n"

    def expr(self, e, prec=P_SEQ) -> str:
        if (self._hoisted is not None and isinstance(e, ast.Expr) and not e.const
                and type(e) not in (ast.Name, ast.Index, ast.Field)   # may be written
                and self._tree_depth(e) % SPLIT == 0 and self._pure(e)
                and e.type is not None and e.type.array is None):
            text = super().expr(e, P_ASSIGN)
            name = f"brdfx_t{self._ntemps}"
            self._ntemps += 1
            self._hoisted.append(f"{self.declaration(e.type, name)} = {text};\n")
            return name
        return super().expr(e, prec)

    def _tree_depth(self, e) -> int:
        """The depth of e's tree (a leaf is 1), without recursion."""
        stack, order = [e], []
        while stack:
            n = stack.pop()
            if id(n) in self._depth or not isinstance(n, ast.Node):
                continue
            order.append(n)
            stack.extend(c for c in _children(n) if id(c) not in self._depth)
        for n in reversed(order):
            self._depth[id(n)] = 1 + max((self._depth.get(id(c), 1) for c in _children(n)),
                                         default=0)
        return self._depth[id(e)]

    def _pure(self, e) -> bool:
        """No write (=, op=, ++, --) and no call of the snippet's own functions (which
        may write globals or out parameters) anywhere in e: it may run earlier."""
        key = ("pure", id(e))
        if key not in self._depth:
            self._depth[key] = not any(
                type(n) is ast.Assign
                or (type(n) in (ast.Postfix, ast.Unary) and n.op in ("++", "--"))
                or (type(n) is ast.Call and (isinstance(n.target, ast.FunctionDef)
                                             or getattr(n.target, "outs", ())))
                for n in ast.walk(e))
        return self._depth[key]

    # ------------------------------------------------------------ names
    def global_name(self, sym) -> str:
        # a parameter of the file (u), or a global of the snippet (g)
        prefix = "u" if sym.qualifier == "uniform" and sym.pos is None else "g"
        return f"{prefix}{sym.slot}_{_clean(sym.name)}"

    def new_function_name(self, name: str) -> str:
        self._nfuncs += 1
        return f"f{self._nfuncs - 1}_{_clean(name)}"

    def _declare_local(self, sym):
        self.names[id(sym)] = f"l{sym.slot}_{_clean(sym.name)}"

    # ------------------------------------------------------------ dialect hooks
    def type_name(self, t) -> str:
        return type_name(t)

    def declaration(self, t, name):
        return declaration(t, name)

    def default_init(self, t):
        return zero(t)     # the evaluator's zero (GLSL leaves the value undefined)

    def loop_guard(self):
        return f"if (++{STEPS} > {self.loop_cap}) break;"

    def literal(self, e):
        if e.ltype == "float":
            return float_literal(e.value)
        if e.ltype == "int":
            return int_literal(e.value)
        return "true" if e.value else "false"

    def convert(self, e):
        op = e.operand
        if isinstance(op, ast.Literal) and e.type.is_scalar:   # 2 -> 2.0, exactly
            return float_literal(float(op.value))
        return f"{type_name(e.type)}({self.expr(op, P_ASSIGN)})"

    def constructor(self, e):
        t = e.type
        head = type_name(t) + (f"[{t.array}]" if t.array is not None else "")
        return f"{head}({', '.join(self.expr(a, P_ASSIGN) for a in e.args)})"

    def swizzle(self, e, write):
        return f"{self.expr(e.base, P_POSTFIX - 0.1)}.{e.name}"

    def _check(self, name, pos, operands, texts) -> str:
        """brdfx_c_<name>(texts, site): the first operand's text, checked at site."""
        self.checked.add((name, tuple(a.type for a in operands)))
        self.sites.append((pos, CHECKED[name][0]))
        return f"brdfx_c_{name}({', '.join(texts)}, {len(self.sites)})"

    def _twice(self, e) -> bool:
        """May e be printed twice (evaluated twice, to the same value)?"""
        return e.const or self._pure(e)

    def x_Binary(self, e):
        lt, rt = e.left.type, e.right.type
        if e.op not in ("/", "%") or lt is None or rt is None or len(lt.shape) > 1 \
                or len(rt.shape) > 1 or e.right.const or (e.op == "%" and e.left.const):
            return super().x_Binary(e)
        p = PREC[e.op]
        if e.op == "/":
            name = "div" if rt.base == "float" else "idiv"
            left = self.expr(e.left, p - 0.1)
            right = self._check(name, e.pos, (e.right,), [self.expr(e.right, P_ASSIGN)])
            return f"{left} / {right}", p
        if not self._twice(e.right):
            return super().x_Binary(e)
        right = self.expr(e.right, P_ASSIGN)
        inner = self._check("mod", e.pos, (e.left, e.right), [self.expr(e.left, P_ASSIGN), right])
        return f"{inner} % {self.expr(e.right, p)}", p

    def builtin_call(self, e, args):
        if e.name in CHECKED and len(args) == (2 if e.name in ("pow", "atan") else 1) \
                and not e.args[0].const and (len(args) == 1 or self._twice(e.args[1])):
            first = self._check(e.name, e.pos, e.args, args)
            return f"{e.name}({', '.join([first] + args[1:])})"
        if e.name in _POLYFILLED:
            self.polyfills.add((e.name, e.target.params[0]))
            self.polyfills.add((e.name, Type("float")))   # vector forms call it
            return f"brdfx_{e.name}({', '.join(args)})"
        return f"{e.name}({', '.join(args)})"

    # ------------------------------------------------------------ program
    def global_decl(self, sym, init):
        name, t = self.sym_name(sym), sym.type
        value = self.expr(init, P_ASSIGN) if init is not None else zero(t)
        if sym.const:
            return f"const {declaration(t, name)} = {value};\n"
        if init is None or init.const:
            return f"{declaration(t, name)} = {value};\n"
        # GLSL ES wants a constant here: brdfx_init() assigns it before BRDF runs
        self.deferred.append(f"    {name} = {value};\n")
        return f"{declaration(t, name)} = {zero(t)};\n"

    def run(self) -> Emitted:
        uniforms, decls = {}, []
        for sym in self.program.globals:
            if sym.qualifier == "uniform" and sym.pos is None:
                name = self.sym_name(sym)
                uniforms[sym.name] = name
                decls.append(f"uniform {declaration(sym.type, name)};\n")
        body = self.program_items()
        init = (f"void {INIT}() {{\n    {STEPS} = 0;\n    {SITE} = 0;\n"
                f"{''.join(self.deferred)}}}\n")
        checks = [f"int {SITE} = 0;",
                  f"void brdfx_undefined(int s) {{ if ({SITE} == 0) {SITE} = s; }}"]
        checks += [_check_function(name, types).rstrip("\n")
                   for name, types in sorted(self.checked, key=str)]
        source = "\n".join([f"int {STEPS} = 0;"] + self.polyfill_lines() + checks) + "\n" \
            + "".join(body) + init
        return Emitted("".join(decls), source, self.function_name("BRDF"), uniforms,
                       self.loop_cap, list(self.sites))

    def program_items(self) -> list[str]:
        """The snippet's functions and globals, printed in source order."""
        body = []
        for item in self.items:
            if isinstance(item, ast.FunctionDef):
                body.append(self.function(item))
            elif isinstance(item, ast.Decl):
                body += [self.global_decl(d.sym, d.init) for d in item.declarators]
        return body

    def parameter_lines(self, declare: str, types: dict, zero: str):
        """(declarations, assignments in brdfx_init()) of the file's parameters read
        from the flat list brdfx_params (file order; a colour 3 floats, a bool one
        float): for a compute translation. declare: "... {t} ... {name} ..."; types:
        the dialect's names of float, bool and color; zero: its 0.0."""
        uniforms = {s.name: self.sym_name(s) for s in self.program.globals
                    if s.qualifier == "uniform" and s.pos is None}
        decls, reads, k = [], [], 0
        for p in self._parameters:
            width = 3 if p.kind == "color" else 1
            name = uniforms.get(p.name)     # None: a parameter the snippet never declares
            if name is not None:
                values = [f"brdfx_params[{i}]" for i in range(k, k + width)]
                value = (f"{types['color']}({', '.join(values)})" if p.kind == "color" else
                         values[0] + (f" != {zero}" if p.kind == "bool" else ""))
                decls.append(declare.format(t=types[p.kind], name=name))
                reads.append(f"    {name} = {value};\n")
            k += width
        return decls, reads

    def polyfill_lines(self) -> list[str]:
        out = []
        for name, t in sorted(self.polyfills, key=lambda k: (k[0], k[1].components)):
            out += _POLYFILL[name](t).splitlines()
        return out


def _scalar_polyfill(name: str) -> str:
    return {
        "fma": "float brdfx_fma(float a, float b, float c) { return a * b + c; }",
        "ldexp": """\
float brdfx_pow2(int k) { return intBitsToFloat((clamp(k, -126, 127) + 127) << 23); }
float brdfx_ldexp(float x, int e) {
    int a = e / 3;
    int b = (e - a) / 2;
    return x * brdfx_pow2(a) * brdfx_pow2(b) * brdfx_pow2(e - a - b);
}""",
        "frexp": """\
float brdfx_frexp(float x, out int e) {
    if (x == 0.0 || isinf(x) || isnan(x)) { e = 0; return x; }
    int bits = floatBitsToInt(x);
    int shift = 0;
    if (((bits >> 23) & 0xff) == 0) {   // subnormal: scale by 2^64 first
        bits = floatBitsToInt(x * 18446744073709551616.0);
        shift = 64;
    }
    e = ((bits >> 23) & 0xff) - 126 - shift;
    return intBitsToFloat((bits & int(0x807fffff)) | 0x3f000000);
}""",
    }[name]


def _vector_polyfill(name: str, t: Type) -> str:
    n = t.shape[0]
    v, iv = f"vec{n}", f"ivec{n}"
    if name == "fma":
        return f"{v} brdfx_fma({v} a, {v} b, {v} c) {{ return a * b + c; }}"
    if name == "ldexp":
        return (f"{v} brdfx_ldexp({v} x, {iv} e) {{ {v} r; for (int i = 0; i < {n}; i++)"
                f" r[i] = brdfx_ldexp(x[i], e[i]); return r; }}")
    return (f"{v} brdfx_frexp({v} x, out {iv} e) {{ {v} r; for (int i = 0; i < {n}; i++)"
            f" {{ int k; r[i] = brdfx_frexp(x[i], k); e[i] = k; }} return r; }}")


def _polyfill(name):
    def make(t: Type) -> str:
        if not t.shape:
            return _scalar_polyfill(name)
        return _vector_polyfill(name, t)
    return make


_POLYFILL = {name: _polyfill(name) for name in _POLYFILLED}


def emit(brdf, loop_cap: int = LOOP_CAP) -> Emitted:
    """GLSL ES 3.00 of a loaded program.BRDF (parsed and resolved)."""
    try:
        _, es = fresh_run(lambda: GlslesPrinter(brdf.ast, brdf.program, loop_cap), "run")
        es.sites = [(*brdf.locate(pos), what) for pos, what in es.sites]
        return es
    except GLSLError as exc:
        raise exc.located(brdf.path) from None
    except EmitError as exc:
        raise brdf.error(exc.message, exc.pos) from None


def source(brdf, loop_cap: int = LOOP_CAP) -> str:
    """A self-contained GLSL ES 3.00 text of a loaded program.BRDF: the header, the
    parameters' uniforms and the printed code; a shader calls brdfx_init() and then
    the printed BRDF (named in the last comment)."""
    es = emit(brdf, loop_cap)
    return (HEADER + es.uniform_block + es.source
            + f"// call {INIT}() first, then vec3 {es.entry}(L, V, N, X, Y); "
            + f"{es.looped()} is true when a loop was cut after {es.loop_cap} steps\n")


def check_compiles(shader: str, path=None) -> None:
    """BrdfxError naming path when glslangValidator (Debian glslang-tools) refuses the
    fragment shader text; nothing when it accepts it or is not installed (the browser
    then reports a failed compile on the page, per file). The verdict is kept in the
    result cache under the text and glslang's version."""
    tool = shutil.which("glslangValidator")
    if tool is None:
        return
    from ... import cache
    error = cache.get_or_compute("glsles-check", (_glslang_version(tool), shader),
                                 lambda: _glslang_error(tool, shader))
    if error:
        raise BrdfxError("the GLSL ES translation does not compile (glslang): " + error,
                         path)


@functools.cache
def _glslang_version(tool: str) -> str:
    return subprocess.run([tool, "--version"], capture_output=True, text=True).stdout


def _glslang_error(tool: str, shader: str) -> str:
    """glslang's first error for the fragment shader, "" when it compiles."""
    r = subprocess.run([tool, "--stdin", "-S", "frag"], input=shader, capture_output=True,
                       text=True)
    if not r.returncode:
        return ""
    errors = [ln for ln in r.stdout.splitlines() if ln.startswith("ERROR")]
    return errors[0] if errors else r.stdout.strip()[-300:]


def indexed_tables(items, program) -> set:
    """ids of the constant array globals (tables) that the code only indexes: the HLSL and
    WGSL printers make each a function of the index with a switch: lavapipe compiled a
    per-invocation array of naga's SPIR-V for minutes (compare_wide.brdf's tables),
    and a switch of constants becomes a lookup table."""
    tables = {id(s) for s in program.globals if s.const and s.type.array is not None}
    if not tables:
        return set()
    bases, names = set(), []
    for item in items:
        for n in ast.walk(item):
            if type(n) is ast.Index and type(n.base) is ast.Name:
                bases.add(id(n.base))
            elif type(n) is ast.Name and getattr(n, "sym", None) is not None:
                names.append(n)
    whole = {id(n.sym) for n in names if id(n.sym) in tables and id(n) not in bases}
    return tables - whole


_COMPARE = {"lessThan": "<", "lessThanEqual": "<=", "greaterThan": ">",
            "greaterThanEqual": ">=", "equal": "==", "notEqual": "!="}


def operator_builtin(name: str, args: list[str]) -> str | None:
    """GLSL built-ins that HLSL and WGSL both spell as operators, or atan2: their text,
    else None."""
    if name == "atan" and len(args) == 2:
        return f"atan2({args[0]}, {args[1]})"
    if name in _COMPARE:
        return f"(({args[0]}) {_COMPARE[name]} ({args[1]}))"
    if name == "not":
        return f"(!({args[0]}))"
    return None


def compute_translation(printer_class, brdf) -> str:
    """The text of a printer of a file with a compute entry (hlsl.py, wgsl.py): run()
    of printer_class(items, program, LOOP_CAP) told the file's parameters and name."""
    import os
    from ...errors import one_line_name

    def make():
        p = printer_class(brdf.ast, brdf.program, LOOP_CAP)
        p._parameters = brdf.parameters
        p._path = one_line_name(os.path.basename(str(brdf.path or "shader")))
        return p
    try:
        return fresh_run(make, "run")[1]
    except GLSLError as exc:
        raise exc.located(brdf.path) from None
    except EmitError as exc:
        raise brdf.error(exc.message, exc.pos) from None
