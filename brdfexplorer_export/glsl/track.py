"""Domain tracking: where a run of the evaluator meets a value GLSL leaves undefined.

    tracker = Tracker()
    tracker.begin(run, lanes)          # before each evaluate (one chunk per run)
    brdf.evaluate(L, V, params=s, instrument=tracker, chunk=lanes)
    tracker.sites                      # key -> Site: where, what, on which lanes

Tracker is a compile hook (program.BRDF.compiled's `instrument`) that brings its own
Compiler subclass, so an evaluation without it runs the plain compiler unchanged. The
tracking compiler wraps, at compile time, each operation GLSL leaves undefined for some
operands, and records per run the lanes where those operands occur, counting only
lanes that are active there (a guarded `if (x > 0.0) y = log(x);` records nothing):
  pow (x < 0, or x = 0 and y <= 0), log/log2 (x <= 0), sqrt (x < 0), inversesqrt
  (x <= 0), asin/acos (|x| > 1), atan(y, x) (both 0), int / and % (by zero, INT_MIN / -1,
  % of a negative operand), normalize (a zero vector), clamp (min > max), smoothstep
  (edge0 >= edge1), a dynamic array or vector index out of range (read or write), a
  local declared without initialiser read (a component of it) before written, and an
  operator or call whose operands write a variable another operand reads or writes.
Each site also knows alternative results that other compilers may give there (NaN,
0, inf, the other clamp edge, the other index end, the other operand order ...):
`tracker.subst = (key, k)` makes the site give its k-th alternative on the lanes where
it fires, so an analysis can tell whether the undefined value reaches the output.
Not tracked: `out` parameters read before written, bool locals (no alternative to
zero that is not also a defined value), int clamp.
"""
from __future__ import annotations

import numpy as np

from . import ast, ops
from .compile import Compiler

INT_MIN = np.int32(-2 ** 31)

# op -> (condition on the operands, what is undefined, alternative results: what
# other GPUs and compilers give there, by name, see _alt)
DOMAINS = {
    "pow": (lambda x, y: (x < 0) | ((x == 0) & (y <= 0)), "x < 0, or x = 0 and y <= 0",
            ("nan", "zero", "inf", "abs")),
    "log": (lambda x: x <= 0, "x <= 0", ("nan", "-inf")),
    "log2": (lambda x: x <= 0, "x <= 0", ("nan", "-inf")),
    "sqrt": (lambda x: x < 0, "x < 0", ("nan", "zero", "abs")),
    "inversesqrt": (lambda x: x <= 0, "x <= 0", ("nan", "inf")),
    "asin": (lambda x: np.abs(x) > 1, "|x| > 1", ("nan", "clamped")),
    "acos": (lambda x: np.abs(x) > 1, "|x| > 1", ("nan", "clamped")),
    "atan2": (lambda y, x: (y == 0) & (x == 0), "y = 0 and x = 0", ("nan", "zero", "pi")),
    "normalize": (lambda v: np.all(v == 0, axis=0, keepdims=True), "a zero vector",
                  ("nan", "zero")),
    "clamp": (lambda x, lo, hi: lo > hi, "minVal > maxVal", ("lo", "hi")),
    "smoothstep": (lambda e0, e1, x: e0 >= e1, "edge0 >= edge1", ("nan", "zero", "one")),
    "/": (lambda a, b: (b == 0) | ((a == INT_MIN) & (b == -1)),
          "int division by zero or INT_MIN / -1", ("izero", "minus1", "imax")),
    "%": (lambda a, b: (b == 0) | (a < 0) | (b < 0),
          "int % by zero or of a negative operand", ("cmod", "izero")),
}
INDEX_ALTS = ("first", "last")
READ_ALTS = ("one", "nan")
ORDER_ALTS = ("reversed",)


def _alt(name, f, args, r):
    """The alternative result `name` of the op f with operands args and result r."""
    if name == "abs":      # the operand's magnitude (SwiftShader's pow of x < 0)
        return f(np.abs(args[0]), *args[1:])
    if name == "clamped":  # the operand clamped into the domain
        return f(np.clip(args[0], -1, 1))
    if name == "lo":
        return args[1]
    if name == "hi":
        return args[2]
    if name == "cmod":   # C's remainder (the dividend's sign) instead of Mesa's
        a, b = (x.astype(np.int64) for x in args)
        return np.where(b == 0, 0, np.fmod(a, np.where(b == 0, 1, b))).astype(r.dtype)
    v = {"nan": np.nan, "zero": 0, "inf": np.inf, "-inf": -np.inf, "pi": np.pi, "one": 1, "izero": 0,
         "minus1": -1, "imax": 2 ** 31 - 1}[name]
    return np.asarray(v).astype(r.dtype)


class Site:
    """One place in the shader where an undefined case can happen."""

    def __init__(self, key, kind, what, pos, alts):
        self.key, self.kind, self.what, self.pos = key, kind, what, pos
        self.alts = alts              # names of the alternative results
        self.hits = {}                # run -> bool lanes where it happened
        self.first = {}               # run -> (lane, operand values there)

    def record(self, run, ev, values):
        if run is None:   # a run with an alternative in force: not a scan
            return
        lanes = np.nonzero(ev)[0]
        if not lanes.size:
            return
        h = self.hits.get(run)
        self.hits[run] = ev.copy() if h is None else (h | ev)
        if run not in self.first:
            k = int(lanes[0])
            self.first[run] = (k, [_at(v, k) for v in values])


def _at(v, k):
    """The value of lane k of a lane array (a uniform one has a single lane)."""
    v = np.asarray(v)
    return v[..., k if v.shape[-1] > 1 else 0].tolist()


def _lanes(cond, n):
    """A condition array (..., 1 or n) as (n,) bools: any over the components."""
    c = np.asarray(cond)
    if c.ndim > 1:
        c = np.any(c.reshape(-1, c.shape[-1]), axis=0)
    return np.broadcast_to(c, (n,))


def _active(fr):
    return fr.mask if fr.mask is not None else np.ones(fr.n, dtype=bool)


def _root(t):
    while isinstance(t, (ast.Field, ast.Index)):
        t = t.base
    return t.sym if isinstance(t, ast.Name) else None


def _selector(t):
    """Which components of its root variable the access t names (Ellipsis: all)."""
    if isinstance(t, ast.Field) and isinstance(t.base, ast.Name):
        return t.swizzle[0] if len(t.swizzle) == 1 else list(t.swizzle)
    if isinstance(t, ast.Index) and isinstance(t.base, ast.Name) and t.index.const:
        return "const"
    return Ellipsis


class Tracker:
    """The hook object: program.BRDF.evaluate(..., instrument=tracker)."""

    def __init__(self):
        self.sites = {}
        self.run = 0
        self.subst = None         # (site key, alternative index) or None
        self.stack = []           # frames of the closures running a tracked site
        self.written = {}         # (id(frame), slot) -> bool components x lanes

    def __call__(self):           # program.py calls the factory once per compile
        return self

    @property
    def compiler(self):
        return TrackingCompiler

    def begin(self, run):
        self.run = run
        self.written.clear()

    def site(self, node, kind, what, alts):
        key = id(node)
        if key not in self.sites:
            self.sites[key] = Site(key, kind, what, node.pos, alts)
        return self.sites[key]

    def chosen(self, site):
        """The alternative name in force at site, or None."""
        s = self.subst
        return site.alts[s[1]] if s is not None and s[0] == site.key else None


class TrackingCompiler(Compiler):
    """compile.Compiler with the undefined cases of track.py's module doc recorded."""

    def __init__(self, fdtype, loop_cap, tracker):
        super().__init__(fdtype, loop_cap, None)
        self.t = tracker
        self.index_sites = {}     # id(index expression) -> (Index node, size)
        self.uninit = set()       # local symbols declared without initialiser
        self.store_depth = 0      # > 0 while compiling the parts of an l-value
        self.inner = 0            # > 0 inside a tracked read (its base is not one)
        self.summaries = {}       # function key -> (globals read, globals written)
        self.reverse = None       # the node compiled with its operands reversed

    # ------------------------------------------------ the frame of a running site
    def expr(self, e):
        before = len(self.t.sites)
        c = self._expr(e)
        if len(self.t.sites) == before:
            return c
        stack = self.t.stack

        def framed(fr):   # the value wrappers read the active lanes from stack[-1]
            stack.append(fr)
            try:
                return c(fr)
            finally:
                stack.pop()
        return framed

    def _expr(self, e):
        if e.const:
            return super().expr(e)
        hit = self.index_sites.get(id(e))
        if hit is not None:
            return self._tracked_index(e, *hit)
        if (isinstance(e, (ast.Name, ast.Field, ast.Index)) and not self.store_depth
                and not self.inner and _root(e) in self.uninit):
            return self._tracked_read(e)
        if isinstance(e, (ast.Field, ast.Index)) and _root(e) in self.uninit:
            self.inner += 1
            try:
                return super().expr(e)
            finally:
                self.inner -= 1
        if self._order_conflict(e):
            return self._tracked_order(e)
        return super().expr(e)

    # ------------------------------------------------ built-ins and operators
    def wrap(self, f, op, node=None):
        if node is None:
            return f
        key = op
        if op == "atan" and len(node.args) == 2:
            key = "atan2"
        if op in ("/", "%") and node.type.base != "int":
            return f
        dom = DOMAINS.get(key)
        if dom is None:
            return f
        cond, what, alts = dom
        name = f"{op}(...)" if isinstance(node, ast.Call) else f"int {op}"
        site = self.t.site(node, key, f"{name}: {what}", alts)
        tracker = self.t

        def tracked(*args):
            r = f(*args)
            fr = tracker.stack[-1]
            ev = _lanes(cond(*args), fr.n) & _active(fr)
            if ev.any():
                site.record(tracker.run, ev, args)
                alt = tracker.chosen(site)
                if alt is not None:
                    r = np.where(ev, _alt(alt, f, args, r), r).astype(r.dtype, copy=False)
            return r
        return tracked

    # The plain compiler runs both sides of a pure ?: and the right side of a pure
    # && / || on every lane (a select, as GPUs may); GLSL evaluates only the chosen
    # side, so here each side runs under its own mask: `x > 0.0 ? log(x) : 0.0` is
    # not a finding.
    select_pure = False

    # ------------------------------------------------ indices
    def x_Index(self, e):
        self._index_site(e)
        return super().x_Index(e)

    def _index_site(self, e):
        if not e.index.const:
            t = e.base.type
            self.index_sites[id(e.index)] = (e, t.array if t.array is not None
                                             else t.shape[0])

    def _tracked_index(self, ie, e, size):
        del self.index_sites[id(ie)]
        c = self._expr(ie)
        self.index_sites[id(ie)] = (e, size)
        site = self.t.site(e, "index", f"index out of range [0, {size - 1}]",
                           INDEX_ALTS)
        tracker = self.t

        def index(fr):
            v = c(fr)
            ev = _lanes((v < 0) | (v >= size), fr.n) & _active(fr)
            if ev.any():
                site.record(tracker.run, ev, [v])
                alt = tracker.chosen(site)
                if alt is not None:
                    v = np.where(ev, 0 if alt == "first" else size - 1, v).astype(v.dtype)
            return v
        return index

    # ------------------------------------------------ reads before writes
    def s_Decl(self, s):
        fresh = []
        for d in s.declarators:
            if (d.init is None and not d.sym.const and d.sym.kind == "local"
                    and d.type.base != "bool"):
                self.uninit.add(d.sym)
                fresh.append((d.sym.slot, self.zeros(d.type).shape[:-1]))
        run = super().s_Decl(s)
        if not fresh or run is None:
            return run
        written = self.t.written

        def decl(fr):
            run(fr)
            for slot, shape in fresh:
                written[(id(fr), slot)] = np.zeros(shape + (fr.n,), dtype=bool)
        return decl

    def store(self, t):
        if isinstance(t, ast.Index):
            self._index_site(t)
        self.store_depth += 1
        try:
            base = super().store(t)
        finally:
            self.store_depth -= 1
        sym = _root(t)
        if self.store_depth or sym not in self.uninit:
            return base
        sel = _selector(t)
        if sel == "const":
            sel = int(self.folded(t.index).reshape(-1)[0])
        slot, written = sym.slot, self.t.written

        def store(fr, v):
            base(fr, v)
            w = written.get((id(fr), slot))
            if w is not None:
                w[sel] |= _active(fr)
        return store

    def _tracked_read(self, e):
        self.inner += 1
        try:
            c = super().expr(e)
        finally:
            self.inner -= 1
        sym = _root(e)
        sel = _selector(e)
        if sel == "const":
            sel = int(self.folded(e.index).reshape(-1)[0])
        site = self.t.site(e, "uninitialised", f"local {sym.name!r} read before written",
                           READ_ALTS)
        slot, tracker = sym.slot, self.t

        def read(fr):
            v = c(fr)
            w = tracker.written.get((id(fr), slot))
            if w is None:
                return v
            ev = _lanes(~w[sel], fr.n) & _active(fr)
            if ev.any():
                site.record(tracker.run, ev, [])
                alt = tracker.chosen(site)
                if alt is not None:
                    x = np.asarray(np.nan if alt == "nan" and v.dtype.kind == "f" else
                                   (1 if alt == "one" else -1)).astype(v.dtype)
                    v = np.where(ev, x, v).astype(v.dtype, copy=False)
            return v
        return read

    # ------------------------------------------------ operand order
    def _order_conflict(self, e):
        """Whether e's operands (whose order GLSL leaves open) write what another
        operand reads or writes."""
        if isinstance(e, ast.Binary) and e.op not in ("&&", "||"):
            parts = [e.left, e.right]
        elif isinstance(e, (ast.Call, ast.Constructor)) and len(e.args) > 1:
            parts = list(e.args)
        elif isinstance(e, ast.Assign) and e.op != "=":
            parts = [e.target, e.value]
        else:
            return False
        if all(p.pure for p in parts):
            return False
        eff = [self._effects(p) for p in parts]
        return any(eff[i][1] & (eff[j][0] | eff[j][1])
                   for i in range(len(eff)) for j in range(len(eff)) if i != j)

    def _effects(self, e):
        """(symbols e reads, symbols e writes), user functions' globals included."""
        reads, writes = set(), set()
        for n in ast.walk(e):
            if isinstance(n, ast.Name) and n.sym is not None:
                reads.add(n.sym)
            elif isinstance(n, (ast.Assign, ast.Postfix)) or (
                    isinstance(n, ast.Unary) and n.op in ("++", "--")):
                sym = _root(n.target if isinstance(n, ast.Assign) else n.operand)
                if sym is not None:
                    writes.add(sym)
            elif isinstance(n, ast.Call):
                tg = n.target
                quals = ([p.qualifier for p in tg.params]
                         if isinstance(tg, ast.FunctionDef) else tg.qualifiers)
                for a, q in zip(n.args, quals):
                    if q in ("out", "inout") and _root(a) is not None:
                        writes.add(_root(a))
                if isinstance(tg, ast.FunctionDef):
                    r, w = self._summary(tg)
                    reads |= r
                    writes |= w
        return reads, writes

    def _summary(self, f):
        if f.key not in self.summaries:
            self.summaries[f.key] = (set(), set())   # no recursion in GLSL: a guard
            r, w = self._effects_stmt(f.body)
            self.summaries[f.key] = ({s for s in r if s.kind == "global"},
                                     {s for s in w if s.kind == "global"})
        return self.summaries[f.key]

    def _effects_stmt(self, s):
        reads, writes = set(), set()
        for n in ast.walk(s):
            if isinstance(n, ast.Expr):
                r, w = self._effects(n)
                reads |= r
                writes |= w
        return reads, writes

    def _tracked_order(self, e):
        c = super().expr(e)
        self.reverse = e
        try:
            alt = self._reversed(e)
        finally:
            self.reverse = None
        site = self.t.site(e, "order", "operands write what another operand reads "
                           "(evaluation order unspecified)", ORDER_ALTS)
        tracker = self.t

        def order(fr):
            ev = _active(fr)
            site.record(tracker.run, ev, [])
            if tracker.chosen(site) is None:
                return c(fr)
            return alt(fr)
        return order

    def _reversed(self, e):
        """e with its operands run right to left (and a compound assignment reading
        its target before the value runs): another compiler's order."""
        if isinstance(e, ast.Binary):
            a, b = super().expr(e.left), super().expr(e.right)
            if e.op in ops.CMP_OPS or e.op in ("==", "!=", "^^"):
                f = ops.compare(e.op, e.left.type)
            else:
                f = ops.binary(e.op, e.left.type, e.right.type, self.fd)

            def rev(fr):
                y = b(fr)
                return f(a(fr), y)
            return rev
        if isinstance(e, ast.Assign):
            store, read, v = self.store(e.target), super().expr(e.target), \
                super().expr(e.value)
            f = ops.binary(e.op[:-1], e.target.type, e.value.type, self.fd)

            def rev_assign(fr):
                x = read(fr)
                x = f(x, v(fr))
                store(fr, x)
                return x
            return rev_assign
        return super().expr(e)

    def operands(self, exprs):
        rev = self.reverse
        if rev is None or not isinstance(rev, (ast.Call, ast.Constructor)) or \
                not any(x is y for x in exprs for y in rev.args):
            return super().operands(exprs)
        self.reverse = None   # nested operand lists keep their usual order
        fs = [super(TrackingCompiler, self).expr(x) for x in exprs]
        n = len(fs)

        def values(fr):
            out = [None] * n
            for i in reversed(range(n)):
                out[i] = fs[i](fr)
            return out
        return values
