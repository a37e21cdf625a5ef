"""Error measurements of the exported files' lobes, shared by the claims and figures.

Every float32 number is measured by evaluating the .brdf file itself at N.H = c with
the parameters under which a generated file returns exactly vec3(lobe) (no diffuse,
divide_by_NdotL off; references.lobe_params); every float64 number comes from the
registry's reference (lobes.METHODS) and the exact target max(c, 0)^n. Relative error
is always |approx - cos^n| / cos^n (relative to the exact value).

Grids (stated in every claim's definition):
- n: every integer 1 .. 256 (the coefficient tables' entries, so the file's
  coefficients are the float32-rounded exact ones);
- epicenter: c = 1 - t (1 - q), t uniform on [0, 1] in EPI_POINTS points (c = q to 1);
- tail bands: c uniform over the band in BAND_POINTS points, endpoints included (the
  supremum over the open band is reached at an endpoint by continuity); the band is
  lo < cos^n < hi ("exact" reading) or lo < g(c) < hi ("approx" reading, c from the
  closed-form inverse c = a y / (1 + b y) of g = c / (a - b c)).
"""
from __future__ import annotations

import functools
import hashlib
import os
from dataclasses import dataclass, field

import numpy as np

from ..brdf import export
from ..lobes import closed_forms
from .. import lobes
from . import references
from ..backends import open_brdf, open_program
from ..brdf.file import load_file, loads_file, read_bytes
from ..errors import BrdfxError

EPI_POINTS = 2049
BAND_POINTS = 513
N_GRID = np.arange(1, 257, dtype=np.float64)
BANDS = {"042_050": (0.42, 0.50), "037_042": (0.37, 0.42), "027_037": (0.27, 0.37)}
READINGS = ("exact", "approx")
REPO_BRDFS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                          "brdfs")


# ---------------------------------------------------------------- the files

@dataclass
class Source:
    """Where the exported files come from: a folder, or rendered by the exporter."""
    folder: str | None
    backend: str
    _cache: dict = field(default_factory=dict)

    def identity(self):
        """What results drawn from these files depend on besides the code (which the
        result cache's keys hold): the files' text; None (never cached) for the GL
        backend, whose float32 belongs to a driver."""
        if self.backend != "numpy":
            return None
        if not self.folder:
            return "rendered by the exporter"
        h = hashlib.sha256()
        for name in sorted(f for f in os.listdir(self.folder) if f.endswith(".brdf")):
            h.update(name.encode() + b"\0" + read_bytes(os.path.join(self.folder, name))
                     + b"\0")
        return h.hexdigest()

    def describe(self) -> str:
        if self.folder:
            return self.folder
        return "rendered in memory by the exporter (no brdfs/ folder found)"

    def file(self, stem: str):
        """(BrdfFile, program) of <stem>.brdf; the file must name the method `stem`."""
        if stem in self._cache:
            return self._cache[stem]
        if self.folder:
            path = os.path.join(self.folder, stem + ".brdf")
            bf = load_file(path)
            prog = open_program(path, self.backend)
        else:
            spec = next((s for s in export.standard_specs() if s.stem == stem), None)
            if spec is None:
                raise BrdfxError(f"no standard export named {stem!r}")
            bf = loads_file(export.render(spec), f"<{stem}.brdf>")
            prog = open_brdf(bf, backend=self.backend)
        fm = references.file_method(bf)
        if fm is None or fm.compare or fm.methods[0].name != stem:
            raise BrdfxError(f"does not say it implements method {stem!r} (its header "
                             "comment '# method: ...')", bf.path)
        self._cache[stem] = (bf, prog)
        return bf, prog


def source(folder: str | None = None, backend: str = "numpy") -> Source:
    if folder is None and os.path.isdir(REPO_BRDFS):
        folder = REPO_BRDFS
    elif folder is None and os.path.isdir("brdfs") and any(
            f.endswith(".brdf") for f in os.listdir("brdfs")):
        # an installed package has no repository beside it: the folder of the same
        # name here (the repository's root, where README's commands run)
        folder = os.path.abspath("brdfs")
    if folder is not None and not os.path.isdir(folder):
        raise BrdfxError("not a folder", folder)
    return Source(folder, backend)


# ---------------------------------------------------------------- grids

def epicenter_c(n: float, points: int = EPI_POINTS) -> np.ndarray:
    q, s = closed_forms.half_point(n)
    t = np.linspace(0.0, 1.0, points)
    return 1.0 - t * s


def band_c(n: float, lo: float, hi: float, reading: str,
           points: int = BAND_POINTS) -> np.ndarray:
    if reading == "exact":
        c0, c1 = lo ** (1.0 / n), hi ** (1.0 / n)
    elif reading == "approx":
        a, b = closed_forms.rational_coefficients(n)
        c0, c1 = a * lo / (1.0 + b * lo), a * hi / (1.0 + b * hi)
    else:
        raise ValueError(reading)
    return np.linspace(c0, c1, points)


def rel_error(approx, c, n):
    exact = lobes.reference_exact(c, n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.abs(np.asarray(approx, dtype=np.float64) - exact) / exact


# ---------------------------------------------------------------- sweeps

@dataclass
class Sweep:
    """Per n: the max relative and absolute error, float32 file and float64 reference."""
    method: str
    ns: np.ndarray
    rel32: np.ndarray
    rel64: np.ndarray
    abs32: np.ndarray
    abs64: np.ndarray
    c_at32: np.ndarray     # where the float32 relative maximum was found


def _cached(fn):
    store = {}

    @functools.wraps(fn)
    def wrapper(src: Source, *args):
        key = (fn.__name__, src.folder, src.backend, id(src) if not src.folder else 0, args)
        if key not in store:
            store[key] = fn(src, *args)
        return store[key]
    wrapper.cache = store
    return wrapper


@_cached
def epicenter_sweep(src: Source, stem: str) -> Sweep:
    """Max errors of method `stem` against cos^n over the epicenter c in [q, 1]."""
    bf, prog = src.file(stem)
    m = lobes.get(stem)
    k = len(N_GRID)
    out = {name: np.zeros(k) for name in ("rel32", "rel64", "abs32", "abs64", "c_at32")}
    for i, n in enumerate(N_GRID):
        c = epicenter_c(n)
        v32, seen = references.file_lobe(prog, bf, c, n)
        r32 = rel_error(v32, seen, n)
        j = int(np.nanargmax(r32))
        out["rel32"][i], out["c_at32"][i] = r32[j], seen[j]
        out["abs32"][i] = np.nanmax(np.abs(v32 - lobes.reference_exact(seen, n)))
        v64 = m.reference(c, n)
        out["rel64"][i] = np.nanmax(rel_error(v64, c, n))
        out["abs64"][i] = np.nanmax(np.abs(v64 - lobes.reference_exact(c, n)))
    return Sweep(stem, N_GRID.copy(), **out)


@_cached
def band_sweep(src: Source, stem: str = "paper_rational"):
    """{(band, reading): Sweep} of the tail g's max relative error inside each band."""
    bf, prog = src.file(stem)
    m = lobes.get(stem)
    keys = [(b, r) for b in BANDS for r in READINGS]
    k = len(N_GRID)
    res = {key: {name: np.zeros(k) for name in ("rel32", "rel64", "abs32", "abs64",
                                                "c_at32")} for key in keys}
    for i, n in enumerate(N_GRID):
        cs = [band_c(n, *BANDS[b], r) for b, r in keys]
        allc = np.concatenate(cs)
        v32, seen = references.file_lobe(prog, bf, allc, n)
        start = 0
        for key, c in zip(keys, cs):
            sl = slice(start, start + len(c))
            start += len(c)
            r32 = rel_error(v32[sl], seen[sl], n)
            j = int(np.nanargmax(r32))
            d = res[key]
            d["rel32"][i], d["c_at32"][i] = r32[j], seen[sl][j]
            d["abs32"][i] = np.nanmax(np.abs(v32[sl] - lobes.reference_exact(seen[sl], n)))
            v64 = m.reference(c, n)
            d["rel64"][i] = np.nanmax(rel_error(v64, c, n))
            d["abs64"][i] = np.nanmax(np.abs(v64 - lobes.reference_exact(c, n)))
    return {key: Sweep(stem, N_GRID.copy(), **d) for key, d in res.items()}


def largest_n_holding(ns, values, bound) -> float | None:
    """The largest n such that the bound holds for every grid n up to it (None: n=1 fails)."""
    bad = np.nonzero(~(np.asarray(values) <= bound))[0]
    if len(bad) == 0:
        return float(ns[-1])
    if bad[0] == 0:
        return None
    return float(ns[bad[0] - 1])


def lobe_curve(src: Source, stem: str, n: float, c):
    """(float32 file value, float64 reference) of method `stem` at c, for figures."""
    bf, prog = src.file(stem)
    v32, _ = references.file_lobe(prog, bf, c, n)
    return v32.astype(np.float64), lobes.get(stem).reference(np.asarray(c), n)
