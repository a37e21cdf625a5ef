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
operation as a GPU does; int is int32 and wraps. Constant expressions are the fold
stage's values (fold.py), in the same precision.

Order of evaluation where GLSL leaves it open (an operand that writes what another
reads): operands run left to right, and a compound assignment `t op= v` reads its
target after v has run, as Mesa does (its GLSL IR lowers `t op= v` to
`t = t op v` with v evaluated first): `f *= f += 1.0` with f = 2 gives 9.
"""
from __future__ import annotations

import numpy as np

from . import ast, ops
from .fold import Folder
from .ops import lanes
from .types import VOID, dtype_of

LOOP_CAP = 1 << 16   # iterations of one loop in one run before it counts as endless
# Operations one sample may run (lane-operations per lane): each loop iteration and each
# call of a user function charges the nodes of its own body (nested loops and calls
# charge themselves) to the chunk's Budget. 10^6 is about a second of Python time on
# one lane, and over 1000 times what the heaviest file of brdfs/, the test corpus or
# BRDF Explorer's 40 runs (822). work.py: the default in force, the static estimate.
MAX_WORK = 10 ** 6


class LoopCapError(Exception):
    def __init__(self, pos, cap):
        super().__init__(pos)
        self.pos, self.cap = pos, cap


class WorkBudgetError(Exception):
    """The work budget ran out; pos is the loop or function that was charging."""

    def __init__(self, pos, budget):
        super().__init__(pos)
        self.pos, self.budget = pos, budget


class Budget:
    """Operations left to one chunk of lanes (shared by all its frames)."""
    __slots__ = ("left", "total")

    def __init__(self, total):
        self.left = self.total = total

    def charge(self, cost, pos):
        self.left -= cost
        if self.left < 0:
            raise WorkBudgetError(pos, self.total)


class Frame:
    __slots__ = ("v", "g", "mask", "ret", "loops", "n", "empty", "budget")

    def __init__(self, n, g=None, mask=None, nslots=0, budget=MAX_WORK):
        self.v = [None] * nslots
        self.g = g if g is not None else []
        self.mask = mask
        self.ret = None
        self.loops = []
        self.n = n
        self.empty = np.zeros(n, dtype=bool)
        self.budget = Budget(budget)


def _union(a, b):
    """Union of masks (None = all lanes)."""
    if a is None or b is None:
        return None
    r = a | b
    return None if r.all() else r


CHAIN = 8   # binary chains at least this long run as one loop, not nested closures


class Compiler:
    # a pure ?: or && / || side runs on every lane and is selected (as GPUs may);
    # glsl/track.py turns that off to see only what GLSL evaluates
    select_pure = True

    def __init__(self, fdtype, loop_cap=LOOP_CAP, instrument=None):
        """instrument: None, or an object whose wrap(f, op) returns the function to
        use in place of f, the NumPy function of one arithmetic operation (op: "+",
        "*=", ...) or float built-in (op: its name), at compile time: an analysis
        hook (the tests use it to nudge every operation by its rounding error)."""
        self.instrument = instrument
        self.fd = np.dtype(fdtype)
        self.loop_cap = loop_cap
        self.funcs = {}
        self.folder = Folder(self.fd)
        self.scopes = []     # per open block: the symbols declared in it
        self.narrowed = 0    # inside && || ?: operands that run on some lanes only
        self.ctl = 0         # return/break/continue statements compiled so far
        self.cost = [0]      # nodes compiled, per open loop body or function body

    # ------------------------------------------------------------ helpers
    def dtype(self, t):
        return dtype_of(t.base, self.fd)

    def zeros(self, t):
        dims = ((t.array,) if t.array is not None else ()) + t.shape + (1,)
        return np.zeros(dims, dtype=self.dtype(t))

    def wrap(self, f, op, node=None):
        """node: the call or operator node of f (an analysis subclass locates it)."""
        return f if self.instrument is None else self.instrument.wrap(f, op)

    def folded(self, e):
        with np.errstate(all="ignore"):
            return self.folder.value(e)

    # ------------------------------------------------------------ expressions
    def expr(self, e):
        self.cost[-1] += 1
        if e.const:
            v = self.folded(e)
            return lambda fr: v
        return getattr(self, "x_" + type(e).__name__)(e)

    def x_Name(self, e):
        sym = e.sym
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
            k = int(self.folded(e.index).reshape(-1)[0])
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
        if e.op in ("++", "--"):
            return self._incdec(e, prefix=True)
        x = self.expr(e.operand)
        if e.op == "+":
            return x
        f = ops.unary(e.op)
        return lambda fr: f(x(fr))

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

    def operands(self, exprs):
        """values(fr) -> the values of exprs, in Mesa's order: operands that write
        something (assignments, ++, calls) run first, left to right, and the others
        are read after them, as Mesa's IR reads a variable where the value is used."""
        fs = [self.expr(x) for x in exprs]
        late = [i for i, x in enumerate(exprs) if x.pure]
        if len(late) in (0, len(fs)):
            if len(fs) == 2:
                a, b = fs
                return lambda fr: (a(fr), b(fr))
            return lambda fr: [f(fr) for f in fs]
        order = [i for i, x in enumerate(exprs) if not x.pure] + late
        n = len(fs)

        def values(fr):
            out = [None] * n
            for i in order:
                out[i] = fs[i](fr)
            return out
        return values

    def arith(self, op, lt, rt, node=None):
        """The (instrumented) NumPy function of an arithmetic lt op rt."""
        return self.wrap(ops.binary(op, lt, rt, self.fd), op, node)

    def x_Binary(self, e):
        chain = list(ast.left_spine(e))
        chain = chain[:next((i for i, b in enumerate(chain) if b.const), len(chain))]
        if len(chain) >= CHAIN and all(b.right.pure and b.op not in ("&&", "||")
                                       for b in chain):
            return self._chain(chain)
        op, lt = e.op, e.left.type
        if op in ("&&", "||"):
            return self._logic(op, self.expr(e.left), e.right)
        if op in ops.CMP_OPS or op in ("==", "!=", "^^"):
            f = ops.compare(op, lt)
        else:
            f = self.arith(op, lt, e.right.type, e)
        if e.left.pure and not e.right.pure:
            vals = self.operands([e.left, e.right])
            return lambda fr: f(*vals(fr))
        a, b = self.expr(e.left), self.expr(e.right)
        return lambda fr: f(a(fr), b(fr))

    def _chain(self, chain):
        """A long left-deep chain (a + b*c + d ...) as one loop over its operators."""
        first = self.expr(chain[-1].left)
        steps = []
        for b in reversed(chain):
            if b.op in ops.CMP_OPS or b.op in ("==", "!=", "^^"):
                f = ops.compare(b.op, b.left.type)
            else:
                f = self.arith(b.op, b.left.type, b.right.type, b)
            steps.append((f, self.expr(b.right)))

        def chain_run(fr):
            v = first(fr)
            for f, r in steps:
                v = f(v, r(fr))
            return v
        return chain_run

    def _logic(self, op, a, right):
        is_and = op == "&&"
        pure = self.select_pure and right.pure
        self.narrowed += 1
        b = self.expr(right)
        self.narrowed -= 1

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
        c = self.expr(e.cond)
        self.narrowed += 1
        a, b = self.expr(e.a), self.expr(e.b)
        self.narrowed -= 1
        pure = self.select_pure and e.a.pure and e.b.pure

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
        f = self.arith(e.op[:-1], e.target.type, e.value.type, e)

        def assign_op(fr):
            y = v(fr)   # first: Mesa reads the target after the value has run
            x = f(read(fr), y)
            store(fr, x)
            return x
        return assign_op

    def x_Constructor(self, e):
        f = ops.constructor(e.type, [a.type for a in e.args], self.dtype(e.type))
        if len(e.args) == 1:
            a = self.expr(e.args[0])
            return lambda fr: f(a(fr))
        vals = self.operands(e.args)
        return lambda fr: f(*vals(fr))

    def x_Call(self, e):
        target = e.target
        if isinstance(target, ast.FunctionDef):
            return self._user_call(e, target)
        if target.outs:
            return self._builtin_with_outs(e, target)
        f = target.impl
        if target.name == "pow":
            y, x = e.args[1], e.args[0]
            f = ops.pow_rewrite(self.folded(y) if y.const else None,
                                self.folded(x) if x.const else None) or f
        if target.ret.base == "float" and target.name not in ops.NO_SUBNORMALS:
            f = ops.ftz(f, self.fd)
        if target.ret.base == "float":
            f = self.wrap(f, target.name, e)
        if len(e.args) == 1:
            a = self.expr(e.args[0])
            return lambda fr: f(a(fr))
        vals = self.operands(e.args)
        return lambda fr: f(*vals(fr))

    def _builtin_with_outs(self, e, target):
        """modf / frexp: the impl returns (result, out values); results are exact,
        so no flushing or instrumenting applies."""
        ins = [self.expr(a) for i, a in enumerate(e.args) if i not in target.outs]
        stores = [self.store(e.args[i]) for i in target.outs]
        f = target.impl

        def call(fr):
            r, *outs = f(*[a(fr) for a in ins])
            for store, v in zip(stores, outs):
                store(fr, v)
            return r
        return call

    def _user_call(self, e, target):
        run = self.function(target)
        outs = []
        ins = [a for a, p in zip(e.args, target.params) if p.qualifier != "out"]
        read_ins = self.operands(ins)
        places = []   # per parameter: index into the in values, or out's zeros
        for a, p, t in zip(e.args, target.params, target.ptypes):
            places.append(self.zeros(t) if p.qualifier == "out" else
                          sum(1 for x in places if isinstance(x, int)))
            if p.qualifier in ("out", "inout"):
                # an unnamed out parameter is never written: it gives back zeros
                outs.append((p.sym.slot if p.sym is not None else None,
                             self.store(a), self.zeros(t)))
        ret_zero = self.zeros(target.ret) if target.ret != VOID else None

        def call(fr):
            vals = read_ins(fr)
            nf = run(fr, [vals[k] if isinstance(k, int) else k for k in places])
            for slot, store, zero in outs:
                store(fr, zero if slot is None else nf.v[slot])
            r = nf.ret
            return ret_zero if r is None else r
        return call

    # ------------------------------------------------------------ l-values
    def _direct(self, sym):
        """Whether a write to sym may skip the merge with inactive lanes: a local
        declared in the block being compiled (lanes that have left the block never
        read it again), and not inside && || ?: (which narrow the mask mid-block)."""
        return (not self.narrowed and sym.kind == "local"
                and sym.qualifier not in ("out", "inout") and bool(self.scopes)
                and sym in self.scopes[-1])

    def store(self, t):
        """store(fr, value): write value into the l-value t under fr.mask."""
        if isinstance(t, ast.Name):
            i = t.sym.slot
            if t.sym.kind == "global":
                def store_global(fr, v):
                    m = fr.mask
                    fr.g[i] = v if m is None else np.where(m, v, fr.g[i])
                return store_global
            if self._direct(t.sym):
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
                new = np.array(np.broadcast_to(old, old.shape[:-1] + (lanes(old, v),)))
                new[idx] = v
                parent(fr, new)
            return store_swizzle
        if t.index.const:
            k = int(self.folded(t.index).reshape(-1)[0])

            def store_index(fr, v):
                old = read(fr)
                new = np.array(np.broadcast_to(old, old.shape[:-1] + (lanes(old, v),)))
                new[k] = v
                parent(fr, new)
            return store_index
        index = self.expr(t.index)

        def store_dynamic(fr, v):
            old = read(fr)
            i = index(fr)
            new = np.array(np.broadcast_to(old, old.shape[:-1] + (lanes(old, v, i),)))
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
    def block(self, stmts, declared=()):
        """The statements of one scope (declared: symbols it starts with)."""
        self.scopes.append(set(declared))
        fns = []
        try:
            for s in stmts:
                ctl = self.ctl
                fns.append((self.stmt(s), self.ctl != ctl))
        finally:
            self.scopes.pop()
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
        self.cost[-1] += 1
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
            self.scopes[-1].add(d.sym)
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

    def _loop(self, s, init, parts, test_first):
        """parts() compiles (cond, step, body); their nodes are charged per iteration."""
        cap = self.loop_cap
        pos = s.pos
        self.cost.append(0)
        try:
            cond, step, body = parts()
        finally:
            cost = self.cost.pop()

        def run_loop(fr):
            if init is not None:
                init(fr)
            entry = [fr.empty, fr.empty]   # lanes that broke, lanes that continued
            fr.loops.append(entry)
            exited = fr.empty
            it = 0
            first = True
            budget = fr.budget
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
                budget.charge(cost, pos)   # the pass about to run (the final test is free)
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
        self.scopes.append(set())   # the loop's own scope: the init's variables
        try:
            init = self.stmt(s.init) if s.init is not None else None
            return self._loop(s, init, lambda: (
                self.expr(s.cond) if s.cond is not None else None,
                self.expr(s.step) if s.step is not None else None,
                self.body(s.body)), True)
        finally:
            self.scopes.pop()

    def s_While(self, s):
        self.scopes.append(set())
        try:
            return self._loop(s, None, lambda: (self.expr(s.cond), None, self.body(s.body)),
                              True)
        finally:
            self.scopes.pop()

    def s_DoWhile(self, s):
        self.scopes.append(set())
        try:
            return self._loop(s, None, lambda: (self.expr(s.cond), None, self.body(s.body)),
                              False)
        finally:
            self.scopes.pop()

    def s_Break(self, s):
        self.ctl += 1
        def brk(fr):
            e = fr.loops[-1]
            e[0] = _union(e[0], fr.mask)
            fr.mask = fr.empty
        return brk

    def s_Continue(self, s):
        self.ctl += 1
        def cont(fr):
            e = fr.loops[-1]
            e[1] = _union(e[1], fr.mask)
            fr.mask = fr.empty
        return cont

    def s_Return(self, s):
        self.ctl += 1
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
        outer = self.scopes, self.narrowed   # compiled from a call site: set aside
        self.scopes, self.narrowed = [], 0
        self.cost.append(1)
        try:
            body = self.block(f.body.stmts, [p.sym for p in f.params if p.sym])
        finally:
            self.scopes, self.narrowed = outer
            cost = self.cost.pop()
        pos = f.pos
        nslots = f.nslots
        pslots = [p.sym.slot if p.sym is not None else None for p in f.params]

        def run(fr, args):
            fr.budget.charge(cost, pos)
            nf = Frame.__new__(Frame)
            nf.v = [None] * nslots
            for slot, a in zip(pslots, args):
                if slot is not None:
                    nf.v[slot] = a
            nf.g, nf.mask, nf.ret, nf.loops = fr.g, fr.mask, None, []
            nf.n, nf.empty, nf.budget = fr.n, fr.empty, fr.budget
            body(nf)
            return nf
        self.funcs[f.key] = run
        return run
