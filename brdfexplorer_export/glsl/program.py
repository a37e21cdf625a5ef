"""A loaded analytic .brdf file that evaluates its own GLSL with NumPy.

    brdf = load("x.brdf")              # parse + type-check once (errors: BrdfxError)
    brdf.parameters                    # brdffile.Parameter list, file order
    brdf.evaluate(L, V)                # (..., 3) float32, N/X/Y default to BRDF
                                       # Explorer's frame, params default to the file's

Inputs broadcast NumPy-style; work is done in chunks of CHUNK lanes so memory stays
bounded for any number of samples. Compiled closures are cached per precision.
"""
from __future__ import annotations

import bisect
import contextlib
import gc
import re
import os

import numpy as np

from ..brdf.file import BrdfFile, Parameter, load_file, loads_file
from ..errors import BrdfxError
from . import compile as _compile
from . import deep, work
from .errors import GLSLError
from .parser import parse_tokens
from .resolve import Entry, resolve
from .tokens import tokenize
from .types import BOOL, FLOAT, Type

CHUNK = 65536
PRECISIONS = {"float32": np.float32, "float64": np.float64}
_VEC3 = Type("float", (3,))
_UNIFORM_TYPES = {"float": FLOAT, "bool": BOOL, "color": _VEC3}

# what BRDF Explorer's shader templates call
ENTRY = Entry("BRDF", _VEC3, (_VEC3,) * 5,
              "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)", "BRDF Explorer")


@contextlib.contextmanager
def _no_gc():
    """The cyclic collector paused: loading makes a node per token and frees none, and
    the collector's full passes over them were a third of the loading time."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _front(tokens, uniforms):
    """parse -> resolve: the tree and the resolved program (raise GLSLError)."""
    tree = parse_tokens(tokens)
    return tree, resolve(tree, uniforms, ENTRY)


class BRDF:
    """An analytic .brdf file, parsed, type-checked and compiled to NumPy closures."""

    def __init__(self, bf: BrdfFile):
        self.file = bf
        self.path = bf.path
        self._line_starts = [0] + [m.end() for m in re.finditer("\n", bf.shader)]
        uniforms = [(p.name, _UNIFORM_TYPES[p.kind]) for p in bf.parameters]
        try:
            # tokenized once: deep.run may need to run the recursive stages twice
            with _no_gc():
                self.ast, self.program = deep.run(_front, tokenize(bf.shader), uniforms)
        except GLSLError as exc:
            line, col = self.locate(exc.pos)
            raise exc.located(self.path, line, col) from None
        except MemoryError:
            raise BrdfxError("out of memory while loading the shader", self.path) from None
        self._compiled = {}

    # ------------------------------------------------------------ locations
    def locate(self, pos):
        """(file line, column) of an offset in the shader text (1-based)."""
        if pos is None:
            return (self.file.shader_lines[0], 1) if self.file.shader_lines else (None, None)
        k = bisect.bisect_right(self._line_starts, pos) - 1
        line = self.file.file_line(k + 1)
        if line is None:   # at the very end of the text
            return (self.file.shader_lines[-1], None) if self.file.shader_lines else \
                (None, None)
        return line, pos - self._line_starts[k] + 1

    def error(self, message, pos) -> BrdfxError:
        line, col = self.locate(pos)
        return BrdfxError(message, self.path, line, col)

    # ------------------------------------------------------------ API
    @property
    def parameters(self) -> list[Parameter]:
        return self.file.parameters

    def uniform_values(self, params, dtype):
        """Lane arrays for every parameter (file defaults, overridden by params)."""
        params = dict(params or {})
        out = {}
        for p in self.file.parameters:
            value = params.pop(p.name, p.default)
            try:
                with np.errstate(over="ignore"):   # 1e40 is inf in float32, quietly
                    arr = self._uniform(p, value, dtype)
            except (ValueError, TypeError):
                raise BrdfxError(f"parameter {p.name!r}: bad {p.kind} value {value!r}",
                                 self.path) from None
            out[p.name] = arr
        if params:
            raise BrdfxError(f"unknown parameter(s): {', '.join(sorted(map(str, params)))}"
                             f" (the file has: "
                             f"{', '.join(p.name for p in self.file.parameters) or 'none'})",
                             self.path)
        return out

    @staticmethod
    def _uniform(p, value, dtype):
        if p.kind == "bool":
            if isinstance(value, str):
                raise ValueError
            return np.array([bool(value)])
        if p.kind == "color":
            return np.asarray(value, dtype=dtype).reshape(3, 1)
        return np.asarray(value, dtype=dtype).reshape(1)

    def compiled(self, precision="float32", loop_cap=_compile.LOOP_CAP, instrument=None):
        """(entry closure, global initializers), compiled once per precision, loop
        cap and instrument (a factory: instrument() gives compile.Compiler's hook)."""
        if precision not in PRECISIONS:
            raise BrdfxError(f"precision must be float32 or float64, not {precision!r}")
        key = (precision, loop_cap, instrument)
        if key not in self._compiled:
            self._compiled[key] = deep.run(self._build, PRECISIONS[precision],
                                           loop_cap, instrument)
        return self._compiled[key]

    def _build(self, fdtype, loop_cap, instrument):
        hook = instrument() if instrument is not None else None
        # a hook may bring its own Compiler subclass (glsl/track.py's domain tracking)
        c = getattr(hook, "compiler", _compile.Compiler)(fdtype, loop_cap, hook)
        entry = c.function(self.program.entry)
        inits = []
        for sym, init in self.program.global_inits:
            if sym.const:
                continue
            f = c.expr(init) if init is not None else None
            inits.append((sym.slot, f, c.zeros(sym.type)))
        return entry, inits

    def evaluate(self, L, V, N=(0, 0, 1), X=(1, 0, 0), Y=(0, 1, 0), params=None,
                 precision="float32", chunk=CHUNK, loop_cap=_compile.LOOP_CAP,
                 instrument=None, max_work=None):
        """BRDF(L, V, N, X, Y) for direction arrays shaped (..., 3); returns (..., 3).

        precision: "float32" (what GPUs compute) or "float64" (analysis). chunk: lanes
        per pass. loop_cap: iterations after which a loop raises BrdfxError.
        max_work: operations per sample (lane-operations per lane) before the
        evaluation is refused; default work.current(), see work.py.
        instrument: None, or a factory of compile.Compiler's analysis hook (the
        tests' rounding-error model), for analysis runs.
        """
        if not isinstance(chunk, int) or chunk < 1:
            raise BrdfxError(f"chunk must be a positive int, not {chunk!r}")
        max_work = work.current(max_work)
        if not isinstance(max_work, int) or max_work < 1:
            raise BrdfxError(f"max_work must be a positive int, not {max_work!r}")
        try:
            return deep.run(self._evaluate, L, V, N, X, Y, params, precision, chunk,
                            loop_cap, instrument, max_work)
        except MemoryError:
            raise BrdfxError(f"out of memory evaluating the shader (use a smaller chunk "
                             f"than {chunk})", self.path) from None

    def _evaluate(self, L, V, N, X, Y, params, precision, chunk, loop_cap, instrument,
                  max_work):
        entry, inits = self.compiled(precision, loop_cap, instrument)
        dtype = PRECISIONS[precision]
        uni = self.uniform_values(params, dtype)
        inputs = []
        for name, a in zip("LVNXY", (L, V, N, X, Y)):
            try:
                a = np.asarray(a, dtype=dtype)
            except (ValueError, TypeError):
                raise BrdfxError(f"{name} must be an array of 3-vectors", self.path) \
                    from None
            if a.ndim == 0 or a.shape[-1] != 3:
                raise BrdfxError(f"{name} must have shape (..., 3), not {a.shape}",
                                 self.path)
            inputs.append(a)
        try:
            shape = np.broadcast_shapes(*(a.shape for a in inputs))
        except ValueError:
            raise BrdfxError("L, V, N, X, Y shapes do not broadcast: "
                             + ", ".join(str(a.shape) for a in inputs), self.path) from None
        count = int(np.prod(shape[:-1]))
        flat = [a.reshape(3, 1) if a.size == 3 else
                np.broadcast_to(a, shape).reshape(count, 3) for a in inputs]
        nglobals = len(self.program.globals)
        # parameters are the first globals; a `uniform` the snippet declares itself
        # (not a parameter) is 0 or its initialiser, as GL leaves it
        uniform_slots = [(s.slot, uni[s.name]) for s in self.program.globals
                         if s.qualifier == "uniform" and s.name in uni and s.pos is None]
        out = np.empty((count, 3), dtype=dtype)
        with np.errstate(all="ignore"):
            for start in range(0, count, chunk):
                stop = min(start + chunk, count)
                n = stop - start
                g = [None] * nglobals
                fr = _compile.Frame(n, g, budget=max_work)
                for slot, v in uniform_slots:
                    g[slot] = v
                for slot, f, zero in inits:   # the snippet's own globals, in order
                    g[slot] = f(fr) if f is not None else zero
                args = [a if a.shape == (3, 1) else np.ascontiguousarray(a[start:stop].T)
                        for a in flat]
                try:
                    r = entry(fr, args).ret
                except _compile.LoopCapError as exc:
                    raise self.error(f"loop did not finish within {exc.cap} iterations "
                                     "(GLSL loops must end; raise loop_cap if it is "
                                     "meant to run longer)", exc.pos) from None
                except _compile.WorkBudgetError as exc:
                    raise self.error(work_message(exc.budget), exc.pos) from None
                if r is None:
                    r = np.zeros((3, 1), dtype=dtype)
                out[start:stop] = np.broadcast_to(r, (3, n)).T
        return out.reshape(shape)


def work_message(budget: int) -> str:
    return (f"the shader runs more than {budget} operations per sample, the work "
            "budget (raise it with --max-work or max_work=)")


def check_work(bf, max_work: int | None = None, loops: list | None = None) -> int | None:
    """Refuse a BrdfFile whose estimate exceeds the budget (a BrdfxError at its BRDF
    function); the estimate, or None where the evaluator cannot read the shader.
    loops, a list, receives the BRDF whose loops have no trip count known before they
    run (the GL backend then counts their work with the evaluator)."""
    try:
        brdf = from_file(bf)
    except BrdfxError:
        return None   # a feature the evaluator lacks: the compiler says what it thinks
    budget = work.current(max_work)
    n, open_loops = work.estimate_loops(brdf)
    if open_loops and loops is not None:
        loops.append(brdf)
    if n > budget:
        raise brdf.error(f"the shader would run about {n:.3g} operations per sample "
                         f"(estimated before compiling), over the work budget of "
                         f"{budget} (raise it with --max-work or max_work=)",
                         brdf.program.entry.pos)
    return n


def from_file(bf: BrdfFile) -> BRDF:
    return BRDF(bf)


def loads(text: str, path=None) -> BRDF:
    return BRDF(loads_file(text, path))


def load(path) -> BRDF:
    return BRDF(load_file(os.fspath(path)))
