"""Compile the resolved tree into NumPy closures, once per precision.

Execution model (SIMT, like a GPU): each closure works on all lanes of a chunk at
once. Statements run under `fr.mask` (None = every lane of the chunk is active, else
a bool array): a divergent `if` runs each side under its part of the mask, loops run
until no lane is active, and `return` / `break` / `continue` take lanes out of the
mask (lanes that returned keep their value in `fr.ret`). A branch or loop whose
condition is the same on every lane runs like ordinary code. Writes under a partial
mask merge with np.where, except writes to a local variable in the block that
declared it (lanes that have left that block can never read it again).
Every value keeps the precision's dtype, so float32 code rounds after every
operation as a GPU does; int is int32 and wraps.
"""
from __future__ import annotations

import numpy as np

from . import ast
from .builtins import _dot
from .types import VOID, dtype_of

LOOP_CAP = 1 << 16   # iterations of one loop in one run before it counts as endless


class LoopCapError(Exception):
    def __init__(self, pos, cap):
        super().__init__(pos)
        self.pos, self.cap = pos, cap


class Frame:
    __slots__ = ("v", "g", "mask", "ret", "loops", "n", "empty")

    def __init__(self, n, g=None, mask=None, nslots=0):
        self.v = [None] * nslots
        self.g = g if g is not None else []
        self.mask = mask
        self.ret = None
        self.loops = []
        self.n = n
        self.empty = np.zeros(n, dtype=bool)


def _union(a, b):
    """Union of masks (None = all lanes)."""
    if a is None or b is None:
        return None
    r = a | b
    return None if r.all() else r


def _stack(parts):
    return np.stack(np.broadcast_arrays(*parts))


def _lanes(*arrays):
    return max(a.shape[-1] for a in arrays)


def _mat_vec(m, v):
    acc = m[0] * v[0]
    for c in range(1, m.shape[0]):
        acc = acc + m[c] * v[c]
    return acc


def _vec_mat(v, m):
    return _stack([_dot(v, m[c]) for c in range(m.shape[0])])


def _mat_mat(a, b):
    return _stack([_mat_vec(a, b[j]) for j in range(b.shape[0])])


def _idiv(a, b):
    # GLSL int division truncates; x / 0 gives 0 (as Mesa llvmpipe does)
    a64, b64 = a.astype(np.int64), b.astype(np.int64)
    bz = b64 == 0
    q = np.abs(a64) // np.where(bz, 1, np.abs(b64))
    q = np.where((a64 < 0) != (b64 < 0), -q, q)
    return np.where(bz, 0, q).astype(np.int32)


def _imod(a, b):
    # GLSL leaves % of negative operands undefined; Mesa computes the remainder of
    # the unsigned bit patterns, and x % 0 = -1 (all bits set): so do we
    au = a.astype(np.int64) & 0xFFFFFFFF
    bu = b.astype(np.int64) & 0xFFFFFFFF
    r = np.where(bu == 0, 0xFFFFFFFF, au % np.where(bu == 0, 1, bu))
    return np.where(r >= 2 ** 31, r - 2 ** 32, r).astype(np.int32)


def _shl(a, b):
    return np.left_shift(a, b & 31)


def _shr(a, b):
    return np.right_shift(a, b & 31)


_FLT_MIN = np.float32(1.17549435e-38)   # smallest normal float32
_F32_ZERO = np.float32(0)
# built-ins whose result is never subnormal when their operands are normal
NO_SUBNORMALS = frozenset("""abs sign floor ceil trunc round roundEven min max clamp step
sqrt inversesqrt radians degrees transpose isnan isinf cos acos""".split())

FLOAT_OPS = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}
INT_OPS = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": _idiv, "%": _imod,
           "&": np.bitwise_and, "|": np.bitwise_or, "^": np.bitwise_xor,
           "<<": _shl, ">>": _shr}
CMP_OPS = {"<": np.less, ">": np.greater, "<=": np.less_equal, ">=": np.greater_equal}


def _contains_ctl(stmt):
    return any(isinstance(n, (ast.Return, ast.Break, ast.Continue))
               for n in ast.walk(stmt))


# Relative size of one float32 rounding (2^-23, an ulp at the bottom of a binade):
# the perturb mode nudges every float operation by it.
OP_ERROR = 2.0 ** -23

# An error model of float32 built-ins on a real implementation, (relative, absolute)
# error of the result, measured against Mesa llvmpipe (its acos/asin are polynomial
# approximations, about 4e-4 off). Only used by the `perturb` analysis mode, which
# the cross-check tests use to bound how far such errors can move a shader's result.
GPU_ERROR = {
    "acos": (0.0, 4e-4), "asin": (0.0, 4e-4), "atan": (3e-5, 4e-6),
    "log": (1e-6, 5e-7), "log2": (1e-6, 5e-7), "exp": (2e-6, 0.0), "exp2": (2e-6, 0.0),
    "pow": (3e-6, 0.0), "sin": (3e-7, 1e-7), "cos": (3e-7, 1e-7), "tan": (3e-7, 1e-7),
    "sqrt": (2e-7, 0.0), "inversesqrt": (2e-7, 0.0), "sinh": (1e-4, 1e-7),
    "cosh": (1e-4, 1e-7), "tanh": (1e-4, 1e-7), "asinh": (1e-4, 1e-7),
    "acosh": (1e-4, 1e-7), "atanh": (1e-4, 1e-7),
}


class Compiler:
    def __init__(self, fdtype, loop_cap=LOOP_CAP, perturb=None):
        """perturb: None, or a seed for the error-bound analysis mode: every float
        operation's result is nudged by one float32 rounding (OP_ERROR) and every
        GPU_ERROR built-in by its error bound, all up (seed 0), all down (seed 1) or
        with a random sign per site (other seeds), so that
        comparing with an unperturbed float64 run shows how sensitive the shader's
        result is to rounding and to built-in accuracy. Use with float64."""
        self.perturb = None if perturb is None else np.random.default_rng(perturb)
        # seed 0 nudges every site up, seed 1 every site down, others at random
        self.perturb_sign = {0: 1.0, 1: -1.0}.get(perturb, 0.0)
        self.fd = np.dtype(fdtype)
        self.loop_cap = loop_cap
        self.funcs = {}
        self.consts = {}
        self._dummy = Frame(1)

    # ------------------------------------------------------------ helpers
    def dtype(self, t):
        return dtype_of(t.base, self.fd)

    def zeros(self, t):
        dims = ((t.array,) if t.array is not None else ()) + t.shape + (1,)
        return np.zeros(dims, dtype=self.dtype(t))

    def const(self, value, t):
        return np.full(t.shape + (1,), value, dtype=self.dtype(t))

    # ------------------------------------------------------------ expressions
    def expr(self, e):
        f = getattr(self, "x_" + type(e).__name__)(e)
        if e.const and not isinstance(e, ast.Literal):
            with np.errstate(all="ignore"):
                v = f(self._dummy)
            return lambda fr: v
        return f

    def x_Literal(self, e):
        v = self.const(e.value, e.type)
        return lambda fr: v

    def x_Name(self, e):
        sym = e.sym
        if sym.const and sym.value_node is not None:
            key = id(sym)
            if key not in self.consts:
                with np.errstate(all="ignore"):
                    self.consts[key] = self.expr(sym.value_node)(self._dummy)
            v = self.consts[key]
            return lambda fr: v
        i = sym.slot
        if sym.kind == "global":
            return lambda fr: fr.g[i]
        return lambda fr: fr.v[i]

    def x_Convert(self, e):
        f = self.expr(e.operand)
        dt = self.dtype(e.type)
        return lambda fr: f(fr).astype(dt)

    def x_Sequence(self, e):
        fs = [self.expr(x) for x in e.exprs]

        def seq(fr):
            for f in fs:
                v = f(fr)
            return v
        return seq

    def x_Index(self, e):
        b = self.expr(e.base)
        t = e.base.type
        size = t.array if t.array is not None else t.shape[0]
        if e.index.const:
            k = int(self.expr(e.index)(self._dummy).reshape(-1)[0])
            return lambda fr: b(fr)[k]
        i = self.expr(e.index)
        last = size - 1

        def index(fr):
            base = b(fr)
            idx = i(fr)
            if idx.shape[0] == 1:   # the same index on every lane
                return base[min(max(int(idx[0]), 0), last)]
            # out-of-range indices are undefined in GLSL: clamp them
            idx = np.clip(idx, 0, last)
            if base.shape[-1] == 1:
                return np.moveaxis(base[..., 0][idx], 0, -1)
            shape = (1,) + (1,) * (base.ndim - 2) + (idx.shape[0],)
            return np.take_along_axis(base, idx.reshape(shape), axis=0)[0]
        return index

    def x_Field(self, e):
        b = self.expr(e.base)
        idx = e.swizzle
        if len(idx) == 1:
            k = idx[0]
            return lambda fr: b(fr)[k]
        if idx == list(range(idx[0], idx[0] + len(idx))):
            sl = slice(idx[0], idx[0] + len(idx))
            return lambda fr: b(fr)[sl]
        return lambda fr: b(fr)[idx]

    def x_Unary(self, e):
        x = self.expr(e.operand)
        op = e.op
        if op in ("++", "--"):
            return self._incdec(e, prefix=True)
        if op == "-":
            return lambda fr: np.negative(x(fr))
        if op == "+":
            return x
        if op == "!":
            return lambda fr: np.logical_not(x(fr))
        return lambda fr: np.invert(x(fr))

    def x_Postfix(self, e):
        return self._incdec(e, prefix=False)

    def _incdec(self, e, prefix):
        read = self.expr(e.operand)
        store = self.store(e.operand)
        one = np.ones((), dtype=self.dtype(e.type))[()]
        op = np.add if e.op == "++" else np.subtract

        def incdec(fr):
            old = read(fr)
            new = op(old, one)
            store(fr, new)
            return new if prefix else old
        return incdec

    def binop(self, op, lt, rt):
        """NumPy function computing lt op rt (operand types after conversion)."""
        if op == "*" and lt.is_matrix and rt.is_matrix:
            f = _mat_mat
        elif op == "*" and lt.is_matrix and rt.is_vector:
            f = _mat_vec
        elif op == "*" and lt.is_vector and rt.is_matrix:
            f = _vec_mat
        elif lt.base == "float" or rt.base == "float":
            f = FLOAT_OPS[op]
        else:
            return INT_OPS[op]
        return self._ftz(f) if op in ("*", "/") else f

    def _ftz(self, f):
        """f with float32 subnormal results flushed to (signed) zero, as GPUs and
        llvmpipe do (FTZ). Only products, quotients and the built-ins that can make
        a subnormal from normal operands are flushed: a sum of normal floats is
        subnormal only when the operands already are. Not in float64 mode."""
        if self.fd != np.float32:
            return f

        def ftz(*a):
            r = f(*a)
            small = np.abs(r) < _FLT_MIN
            if small.any():
                r = np.where(small, r * _F32_ZERO, r)
            return r
        return ftz

    def x_Binary(self, e):
        op = e.op
        lt, rt = e.left.type, e.right.type
        a, b = self.expr(e.left), self.expr(e.right)
        if op in CMP_OPS:
            f = CMP_OPS[op]
            return lambda fr: f(a(fr), b(fr))
        if op in ("==", "!="):
            axes = tuple(range(len(lt.shape) + (lt.array is not None)))
            if not axes:
                f = np.equal if op == "==" else np.not_equal
                return lambda fr: f(a(fr), b(fr))
            if op == "==":
                return lambda fr: np.all(a(fr) == b(fr), axis=axes)
            return lambda fr: np.any(a(fr) != b(fr), axis=axes)
        if op == "^^":
            return lambda fr: np.not_equal(a(fr), b(fr))
        if op in ("&&", "||"):
            return self._logic(op, a, b, e.right.pure)
        f = self.binop(op, lt, rt)
        if self.perturb is not None:
            f = self._perturbed(f)
        return lambda fr: f(a(fr), b(fr))

    def _logic(self, op, a, b, pure):
        is_and = op == "&&"

        def logic(fr):
            x = a(fr)
            if x.shape[0] == 1:   # same on every lane: short-circuit like C
                if bool(x[0]) != is_and:
                    return x
                return b(fr)
            if pure:
                y = b(fr)
                return np.logical_and(x, y) if is_and else np.logical_or(x, y)
            m = fr.mask
            need = x if is_and else ~x
            active = need if m is None else m & need
            if not active.any():
                return x
            fr.mask = active
            y = b(fr)   # the right side runs only where C would evaluate it
            fr.mask = m
            return np.logical_and(x, y) if is_and else np.logical_or(x, y)
        return logic

    def x_Ternary(self, e):
        c, a, b = self.expr(e.cond), self.expr(e.a), self.expr(e.b)
        pure = e.a.pure and e.b.pure

        def ternary(fr):
            cv = c(fr)
            if cv.shape[0] == 1:
                return a(fr) if cv[0] else b(fr)
            if pure:
                return np.where(cv, a(fr), b(fr))
            m = fr.mask
            ma = cv if m is None else m & cv
            mb = ~cv if m is None else m & ~cv
            if not mb.any():
                return a(fr)
            if not ma.any():
                return b(fr)
            fr.mask = ma
            va = a(fr)
            fr.mask = mb
            vb = b(fr)
            fr.mask = m
            return np.where(cv, va, vb)
        return ternary

    def x_Assign(self, e):
        store = self.store(e.target)
        v = self.expr(e.value)
        if e.op == "=":
            def assign(fr):
                x = v(fr)
                store(fr, x)
                return x
            return assign
        read = self.expr(e.target)
        f = self.binop(e.op[:-1], e.target.type, e.value.type)
        if self.perturb is not None:
            f = self._perturbed(f)

        def assign_op(fr):
            x = f(read(fr), v(fr))
            store(fr, x)
            return x
        return assign_op

    def x_Constructor(self, e):
        t = e.type
        args = [self.expr(a) for a in e.args]
        dt = self.dtype(t)
        if t.array is not None:
            return lambda fr: _stack([a(fr) for a in args])
        ats = [a.type for a in e.args]

        def conv(x, src):
            if src.base == t.base:
                return x
            if t.base == "bool":
                return x != 0
            return x.astype(dt)
        if t.shape == ():
            a, at = args[0], ats[0]
            if at.shape == ():
                return lambda fr: conv(a(fr), at)
            def first(fr):
                x = a(fr)
                return conv(x.reshape(-1, x.shape[-1])[0], at)
            return first
        need = t.components
        if len(args) == 1 and ats[0].shape == ():
            a, at = args[0], ats[0]
            if t.is_vector:
                n = t.shape[0]
                return lambda fr: _stack([conv(a(fr), at)] * n)
            c, r = t.shape

            def diag(fr):
                s = conv(a(fr), at)
                z = np.zeros_like(s)
                return _stack([_stack([s if i == j else z for i in range(r)])
                               for j in range(c)])
            return diag
        if len(args) == 1 and t.is_matrix and ats[0].is_matrix:
            a, (sc, sr) = args[0], ats[0].shape
            c, r = t.shape

            def resize(fr):
                m = a(fr)
                one = np.ones_like(m[0, 0])
                zero = np.zeros_like(m[0, 0])
                return _stack([_stack([m[j, i] if j < sc and i < sr else
                                       (one if i == j else zero) for i in range(r)])
                               for j in range(c)])
            return resize

        def build(fr):
            comps = []
            for a, at in zip(args, ats):
                x = conv(a(fr), at)
                if at.shape == ():
                    comps.append(x)
                else:
                    comps.extend(x.reshape(-1, x.shape[-1]))
            v = _stack(comps[:need])
            return v.reshape(t.shape + (v.shape[-1],))
        return build

    def x_Call(self, e):
        target = e.target
        args = [self.expr(a) for a in e.args]
        if isinstance(target, ast.FunctionDef):
            return self._user_call(e, target)
        if target.outs:
            return self._builtin_with_outs(e, target)
        f = target.impl
        if target.name == "pow":
            f = self._pow(e, args) or f
        if target.ret.base == "float" and target.name not in NO_SUBNORMALS:
            f = self._ftz(f)
        if self.perturb is not None:
            f = self._perturbed(f, target.name)
        if len(args) == 1:
            a = args[0]
            return lambda fr: f(a(fr))
        if len(args) == 2:
            a, b = args
            return lambda fr: f(a(fr), b(fr))
        return lambda fr: f(*[a(fr) for a in args])

    def _builtin_with_outs(self, e, target):
        """modf / frexp: the impl returns (result, out values); results are exact,
        so no flushing or perturbing applies."""
        ins = [self.expr(a) for i, a in enumerate(e.args) if i not in target.outs]
        stores = [self.store(e.args[i]) for i in target.outs]
        f = target.impl

        def call(fr):
            r, *outs = f(*[a(fr) for a in ins])
            for store, v in zip(stores, outs):
                store(fr, v)
            return r
        return call

    def _pow(self, e, args):
        """pow with a constant operand, rewritten as GPU compilers do (Mesa's NIR:
        pow(x, 1) = x, pow(x, 2) = x*x, pow(x, 4) = (x*x)^2, pow(2, y) = exp2(y)),
        so that e.g. pow(negative, 2.0) is x*x, not NaN."""
        x, y = e.args
        if y.const:
            v = self.expr(y)(self._dummy)
            if np.all(v == v.flat[0]):
                k = float(v.flat[0])
                if k == 1:
                    return lambda a, b: a
                if k == 2:
                    return lambda a, b: a * a
                if k == 4:
                    return lambda a, b: (a * a) * (a * a)
        if x.const:
            v = self.expr(x)(self._dummy)
            if np.all(v == 2):
                return lambda a, b: np.exp2(b) + np.zeros_like(a)
        return None

    def _perturbed(self, f, name=None):
        """f with its float results nudged: by OP_ERROR (rounding) and, for a
        built-in in GPU_ERROR, by that error bound; one random sign per call site."""
        rel, absolute = GPU_ERROR.get(name, (0.0, 0.0))
        rel += OP_ERROR
        sign = self.perturb_sign if self.perturb_sign else \
            float(self.perturb.choice((-1.0, 1.0)))

        def nudged(*a):
            r = f(*a)
            if r.dtype.kind != "f":
                return r
            err = absolute + rel * np.abs(r)
            if name == "pow":   # exp2(y * log2(x)): log2's error near 1 times |y|
                err = err + (1.4e-7 * np.abs(a[1])
                             + 2e-8 * np.abs(a[1] * np.log2(np.abs(a[0])))) * np.abs(r)
            return r + sign * err
        return nudged

    def _user_call(self, e, target):
        run = self.function(target)
        args, outs = [], []
        for a, p in zip(e.args, target.params):
            t = p.sym.type if p.sym is not None else None
            if p.qualifier == "out":
                z = self.zeros(t)
                args.append(lambda fr, z=z: z)
            else:
                args.append(self.expr(a))
            if p.qualifier in ("out", "inout"):
                outs.append((p.sym.slot, self.store(a)))
        ret_zero = self.zeros(target.ret) if target.ret != VOID else None

        def call(fr):
            nf = run(fr, [a(fr) for a in args])
            for slot, store in outs:
                store(fr, nf.v[slot])
            r = nf.ret
            return ret_zero if r is None else r
        return call

    # ------------------------------------------------------------ l-values
    def store(self, t):
        """store(fr, value): write value into the l-value t under fr.mask."""
        if isinstance(t, ast.Name):
            i = t.sym.slot
            if t.sym.kind == "global":
                def store_global(fr, v):
                    m = fr.mask
                    fr.g[i] = v if m is None else np.where(m, v, fr.g[i])
                return store_global
            if t.direct:
                def store_direct(fr, v):
                    fr.v[i] = v
                return store_direct

            def store_local(fr, v):
                m = fr.mask
                fr.v[i] = v if m is None else np.where(m, v, fr.v[i])
            return store_local
        read = self.expr(t.base)
        parent = self.store(t.base)
        if isinstance(t, ast.Field):
            idx = t.swizzle[0] if len(t.swizzle) == 1 else t.swizzle

            def store_swizzle(fr, v):
                old = read(fr)
                new = np.array(np.broadcast_to(old, old.shape[:-1] + (_lanes(old, v),)))
                new[idx] = v
                parent(fr, new)
            return store_swizzle
        if t.index.const:
            k = int(self.expr(t.index)(self._dummy).reshape(-1)[0])

            def store_index(fr, v):
                old = read(fr)
                new = np.array(np.broadcast_to(old, old.shape[:-1] + (_lanes(old, v),)))
                new[k] = v
                parent(fr, new)
            return store_index
        index = self.expr(t.index)

        def store_dynamic(fr, v):
            old = read(fr)
            i = index(fr)
            new = np.array(np.broadcast_to(old, old.shape[:-1] + (_lanes(old, v, i),)))
            if i.shape[0] == 1:
                k = int(i[0])
                if 0 <= k < new.shape[0]:   # out of range: undefined, write nothing
                    new[k] = v
            else:
                for k in range(new.shape[0]):
                    new[k] = np.where(i == k, v, new[k])
            parent(fr, new)
        return store_dynamic

    # ------------------------------------------------------------ statements
    def block(self, stmts):
        fns = [(self.stmt(s), _contains_ctl(s)) for s in stmts]
        fns = [(f, c) for f, c in fns if f is not None]
        if len(fns) == 1:
            return fns[0][0]

        def run(fr):
            for f, ctl in fns:
                f(fr)
                if ctl:
                    m = fr.mask
                    if m is not None and not m.any():
                        return
        return run

    def body(self, s):
        return self.block(s.stmts) if isinstance(s, ast.Block) else self.block([s])

    def stmt(self, s):
        return getattr(self, "s_" + type(s).__name__)(s)

    def s_Empty(self, s):
        return None

    s_Precision = s_Empty

    def s_ExprStmt(self, s):
        f = self.expr(s.expr)

        def run(fr):
            f(fr)
        return run

    def s_Block(self, s):
        return self.block(s.stmts)

    def s_Decl(self, s):
        parts = []
        for d in s.declarators:
            if d.sym.const:
                continue   # folded: every read is the constant itself
            init = self.expr(d.init) if d.init is not None else None
            if init is None:
                z = self.zeros(d.type)
                init = (lambda z: lambda fr: z)(z)
            parts.append((d.sym.slot, init))
        if not parts:
            return None

        def decl(fr):
            for i, f in parts:
                fr.v[i] = f(fr)
        return decl

    def s_If(self, s):
        c = self.expr(s.cond)
        then = self.body(s.then)
        orelse = self.body(s.orelse) if s.orelse is not None else None

        def run_if(fr):
            cv = c(fr)
            m = fr.mask
            if cv.shape[0] == 1:
                if cv[0]:
                    then(fr)
                elif orelse is not None:
                    orelse(fr)
                return
            mt = cv if m is None else m & cv
            if not mt.any():
                if orelse is not None:
                    orelse(fr)
                return
            me = ~cv if m is None else m & ~cv
            if not me.any():
                then(fr)
                return
            fr.mask = mt
            then(fr)
            mt = fr.mask
            if orelse is not None:
                fr.mask = me
                orelse(fr)
                me = fr.mask
            fr.mask = _union(mt, me)
        return run_if

    def _loop(self, s, init, cond, step, body, test_first):
        cap = self.loop_cap
        pos = s.pos

        def run_loop(fr):
            if init is not None:
                init(fr)
            entry = [fr.empty, fr.empty]   # lanes that broke, lanes that continued
            fr.loops.append(entry)
            exited = fr.empty
            it = 0
            first = True
            while True:
                if cond is not None and (test_first or not first):
                    m = fr.mask
                    cv = cond(fr)
                    if cv.shape[0] == 1:
                        if not cv[0]:
                            exited = _union(exited, m)
                            break
                    else:
                        if m is None:
                            gone, active = ~cv, cv
                        else:
                            gone, active = m & ~cv, m & cv
                        exited = exited | gone
                        if not active.any():
                            break
                        fr.mask = None if (m is None and active.all()) else active
                    it += 1
                    if it > cap:
                        raise LoopCapError(pos, cap)
                first = False
                body(fr)
                cont = entry[1]
                entry[1] = fr.empty
                m = _union(fr.mask, cont) if cont is not fr.empty else fr.mask
                fr.mask = m
                if m is not None and not m.any():
                    break
                if step is not None:
                    step(fr)
                if cond is None:
                    it += 1
                    if it > cap:
                        raise LoopCapError(pos, cap)
            fr.loops.pop()
            fr.mask = _union(exited, entry[0])
        return run_loop

    def s_For(self, s):
        init = self.stmt(s.init) if s.init is not None else None
        cond = self.expr(s.cond) if s.cond is not None else None
        step = self.expr(s.step) if s.step is not None else None
        return self._loop(s, init, cond, step, self.body(s.body), True)

    def s_While(self, s):
        return self._loop(s, None, self.expr(s.cond), None, self.body(s.body), True)

    def s_DoWhile(self, s):
        return self._loop(s, None, self.expr(s.cond), None, self.body(s.body), False)

    def s_Break(self, s):
        def brk(fr):
            e = fr.loops[-1]
            e[0] = _union(e[0], fr.mask)
            fr.mask = fr.empty
        return brk

    def s_Continue(self, s):
        def cont(fr):
            e = fr.loops[-1]
            e[1] = _union(e[1], fr.mask)
            fr.mask = fr.empty
        return cont

    def s_Return(self, s):
        v = self.expr(s.value) if s.value is not None else None

        def ret(fr):
            if v is not None:
                x = v(fr)
                m = fr.mask
                fr.ret = x if (fr.ret is None or m is None) else np.where(m, x, fr.ret)
            fr.mask = fr.empty
        return ret

    # ------------------------------------------------------------ functions
    def function(self, f):
        """run(fr, args) -> the callee's finished Frame (for .ret and out params)."""
        if f.key in self.funcs:
            return self.funcs[f.key]
        body = self.block(f.body.stmts)
        nslots = f.nslots
        pslots = [p.sym.slot if p.sym is not None else None for p in f.params]
        empty_body = body is None

        def run(fr, args):
            nf = Frame.__new__(Frame)
            nf.v = [None] * nslots
            for slot, a in zip(pslots, args):
                if slot is not None:
                    nf.v[slot] = a
            nf.g, nf.mask, nf.ret, nf.loops = fr.g, fr.mask, None, []
            nf.n, nf.empty = fr.n, fr.empty
            if not empty_body:
                body(nf)
            return nf
        self.funcs[f.key] = run
        return run


def constant_value(node):
    """The value of a resolved constant expression (float64 compile)."""
    with np.errstate(all="ignore"):
        return Compiler(np.float64).expr(node)(Frame(1))
