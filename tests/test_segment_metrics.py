"""The sweep's error measures of many n at once equal metrics() of each n alone."""
import math

import numpy as np
import pytest

from brdfexplorer_export import lobes
from brdfexplorer_export.analysis import accuracy as A


@pytest.mark.parametrize("trial", range(12))
def test_segment_metrics_equal_metrics_per_n(trial):
    rng = np.random.default_rng(trial)
    ns = sorted(rng.uniform(1, 3000, size=rng.integers(1, 10)))
    grids = [A.c_grid(n, quick=bool(trial % 2)) for n in ns]
    c = np.concatenate(grids)
    nn = np.concatenate([np.full(g.size, n) for g, n in zip(grids, ns)])
    exact = lobes.reference_exact(c, nn)
    f = exact * (1 + rng.normal(0, 1e-3, c.size)) + rng.normal(0, 1e-4, c.size)
    if trial % 3 == 0:
        f[rng.integers(0, c.size, 3)] = np.nan
    if trial % 4 == 0:
        f[rng.integers(0, c.size, 3)] = -0.5
    rows = A.segment_metrics(c, f, exact, [g.size for g in grids])
    pos = 0
    for g, row in zip(grids, rows):
        one = A.metrics(c[pos:pos + g.size], f[pos:pos + g.size], exact[pos:pos + g.size])
        pos += g.size
        assert list(row) == list(one)
        for k, v in one.items():
            if k == "rms" and math.isfinite(v):
                assert row[k] == pytest.approx(v, rel=1e-12, abs=1e-300)
            else:
                assert row[k] == v, k


def test_c_grids_are_shared_and_read_only():
    g = A.c_grid(37.0)
    assert A.c_grid(37) is g and not g.flags.writeable
    with pytest.raises(ValueError):
        g[0] = 1.0


def test_sweeps_of_every_evaluator_go_through_the_cache(tmp_path, monkeypatch):
    """NumpyLobe and ReferenceLobe rows are cached and a hit equals the miss."""
    from brdfexplorer_export import cache
    from brdfexplorer_export.analysis.variants import Variant
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))
    v = Variant("schlick")
    for ev, precision in ((A.NumpyLobe(), "float64"), (A.ReferenceLobe(), "float64")):
        miss = A.sweep(ev, v, [4.0, 100.0], precision, quick=True)
        monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))
        hit = A.sweep(ev, v, [4.0, 100.0], precision, quick=True)
        assert hit == miss and cache.store().hits == 1
