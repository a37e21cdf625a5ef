"""The work budget: operations one sample may run, counted as it runs or estimated.

The evaluator (compile.py) charges every loop iteration and every call of a user
function with the operations of its own body; an evaluation that runs more than
`max_work` operations per sample (compile.MAX_WORK unless the caller or `--max-work`
says otherwise) stops with a located error. A real GLSL compiler cannot be stopped
once started (Mesa inlines every call and may unroll every loop), so the GL backend
asks estimate() first (program.check_work): the same count, made from the resolved tree before compiling.
Rules of the estimate: every call costs its callee's body (counted once per function,
so 40 functions calling the previous twice cost 2^40 without taking 2^40 steps); a
`for (int i = A; i < B; i += C)` loop (< <= > >=, ++ -- += -=, constant A B C, the
counter written nowhere else) costs its trip count times its body; any other loop
costs its body once (its count is not known before it runs).

limit(n) sets the default for the calls made inside it (the CLI's `--max-work`).
"""
from __future__ import annotations

import contextlib
import contextvars
import math
from collections import Counter

from . import ast, deep, fold
from .compile import MAX_WORK

_DEFAULT = contextvars.ContextVar("brdfx_max_work", default=MAX_WORK)


def current(max_work: int | None = None) -> int:
    """max_work, or the default in force (limit(), else compile.MAX_WORK)."""
    return _DEFAULT.get() if max_work is None else max_work


@contextlib.contextmanager
def limit(max_work: int | None):
    """The default budget for evaluations and GL compiles started inside (None: keep)."""
    token = _DEFAULT.set(current(max_work))
    try:
        yield
    finally:
        _DEFAULT.reset(token)


def estimate(program) -> int:
    """Operations one sample of program (a resolve.Program, or a BRDF) runs, estimated
    before it runs (see the module doc)."""
    return estimate_loops(program)[0]


def estimate_loops(program) -> tuple[int, list[int]]:
    """(estimate(program), the text offsets of the loops it reached whose trip count
    is not known before they run: the estimate counts their bodies once)."""
    prog = getattr(program, "program", program)
    est = _Estimator(prog)
    return deep.run(est.function, prog.entry), sorted(set(est.open_loops))


class _Estimator:
    def __init__(self, prog):
        self.costs = {}
        self.open_loops = []      # offsets of loops with no trip count known ahead
        self.writes = Counter()   # symbol -> places that write it
        for f in prog.functions.values():
            self._count_writes(f.body)

    def _count_writes(self, body):
        for n in ast.walk(body):
            k = type(n)
            if k is ast.Assign:
                self.writes[_root(n.target)] += 1
            elif k in (ast.Postfix, ast.Unary) and n.op in ("++", "--"):
                self.writes[_root(n.operand)] += 1
            elif k is ast.Call:
                t = n.target
                outs = ([i for i, p in enumerate(t.params) if p.qualifier != "in"]
                        if isinstance(t, ast.FunctionDef) else getattr(t, "outs", ()))
                for i in outs:
                    self.writes[_root(n.args[i])] += 2   # never a loop counter

    def function(self, f):
        if f.key not in self.costs:
            self.costs[f.key] = 1 + self.stmt(f.body)
        return self.costs[f.key]

    def expr(self, e):
        total = 0
        stack = [e]
        while stack:   # a loop: binary chains are as long as the text makes them
            n = stack.pop()
            if isinstance(n, list):
                stack.extend(n)
                continue
            if not isinstance(n, ast.Node):
                continue
            total += 1
            if isinstance(n, ast.Expr) and n.const:
                continue
            if type(n) is ast.Call and isinstance(n.target, ast.FunctionDef):
                total += self.function(n.target)
            stack.extend(getattr(n, f, None) for f in n.fields)
        return total

    def stmt(self, s):
        if s is None:
            return 0
        k = type(s)
        if k is ast.Block:
            return 1 + sum(self.stmt(x) for x in s.stmts)
        if k is ast.Decl:
            return 1 + sum(self.expr(d.init) for d in s.declarators
                           if d.init is not None and not d.sym.const)
        if k in (ast.ExprStmt,):
            return 1 + self.expr(s.expr)
        if k is ast.Return:
            return 1 + (self.expr(s.value) if s.value is not None else 0)
        if k is ast.If:
            return 1 + self.expr(s.cond) + self.stmt(s.then) + self.stmt(s.orelse)
        if k is ast.For:
            per = sum(self.expr(x) for x in (s.cond, s.step) if x is not None)
            trips = self._trips(s)
            if trips is None:
                self.open_loops.append(s.pos)
            return 1 + self.stmt(s.init) + (1 if trips is None else trips) * \
                (per + self.stmt(s.body))
        if k in (ast.While, ast.DoWhile):
            self.open_loops.append(s.pos)
            return 1 + self.expr(s.cond) + self.stmt(s.body)
        return 1

    def _trips(self, s):
        """Trip count of a counted for loop (the module doc's form), else None."""
        init, cond, step = s.init, s.cond, s.step
        if not (type(init) is ast.Decl and len(init.declarators) == 1
                and init.declarators[0].init is not None
                and init.declarators[0].init.const
                and type(cond) is ast.Binary and cond.op in ("<", "<=", ">", ">=")
                and type(cond.left) is ast.Name and cond.right.const):
            return None
        sym = init.declarators[0].sym
        if cond.left.sym is not sym or self.writes[sym] != 1:
            return None
        if type(step) in (ast.Postfix, ast.Unary) and step.op in ("++", "--") \
                and _root(step.operand) is sym:
            inc = 1.0 if step.op == "++" else -1.0
        elif type(step) is ast.Assign and step.op in ("+=", "-=") \
                and _root(step.target) is sym and step.value.const:
            inc = float(fold.value(step.value).reshape(-1)[0])
            inc = inc if step.op == "+=" else -inc
        else:
            return None
        a = float(fold.value(init.declarators[0].init).reshape(-1)[0])
        b = float(fold.value(cond.right).reshape(-1)[0])
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(inc)):
            return None
        up = cond.op in ("<", "<=")
        if (b - a) * (1 if up else -1) < 0 or (cond.op in ("<", ">") and a == b):
            return 0
        if inc == 0 or (inc > 0) != up:
            return None   # runs until the counter wraps: not a count we can state
        span = abs(b - a) / abs(inc)
        if cond.op in ("<=", ">="):
            return int(math.floor(span)) + 1
        return int(math.ceil(span))


def _root(e):
    """The symbol an l-value writes (v of v.xy[1]), or None."""
    while isinstance(e, (ast.Field, ast.Index)):
        e = e.base
    return e.sym if type(e) is ast.Name else None
