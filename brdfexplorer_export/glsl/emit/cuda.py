"""CUDA C++ from a loaded .brdf file's resolved GLSL (for NVRTC; see backends/isa/nvidia.py).

    text = translate(brdf)          # the device header + `namespace brdfx_shader { ... }`
    text = translate(brdf, host=True)   # the same as plain C++17, with brdfx_eval()

The snippet's functions become `__device__ __forceinline__` functions (a GLSL driver
inlines everything), `out`/`inout` parameters references, the file's parameters and the
snippet's own uniforms `__constant__` variables (what a driver's uniform buffer is),
constant tables `__constant__` arrays, and other constant globals `static __device__
const` values folded by the evaluator (so the compiler sees their numbers, as a GLSL
driver does). The functions are members of `struct state`, whose data members are the
globals the snippet writes (per thread, like GLSL's): a kernel calls
`brdfx_shader::state().BRDF(L, V, N, X, Y)`.

The printed code means what the GLSL means, as the evaluator runs it (glsl/compile.py):
- operands that write what another operand reads (`h + (h += 1.0)`, `g(h, h += 1.0)`,
  `vec2(t, t += 1.0)`) run in the evaluator's (Mesa's) order, through an immediately
  called lambda with one temporary per operand (C++ leaves that order unspecified);
  `=` and `op=` need none: C++17 runs the right side first, as Mesa does;
- a call with out/inout parameters copies in and out through temporaries, as GLSL
  does (a C++ reference would alias: `f(g0)` writing g0 inside, `f(x, x)`);
- swizzle writes go through glsl::swizzle_ref (a proxy) and an indexed swizzle
  (`v.yz[i]`) indexes the vector itself (glsl::lane_), never a temporary copy;
- int `/`, `%` and shifts give the evaluator's results where C++'s are undefined:
  x / 0 = 0, `%` is the remainder of the unsigned bit patterns (Mesa's: -7 % 3 = 0,
  x % 0 = -1), shift counts are taken mod 32;
- every identifier of the snippet is printed with the prefix `s_` (`n` is `s_n`,
  `BRDF` is `s_BRDF`): no header's macro or name starts with it.
With host=True (translate(brdf, host=True)) the code is plain C++17 and every loop
counts its iterations per sample: past LOOP_CAP in all, loops break and brdfx_eval
gives NaN for that sample (the evaluator refuses such a file; a CPU must not hang).
"""
from __future__ import annotations

import numpy as np

from .. import ast
from ..builtins import BUILTINS
from ..compile import LOOP_CAP
from ..errors import GLSLError
from ..fold import value as constant_value
from .base import P_ASSIGN, P_POSTFIX, Conflicts, EmitError, Printer, fresh_run
from .cuda_header import ELEM, HEADER_NAMES, INT_HELPERS, header, mat, vec

NAMESPACE = "brdfx_shader"
PREFIX = "s_"   # of every user identifier in the C++ (CudaPrinter.global_name)

CXX_KEYWORDS = frozenset("""alignas alignof and and_eq asm auto bitand bitor bool break case
catch char char8_t char16_t char32_t class compl concept const consteval constexpr constinit
const_cast continue co_await co_return co_yield decltype default delete do double
dynamic_cast else enum explicit export extern false float for friend goto if inline int long
mutable namespace new noexcept not not_eq nullptr operator or or_eq private protected public
register reinterpret_cast requires return short signed sizeof static static_assert
static_cast struct switch template this thread_local throw true try typedef typeid typename
union unsigned using virtual void volatile wchar_t while xor xor_eq
threadIdx blockIdx blockDim gridDim warpSize main NULL""".split())

# CUDA's vector types and the C library's macros (<cmath>, <cstring> on the host)
CUDA_C_NAMES = frozenset(
    [f"{t}{n}" for t in ("char", "uchar", "short", "ushort", "int", "uint", "long",
                         "ulong", "longlong", "ulonglong", "float", "double")
     for n in (1, 2, 3, 4)]
    + """dim3 uint ushort uchar ulong INFINITY NAN HUGE_VAL HUGE_VALF HUGE_VALL FP_NAN
FP_INFINITE FP_ZERO FP_SUBNORMAL FP_NORMAL FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL
FP_ILOGB0 FP_ILOGBNAN MATH_ERRNO MATH_ERREXCEPT math_errhandling EOF errno assert
offsetof state""".split())
ENTRY_NAMES = frozenset(("brdfx_eval", "brdfx_entry", "brdfx_steps", "brdfx_lobe"))
STEPS = "brdfx_steps"


def _float_literal(v) -> str:
    f = np.float32(v)
    if np.isnan(f):
        return "__int_as_float(0x7fffffff)"
    if np.isinf(f):
        return "__int_as_float(0x7f800000)" if f > 0 else "__int_as_float(0xff800000)"
    text = np.format_float_scientific(f, unique=True, trim="0") if f and (
        abs(f) >= 1e7 or abs(f) < 1e-4) else np.format_float_positional(f, unique=True, trim="0")
    if "." not in text and "e" not in text:
        text += ".0"
    return text.replace(".e", ".0e") + "f"


def _int_literal(v) -> str:
    v = int(v) & 0xFFFFFFFF
    return str(v) if v < 2 ** 31 else f"int({v}u)"


def _scalar_literal(base, v) -> str:
    if base == "float":
        return _float_literal(v)
    if base == "int":
        return _int_literal(v)
    return "true" if bool(v) else "false"


class _Temp:
    """The symbol of a printer's temporary (a lambda's local)."""
    __slots__ = ("name",)

    def __init__(self, name):
        self.name = name


def _clone(e, **fields):
    """A copy of node e with some fields replaced (nodes have __slots__ only)."""
    n = object.__new__(type(e))
    for cls in type(e).__mro__:
        for slot in getattr(cls, "__slots__", ()):
            if hasattr(e, slot):
                setattr(n, slot, getattr(e, slot))
    for k, v in fields.items():
        setattr(n, k, v)
    return n


def _lanes(e):
    """(root, component indices) of a swizzle chain: `v.zyx.yz` is v with (1, 0)."""
    lanes = list(e.swizzle)
    e = e.base
    while isinstance(e, ast.Field):
        lanes = [e.swizzle[i] for i in lanes]
        e = e.base
    return e, lanes


class CudaPrinter(Conflicts, Printer):
    reserved = (CXX_KEYWORDS | HEADER_NAMES | CUDA_C_NAMES | ENTRY_NAMES
                | frozenset(BUILTINS) | {NAMESPACE})

    def __init__(self, items, program, namespace=NAMESPACE, loop_cap=None):
        super().__init__(items, program)
        self.namespace = namespace
        self.loop_cap = loop_cap           # None: no loop guard (device code)
        self.conflicts_init(program)
        self._ntemps = 0
        self._temps = []                   # keeps temporaries and clones alive

    # ------------------------------------------------------------ names
    # Every identifier of the snippet gets PREFIX: no macro or name of a C++, CUDA or
    # C library header starts with it, so no header can turn a user's name into
    # something else (glibc's M_PI, CUDA's __restrict__ ...), whatever it defines.
    def global_name(self, sym) -> str:
        return self._fresh(PREFIX + sym.name, self.taken)

    def new_function_name(self, name: str) -> str:
        return self._fresh(PREFIX + name, self.taken)

    def _declare_local(self, sym):
        self.names[id(sym)] = self._fresh(PREFIX + sym.name, self._local_taken)

    def loop_guard(self):
        if self.loop_cap is None:
            return None
        return f"if (++{STEPS} > {self.loop_cap}) break;"

    # ------------------------------------------------------------ evaluation order
    @staticmethod
    def _order(operands):
        """The evaluator's order (compile.Compiler.operands): operands that write run
        first, left to right, then the others."""
        return ([i for i, x in enumerate(operands) if not x.pure]
                + [i for i, x in enumerate(operands) if x.pure])

    def _temp(self, like):
        """(name, a Name node standing for a new temporary of like's type)."""
        while True:
            name = f"brdfx_t{self._ntemps}"
            self._ntemps += 1
            if name not in self._all_idents:
                break
        sym = _Temp(name)
        self._temps.append(sym)
        self.names[id(sym)] = name
        n = ast.Name(like.pos, name)
        n.sym, n.type, n.const, n.pure = sym, like.type, False, True
        return name, n

    def _sequenced(self, operands, order, rebuild):
        """`[&]() { auto t = operand; ... return rebuild(temps); }()`: the operands
        run in `order`, each once."""
        decls, temps = [], [None] * len(operands)
        for i in order:
            name, temps[i] = self._temp(operands[i])
            decls.append(f"auto {name} = {self.expr(operands[i], P_ASSIGN)}; ")
        node = rebuild(temps)
        self._temps.append(node)   # alive while printing: _rw_memo is keyed by id
        return f"[&]() {{ {''.join(decls)}return {self.expr(node, P_ASSIGN)}; }}()"

    # ------------------------------------------------------------ types
    def type_name(self, t) -> str:
        if t.base == "void":
            return "void"
        if t.array is not None:
            return f"arr<{self.type_name(t.element())}, {t.array}>"
        if t.is_matrix:
            return mat(*t.shape)
        if t.is_vector:
            return vec(t.base, t.shape[0])
        return ELEM[t.base]

    def declaration(self, t, name):
        return f"{self.type_name(t)} {name}"

    def default_init(self, t):
        return f"{self.type_name(t)}{{}}"   # the evaluator's zero, not C++'s garbage

    def param(self, p, t):
        sym = getattr(p, "sym", None)
        name = self.sym_name(sym) if sym is not None and id(sym) in self.names else ""
        ref = "&" if p.qualifier in ("out", "inout") else ""
        return f"{self.type_name(t)} {ref}{name}".rstrip()

    def function_head(self, f):
        return "__device__ __forceinline__ " + super().function_head(f)

    # ------------------------------------------------------------ values
    def literal(self, e):
        return _scalar_literal(e.type.base, e.value)

    def value(self, t, v) -> str:
        """A constant of Type t from the evaluator's folded value (lanes last)."""
        v = np.asarray(v)
        if t.array is not None:
            el = t.element()
            return f"{self.type_name(t)}{{{{{', '.join(self.value(el, v[i]) for i in range(t.array))}}}}}"
        if t.is_matrix:
            cols = ", ".join(self.value(t.element(), v[c]) for c in range(t.shape[0]))
            return f"{self.type_name(t)}{{{{{cols}}}}}"
        if t.is_vector:
            comps = ", ".join(_scalar_literal(t.base, v[i].reshape(-1)[0])
                              for i in range(t.shape[0]))
            return f"{self.type_name(t)}{{{comps}}}"
        return _scalar_literal(t.base, v.reshape(-1)[0])

    def convert(self, e):
        x = e.operand
        if isinstance(x, ast.Literal):
            return _scalar_literal(e.type.base, x.value)
        if e.type.is_scalar:
            return f"{self.type_name(e.type)}({self.expr(x)})"
        return f"glsl::make<{self.type_name(e.type)}>({self.expr(x)})"

    def constructor(self, e):
        t = e.type
        args = [self.expr(a, P_ASSIGN) for a in e.args]
        name = self.type_name(t)
        if t.array is not None:
            return f"{name}{{{{{', '.join(args)}}}}}"
        if t.is_scalar:
            a = e.args[0]
            if a.type == t:
                return args[0]
            if a.type.is_matrix:
                return f"{name}({self.expr(a, P_POSTFIX - 0.1)}[0].x)"
            if a.type.is_vector:
                return f"{name}({self.expr(a, P_POSTFIX - 0.1)}.x)"
            return f"{name}({args[0]})"
        if (not t.is_matrix and len(args) == t.components
                and all(a.type == t.element() for a in e.args)):
            return f"{name}{{{', '.join(args)}}}"
        return f"glsl::make<{name}>({', '.join(args)})"

    def swizzle(self, e, write):
        root, lanes = _lanes(e)   # v.zy.x = 1.0 writes v.y, not a copy's
        base = self.expr(root, P_POSTFIX - 0.1)
        if len(lanes) == 1:
            return f"{base}.{'xyzw'[lanes[0]]}"
        idx = ", ".join(map(str, lanes))
        return f"glsl::swizzle{'_ref' if write else ''}<{idx}>({base})"

    def x_Index(self, e):
        if not isinstance(e.base, ast.Field):
            t = e.base.type
            if self.loop_cap is None or e.index.const:
                return super().x_Index(e)
            # host code: an index out of range reads the nearest element and writes
            # nowhere, as the evaluator does (robust access allows both), never memory
            # past the array
            size = t.array if t.array is not None else t.shape[0]
            return (f"glsl::at_<{size}>({self.expr(e.base, P_ASSIGN)}, "
                    f"{self.expr(e.index, P_ASSIGN)})"), P_POSTFIX
        # v.yz[i]: a component of v itself (a write must not land on a copy)
        root, lanes = _lanes(e.base)
        base = self.expr(root, P_POSTFIX - 0.1)
        if e.index.const:
            k = int(np.asarray(constant_value(e.index)).reshape(-1)[0])
            if 0 <= k < len(lanes):
                return f"{base}.{'xyzw'[lanes[k]]}", P_POSTFIX
        idx = ", ".join(map(str, lanes))
        return f"{base}[glsl::lane_<{idx}>({self.expr(e.index)})]", P_POSTFIX

    def x_Constructor(self, e):
        if len(e.args) > 1 and self._conflict(e.args):
            return self._sequenced(e.args, self._order(e.args),
                                   lambda t: _clone(e, args=t)), P_POSTFIX
        return super().x_Constructor(e)

    def x_Call(self, e):
        t = e.target
        if isinstance(t, ast.FunctionDef):
            if any(p.qualifier != "in" for p in t.params):
                return self._copy_in_out(e), P_POSTFIX
        elif t.outs:
            return self._builtin_outs(e), P_POSTFIX
        if len(e.args) > 1 and self._conflict(e.args):
            return self._sequenced(e.args, self._order(e.args),
                                   lambda tt: _clone(e, args=tt)), P_POSTFIX
        return super().x_Call(e)

    def _copy_in_out(self, e):
        """A call with out/inout parameters as GLSL defines it: the in values are
        taken (in the evaluator's order), the function runs on copies, and the copies
        are written back to the arguments in parameter order."""
        f = e.target
        ins = [i for i, p in enumerate(f.params) if p.qualifier != "out"]
        order = [ins[k] for k in self._order([e.args[i] for i in ins])]
        names, decls = [None] * len(e.args), []
        for i in order:
            names[i], _ = self._temp(e.args[i])
            decls.append(f"{self.declaration(f.ptypes[i], names[i])} = "
                         f"{self.expr(e.args[i], P_ASSIGN)}; ")
        for i, p in enumerate(f.params):
            if p.qualifier == "out":
                names[i], _ = self._temp(e.args[i])
                decls.append(f"{self.declaration(f.ptypes[i], names[i])}{{}}; ")
        call = f"{self.function_name(f.name)}({', '.join(names)})"
        back = "".join(f"{self.target(e.args[i])} = {names[i]}; "
                       for i, p in enumerate(f.params) if p.qualifier != "in")
        if f.ret.base == "void":
            return f"[&]() {{ {''.join(decls)}{call}; {back}}}()"
        r, _ = self._temp(e)
        return f"[&]() {{ {''.join(decls)}auto {r} = {call}; {back}return {r}; }}()"

    def _builtin_outs(self, e):
        """modf / frexp: the out argument through a temporary (it may be a swizzle)."""
        outs = e.target.outs
        names, decls = [], []
        for i, a in enumerate(e.args):
            name, _ = self._temp(a)
            names.append(name)
            decls.append(f"{self.declaration(a.type, name)}{{}}; " if i in outs else
                         f"auto {name} = {self.expr(a, P_ASSIGN)}; ")
        r, _ = self._temp(e)
        back = "".join(f"{self.target(e.args[i])} = {names[i]}; " for i in outs)
        return (f"[&]() {{ {''.join(decls)}auto {r} = {self.builtin_call(e, names)}; "
                f"{back}return {r}; }}()")

    def builtin_call(self, e, args):
        name = e.target.name
        if name == "pow":
            rewritten = self._pow(e, args)
            if rewritten is not None:
                return rewritten
        return f"glsl::{'not_' if name == 'not' else name}({', '.join(args)})"

    def _pow(self, e, args):
        """Constant-operand pow as GPU compilers rewrite it (the evaluator's rule,
        compile.Compiler._pow): pow(x, 1) = x, pow(x, 2) = x*x, pow(x, 4), pow(2, y)."""
        x, y = e.args
        if y.const:
            v = np.asarray(constant_value(y))
            if np.all(v == v.flat[0]) and v.flat[0] in (1.0, 2.0, 4.0):
                k = float(v.flat[0])
                if k == 1:
                    return f"({args[0]})"
                if k == 2:
                    return f"glsl::sq_({args[0]})"
                return f"glsl::sq_(glsl::sq_({args[0]}))"
        if x.const and np.all(np.asarray(constant_value(x)) == 2):
            return f"glsl::exp2({args[1]})"
        return None

    def x_Binary(self, e):
        if e.op not in ("&&", "||") and self._conflict([e.left, e.right]):
            # the evaluator's order: a writing right operand under a pure left runs first
            first = e.left.pure and not e.right.pure
            return self._sequenced([e.left, e.right], [1, 0] if first else [0, 1],
                                   lambda t: _clone(e, left=t[0], right=t[1])), P_POSTFIX
        if e.op == "^^":
            return (f"bool({self.expr(e.left)}) != bool({self.expr(e.right)})", 7)
        if e.op in INT_HELPERS and e.type.is_scalar and e.type.base == "int" \
                and not self._safe_int_op(e.op, e.right):
            return (f"glsl::{INT_HELPERS[e.op]}({self.expr(e.left, P_ASSIGN)}, "
                    f"{self.expr(e.right, P_ASSIGN)})", P_POSTFIX)
        return super().x_Binary(e)

    @staticmethod
    def _safe_int_op(op, right) -> bool:
        """Whether C++'s int op means the evaluator's for this right operand: a
        constant divisor other than 0 and -1, a constant shift count in 0..31."""
        if op == "%" or not right.const:
            return False
        k = int(np.asarray(constant_value(right)).reshape(-1)[0])
        return k not in (0, -1) if op == "/" else 0 <= k < 32

    def x_Assign(self, e):
        op = e.op[:-1]
        if op in INT_HELPERS and e.target.type.is_scalar and e.target.type.base == "int" \
                and not self._safe_int_op(op, e.value):
            return (f"glsl::{INT_HELPERS[op]}eq_({self.target(e.target)}, "
                    f"{self.expr(e.value, P_ASSIGN)})", P_POSTFIX)
        return super().x_Assign(e)

    # ------------------------------------------------------------ globals
    def global_decl(self, sym, init):
        """A namespace-scope global: uniform, constant, or a variable never written."""
        name, t = self.sym_name(sym), sym.type
        if sym.qualifier == "uniform":
            if init is not None:
                return f"__constant__ {self.declaration(t, name)} = {self.value(t, constant_value(init))};\n"
            return f"__constant__ {self.declaration(t, name)};\n"
        if init is None:   # never written and never initialised: GLSL's zero
            v = np.zeros(t.shape + (1,)) if t.array is None else \
                np.zeros((t.array,) + t.shape + (1,))
        else:
            v = constant_value(init)
        if t.array is not None:   # tables: the constant bank, as a driver places them
            return f"__constant__ {self.declaration(t, name)} = {self.value(t, v)};\n"
        return f"static __device__ const {self.declaration(t, name)} = {self.value(t, v)};\n"

    def member_decl(self, sym, init):
        """A global the snippet writes: a member of the per-thread state."""
        decl = self.declaration(sym.type, self.sym_name(sym))
        return f"    {decl}{{}};\n" if init is None else \
            f"    {decl} = {self.expr(init, P_ASSIGN)};\n"

    def program_text(self) -> str:
        """Namespace-scope globals, then `struct state`: the written globals and those
        whose initialiser is not a constant (each thread's own, as GLSL's globals are)
        and the functions as members."""
        inits = {id(s): i for s, i in self.program.global_inits}
        shared, members = [], []
        for sym in self.program.globals:
            init = inits.get(id(sym))
            if id(sym) in self._written or (sym.qualifier != "uniform" and init is not None
                                            and not init.const):
                members.append(self.member_decl(sym, init))
            else:
                shared.append(self.global_decl(sym, init))
        if self.loop_cap is not None:
            members.append(f"    int {STEPS} = 0;\n")
        # in a class every member function sees every other: no prototypes needed
        funcs = [self.function(f) for f in self.items
                 if isinstance(f, ast.FunctionDef) and f.body is not None]
        body = "".join(members) + "\n".join(_indent(f) for f in funcs)
        return (f"namespace {self.namespace} {{\nusing namespace glsl;\n" + "".join(shared)
                + f"struct state {{\n{body}}};\n}}  // namespace {self.namespace}\n")

    # ------------------------------------------------------------ entry points
    def _call_brdf(self, obj):
        p = ", ".join(f"vec3{{p[{3 * k}], p[{3 * k + 1}], p[{3 * k + 2}]}}" for k in range(5))
        return f"{obj}.{self.function_name('BRDF')}({p})"

    def _parameters(self, brdf):
        """(file parameter, printed name, number of floats) in file order."""
        syms = {s.name: s for s in self.program.globals
                if s.qualifier == "uniform" and s.pos is None}
        return [(q, f"{self.namespace}::{self.sym_name(syms[q.name])}",
                 3 if q.kind == "color" else 1) for q in brdf.parameters]

    def host_entry(self, brdf, entry="brdfx_eval") -> str:
        """`extern "C" void entry(count, dirs, params, out)` of the host build: dirs
        15 floats per sample (L, V, N, X, Y), params the file's parameters in file
        order (float or bool: one float, colour: three), out 3 floats per sample."""
        sets, k = [], 0
        for q, name, n in self._parameters(brdf):
            if q.kind == "color":
                sets.append(f"    {name} = vec3{{params[{k}], params[{k + 1}], params[{k + 2}]}};\n")
            elif q.kind == "bool":
                sets.append(f"    {name} = params[{k}] != 0.0f;\n")
            else:
                sets.append(f"    {name} = params[{k}];\n")
            k += n
        unused = "" if sets else "    (void)params;\n"
        return (f'\nextern "C" void {entry}(int count, const float *dirs, const float *params, '
                f"float *out)\n{{\n    using namespace glsl;\n{''.join(sets)}{unused}"
                f"    for (int i = 0; i < count; ++i) {{\n"
                f"        const float *p = dirs + 15 * i;\n"
                f"        {self.namespace}::state s;\n"
                f"        vec3 r = {self._call_brdf('s')};\n"
                f"        if (s.{STEPS} > {self.loop_cap}) r = vec3{{NAN, NAN, NAN}};\n"
                f"        out[3 * i] = r.x;\n        out[3 * i + 1] = r.y;\n"
                f"        out[3 * i + 2] = r.z;\n    }}\n}}\n")

    def device_entry(self, brdf, entry="brdfx_eval") -> str:
        """A kernel `entry(count, dirs, out)` (one thread per sample, the layout of
        host_entry); the parameters are the __constant__ variables listed above it."""
        names = "".join(f"//   {q.name} ({q.kind}): {name}\n"
                        for q, name, _ in self._parameters(brdf))
        return (f"\n// parameters (set with cudaMemcpyToSymbol before the launch):\n{names}"
                f'extern "C" __global__ void {entry}(int count, const float *__restrict__ dirs, '
                f"float *__restrict__ out)\n{{\n    using namespace glsl;\n"
                f"    int i = blockIdx.x * blockDim.x + threadIdx.x;\n"
                f"    if (i >= count) return;\n    const float *p = dirs + 15 * i;\n"
                f"    vec3 r = {self._call_brdf(f'{self.namespace}::state()')};\n"
                f"    out[3 * i] = r.x;\n    out[3 * i + 1] = r.y;\n"
                f"    out[3 * i + 2] = r.z;\n}}\n")


def _indent(text):
    return "".join("    " + line if line.strip() else line
                   for line in text.splitlines(keepends=True))


def translate_parts(brdf, namespace=NAMESPACE, host=False):
    """(printer, code in `namespace`) of a loaded program.BRDF (host: with the host
    build's loop guard); EmitError -> BrdfxError with the file's line and column."""
    try:
        return fresh_run(lambda: CudaPrinter(brdf.ast, brdf.program, namespace,
                                             LOOP_CAP if host else None), "program_text")
    except GLSLError as exc:
        raise exc.located(brdf.path) from None
    except EmitError as exc:
        raise brdf.error(exc.message, exc.pos) from None


def translate(brdf, host=False, entry=None) -> str:
    """The CUDA C++ of a loaded program.BRDF: the header and the snippet's code, with
    `entry` (host: the brdfx_eval function, see CudaPrinter.host_entry; device: a
    kernel) when entry is given or host is set."""
    printer, code = translate_parts(brdf, host=host)
    text = header(host) + code
    if host:
        return text + printer.host_entry(brdf, entry or "brdfx_eval")
    return text + (printer.device_entry(brdf, entry) if entry else "")
