"""HLSL (for Unreal, Unity and DXC; glslang's HLSL front end compiles it to SPIR-V)
printed from the resolved syntax tree, with one compute entry point:

    text = translate(brdf)    # the whole file + brdfx_eval

The contract of every translation's entry (the CUDA host entry's): `brdfx_eval`,
64 threads a group; set 0, binding 0 = directions (15 floats a sample: L, V, N, X, Y),
binding 1 = parameters (file order; a colour 3 floats, a bool one float 0 or 1),
binding 2 = the colours out (3 floats a sample); the sample count is the output's
length / 3. `[[vk::binding(k, 0)]]` lets `glslangValidator -D -V -S comp -e brdfx_eval`
compile it unchanged.

The printer is the GLSL ES one's (glsles.py: every name prefixed and unique, explicit
conversions, loops capped at LOOP_CAP, a global initialised from a parameter assigned
in brdfx_init()) with HLSL's types and what GLSL means where HLSL differs:
- a GLSL matrix is stored transposed (an HLSL row is a GLSL column), so `m[i]` is the
  same column, a constructor's arguments fill it in the same order, and `M * v`,
  `v * M`, `A * B` are `mul(v, M)`, `mul(M, v)`, `mul(B, A)`; inverse, determinant
  and transpose commute with the transposition;
- `==` and `!=` of vectors and matrices give one bool (all / any);
- mod is x - y floor(x / y) (HLSL's fmod truncates), atan(y, x) is atan2(y, x), mix
  lerp (or a select with a bool mix), fract frac, inversesqrt rsqrt, sign a float;
- int `/` and `%` give the evaluator's (Mesa's) results where GLSL leaves them open:
  x / 0 = 0, INT_MIN / -1 = INT_MIN, `%` of the unsigned bit patterns, x % 0 = -1;
- a vector from one scalar is a cast `(float3)(x)` (HLSL's float3(x) is an error), an
  array constructor is an initializer list (only where one is declared);
- globals are `static` (a plain HLSL global is a uniform);
- glslang runs an operation's operands left to right, the evaluator (as Mesa) the
  writing ones first, and HLSL runs both sides of `&&`, `||` and `?:`: in an expression
  statement, a declaration or a return, every operand that writes or calls one of the
  snippet's functions runs first into a temporary declared before the statement, in the
  evaluator's order, and a side of `&&`, `||` or `?:` that writes runs in an `if`; in
  a condition or a loop's header, where there is no room for that, such a side, or an
  operand that writes what an operand left of it reads, is refused;
- matrixCompMult is printed row by row (glslang reads a matrix `*` as a product);
- constant expressions are the evaluator's folded values, an infinity or NaN from a
  run-time zero (glslang folds `1.0 / 0.0` into a literal naga refuses); modf and frexp
  are helpers (naga reads neither of glslang's forms);
- a constant table read only by index is a function of a switch (glsles.indexed_tables).
"""
from __future__ import annotations

import numpy as np

from .. import ast
from ..fold import value as constant_value
from ..types import Type
from .base import P_ASSIGN, P_POSTFIX, PREC, Conflicts, EmitError, place_ids
from .glsles import (INIT, STEPS, GlslesPrinter, compute_translation, indexed_tables,
                     operator_builtin, float_literal as _es_float)

ENTRY = "brdfx_eval"
LOCAL_SIZE = 64
KEYWORDS = frozenset("""AppendStructuredBuffer asm asm_fragment BlendState bool break Buffer
ByteAddressBuffer case cbuffer centroid class column_major compile compile_fragment
CompileShader const continue ComputeShader ConsumeStructuredBuffer default DepthStencilState
DepthStencilView discard do double DomainShader dword else export extern false float for
fxgroup GeometryShader groupshared half Hullshader if in inline inout InputPatch int
interface line lineadj linear LineStream matrix min16float min10float min16int min12int
min16uint namespace nointerpolation noperspective NULL out OutputPatch packoffset pass
pixelfragment PixelShader point PointStream precise RasterizerState RenderTargetView return
register row_major RWBuffer RWByteAddressBuffer RWStructuredBuffer RWTexture1D sample
sampler SamplerState SamplerComparisonState shared snorm stateblock stateblock_state static
string struct switch StructuredBuffer tbuffer technique technique10 technique11 texture
Texture1D Texture2D Texture3D TextureCube triangle triangleadj TriangleStream true typedef
uniform unorm uint unsigned vector vertexfragment VertexShader void volatile while""".split())

_RENAMED = {"mix": "lerp", "fract": "frac", "inversesqrt": "rsqrt", "roundEven": "round",
            "floatBitsToInt": "asint", "intBitsToFloat": "asfloat", "bitCount": "countbits",
            "bitfieldReverse": "reversebits", "findLSB": "firstbitlow",
            "findMSB": "firstbithigh", "dFdx": "ddx", "dFdy": "ddy"}
_HELPERS = """static int brdfx_steps = 0;
static uint brdfx_zero = 0u;   // 0, known only at run time (see float_literal)
// GLSL's int / and % where C's (and HLSL's) are undefined, as the evaluator gives them
int brdfx_idiv(int a, int b) { return b == 0 ? 0 : (b == -1 ? int(0u - uint(a)) : a / b); }
int brdfx_imod(int a, int b) { return b == 0 ? -1 : int(uint(a) % uint(b)); }
float brdfx_asinh(float x) { return sign(x) * log(abs(x) + sqrt(x * x + 1.0)); }
float brdfx_acosh(float x) { return log(x + sqrt(x * x - 1.0)); }
float brdfx_atanh(float x) { return 0.5 * log((1.0 + x) / (1.0 - x)); }
float brdfx_modf(float x, out float i) { i = trunc(x); return x - i; }
float2 brdfx_modf(float2 x, out float2 i) { i = trunc(x); return x - i; }
float3 brdfx_modf(float3 x, out float3 i) { i = trunc(x); return x - i; }
float4 brdfx_modf(float4 x, out float4 i) { i = trunc(x); return x - i; }
float brdfx_frexp(float x, out int e) { float f; float m = frexp(x, f); e = int(f); return m; }
float2 brdfx_frexp(float2 x, out int2 e) { float2 f; float2 m = frexp(x, f); e = int2(f); return m; }
float3 brdfx_frexp(float3 x, out int3 e) { float3 f; float3 m = frexp(x, f); e = int3(f); return m; }
float4 brdfx_frexp(float4 x, out int4 e) { float4 f; float4 m = frexp(x, f); e = int4(f); return m; }
float2x2 brdfx_inverse(float2x2 m) {
    return float2x2(m[1][1], -m[0][1], -m[1][0], m[0][0]) / determinant(m);
}
float3x3 brdfx_inverse(float3x3 m) {
    float3x3 c = float3x3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
    return transpose(c) / dot(m[0], c[0]);
}
"""


def type_name(t: Type) -> str:
    """The HLSL name of a non-array type (a GLSL matCxR is stored as floatCxR: C rows)."""
    if len(t.shape) == 2:
        return f"float{t.shape[0]}x{t.shape[1]}"
    if t.base == "void":
        return "void"
    return t.base + (str(t.shape[0]) if t.shape else "")


def declaration(t: Type, name: str) -> str:
    return f"{type_name(t)} {name}" + (f"[{t.array}]" if t.array is not None else "")


def zero(t: Type) -> str:
    scalar = {"float": "0.0", "int": "0", "bool": "false"}[t.base]
    one = scalar if not t.shape else f"({type_name(t)})({scalar})"
    if t.array is None:
        return one
    return "{" + ", ".join([one] * t.array) + "}"


def float_literal(value: float) -> str:
    # an infinity or NaN from a run-time zero: glslang folds asfloat(0x7f800000) into
    # an infinite literal, which wgpu's SPIR-V reader refuses
    with np.errstate(over="ignore"):
        v = np.float32(value)
    if not np.isfinite(v):
        return f"asfloat(0x{int(np.array(v).view(np.uint32)):08x}u | brdfx_zero)"
    return _es_float(v)


class HlslPrinter(Conflicts, GlslesPrinter):
    """The GLSL ES printer (names, loops, hoisting) with HLSL's types and semantics."""
    reserved = KEYWORDS

    def __init__(self, items, program, loop_cap):
        self.elementwise = set()          # (name, types) of componentwise int helpers
        self._root = None                 # an expression statement's own expression
        self._lvalues = set()             # ids of what is written (never a temporary)
        super().__init__(items, program, loop_cap)
        self.switched = indexed_tables(items, program)   # tables printed as functions
        self.conflicts_init(program)

    def expr(self, e, prec=-1):
        # a constant expression as the evaluator's fold stage computes it (float32):
        # glslang folds `1.0 / 0.0` into an infinite literal, which naga refuses
        if e.const and type(e) not in (ast.Name, ast.Literal) and e.type.array is None:
            return self._value_text(e.type, constant_value(e, np.float32))
        if self._sequencing() and not e.pure and e is not self._root \
                and id(e) not in self._lvalues and e.type.base != "void" \
                and e.type.array is None:
            # an operand that writes or calls runs now, into a temporary declared
            # before the statement: the evaluator's order (the writing operands first,
            # left to right, the pure ones read after them), whatever glslang's is
            text = self._sequenced_text(e)
            if text.startswith("brdfx_t") and text.isidentifier():   # one already
                return text
            name = f"brdfx_t{self._ntemps}"
            self._ntemps += 1
            self._hoisted.append(f"{declaration(e.type, name)} = {text};\n")
            return name
        return super().expr(e, prec)

    def _sequencing(self) -> bool:
        """In a statement whose operands can run in temporaries before it (an
        expression statement, a declaration, a return; not a loop's header)."""
        return self._hoisted is not None and not self._no_hoist

    def stmt(self, s, depth):
        saved = self._root
        self._root = s.expr if type(s) is ast.ExprStmt else None
        try:
            return super().stmt(s, depth)
        finally:
            self._root = saved

    def _sequenced_text(self, e) -> str:
        """e's text; && and || whose right side writes, and ?: whose branch writes,
        as ifs (only the side GLSL runs runs)."""
        branches = None
        if type(e) is ast.Binary and e.op in ("&&", "||") and self._writes(e.right):
            branches = (e.left, e.right)
        elif type(e) is ast.Ternary and (self._writes(e.a) or self._writes(e.b)):
            branches = (e.cond, e.a, e.b)
        if branches is None:
            text, _ = getattr(self, "x_" + type(e).__name__)(e)
            return text
        name = f"brdfx_t{self._ntemps}"
        self._ntemps += 1
        first = self.expr(branches[0], P_ASSIGN)
        sides = []
        for side in branches[1:]:
            saved, self._hoisted = self._hoisted, []
            try:
                text = self.expr(side, P_ASSIGN)
                sides.append("".join("    " + h for h in self._hoisted)
                             + f"    {name} = {text};\n")
            finally:
                self._hoisted = saved
        if type(e) is ast.Ternary:
            self._hoisted.append(f"{declaration(e.type, name)} = {zero(e.type)};\n"
                                 f"if ({first}) {{\n{sides[0]}}} else {{\n{sides[1]}}}\n")
        else:
            test = name if e.op == "&&" else f"!{name}"
            self._hoisted.append(f"bool {name} = {first};\nif ({test}) {{\n{sides[0]}}}\n")
        return name

    def _value_text(self, t, v):
        flat = np.asarray(v).reshape(-1)
        if t.base == "float":
            parts = [float_literal(x) for x in flat]
        elif t.base == "int":
            parts = [str(int(x)) if x >= 0 else f"int({int(x) & 0xFFFFFFFF}u)" for x in flat]
        else:
            parts = ["true" if x else "false" for x in flat]
        return parts[0] if not t.shape else f"{type_name(t)}({', '.join(parts)})"

    def _twice(self, e) -> bool:
        # sequencing puts every operand that writes or calls into a temporary first
        return self._sequencing() or super()._twice(e)

    def _writes(self, e) -> bool:
        """Whether e may write anything (a call of a function that writes nothing does
        not: HLSL may run it where GLSL would not)."""
        return not e.pure and bool(self._rw(e)[1])

    def _ordered(self, e, operands):
        """Refuse operands whose order matters where the compilers' differ: glslang runs
        an operation's operands left to right, the evaluator (as Mesa) those that write
        first, so a pure operand left of one that writes what it reads is read at
        another time (HLSL itself leaves the order open)."""
        if len(operands) < 2 or all(x.pure for x in operands) or self._sequencing():
            return
        for j, q in enumerate(operands):
            if not q.pure:
                writes = self._rw(q)[1]
                if any(p.pure and writes & self._rw(p)[0] for p in operands[:j]):
                    self._refuse(e, "an operand that writes what an operand left of it reads")

    def x_Index(self, e):
        if type(e.base) is ast.Name and id(e.base.sym) in self.switched:
            # a table read: an index past either end is clamped, as the evaluator's
            return f"{self.sym_name(e.base.sym)}_at({self.expr(e.index, P_ASSIGN)})", P_POSTFIX
        return super().x_Index(e)

    def target(self, e):
        self._lvalues |= place_ids(e)
        return super().target(e)

    def x_Call(self, e):
        t = e.target
        outs = ([i for i, p in enumerate(t.params) if p.qualifier != "in"]
                if isinstance(t, ast.FunctionDef) else t.outs)
        for i in outs:           # an out argument is written: the place, not a copy
            self._lvalues |= place_ids(e.args[i])
        self._ordered(e, e.args)
        return super().x_Call(e)

    def x_Constructor(self, e):
        self._ordered(e, e.args)
        return super().x_Constructor(e)

    # ------------------------------------------------------------ types and names
    def type_name(self, t) -> str:
        return type_name(t)

    def declaration(self, t, name):
        return declaration(t, name)

    def default_init(self, t):
        return zero(t)

    def literal(self, e):
        if e.ltype == "float":
            return float_literal(e.value)
        if e.ltype == "int":
            return str(e.value) if e.value >= 0 else f"int({e.value & 0xFFFFFFFF}u)"
        return "true" if e.value else "false"

    def convert(self, e):
        op = e.operand
        if isinstance(op, ast.Literal) and e.type.is_scalar and e.type.base == "float":
            return float_literal(float(op.value))
        return f"(({type_name(e.type)})({self.expr(op, P_ASSIGN)}))"

    def swizzle(self, e, write):
        name = e.name.translate(str.maketrans("stpq", "xyzw"))
        return f"{self.expr(e.base, P_POSTFIX - 0.1)}.{name}"

    def constructor(self, e):
        t = e.type
        args = [self.expr(a, P_ASSIGN) for a in e.args]
        if t.array is not None:
            # HLSL has array initializers only: a temporary declared just before the
            # statement (its operands may run earlier only when they write nothing)
            if self._hoisted is None or not all(self._pure(a) for a in e.args):
                self._refuse(e, "an array constructor here")
            name = f"brdfx_t{self._ntemps}"
            self._ntemps += 1
            self._hoisted.append(f"{declaration(t, name)} = {{{', '.join(args)}}};\n")
            return name
        if len(t.shape) == 2:
            if len(e.args) == 1 and e.args[0].type.is_scalar:    # s on the diagonal
                if not self._twice(e.args[0]):
                    self._refuse(e, "a diagonal matrix of an operand with side effects")
                c, r = t.shape
                return f"{type_name(t)}(" + ", ".join(
                    args[0] if i == j else "0.0" for i in range(c) for j in range(r)) + ")"
            if len(e.args) == 1 and len(e.args[0].type.shape) == 2:   # resized
                if not self._twice(e.args[0]):
                    self._refuse(e, "a matrix resized from an operand with side effects")
                (c, r), (sc, sr) = t.shape, e.args[0].type.shape
                return f"{type_name(t)}(" + ", ".join(
                    f"({args[0]})[{i}][{j}]" if i < sc and j < sr else
                    ("1.0" if i == j else "0.0") for i in range(c) for j in range(r)) + ")"
            return f"{type_name(t)}({', '.join(args)})"
        if len(e.args) == 1:
            return f"(({type_name(t)})({args[0]}))"
        return f"{type_name(t)}({', '.join(args)})"

    def _array_init(self, init) -> str | None:
        if isinstance(init, ast.Constructor) and init.type.array is not None:
            return "{" + ", ".join(self.expr(a, P_ASSIGN) for a in init.args) + "}"
        return None

    def s_Decl(self, s, depth, pad):
        const = "const " if "const" in s.qualifiers else ""
        out = []
        for d in s.declarators:
            init = self.default_init(d.type) if d.init is None else \
                (self._array_init(d.init) or self.expr(d.init, P_ASSIGN))
            self._declare_local(d.sym)
            out.append(f"{pad}{const}{declaration(d.type, self.sym_name(d.sym))} = {init};\n")
        return "".join(out)

    def global_decl(self, sym, init):
        name, t = self.sym_name(sym), sym.type
        value = zero(t) if init is None else (self._array_init(init) or
                                              self.expr(init, P_ASSIGN))
        if id(sym) in self.switched and init is not None and init.const:
            one = Type(t.base, t.shape)
            v = np.asarray(constant_value(init, np.float32)).reshape(t.array, -1)
            values = [self._value_text(one, row) for row in v]
            # cases that assign (as the WGSL printer's: a switch of returns met a
            # lavapipe bug there)
            cases = "".join(f"    case {k}: r = {x}; break;\n" for k, x in enumerate(values[:-1]))
            return (f"{type_name(one)} {name}_at(int i)   // {name}[i]\n{{\n"
                    f"    {type_name(one)} r;\n    switch (max(i, 0)) {{\n{cases}"
                    f"    default: r = {values[-1]}; break;\n    }}\n    return r;\n}}\n")
        if sym.const and t.array is not None:
            # a table read whole too: a plain static (naga copies a `static const` array
            # at every read)
            return f"static {declaration(t, name)} = {value};\n"
        if sym.const:
            return f"static const {declaration(t, name)} = {value};\n"
        if init is None or init.const:
            return f"static {declaration(t, name)} = {value};\n"
        self.deferred.append(f"    {name} = {value};\n")
        return f"static {declaration(t, name)} = {zero(t)};\n"

    # ------------------------------------------------------------ operators
    def x_Binary(self, e):
        lt, rt, op = e.left.type, e.right.type, e.op
        p = PREC[op]
        if op not in ("&&", "||"):
            self._ordered(e, [e.left, e.right])
        if op == "*" and (len(lt.shape) == 2 or len(rt.shape) == 2) \
                and lt.shape and rt.shape:
            a, b = self.expr(e.left, P_ASSIGN), self.expr(e.right, P_ASSIGN)
            return f"mul({b}, {a})", P_POSTFIX          # transposed storage
        if op in ("==", "!=") and (lt.shape or rt.shape):
            a, b = self.expr(e.left, p - 0.1), self.expr(e.right, p)
            return f"{'all' if op == '==' else 'any'}({a} {op} {b})", P_POSTFIX
        if op in ("&&", "||") and self._writes(e.right):
            # HLSL evaluates both sides of && and || (and of ?:): a right side that
            # writes would run where GLSL skips it
            self._refuse(e, f"a right operand of {op} that writes")
        if op == "^^":
            return f"({self.expr(e.left, P_ASSIGN)}) != ({self.expr(e.right, P_ASSIGN)})", 7
        if op in ("/", "%") and e.type.base == "int":
            return self._int_op(op, e.type, e.left, e.right), P_POSTFIX
        a, b = self.expr(e.left, p - 0.1), self.expr(e.right, p)
        return f"{a} {op} {b}", p

    def _int_op(self, op, t, left, right) -> str:
        name = "brdfx_idiv" if op == "/" else "brdfx_imod"
        a, b = self.expr(left, P_ASSIGN), self.expr(right, P_ASSIGN)
        if not t.shape:
            return f"{name}({a}, {b})"
        self.elementwise.add((name, t.shape[0]))
        cast = f"(int{t.shape[0]})"
        return f"{name}({cast}({a}), {cast}({b}))"

    def x_Assign(self, e):
        op, t = e.op, e.target.type
        if op in ("*=",) and (len(t.shape) == 2 or len(e.value.type.shape) == 2) \
                and t.shape and e.value.type.shape:
            target = self.target(e.target)
            return f"{target} = mul({self.expr(e.value, P_ASSIGN)}, {target})", P_ASSIGN
        if op in ("/=", "%=") and t.base == "int":
            target = self.target(e.target)
            return (f"{target} = {self._int_op(op[0], t, e.target, e.value)}", P_ASSIGN)
        return super().x_Assign(e)

    def x_Ternary(self, e):
        if self._writes(e.a) or self._writes(e.b):
            self._refuse(e, "a branch of ?: that writes (HLSL evaluates both)")
        return super().x_Ternary(e)

    # ------------------------------------------------------------ built-ins
    def builtin_call(self, e, args):
        name, types = e.name, [a.type for a in e.args]
        text = operator_builtin(name, args)
        if text is not None:
            return text
        if name == "mod":
            return f"(({args[0]}) - ({args[1]}) * floor(({args[0]}) / ({args[1]})))" \
                if self._twice(e.args[0]) and self._twice(e.args[1]) else \
                self._refuse(e, "mod of operands with side effects")
        if name == "mix" and types[2].base == "bool":
            return f"(({args[2]}) ? ({args[1]}) : ({args[0]}))"
        if name == "sign":
            return f"(({type_name(e.type)})sign({args[0]}))"
        if name in ("asinh", "acosh", "atanh"):
            if types[0].shape:
                n = types[0].shape[0]
                return f"float{n}(" + ", ".join(
                    f"brdfx_{name}(({args[0]})[{i}])" for i in range(n)) + ")" \
                    if self._twice(e.args[0]) else self._refuse(e, f"vector {name}")
            return f"brdfx_{name}({args[0]})"
        if name == "fma":
            return f"mad({', '.join(args)})"
        if name == "ldexp":
            return f"ldexp({args[0]}, (({type_name(types[0])})({args[1]})))"
        if name in ("frexp", "modf"):     # naga reads neither of glslang's forms
            return f"brdfx_{name}({args[0]}, {args[1]})"
        if name == "matrixCompMult":
            # row by row: glslang reads HLSL's matrix `*` as a matrix product (DXC as
            # componentwise), and a row times a row is componentwise in both
            if not (self._twice(e.args[0]) and self._twice(e.args[1])):
                return self._refuse(e, "matrixCompMult of operands with side effects")
            return f"{type_name(e.type)}(" + ", ".join(
                f"({args[0]})[{i}] * ({args[1]})[{i}]" for i in range(types[0].shape[0])) + ")"
        if name == "inverse":
            if types[0].shape not in ((2, 2), (3, 3)):
                return self._refuse(e, "inverse of a 4 x 4 matrix")
            return f"brdfx_inverse({args[0]})"
        if name == "outerProduct":
            c, r = types[0].shape[0], types[1].shape[0]
            if not (self._twice(e.args[0]) and self._twice(e.args[1])):
                return self._refuse(e, "outerProduct of operands with side effects")
            return f"float{r}x{c}(" + ", ".join(
                f"({args[0]}) * ({args[1]})[{i}]" for i in range(r)) + ")"
        if name in ("uintBitsToFloat", "floatBitsToUint", "bitfieldExtract",
                    "bitfieldInsert", "packHalf2x16", "unpackHalf2x16"):
            return self._refuse(e, name)
        return f"{_RENAMED.get(name, name)}({', '.join(args)})"

    def _refuse(self, e, what):
        raise EmitError(f"{what} has no HLSL translation here", e.pos)

    # ------------------------------------------------------------ program
    def run(self) -> str:
        body = self.program_items()
        decls, reads = self.parameter_lines(
            "static {t} {name};\n", {"float": "float", "bool": "bool", "color": "float3"},
            "0.0")
        helpers = _HELPERS + "".join(
            f"int{n} {h}(int{n} a, int{n} b) {{ return int{n}("
            + ", ".join(f"{h}(a[{i}], b[{i}])" for i in range(n)) + "); }\n"
            for h, n in sorted(self.elementwise))
        init = (f"void {INIT}() {{\n    {STEPS} = 0;\n{''.join(reads)}"
                f"{''.join(self.deferred)}}}\n")
        entry = self.function_name("BRDF")
        read = ", ".join(f"brdfx_v(15 * i + {3 * j})" for j in range(5))
        return (f"// {self._path}: HLSL printed by brdfx (brdfexplorer_export)\n"
                "[[vk::binding(0, 0)]] StructuredBuffer<float> brdfx_dirs;\n"
                "[[vk::binding(1, 0)]] StructuredBuffer<float> brdfx_params;\n"
                "[[vk::binding(2, 0)]] RWStructuredBuffer<float> brdfx_out;\n"
                + helpers + "".join(decls) + "".join(body) + init
                + "float3 brdfx_v(uint k) { return float3(brdfx_dirs[k], brdfx_dirs[k + 1], "
                  "brdfx_dirs[k + 2]); }\n"
                f"[numthreads({LOCAL_SIZE}, 1, 1)]\n"
                f"void {ENTRY}(uint3 brdfx_id : SV_DispatchThreadID)\n{{\n"
                "    uint count, stride;\n    brdfx_out.GetDimensions(count, stride);\n"
                "    uint i = brdfx_id.x;\n    if (i >= count / 3)\n        return;\n"
                "    brdfx_zero = i & 0u;\n"
                f"    {INIT}();\n    float3 f = {entry}({read});\n"
                f"    if ({STEPS} > {self.loop_cap})   // a loop was cut: not a value\n"
                "        f = (float3)(asfloat(0x7fc00000u | brdfx_zero));\n"
                "    brdfx_out[3 * i] = f.x;\n    brdfx_out[3 * i + 1] = f.y;\n"
                "    brdfx_out[3 * i + 2] = f.z;\n}\n")


def translate(brdf) -> str:
    """The HLSL of a loaded program.BRDF (BrdfxError at the file's line and column for
    what has no HLSL form)."""
    return compute_translation(HlslPrinter, brdf)
