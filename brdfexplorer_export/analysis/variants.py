"""What the bench, the error tables, the stability matrix and `select` measure.

A *variant* is one registry method with one way of delivering its coefficients
(`lobes.Delivery`): the unit that has a cost and an error. Methods without
coefficients have a single variant (their GLSL only reads n). Everything here is
built by iterating `lobes.METHODS`, so a method added to the registry is measured
everywhere without a change in this file.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from ..brdf import export
from .. import lobes
from ..lobes.literals import glsl_float

WIDE = export.WIDE                   # BRDF Explorer's own Blinn-Phong slider: 1 .. 1000
FULL_RANGE = (1.0, 10000.0)          # the n range of the accuracy sweep (issue 5)
LITERAL_N = 100.0                    # BRDF Explorer's default n, for literal-mode costs
# The n every variant is scored on (literal ones baked anew for each): the Pareto chart
# and the demo's recommendation compare variants on exactly these. All lie in
# accuracy.n_grid, quick and full, so computed deliveries have them too.
SCORE_N = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 16.0, 25.0, 64.0, 100.0, 256.0, 1000.0,
           10000.0)


@functools.lru_cache(maxsize=1024)
def _glsl(method: str, delivery) -> str:
    """Built once per run: every stage asks for the same variants' text."""
    m = lobes.get(method)
    g = m.glsl(m, delivery or lobes.Delivery())
    return g.source


@dataclass(frozen=True)
class Variant:
    method: str
    delivery: lobes.Delivery | None = None   # None: the method has no coefficients

    def __post_init__(self):
        m = lobes.get(self.method)
        if m.has_coefficients and self.delivery is None:
            raise ValueError(f"{self.method} needs a coefficient delivery")
        if not m.has_coefficients and self.delivery is not None:
            object.__setattr__(self, "delivery", None)

    @property
    def m(self) -> lobes.Method:
        return lobes.get(self.method)

    @property
    def mode(self) -> str | None:
        return self.delivery.mode if self.delivery else None

    @property
    def form(self) -> str:
        return self.delivery.form if self.delivery else "stable"

    @property
    def id(self) -> str:
        """A unique, stable, human-readable key: method/form/delivery."""
        d = self.delivery
        if d is None:
            return self.method
        parts = [self.method]
        if d.form != "stable":
            parts.append("monomial" if d.form == "paper" else d.form)
        if d.mode == "literal":
            parts.append(f"literal:n={d.n:g}")
        elif d.mode == "table":
            parts.append(f"table:{d.n_range[0]:g}-{d.n_range[1]:g}")
        else:
            parts.append("closed-form")
        return "/".join(parts)

    def glsl(self) -> str:
        """The variant's GLSL: helper blocks, then `float lobe_<name>(float c, float n)`."""
        return _glsl(self.method, self.delivery)

    @property
    def function_name(self) -> str:
        return self.m.function_name

    def served(self) -> tuple[float, float]:
        """The n interval the shader computes without clamping or refusing."""
        d = self.delivery
        if d is None:
            return (0.0, math.inf)
        if d.mode == "literal":
            return (float(d.n), float(d.n))
        if d.mode == "table":
            return (float(d.n_range[0]), float(d.n_range[1]))
        return (1.0, math.inf)

    def serves(self, n: float) -> bool:
        lo, hi = self.served()
        if self.delivery is not None and self.delivery.mode == "literal":
            return float(n) == float(self.delivery.n)
        return lo <= n <= hi

    def cost_n_range(self) -> tuple[float, float]:
        """The n values the timing loop draws from (the literal n is ignored)."""
        d = self.delivery
        if d is not None and d.mode in ("table", "literal"):
            return (float(d.n_range[0]), float(d.n_range[1]))
        return WIDE

    def spec(self, stem: str | None = None) -> export.ExportSpec:
        d = self.delivery
        if d is None:
            d = lobes.Delivery(n_range=WIDE)
        elif d.mode == "closed-form" and d.n_range[1] > 1e6:
            d = lobes.Delivery(mode="closed-form", n_range=WIDE, form=d.form)
        return export.ExportSpec(stem or self.id.replace("/", "_").replace(":", "_")
                                 .replace("=", ""), (self.method,), d)

    def describe(self) -> str:
        d = self.delivery
        if d is None:
            return "n only"
        form = "" if d.form == "stable" else ", paper's monomial form"
        if d.mode == "literal":
            return f"literal n = {glsl_float(d.n)}{form}"
        if d.mode == "table":
            return f"table n = {d.n_range[0]:g}..{d.n_range[1]:g}{form}"
        return f"closed form{form}"


def modes_of(m: lobes.Method) -> tuple[str, ...]:
    """The coefficient deliveries a registry method supports (all, unless it says)."""
    return tuple(m.modes)


def delivery(m: lobes.Method, mode: str, *, form: str = "stable", n: float = LITERAL_N,
             table_range=WIDE) -> lobes.Delivery:
    if mode == "literal":
        return lobes.Delivery(mode="literal", n=float(n), form=form)
    if mode == "table":
        return lobes.Delivery(mode="table", n_range=tuple(table_range), form=form)
    return lobes.Delivery(mode="closed-form", n_range=FULL_RANGE, form=form)


def with_literal(v: Variant, n: float) -> Variant:
    """The same method and form with coefficients baked for n (ValueError if n < 1)."""
    if v.delivery is None:
        return v
    return Variant(v.method, lobes.Delivery(mode="literal", n=float(n), form=v.form))


def primary_variants() -> list[Variant]:
    """One variant per method that serves every n >= 1: closed form where needed."""
    out = []
    for m in lobes.METHODS:
        if not m.has_coefficients:
            out.append(Variant(m.name))
            continue
        modes = modes_of(m)
        if "closed-form" in modes:
            out.append(Variant(m.name, delivery(m, "closed-form")))
        elif "table" in modes:
            out.append(Variant(m.name, delivery(m, "table", table_range=FULL_RANGE)))
        else:
            out.append(Variant(m.name, delivery(m, "literal")))
    return out


def delivery_variants(table_range=WIDE, literal_n: float = LITERAL_N,
                      forms: bool = True) -> list[Variant]:
    """Every coefficient method x form x {literal, table, closed form}."""
    out = []
    for m in lobes.METHODS:
        if not m.has_coefficients:
            continue
        for form in (m.forms if forms else ("stable",)):
            for mode in lobes.MODES:
                if mode in modes_of(m):
                    out.append(Variant(m.name, delivery(m, mode, form=form, n=literal_n,
                                                        table_range=table_range)))
    return out
