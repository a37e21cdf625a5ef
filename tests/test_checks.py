"""`brdfx check`: each check catches a file built to fail it; JSON schema; exit codes."""
import json

import numpy as np
import pytest

from brdfexplorer_export.analysis import checks
from brdfexplorer_export.cli import main
from viewhelpers import BAD, BRDFS




def report(path, backend, *params):
    """run_checks from Python: settings as (name, value text) pairs, no --param text."""
    return checks.run_checks(str(path), [tuple(p.split("=", 1)) for p in params], backend)


def by_check(rep):
    return {f["check"]: f for f in rep["findings"]}


def test_good_file_passes_everything(backend):
    rep = report(BAD / "good_lambert.brdf", backend)
    assert rep["passed"]
    f = by_check(rep)
    assert all(x["passed"] for x in rep["findings"]), rep
    assert set(f) >= {"load", "finite", "nonnegative", "reciprocity", "energy"}
    # the albedo of a constant k is k * pi, within the stated error estimate
    e = f["energy"]
    assert abs(e["worst_value"] - 0.3 * np.pi) <= max(e["error_estimate"], 1e-3)
    assert e["params"]["k"] == 0.3          # the worst setting: k at its slider max


@pytest.mark.parametrize("name, check, level", [
    ("negative.brdf", "nonnegative", "error"),
    ("inf_at_max.brdf", "finite", "error"),
    ("too_bright.brdf", "energy", "error"),
    ("nonreciprocal.brdf", "reciprocity", "warning"),
    ("syntax_error.brdf", "load", "error"),
])
def test_each_check_catches_its_bad_file(backend, name, check, level):
    rep = report(BAD / name, backend)
    f = by_check(rep)[check]
    assert not f["passed"] and f["level"] == level
    assert rep["passed"] == (level != "error")
    if check == "finite":
        assert f["params"]["k"] == 1.0 and f["setting"] == "k=max"
        assert "L" in f and "V" in f
    if check == "nonnegative":
        assert f["worst_value"] < 0 and f["params"]["offset"] == 1.0
        assert set(f["L"]) == {"theta", "phi"}
    if check == "energy":
        assert f["worst_value"] > 1.5 and f["params"]["albedo_over_pi"] == 1.0
    if check == "reciprocity":
        assert f["worst_value"] > 0.1 and f["f_LV"] != f["f_VL"]
    if check == "load":
        assert "syntax_error.brdf:" in f["worst_value"]


def test_param_pins_a_value(backend):
    rep = report(BAD / "inf_at_max.brdf", backend, "k=0.5")
    assert by_check(rep)["finite"]["passed"]


def test_generated_files_get_fidelity_and_accuracy(backend):
    rep = report(BRDFS / "paper_combined.brdf", backend)
    f = by_check(rep)
    assert f["fidelity"]["passed"], f["fidelity"]
    acc = f["accuracy"]
    assert acc["level"] == "warning"
    assert 0.005 < acc["max_rel_error_epicenter"] < 0.008     # the cubic's 0.69 %
    assert acc["max_abs_error"] > 0.05                         # the fat tail of g
    assert not f["reciprocity"]["passed"]       # divide_by_NdotL on by default


def test_cli_json_schema_and_exit_codes(capsys, backend):
    rc = main(["check", str(BAD / "good_lambert.brdf"), "--json", "--backend", backend])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0 and data["passed"] is True
    for f in data["findings"]:
        assert {"check", "passed", "worst_value", "params", "level"} <= set(f)
    rc = main(["check", str(BAD / "too_bright.brdf"), "--backend", backend])
    out = capsys.readouterr().out
    assert rc == 1 and "FAIL energy" in out and "albedo_over_pi=1" in out
    rc = main(["check", str(BAD / "nonreciprocal.brdf"), "--backend", backend])
    assert rc == 0 and "WARN reciprocity" in capsys.readouterr().out
    rc = main(["check", str(BAD / "nonreciprocal.brdf"), "--strict", "--backend", backend])
    assert rc == 1
    capsys.readouterr()


@pytest.mark.parametrize("argv", [["check", "NOFILE.brdf"],
                                  ["check", str(BAD / "good_lambert.brdf"), "--param", "zz=1"]])
def test_cli_input_errors_exit_2(capsys, backend, argv):
    rc = main(argv + ["--backend", backend])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and err.startswith("brdfx: error:")


def test_albedo_quadrature_integrates_cosine():
    local, w = checks.albedo_quadrature(96, 64)
    assert np.isclose(w.sum(), 4 * np.pi, rtol=1e-3)       # the whole sphere
    R = checks.rotation_to([0.3, -0.2, 0.9])
    V = local @ R.T
    assert np.isclose(np.sum(w * np.maximum(V[:, 2], 0)), np.pi, rtol=2e-3)


def test_lobe_mode_is_picked_from_the_header(capsys, backend):
    lobe = str(BRDFS / "octave_power.brdf")
    rep = checks.run_checks(lobe, [], backend)
    assert rep["mode"] == "lobe" and "octave_power" in rep["mode_reason"]
    assert "energy" in rep["skipped"] and "energy" not in by_check(rep)
    assert rep["passed"]
    # forced whole-BRDF mode: the unnormalised lobe fails conservation, as it should
    forced = checks.run_checks(lobe, [], backend, mode="brdf", only=["energy"])
    assert forced["mode"] == "brdf" and [f["check"] for f in forced["findings"]] == \
        ["load", "energy"]
    assert not forced["passed"] and by_check(forced)["energy"]["worst_value"] > 1.0
    assert main(["check", lobe, "--backend", backend]) == 0
    assert "SKIP energy: lobe mode" in capsys.readouterr().out
    # a file without the project's header is a whole BRDF
    assert checks.run_checks(str(BAD / "too_bright.brdf"), [], backend)["mode"] == "brdf"


def test_only_and_skip(capsys, backend):
    rep = checks.run_checks(str(BAD / "negative.brdf"), [], backend, skip=["nonnegative"])
    assert "nonnegative" not in by_check(rep) and rep["passed"]
    rep = checks.run_checks(str(BAD / "negative.brdf"), [], backend,
                            only=["finite,reciprocity"])
    assert set(by_check(rep)) == {"load", "finite", "reciprocity"}
    assert main(["check", str(BAD / "negative.brdf"), "--only", "energy",
                 "--backend", backend]) == 0
    assert main(["check", str(BAD / "negative.brdf"), "--only", "nosuch"]) == 2
    assert "unknown check 'nosuch'" in capsys.readouterr().err


def test_one_verdict_with_strict(capsys, backend):
    path = str(BAD / "nonreciprocal.brdf")
    for strict in (False, True):
        rc = main(["check", path, "--json", "--backend", backend]
                  + (["--strict"] if strict else []))
        data = json.loads(capsys.readouterr().out)
        assert data["passed"] is (not strict) and rc == (1 if strict else 0)
        assert data["strict"] is strict


def test_small_errors_keep_their_digits(backend):
    rep = checks.run_checks(str(BRDFS / "octave_power.brdf"), [], backend,
                            only=["accuracy"])
    msg = by_check(rep)["accuracy"]["message"]
    rel = by_check(rep)["accuracy"]["max_rel_error_epicenter"]
    assert 0 < rel < 1e-5 and "0.000 %" not in msg
    assert f"{100 * rel:.3g} %" in msg
