"""WGSL (WebGPU; what wgpu's naga reads) printed from the resolved syntax tree, with one
compute entry point:

    text = translate(brdf)    # the whole file + brdfx_eval

The entry's contract is every translation's (hlsl.py): `brdfx_eval`, 64 invocations a
workgroup; group 0, binding 0 = directions (15 floats a sample: L, V, N, X, Y),
binding 1 = parameters (file order; a colour 3 floats, a bool one float 0 or 1),
binding 2 = the colours out (3 floats a sample); the sample count is the output's
length / 3.

The names, the loop cap and brdfx_init() are the GLSL ES printer's (glsles.py). What
WGSL lacks, and how the printed code keeps the GLSL's meaning as the evaluator runs it:
- assignments, ++ and -- are statements, and WGSL has no `out` parameters: a statement
  whose expression writes is printed as a sequence of statements. Each operand that
  writes or calls one of the snippet's functions runs first, in order, into a `let`
  temporary; the pure operands are read after them. That is the evaluator's (Mesa's)
  order (compile.Compiler.operands). A ?: whose branch writes becomes an if, and so do
  && and || whose right side writes (the other side is not run, as in GLSL);
- a function with out / inout parameters returns a struct of its value and the
  parameters' final values, which the caller copies back in parameter order: GLSL's
  copy-in, copy-out. Parameters are copied into variables (a WGSL parameter is
  read-only). An overload gets a name of its own;
- a constant expression is printed as its value, folded in float32 by the evaluator's
  own fold stage: WGSL evaluates literal arithmetic at compile time and refuses what
  GLSL allows there (1.0 / 0.0, an overflow). An infinity or NaN comes from a run-time
  zero (brdfx_zero), for the same reason;
- no implicit conversions: a scalar beside a vector is splatted where WGSL asks for equal
  types (min, clamp, step, bitwise operators); a vector == gives one bool (all / any);
  a swizzle is written one component at a time; ?: of scalars and vectors is `select`;
- mod is x - y floor(x / y); int `/` and `%` give the evaluator's results (x / 0 = 0,
  `%` of the unsigned bit patterns, x % 0 = -1); a shift count is taken mod 32;
  isnan and isinf test the bits (WGSL has neither); matrix / and scalar + matrix are
  printed column by column;
- loops are `loop` with a `continuing` block (a for's step, a do-while's condition), and
  every loop counts its iterations in brdfx_steps: past the cap they all break and the
  sample is NaN, as in the other translations.
"""
from __future__ import annotations

import numpy as np

from .. import ast
from ..fold import value as constant_value
from ..types import Type
from .base import P_ASSIGN, P_ATOM, P_POSTFIX, P_UNARY, PREC, EmitError, indent, place_ids
from .glsles import (INIT, STEPS, GlslesPrinter, compute_translation, indexed_tables,
                     operator_builtin)

ENTRY = "brdfx_eval"
LOCAL_SIZE = 64
_SWZ = str.maketrans("stpqrgba", "xyzwxyzw")
_RENAMED = {"inversesqrt": "inverseSqrt", "faceforward": "faceForward", "roundEven": "round"}
_SPLAT_ARGS = ("min", "max", "clamp", "step", "smoothstep", "mix")
_BITWISE = ("&", "|", "^")
_HELPERS = """var<private> brdfx_steps: i32 = 0i;
var<private> brdfx_zero: u32 = 0u;   // 0, known only at run time (see wgsl.py)
fn brdfx_inverse2(m: mat2x2<f32>) -> mat2x2<f32> {   // the adjugate over the determinant
    let d = determinant(m);
    return mat2x2<f32>(vec2<f32>(m[1][1], -m[0][1]) / d, vec2<f32>(-m[1][0], m[0][0]) / d);
}
fn brdfx_inverse3(m: mat3x3<f32>) -> mat3x3<f32> {
    let c = transpose(mat3x3<f32>(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])));
    let d = dot(m[0], cross(m[1], m[2]));
    return mat3x3<f32>(c[0] / d, c[1] / d, c[2] / d);
}
"""


def type_name(t: Type) -> str:
    """The WGSL name of a type (a GLSL matCxR is WGSL's matCxR: C columns)."""
    if t.base == "void":
        return "void"
    scalar = {"float": "f32", "int": "i32", "bool": "bool"}[t.base]
    if len(t.shape) == 2:
        one = f"mat{t.shape[0]}x{t.shape[1]}<f32>"
    elif t.shape:
        one = f"vec{t.shape[0]}<{scalar}>"
    else:
        one = scalar
    return one if t.array is None else f"array<{one}, {t.array}>"


def float_literal(value) -> str:
    with np.errstate(over="ignore"):
        v = np.float32(value)
    if not np.isfinite(v):
        bits = int(np.array(v, np.float32).view(np.uint32))
        return f"bitcast<f32>(0x{bits:08x}u | brdfx_zero)"
    text = str(v)
    if not any(c in text for c in ".e"):
        text += ".0"
    return text + "f"


def int_literal(value) -> str:
    value = int(value)
    if value < 0:
        return f"bitcast<i32>(0x{value & 0xFFFFFFFF:08x}u)"
    return f"{value}i"


def scalar_text(base: str, v) -> str:
    if base == "float":
        return float_literal(v)
    if base == "int":
        return int_literal(v)
    return "true" if bool(v) else "false"


def value_text(t: Type, v) -> str:
    """A folded value (fold.py's lane array with one lane) as WGSL."""
    flat = np.asarray(v).reshape(-1)
    if t.array is not None:
        one = Type(t.base, t.shape)
        k = one.components
        return f"{type_name(t)}(" + ", ".join(
            value_text(one, flat[i * k:(i + 1) * k]) for i in range(t.array)) + ")"
    parts = [scalar_text(t.base, x) for x in flat]
    return parts[0] if not t.shape else f"{type_name(t)}({', '.join(parts)})"


def zero(t: Type) -> str:
    return f"{type_name(t)}()"     # WGSL's zero value of any constructible type


class WgslPrinter(GlslesPrinter):
    """The GLSL ES printer's names and loop cap, with WGSL's syntax and semantics."""

    def __init__(self, items, program, loop_cap):
        self.results = {}                 # FunctionDef key -> its result struct's name
        self.fnames = {}                  # FunctionDef key -> printed name
        self.structs: list[str] = []
        self._outs = None                 # in a function with outs: its out locals
        self._lvalues = set()             # ids of what is written (never a temporary)
        self._places = {}                 # id(l-value) -> its places, printed once
        super().__init__(items, program, loop_cap)
        self.switched = indexed_tables(items, program)   # tables printed as functions
        self._nfuncs = 0
        for item in items:
            if isinstance(item, ast.FunctionDef) and item.key not in self.fnames:
                self.fnames[item.key] = self.new_function_name(item.name)

    # ------------------------------------------------------------ types, values
    def type_name(self, t) -> str:
        return type_name(t)

    def declaration(self, t, name):
        return f"var {name}: {type_name(t)}"

    def default_init(self, t):
        return zero(t)

    def loop_guard(self):
        return f"{STEPS} += 1i; if ({STEPS} > {self.loop_cap}i) {{ break; }}"

    def literal(self, e):
        return scalar_text(e.ltype, e.value)

    def _refuse(self, e, what):
        raise EmitError(f"{what} has no WGSL translation here", e.pos)

    # ------------------------------------------------------------ statements
    def _collect(self, fn):
        """(fn()'s text, the statement lines its expressions hoisted)."""
        saved, self._hoisted = self._hoisted, []
        try:
            text = fn()
            return text, self._hoisted
        finally:
            self._hoisted = saved

    def _emit(self, line: str):
        self._hoisted.append(line)

    def stmt(self, s, depth):
        pad = indent(self.indent_unit, depth)
        text, lines = self._collect(
            lambda: getattr(self, "s_" + type(s).__name__)(s, depth, pad))
        return "".join(_reindent(lines, pad)) + text

    def s_ExprStmt(self, s, depth, pad):
        lines = self._effect_statements(s.expr)
        return "".join(_reindent(lines, pad))

    def _effect_statements(self, e) -> list[str]:
        """The statements of an expression run for its effects."""
        def run():
            self._top(e)
            return ""
        _, lines = self._collect(run)
        return lines

    def _top(self, e):
        """Print e as statements (into the hoisted lines), its value unused."""
        if isinstance(e, ast.Sequence):
            for x in e.exprs:
                self._top(x)
        elif isinstance(e, ast.Assign):
            self._assign(e)
        elif isinstance(e, (ast.Unary, ast.Postfix)) and e.op in ("++", "--"):
            self._step(e.operand, e.op)
        elif isinstance(e, ast.Call) and isinstance(e.target, ast.FunctionDef):
            text = self._user_call(e)
            if text is not None and e.target.key not in self.results:
                self._emit(f"{text};\n")
        elif not e.pure:
            self._emit(f"_ = {self._value(e)};\n")

    def s_Decl(self, s, depth, pad):
        out = []
        for d in s.declarators:
            def one(d=d):
                init = zero(d.type) if d.init is None else self._value(d.init)
                self._declare_local(d.sym)
                return f"var {self.sym_name(d.sym)}: {type_name(d.type)} = {init};\n"
            text, lines = self._collect(one)
            out += lines + [text]
        return "".join(_reindent(out, pad))

    def s_Return(self, s, depth, pad):
        value = None if s.value is None else self._value(s.value)
        if self._outs is not None:
            parts = ([value] if value is not None else []) + self._outs
            return f"{pad}return {self._result_name}({', '.join(parts)});\n"
        return f"{pad}return;\n" if value is None else f"{pad}return {value};\n"

    def s_If(self, s, depth, pad):
        cond = self._value(s.cond)
        text = f"{pad}if ({cond}) {self._sub(s.then, depth)}"
        if s.orelse is not None:
            text += f" else {self._sub(s.orelse, depth)}"
        return text + "\n"

    def _loop(self, depth, cond, body, step=None, cond_last=False):
        """`loop { [if (!cond) break;] guard body continuing { step [break if] } }`."""
        pad = indent(self.indent_unit, depth)
        inner = indent(self.indent_unit, depth + 1)
        deeper = indent(self.indent_unit, depth + 2)
        out = [f"{pad}loop {{\n"]
        if cond is not None and not cond_last:
            text, lines = self._collect(lambda: self._value(cond))
            out += _reindent(lines, inner) + [f"{inner}if (!({text})) {{ break; }}\n"]
        out.append(f"{inner}{self.loop_guard()}\n")
        stmts = body.stmts if isinstance(body, ast.Block) else [body]
        out += [self.stmt(x, depth + 1) for x in stmts]
        cont = []
        if step is not None:
            cont += _reindent(self._effect_statements(step), deeper)
        if cond is not None and cond_last:
            text, lines = self._collect(lambda: self._value(cond))
            cont += _reindent(lines, deeper) + [f"{deeper}break if !({text});\n"]
        if cont:
            out += [f"{inner}continuing {{\n"] + cont + [f"{inner}}}\n"]
        return "".join(out) + f"{pad}}}\n"

    def s_For(self, s, depth, pad):
        if s.init is None or isinstance(s.init, ast.Empty):
            return self._loop(depth, s.cond, s.body, s.step)
        init = self.stmt(s.init, depth + 1)
        return f"{pad}{{\n{init}{self._loop(depth + 1, s.cond, s.body, s.step)}{pad}}}\n"

    def s_While(self, s, depth, pad):
        return self._loop(depth, s.cond, s.body)

    def s_DoWhile(self, s, depth, pad):
        return self._loop(depth, s.cond, s.body, cond_last=True)

    # ------------------------------------------------------------ functions
    def function(self, f):
        if f.body is None:
            return ""             # WGSL needs no prototypes
        self._local_taken = set(self.taken)
        name = self.fnames[f.key]
        params, copies, outs = [], [], []
        for p, t in zip(f.params, f.ptypes):
            self._declare_local(p.sym)
            local = self.sym_name(p.sym)
            if p.qualifier != "out":
                params.append(f"{local}_in: {type_name(t)}")
                copies.append(f"{self.indent_unit}var {local}: {type_name(t)} = {local}_in;\n")
            else:
                copies.append(f"{self.indent_unit}var {local}: {type_name(t)} = {zero(t)};\n")
            if p.qualifier != "in":
                outs.append(local)
        ret = "" if f.ret.base == "void" else f" -> {type_name(f.ret)}"
        saved = self._outs
        if outs:
            rname = f"brdfx_r_{name}"
            outs_t = [t for p, t in zip(f.params, f.ptypes) if p.qualifier != "in"]
            fields = ([f"r: {type_name(f.ret)}"] if f.ret.base != "void" else []) + [
                f"o{k}: {type_name(t)}" for k, t in enumerate(outs_t)]
            self.structs.append(f"struct {rname} {{ {', '.join(fields)} }}\n")
            self.results[f.key] = rname
            self._outs, self._result_name = outs, rname
            ret = f" -> {rname}"
        try:
            body = "".join(self.stmt(s, 1) for s in f.body.stmts)
            last = f.body.stmts[-1] if f.body.stmts else None
            if not isinstance(last, ast.Return):
                # a non-void function that runs off its end returns zeros, as the
                # evaluator's; WGSL wants a return on every path
                if f.ret.base != "void" or outs:
                    fake = ast.Return(f.pos, None)
                    if f.ret.base != "void":
                        fake.value = _Text(zero(f.ret), f.ret)
                    body += self.s_Return(fake, 1, self.indent_unit)
        finally:
            self._outs = saved
        return f"fn {name}({', '.join(params)}){ret}\n{{\n{''.join(copies)}{body}}}\n"

    def _user_call(self, e):
        """A call of the snippet's function: its text, or (with outs) the name of the
        temporary holding its value after the copies back (None for void)."""
        f = e.target
        name = self.fnames[f.key]
        if f.key not in self.results:
            args = [self._operand(a) for a in e.args]
            return f"{name}({', '.join(args)})"
        args = [self._operand(a) for a, p in zip(e.args, f.params) if p.qualifier != "out"]
        r = self._temp_name()
        self._emit(f"let {r} = {name}({', '.join(args)});\n")
        k = 0
        for a, p in zip(e.args, f.params):
            if p.qualifier != "in":
                self._store(a, "=", f"{r}.o{k}", a.type)
                k += 1
        return None if f.ret.base == "void" else f"{r}.r"

    # ------------------------------------------------------------ values
    def _temp_name(self):
        name = f"brdfx_t{self._ntemps}"
        self._ntemps += 1
        return name

    def _value(self, e) -> str:
        """e's text, its writes already hoisted (the statement's root value)."""
        return self.expr(e, P_ASSIGN)

    def _operand(self, e) -> str:
        return self.expr(e, P_ASSIGN)

    def expr(self, e, prec=-1) -> str:
        if isinstance(e, _Text):
            return e.text
        if e.const and type(e) not in (ast.Name, ast.Literal) and e.type.array is None:
            return value_text(e.type, constant_value(e, np.float32))
        if not e.pure and self._hoisted is not None and id(e) not in self._lvalues:
            # a writing operand runs now, into a temporary (the evaluator's order)
            text = self._effect_value(e)
            if text is None:
                return "brdfx_void"
            t = self._temp_name()
            self._emit(f"let {t} = {text};\n")
            return t
        text, own = getattr(self, "x_" + type(e).__name__)(e)
        return f"({text})" if own <= prec and own < P_ATOM else text

    def _effect_value(self, e):
        if isinstance(e, ast.Assign):
            self._assign(e)
            return self._read(e.target)
        if isinstance(e, (ast.Unary, ast.Postfix)) and e.op in ("++", "--"):
            before = None
            self._lvalue(e.operand)           # its place first: an index runs once
            if isinstance(e, ast.Postfix):
                before = self._temp_name()
                self._emit(f"let {before} = {self._read(e.operand)};\n")
            self._step(e.operand, e.op)
            return before or self._read(e.operand)
        if isinstance(e, ast.Call) and isinstance(e.target, ast.FunctionDef):
            return self._user_call(e)
        if isinstance(e, ast.Call) and e.target.outs:
            return self._builtin_outs(e)
        if isinstance(e, ast.Sequence):
            for x in e.exprs[:-1]:
                self._top(x)
            return self._effect_value(e.exprs[-1]) if not e.exprs[-1].pure \
                else self._pure_text(e.exprs[-1])
        if isinstance(e, ast.Ternary) and not (e.a.pure and e.b.pure):
            return self._branch(e.cond, e.a, e.b, e.type)
        if isinstance(e, ast.Binary) and e.op in ("&&", "||") and not e.right.pure:
            t = self._temp_name()
            self._emit(f"var {t}: bool = {self._operand(e.left)};\n")
            text, lines = self._collect(lambda: self._operand(e.right))
            test = t if e.op == "&&" else f"!{t}"
            self._emit(f"if ({test}) {{\n" + "".join(_reindent(lines, self.indent_unit))
                       + f"{self.indent_unit}{t} = {text};\n}}\n")
            return t
        return self._pure_text(e)

    def _pure_text(self, e):
        text, _ = getattr(self, "x_" + type(e).__name__)(e)
        return text

    def _branch(self, cond, a, b, t):
        """?: as an if (a branch that writes runs only when taken)."""
        c = self._operand(cond)
        r = self._temp_name()
        self._emit(f"var {r}: {type_name(t)};\n")
        parts = []
        for side in (a, b):
            text, lines = self._collect(lambda side=side: self._operand(side))
            parts.append("".join(_reindent(lines, self.indent_unit))
                         + f"{self.indent_unit}{r} = {text};\n")
        self._emit(f"if ({c}) {{\n{parts[0]}}} else {{\n{parts[1]}}}\n")
        return r

    # ------------------------------------------------------------ writes
    def _lvalue(self, e) -> list[tuple[str, int | None]]:
        """The written places of an l-value: [(text, component of the value or None)],
        printed once (an index that writes, `a[i++]`, runs once)."""
        if id(e) not in self._places:
            self._lvalues |= place_ids(e)
            self._places[id(e)] = self._lvalue_places(e)
        return self._places[id(e)]

    def _lvalue_places(self, e):
        if isinstance(e, ast.Field):
            base, comps = _root(e)
            base = self.expr(base, P_POSTFIX - 0.1)
            if len(comps) == 1:
                return [(f"{base}.{'xyzw'[comps[0]]}", None)]
            return [(f"{base}.{'xyzw'[c]}", k) for k, c in enumerate(comps)]
        if isinstance(e, ast.Index) and isinstance(e.base, ast.Field) \
                and len(e.base.swizzle) > 1:
            # v.yz[i]: the component itself; an index out of range is clamped, as
            # the evaluator clamps it
            root, comps = _root(e.base)
            base = self.expr(root, P_POSTFIX - 0.1)
            if e.index.const:
                k = int(np.asarray(constant_value(e.index)).reshape(-1)[0])
                return [(f"{base}.{'xyzw'[comps[min(max(k, 0), len(comps) - 1)]]}", None)]
            k = self._temp_name()
            self._emit(f"let {k} = clamp({self._operand(e.index)}, 0i, {len(comps) - 1}i);\n")
            return [(f"{base}.{'xyzw'[c]}", (k, j)) for j, c in enumerate(comps)]
        return [(self._read(e), None)]

    def _read(self, e) -> str:
        places = self._places.get(id(e))
        if places is not None and places and not isinstance(places[0][1], tuple):
            if len(places) == 1:
                return places[0][0]
            return f"{type_name(e.type)}({', '.join(p for p, _ in places)})"
        if places is not None:             # v.yz[i]: read the vector's component again
            self._refuse(e, "the value of a write to a swizzle indexed at run time")
        return getattr(self, "x_" + type(e).__name__)(e)[0]

    def _store(self, target, op, value: str, vtype):
        """target op= value (value: a text already evaluated)."""
        places = self._lvalue(target)
        if len(places) > 1 and not value.isidentifier():
            t = self._temp_name()
            self._emit(f"let {t} = {value};\n")
            value = t
        if len(places) > 1 and isinstance(places[0][1], tuple):    # v.yz[i]
            one = Type(target.type.base)
            self._emit(" else ".join(
                f"if ({k} == {j}i) {{ {self._assign_text(text, op, value, one, vtype)}; }}"
                for text, (k, j) in places) + "\n")
            return
        if len(places) > 1:
            for text, k in places:
                part = value if vtype.is_scalar else f"{value}.{'xyzw'[k]}"
                self._emit(self._assign_text(text, op, part, Type(target.type.base), vtype)
                           + ";\n")
            return
        self._emit(self._assign_text(places[0][0], op, value, target.type, vtype) + ";\n")

    def _assign_text(self, target: str, op: str, value: str, ttype, vtype) -> str:
        if op == "=":
            return f"{target} = {value}"
        o = op[:-1]
        if o in ("/", "%") and ttype.base == "int":
            return f"{target} = {self._int_op(o, ttype, target, value, vtype)}"
        if o in ("<<", ">>"):
            return f"{target} = {target} {o} {self._shift_count(value, vtype, ttype)}"
        if o in _BITWISE:
            return f"{target} = {target} {o} {self._splat(value, vtype, ttype)}"
        if ttype.is_matrix and (o in ("/",) or (o in ("+", "-") and not vtype.is_matrix)):
            return f"{target} = {self._columnwise(o, target, ttype, value, vtype, ttype)}"
        return f"{target} {op} {value}"

    def _assign(self, e):
        value = self._operand(e.value)
        self._store(e.target, e.op, value, e.value.type)

    def _step(self, target, op):
        t = target.type
        if t.is_matrix or t.array is not None:
            self._refuse(target, f"{op} of a matrix")
        one = "1.0f" if t.base == "float" else "1i"
        self._store(target, "+=" if op == "++" else "-=", one, Type(t.base))

    def _builtin_outs(self, e):
        """modf / frexp: WGSL returns a struct of both results."""
        x = self._operand(e.args[0])
        r = self._temp_name()
        self._emit(f"let {r} = {e.name}({x});\n")
        second = "whole" if e.name == "modf" else "exp"
        self._store(e.args[1], "=", f"{r}.{second}", e.args[1].type)
        return f"{r}.fract"

    # ------------------------------------------------------------ expressions
    def x_Name(self, e):
        return self.sym_name(e.sym), P_ATOM

    def x_Convert(self, e):
        return f"{type_name(e.type)}({self._operand(e.operand)})", P_POSTFIX

    def x_Index(self, e):
        if type(e.base) is ast.Name and id(e.base.sym) in self.switched:
            # a table read: an index past either end is clamped, as the evaluator's
            return f"{self.sym_name(e.base.sym)}_at({self._operand(e.index)})", P_POSTFIX
        base = self.expr(e.base, P_POSTFIX - 0.1)
        if isinstance(e.base, ast.Field) and len(e.base.swizzle) > 1:
            base = f"({base})"
        return f"{base}[{self._operand(e.index)}]", P_POSTFIX

    def x_Field(self, e, write=False):
        return f"{self.expr(e.base, P_POSTFIX - 0.1)}.{e.name.translate(_SWZ)}", P_POSTFIX

    def x_Sequence(self, e):     # pure: only the last value matters
        return self._pure_text(e.exprs[-1]), P_ASSIGN

    def x_Ternary(self, e):
        t = e.type
        if t.array is not None or t.is_matrix:
            return self._branch(e.cond, e.a, e.b, t), P_ATOM
        c, a, b = self._operand(e.cond), self._operand(e.a), self._operand(e.b)
        return f"select({b}, {a}, {c})", P_POSTFIX

    def x_Unary(self, e):
        t, op = e.type, e.op
        inner = self.expr(e.operand, P_UNARY - 0.1)
        if op == "+":
            return inner, P_UNARY
        if op == "-" and t.is_matrix:
            return f"{inner} * -1.0f", PREC["*"]
        sep = " " if inner[:1] == op else ""
        return f"{op}{sep}{inner}", P_UNARY

    def x_Binary(self, e):
        lt, rt, op, t = e.left.type, e.right.type, e.op, e.type
        p = PREC[op]
        if op == "^^":
            return f"({self._operand(e.left)}) != ({self._operand(e.right)})", PREC["!="]
        if op in ("==", "!=") and (lt.shape or lt.array is not None):
            a, b = self._operand(e.left), self._operand(e.right)
            if lt.array is not None:
                one = Type(lt.base, lt.shape)
                parts = [self._equal(f"({a})[{i}]", f"({b})[{i}]", one, "==")
                         for i in range(lt.array)]
                text = "(" + " && ".join(parts) + ")"
                return (text if op == "==" else f"!{text}"), P_ATOM
            if lt.is_matrix:
                join = " && " if op == "==" else " || "
                word = "all" if op == "==" else "any"
                return "(" + join.join(f"{word}(({a})[{i}] {op} ({b})[{i}])"
                                       for i in range(lt.shape[0])) + ")", P_ATOM
            return f"{'all' if op == '==' else 'any'}(({a}) {op} ({b}))", P_POSTFIX
        if op in ("/", "%") and t.base == "int":
            return self._int_op(op, t, self._operand(e.left), self._operand(e.right),
                                rt, lt), P_POSTFIX
        if op in ("<<", ">>"):
            a = self._splat(self.expr(e.left, p - 0.1), lt, t)
            return f"{a} {op} {self._shift_count(self._operand(e.right), rt, t)}", p
        if op in _BITWISE and lt != rt:
            a = self._splat(self._operand(e.left), lt, t)
            b = self._splat(self._operand(e.right), rt, t)
            return f"({a}) {op} ({b})", p
        if t.is_matrix and op != "*" and not (lt.is_matrix and rt.is_matrix
                                              and op in ("+", "-")):
            return self._columnwise(op, self._operand(e.left), lt,
                                    self._operand(e.right), rt, t), P_POSTFIX
        a, b = self._side(e.left, op, p - 0.1), self._side(e.right, op, p)
        return f"{a} {op} {b}", p

    def _side(self, e, op, prec):
        """An operand of op: WGSL's grammar takes a comparison, a bitwise or a
        logical operand only as a unary expression, or (&&, ||) the same operator's
        chain: anything else is parenthesised."""
        text = self.expr(e, prec)
        arith = ("+", "-", "*", "/", "%")
        if type(e) is ast.Binary and not (op in arith and e.op in arith) \
                and not (op in ("&&", "||") and e.op == op):
            return f"({text})"
        return text

    def _equal(self, a, b, t, op):
        if t.is_matrix:
            return "(" + " && ".join(f"all({a}[{i}] == {b}[{i}])" for i in range(t.shape[0])) + ")"
        return f"all({a} == {b})" if t.shape else f"({a} == {b})"

    def _columnwise(self, op, a, at, b, bt, t):
        """A matrix op printed column by column (WGSL has no matrix / or + scalar)."""
        col = (lambda x, xt, i: f"({x})[{i}]" if xt.is_matrix else f"({x})")
        return f"{type_name(t)}(" + ", ".join(
            f"{col(a, at, i)} {op} {col(b, bt, i)}" for i in range(t.shape[0])) + ")"

    def _splat(self, text, have, want):
        if have.shape == want.shape:
            return text
        return f"{type_name(Type(have.base, want.shape))}({text})"

    def _shift_count(self, text, have, t):
        """A shift count as WGSL wants it: u32 (a vector's when t is one), mod 32."""
        if t.shape:
            n = t.shape[0]
            count = f"vec{n}<u32>({text})" if have.shape else f"vec{n}<u32>(u32({text}))"
            return f"({count} & vec{n}<u32>(31u))"
        return f"(u32({text}) & 31u)"

    def _int_op(self, op, t, a, b, bt=None, at=None):
        """The evaluator's int / and %: x / 0 = 0, % of the unsigned bits, x % 0 = -1."""
        bt = bt or t
        at = at or t
        a, b = self._splat(a, at, t), self._splat(b, bt, t)
        tn = type_name(t)
        if op == "/":
            return f"select(({a}) / ({b}), {tn}(), ({b}) == {tn}())"
        u = type_name(Type("int", t.shape)).replace("i32", "u32")
        return (f"select(bitcast<{tn}>(bitcast<{u}>({a}) % bitcast<{u}>({b})), "
                f"{tn}(-1i), ({b}) == {tn}())")

    def x_Constructor(self, e):
        t = e.type
        args = [self._operand(a) for a in e.args]
        types = [a.type for a in e.args]
        if t.array is not None:
            return f"{type_name(t)}({', '.join(args)})", P_POSTFIX
        if t.is_scalar:
            a = args[0] if not types[0].shape else f"({args[0]}).x"
            return f"{type_name(t)}({a})", P_POSTFIX
        if t.is_matrix:
            return self._matrix(e, t, args, types), P_POSTFIX
        n = t.shape[0]
        if len(args) == 1 and types[0].is_scalar:
            return f"{type_name(t)}({self._convert_to(args[0], types[0], t.base)})", P_POSTFIX
        parts, have = [], 0
        for a, at in zip(args, types):
            k = at.components
            if have + k > n:           # GLSL drops the last argument's extra components
                need = n - have
                a, at = f"({a}).{'xyzw'[:need]}", Type(at.base, (need,) if need > 1 else ())
                k = need
            if at.is_matrix:
                self._refuse(e, "a vector from a matrix")
            parts.append(self._convert_to(a, at, t.base))
            have += k
        return f"{type_name(t)}({', '.join(parts)})", P_POSTFIX

    def _convert_to(self, text, have, base):
        if have.base == base:
            return text
        return f"{type_name(have.with_base(base))}({text})"

    def _matrix(self, e, t, args, types):
        c, r = t.shape
        if len(args) == 1 and types[0].is_scalar:          # s on the diagonal
            s = self._convert_to(args[0], types[0], "float")
            return f"{type_name(t)}(" + ", ".join(
                s if i == j else "0.0f" for i in range(c) for j in range(r)) + ")"
        if len(args) == 1 and types[0].is_matrix:          # resized
            (sc, sr) = types[0].shape
            return f"{type_name(t)}(" + ", ".join(
                f"({args[0]})[{i}][{j}]" if i < sc and j < sr else
                ("1.0f" if i == j else "0.0f") for i in range(c) for j in range(r)) + ")"
        if all(tt.shape == (r,) for tt in types) and len(args) == c:
            return f"{type_name(t)}({', '.join(self._convert_to(a, tt, 'float') for a, tt in zip(args, types))})"
        comps = []                                         # scalars, vectors, mixed
        for a, tt in zip(args, types):
            if tt.is_matrix:
                self._refuse(e, "a matrix from a matrix and more")
            if tt.shape:
                comps += [f"f32(({a}).{'xyzw'[k]})" if tt.base != "float" else
                          f"({a}).{'xyzw'[k]}" for k in range(tt.shape[0])]
            else:
                comps.append(self._convert_to(a, tt, "float"))
        return f"{type_name(t)}({', '.join(comps[:c * r])})"

    def x_Call(self, e):
        if isinstance(e.target, ast.FunctionDef):     # pure calls are never of these
            return self._user_call(e), P_POSTFIX
        args = [self._operand(a) for a in e.args]
        return self.builtin_call(e, args), P_POSTFIX

    def builtin_call(self, e, args):
        name, types, t = e.name, [a.type for a in e.args], e.type
        text = operator_builtin(name, args)
        if text is not None:
            return text
        if name == "mod":
            y = self._splat(args[1], types[1], types[0])
            return f"(({args[0]}) - ({y}) * floor(({args[0]}) / ({y})))"
        if name == "mix" and types[2].base == "bool":
            return f"select({args[0]}, {args[1]}, {args[2]})"
        if name in _SPLAT_ARGS and not (name == "mix" and types[2].is_scalar):
            want = max(types, key=lambda x: x.components)
            args = [self._splat(a, tt, want) for a, tt in zip(args, types)]
        if name in ("isnan", "isinf"):
            u = "u32" if not types[0].shape else f"vec{types[0].shape[0]}<u32>"
            bits = f"(bitcast<{u}>({args[0]}) & {u}(0x7fffffffu))"
            return f"({bits} {'>' if name == 'isnan' else '=='} {u}(0x7f800000u))"
        if name == "floatBitsToInt":
            return f"bitcast<{type_name(t)}>({args[0]})"
        if name == "intBitsToFloat":
            return f"bitcast<{type_name(t)}>({args[0]})"
        if name == "matrixCompMult":
            return f"{type_name(t)}(" + ", ".join(
                f"({args[0]})[{i}] * ({args[1]})[{i}]" for i in range(t.shape[0])) + ")"
        if name == "outerProduct":
            return f"{type_name(t)}(" + ", ".join(
                f"({args[0]}) * ({args[1]})[{i}]" for i in range(t.shape[0])) + ")"
        if name == "inverse":
            if types[0].shape not in ((2, 2), (3, 3)):
                self._refuse(e, "inverse of a 4 x 4 matrix")
            return f"brdfx_inverse{types[0].shape[0]}({args[0]})"
        if name == "ldexp":
            return f"ldexp({args[0]}, {args[1]})"
        return f"{_RENAMED.get(name, name)}({', '.join(args)})"

    # ------------------------------------------------------------ program
    def global_decl(self, sym, init):
        name, t = self.sym_name(sym), sym.type
        if id(sym) in self.switched and init is not None and init.const:
            one = Type(t.base, t.shape)
            v = np.asarray(constant_value(init, np.float32)).reshape(t.array, -1)
            values = [value_text(one, row) for row in v]
            if not any("brdfx_zero" in x for x in values):
                # cases that assign, not return: lavapipe gave one case's value for
                # every index of a 256-case switch of returns from naga's SPIR-V
                cases = "".join(f"        case {k}i: {{ r = {x}; }}\n"
                                for k, x in enumerate(values[:-1]))
                return (f"fn {name}_at(i: i32) -> {type_name(one)} {{   // {name}[i]\n"
                        f"    var r: {type_name(one)};\n    switch (max(i, 0i)) {{\n{cases}"
                        f"        default: {{ r = {values[-1]}; }}\n    }}\n    return r;\n}}\n")
            self.switched.discard(id(sym))
        if init is not None and init.const:
            # a constant (a table's elements each folded): a WGSL const-expression,
            # unless it holds an infinity or NaN (a run-time zero makes those)
            value = self.expr(init, P_ASSIGN)
            if "brdfx_zero" not in value:
                return f"var<private> {name}: {type_name(t)} = {value};\n"
        if init is not None:
            text, lines = self._collect(lambda: self._value(init))
            self.deferred += ["    " + ln for ln in lines] + [f"    {name} = {text};\n"]
        return f"var<private> {name}: {type_name(t)};\n"

    def run(self) -> str:
        body = self.program_items()
        decls, reads = self.parameter_lines(
            "var<private> {name}: {t};\n",
            {"float": "f32", "bool": "bool", "color": "vec3<f32>"}, "0.0f")
        init = (f"fn {INIT}() {{\n    {STEPS} = 0i;\n{''.join(reads)}"
                f"{''.join(self.deferred)}}}\n")
        entry = self.fnames[next(i.key for i in self.items if isinstance(i, ast.FunctionDef)
                                 and i.name == "BRDF" and i.body is not None)]
        read = ", ".join(f"brdfx_v(15u * i + {3 * j}u)" for j in range(5))
        return (f"// {self._path}: WGSL printed by brdfx (brdfexplorer_export)\n"
                "@group(0) @binding(0) var<storage, read> brdfx_dirs: array<f32>;\n"
                "@group(0) @binding(1) var<storage, read> brdfx_params: array<f32>;\n"
                "@group(0) @binding(2) var<storage, read_write> brdfx_out: array<f32>;\n"
                + _HELPERS + "".join(self.structs) + "".join(decls) + "".join(body) + init
                + "fn brdfx_v(k: u32) -> vec3<f32> {\n"
                  "    return vec3<f32>(brdfx_dirs[k], brdfx_dirs[k + 1u], brdfx_dirs[k + 2u]);\n"
                  "}\n"
                f"@compute @workgroup_size({LOCAL_SIZE})\n"
                f"fn {ENTRY}(@builtin(global_invocation_id) brdfx_id: vec3<u32>) {{\n"
                "    let i = brdfx_id.x;\n"
                "    if (i >= arrayLength(&brdfx_out) / 3u) {\n        return;\n    }\n"
                f"    {INIT}();\n    var f = {entry}({read});\n"
                f"    if ({STEPS} > {self.loop_cap}i) {{   // a loop was cut: not a value\n"
                "        f = vec3<f32>(bitcast<f32>(0x7fc00000u | brdfx_zero));\n    }\n"
                "    brdfx_out[3u * i] = f.x;\n    brdfx_out[3u * i + 1u] = f.y;\n"
                "    brdfx_out[3u * i + 2u] = f.z;\n}\n")


class _Text:
    """An already printed value standing in for an expression."""
    pure = True
    const = False

    def __init__(self, text, t):
        self.text, self.type = text, t


def _root(e):
    """(the vector a chain of swizzles writes, its components): v.zyx.z is v.x."""
    comps = list(e.swizzle)
    while isinstance(e.base, ast.Field):
        e = e.base
        comps = [e.swizzle[c] for c in comps]
    return e.base, comps


def _reindent(lines, pad):
    """Hoisted lines (each possibly several lines, indented from 0) at pad."""
    out = []
    for block in lines:
        for ln in block.splitlines(keepends=True):
            out.append(pad + ln if ln.strip() else ln)
    return out


def translate(brdf) -> str:
    """The WGSL of a loaded program.BRDF (BrdfxError at the file's line and column for
    what has no WGSL form)."""
    return compute_translation(WgslPrinter, brdf)
