"""GLSL ES 3.00 (what WebGL2 compiles) printed from the resolved syntax tree.

    es = emit(load("x.brdf"))      # program.BRDF -> Emitted
    es.uniform_block               # `uniform float u0_n;` ... one per parameter
    es.source                      # globals, the file's functions, brdfx_init()
    es.uniforms["n"]               # the printed name of parameter n
    es.entry                       # the printed name of BRDF

The tree is the evaluator's own (grammar.py, annotated by resolve.py), so the printed
code is the file's code: nothing is rewritten from its text. What GLSL ES needs that
GLSL 4.10 does not, and how the printer provides it:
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
  `looped(es)` as the evaluator reports its loop cap.
Precision: highp float and int, the float32 of BRDF Explorer's GPU shaders.
Expressions are printed fully parenthesised: precedence never has to be re-derived.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .. import ast, deep
from ..errors import GLSLError
from ..compile import LOOP_CAP
from ..types import Type
from .base import indent

HEADER = "#version 300 es\nprecision highp float;\nprecision highp int;\n"
STEPS = "brdfx_steps"
INIT = "brdfx_init"
_ATOMS = (ast.Literal, ast.Name, ast.Call, ast.Constructor, ast.Index, ast.Field,
          ast.Convert, ast.Postfix, ast.Sequence)
_POLYFILLED = ("fma", "frexp", "ldexp")


@dataclass
class Emitted:
    uniform_block: str                # one `uniform` line per parameter
    source: str                       # globals, functions, brdfx_init()
    entry: str                        # printed name of vec3 BRDF(vec3 x5)
    uniforms: dict = field(default_factory=dict)   # parameter name -> printed name
    loop_cap: int = LOOP_CAP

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


def int_literal(value: int) -> str:
    # the grammar keeps a hex literal >= 2^31 as its signed value: print its bits
    return str(value) if value >= 0 else hex(value & 0xFFFFFFFF)


class Printer:
    def __init__(self, program, items, loop_cap=LOOP_CAP):
        self.program = program
        self.items = items
        self.loop_cap = loop_cap
        self.names: dict[int, str] = {}
        self.func_names: dict[str, str] = {}
        self.polyfills: set = set()
        self.deferred: list[str] = []
        self.lines: list[str] = []
        self.depth = 0

    # ------------------------------------------------------------ names
    def sym_name(self, sym) -> str:
        key = id(sym)
        if key not in self.names:
            if sym.kind == "local":
                prefix = f"l{sym.slot}"
            elif sym.qualifier == "uniform" and sym.pos is None:
                prefix = f"u{sym.slot}"       # a parameter of the file
            else:
                prefix = f"g{sym.slot}"
            self.names[key] = f"{prefix}_{_clean(sym.name)}"
        return self.names[key]

    def func_name(self, name: str) -> str:
        if name not in self.func_names:
            self.func_names[name] = f"f{len(self.func_names)}_{_clean(name)}"
        return self.func_names[name]

    # ------------------------------------------------------------ output
    def line(self, text: str) -> None:
        self.lines.append(indent("    ", self.depth) + text)

    def run(self) -> Emitted:
        uniforms, decls = {}, []
        for sym in self.program.globals:
            if sym.qualifier == "uniform" and sym.pos is None:
                name = self.sym_name(sym)
                uniforms[sym.name] = name
                decls.append(f"uniform {declaration(sym.type, name)};\n")
        self.line(f"int {STEPS} = 0;")
        body_start = len(self.lines)
        for item in self.items:
            if isinstance(item, ast.FunctionDef):
                self.function(item)
            elif isinstance(item, ast.Decl):
                self.global_decl(item)
        self.lines[body_start:body_start] = self.polyfill_lines()
        self.line(f"void {INIT}() {{")
        self.depth += 1
        self.line(f"{STEPS} = 0;")
        for text in self.deferred:
            self.line(text)
        self.depth -= 1
        self.line("}")
        return Emitted("".join(decls), "\n".join(self.lines) + "\n",
                       self.func_name("BRDF"), uniforms, self.loop_cap)

    # ------------------------------------------------------------ top level
    def global_decl(self, d) -> None:
        for dec in d.declarators:
            sym, t = dec.sym, dec.type
            name = self.sym_name(sym)
            init = dec.init
            value = self.expr(init, top=True) if init is not None else zero(t)
            if sym.const:
                self.line(f"const {declaration(t, name)} = {value};")
            elif init is None or init.const:
                self.line(f"{declaration(t, name)} = {value};")
            else:
                self.line(f"{declaration(t, name)} = {zero(t)};")
                self.deferred.append(f"{name} = {value};")

    def function(self, f) -> None:
        params = []
        for p, t in zip(f.params, f.ptypes):
            if f.body is not None and p.sym is not None:
                text = declaration(t, self.sym_name(p.sym))
            else:   # a prototype, or an unnamed parameter: the type alone
                text = type_name(t) + (f"[{t.array}]" if t.array is not None else "")
            params.append(f"{p.qualifier} {text}")
        head = f"{type_name(f.ret)} {self.func_name(f.name)}({', '.join(params)})"
        if f.body is None:
            self.line(head + ";")
            return
        self.line(head + " {")
        self.block_body(f.body.stmts)
        self.line("}")

    # ------------------------------------------------------------ statements
    def block_body(self, stmts, guard=False) -> None:
        self.depth += 1
        if guard:
            self.line(f"if (++{STEPS} > {self.loop_cap}) break;")
        for s in stmts:
            self.stmt(s)
        self.depth -= 1

    def body(self, s, guard=False) -> None:
        """A branch or loop body, always printed as a block."""
        stmts = s.stmts if isinstance(s, ast.Block) else [s]
        self.block_body(stmts, guard)

    def local_decl(self, d) -> list[str]:
        out = []
        const = "const " if "const" in d.qualifiers else ""
        for dec in d.declarators:
            name = self.sym_name(dec.sym)
            init = self.expr(dec.init, top=True) if dec.init is not None else \
                zero(dec.type)
            out.append(f"{const}{declaration(dec.type, name)} = {init};")
        return out

    def stmt(self, s) -> None:
        getattr(self, "s_" + type(s).__name__)(s)

    def s_Decl(self, s):
        for text in self.local_decl(s):
            self.line(text)

    def s_ExprStmt(self, s):
        self.line(self.expr(s.expr, top=True) + ";")

    def s_Block(self, s):
        self.line("{")
        self.body(s)
        self.line("}")

    def s_If(self, s):
        self.line(f"if ({self.expr(s.cond, top=True)}) {{")
        self.body(s.then)
        if s.orelse is not None:
            self.line("} else {")
            self.body(s.orelse)
        self.line("}")

    def s_For(self, s):
        # the init declares into a scope of its own, as in GLSL; names are unique
        self.line("{")
        self.depth += 1
        if s.init is not None:
            self.stmt(s.init)
        cond = self.expr(s.cond, top=True) if s.cond is not None else ""
        step = self.expr(s.step, top=True) if s.step is not None else ""
        self.line(f"for (; {cond}; {step}) {{")
        self.body(s.body, guard=True)
        self.line("}")
        self.depth -= 1
        self.line("}")

    def s_While(self, s):
        self.line(f"while ({self.expr(s.cond, top=True)}) {{")
        self.body(s.body, guard=True)
        self.line("}")

    def s_DoWhile(self, s):
        self.line("do {")
        self.body(s.body, guard=True)
        self.line(f"}} while ({self.expr(s.cond, top=True)});")

    def s_Break(self, s):
        self.line("break;")

    def s_Continue(self, s):
        self.line("continue;")

    def s_Return(self, s):
        self.line("return;" if s.value is None else
                  f"return {self.expr(s.value, top=True)};")

    def s_Empty(self, s):
        pass

    def s_Precision(self, s):
        pass    # HEADER sets highp for everything

    # ------------------------------------------------------------ expressions
    def expr(self, e, top=False) -> str:
        text = getattr(self, "x_" + type(e).__name__)(e)
        return text if top or isinstance(e, _ATOMS) else f"({text})"

    def x_Literal(self, e):
        if e.ltype == "float":
            return float_literal(e.value)
        if e.ltype == "int":
            return int_literal(e.value)
        return "true" if e.value else "false"

    def x_Name(self, e):
        return self.sym_name(e.sym)

    def x_Convert(self, e):
        op = e.operand
        if isinstance(op, ast.Literal) and e.type.is_scalar:   # 2 -> 2.0, exactly
            return float_literal(float(op.value))
        return f"{type_name(e.type)}({self.expr(e.operand, top=True)})"

    def x_Constructor(self, e):
        t = e.type
        head = type_name(t) + (f"[{t.array}]" if t.array is not None else "")
        return f"{head}({', '.join(self.expr(a, top=True) for a in e.args)})"

    def x_Call(self, e):
        args = ", ".join(self.expr(a, top=True) for a in e.args)
        target = e.target
        if isinstance(target, ast.FunctionDef):
            return f"{self.func_name(e.name)}({args})"
        if e.name in _POLYFILLED:
            self.polyfills.add((e.name, target.params[0]))
            self.polyfills.add((e.name, Type("float")))   # vector forms call it
            return f"brdfx_{e.name}({args})"
        return f"{e.name}({args})"

    def x_Index(self, e):
        return f"{self.expr(e.base)}[{self.expr(e.index, top=True)}]"

    def x_Field(self, e):
        return f"{self.expr(e.base)}.{e.name}"

    def x_Unary(self, e):
        return f"{e.op}{self.expr(e.operand)}"

    def x_Postfix(self, e):
        return f"{self.expr(e.operand)}{e.op}"

    def x_Binary(self, e):
        return f"{self.expr(e.left)} {e.op} {self.expr(e.right)}"

    def x_Ternary(self, e):
        return f"{self.expr(e.cond)} ? {self.expr(e.a)} : {self.expr(e.b)}"

    def x_Assign(self, e):
        return f"{self.expr(e.target)} {e.op} {self.expr(e.value)}"

    def x_Sequence(self, e):
        # always in parentheses: a bare comma would split a declaration or call
        return "(" + ", ".join(self.expr(x) for x in e.exprs) + ")"

    # ------------------------------------------------------------ built-ins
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
    try:   # printing recurses per nesting level, like the other stages
        return deep.run(Printer(brdf.program, brdf.ast, loop_cap).run)
    except GLSLError as exc:
        raise exc.located(brdf.path) from None
