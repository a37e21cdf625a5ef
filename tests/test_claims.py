"""`brdfx paper`: the claims JSON schema, and its numbers against a direct computation."""
import json

import numpy as np
import pytest

from brdfexplorer_export.analysis import claims
from brdfexplorer_export.lobes import closed_forms
from brdfexplorer_export.analysis import measure
from brdfexplorer_export.cli import main
from viewhelpers import BRDFS

IDS = ["cubic_max_rel_error_n1_256", "schlick_ratio"] + [
    f"tail_band_{b}_{r}" for b in ("042_050", "037_042", "027_037")
    for r in ("exact", "approx")]
SCENE_IDS = ["gg_lit_view_flip_n25", "gg_furnace_energy_n100"]




@pytest.fixture(scope="module")
def rows(backend):
    return {r["id"]: r for r in claims.compute(measure.source(str(BRDFS), backend),
                                               scene=False)}


def test_schema(rows):
    assert list(rows) == IDS
    for r in rows.values():
        for key, kind in (("id", str), ("claim", str), ("unit", str), ("definition", str),
                          ("holds", bool), ("holds_float64", bool)):
            assert isinstance(r[key], kind), key
        for key in ("paper_value", "measured_value", "measured_float64"):
            assert isinstance(r[key], float) and np.isfinite(r[key]), key
        assert r["comparison"] in ("<=", "<", ">")
        assert "relative to" in r["definition"] and "n = every integer 1 .. 256" in r["definition"]
    assert {rows[i]["reading"] for i in IDS[2:]} == {"exact", "approx"}


def _direct_cubic_max():
    worst = 0.0
    for n in range(1, 257):
        q, s = closed_forms.half_point(float(n))
        c = 1.0 - np.linspace(0, 1, measure.EPI_POINTS) * s
        e = c ** n
        worst = max(worst, np.max(np.abs(closed_forms.cubic_t(c, float(n)) - e) / e))
    return 100 * worst


def test_cubic_numbers_match_a_direct_computation(rows):
    r = rows["cubic_max_rel_error_n1_256"]
    assert r["measured_float64"] == pytest.approx(_direct_cubic_max(), rel=1e-9)
    # float32 through the file agrees to float32 accuracy of c near 1
    assert r["measured_value"] == pytest.approx(r["measured_float64"], rel=1e-2)
    assert r["paper_value"] == 0.67 and r["at_n"] == 256
    assert r["holds"] == (r["measured_value"] <= 0.67)


def test_schlick_ratio_matches(rows):
    r = rows["schlick_ratio"]
    n = 256.0
    q, s = closed_forms.half_point(n)
    c = 1.0 - np.linspace(0, 1, measure.EPI_POINTS) * s
    sch = np.max(np.abs(closed_forms.schlick(c, n) - c ** n) / c ** n)
    cub = np.max(np.abs(closed_forms.cubic_t(c, n) - c ** n) / c ** n)
    # both maxima are reached at n = 256
    assert r["measured_float64"] == pytest.approx(sch / cub, rel=1e-9)
    assert r["holds"] == (r["measured_value"] > 17)


@pytest.mark.parametrize("band, lo, hi, bound", [("042_050", 0.42, 0.5, 1.0),
                                                 ("037_042", 0.37, 0.42, 3.0),
                                                 ("027_037", 0.27, 0.37, 10.0)])
def test_tail_bands_match_a_direct_computation(rows, band, lo, hi, bound):
    n = 25.0
    for reading in ("exact", "approx"):
        r = rows[f"tail_band_{band}_{reading}"]
        assert r["paper_value"] == bound
        if reading == "exact":
            c = np.linspace(lo ** (1 / n), hi ** (1 / n), 20001)
        else:   # invert g(c) = y: c = a y / (1 + b y)
            a, b = closed_forms.rational_coefficients(n)
            c = np.linspace(a * lo / (1 + b * lo), a * hi / (1 + b * hi), 20001)
        g = closed_forms.rational_tail(c, n)
        direct = 100 * np.max(np.abs(g - c ** n) / c ** n)
        assert r["at_n25_float64"] == pytest.approx(direct, rel=1e-6)
        assert r["at_n25"] == pytest.approx(direct, rel=1e-3)
        assert r["holds"] == (r["measured_value"] < bound)


def test_cli_table_and_json(capsys, backend):
    assert main(["paper", "--backend", backend, "--brdfs", str(BRDFS)]) == 0
    out = capsys.readouterr().out
    for i in IDS + SCENE_IDS:
        assert i in out
    assert main(["paper", "--json", "--backend", backend, "--brdfs", str(BRDFS)]) == 0
    data = json.loads(capsys.readouterr().out)["claims"]
    assert [d["id"] for d in data] == IDS + SCENE_IDS
    rc = main(["paper", "--brdfs", "/nonexistent", "--backend", backend])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1


def test_the_lit_view_claims_judge_the_scene(gl_context):
    """gg's tail reflects about twice pow's light at n = 100 (the furnace, against an
    independent quadrature in tests/test_scene.py) and its lit image differs from
    pow's far beyond the noise floor: neither claim holds, and the rows say why."""
    rows = {r["id"]: r for r in claims.scene_rows(measure.source(str(BRDFS), "numpy"))}
    assert list(rows) == SCENE_IDS
    flip, energy = rows["gg_lit_view_flip_n25"], rows["gg_furnace_energy_n100"]
    assert flip["measured_value"] > 5 * flip["noise_floor"] > 0 and not flip["holds"]
    assert flip["paper_value"] == flip["noise_floor"] and "FLIP" in flip["definition"]
    r = energy["ratios"]
    assert 1.3 < r["25"] < r["100"] < r["256"] and 1.9 < r["100"] < 2.1
    assert not energy["holds"] and energy["measured_value"] == r["100"]
