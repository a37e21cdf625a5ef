"""The exporter: the committed brdfs/ set, reproducibility, safety of writes, CLI errors."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from brdfexplorer_export import outputs
from brdfexplorer_export import cli
from brdfexplorer_export.brdf import export
from brdfexplorer_export import lobes
from brdfexplorer_export.brdf.file import load_file

ROOT = Path(__file__).resolve().parents[1]
BRDFS = ROOT / "brdfs"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "brdfexplorer_export", *args],
                          capture_output=True, text=True, cwd=ROOT)


def test_committed_brdfs_are_what_the_exporter_writes():
    r = run_cli("export", "--check", "-o", str(BRDFS))
    assert r.returncode == 0, r.stdout + r.stderr


def test_export_regenerates_byte_for_byte(tmp_path):
    assert cli.main(["export", "-o", str(tmp_path)]) == 0
    names = sorted(os.listdir(tmp_path))
    assert names == sorted(s.filename for s in export.standard_specs())
    for name in names:
        assert (tmp_path / name).read_bytes() == (BRDFS / name).read_bytes(), name


def test_check_fails_on_a_stale_or_missing_file(tmp_path, capsys):
    cli.main(["export", "-o", str(tmp_path)])
    (tmp_path / "schlick.brdf").write_text((tmp_path / "schlick.brdf").read_text() + "\n# x\n")
    os.remove(tmp_path / "compare.brdf")
    assert cli.main(["export", "--check", "-o", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "schlick.brdf" in out and "compare.brdf" in out


def test_required_files_and_sliders():
    names = {p.name for p in BRDFS.iterdir()}
    for m in lobes.METHODS:
        assert f"{m.name}.brdf" in names and f"{m.name}_wide.brdf" in names
    gg = load_file(BRDFS / "paper_combined.brdf")
    n = gg.parameter("n")
    assert (n.kind, n.min, n.max) == ("float", 1.0, 256.0)
    assert load_file(BRDFS / "paper_combined_wide.brdf").parameter("n").max >= 1000
    for p in BRDFS.iterdir():
        bf = load_file(p)
        kinds = {q.name: (q.kind, q.default) for q in bf.parameters}
        assert kinds["divide_by_NdotL"] == ("bool", True)
        assert kinds["use_RdotV"][0] == "bool"
        assert kinds["diffuse_weight"] == ("float", 0.0)
        assert kinds["specular_weight"] == ("float", 1.0)
        assert kinds["specular_color"] == ("color", (1.0, 1.0, 1.0))
        header = "\n".join(bf.comments)
        assert header.startswith(export.GENERATOR_MARK)
        for word in ("method:", "coefficients:"):
            assert word in header
        assert "n range:" in header or "n: fixed at" in header
    compare = load_file(BRDFS / "compare.brdf")
    shows = [q.name for q in compare.parameters if q.name.startswith("show_")]
    assert len(shows) >= 6 and "show_paper_combined" in shows
    assert compare.parameter("error_channels").kind == "bool"
    assert load_file(BRDFS / "phong.brdf").parameter("use_RdotV").default is True


def test_refuses_to_overwrite_a_file_it_did_not_write(tmp_path, capsys):
    mine = tmp_path / "schlick.brdf"
    mine.write_text("analytic\n# my own work\n")
    assert cli.main(["export", "--method", "schlick", "-o", str(tmp_path)]) == 2
    assert "use --force" in capsys.readouterr().err
    assert mine.read_text() == "analytic\n# my own work\n"
    assert not (tmp_path / "paper_cubic.brdf").exists()
    assert cli.main(["export", "--method", "schlick", "-o", str(tmp_path), "--force"]) == 0
    assert outputs.written_by_brdfx(mine)


def test_custom_export_options(tmp_path):
    assert cli.main(["export", "--method", "paper_combined", "--coefficients", "literal",
                     "--n", "40", "-o", str(tmp_path)]) == 0
    bf = load_file(tmp_path / "paper_combined_literal_n40.brdf")
    assert "n" not in {p.name for p in bf.parameters}
    assert "n: fixed at 40.0" in bf.comments
    assert cli.main(["export", "--method", "schlick", "--n-range", "2", "500",
                     "--name", "mine", "-o", str(tmp_path)]) == 0
    n = load_file(tmp_path / "mine.brdf").parameter("n")
    assert (n.min, n.max, n.default) == (2.0, 500.0, 100.0)


@pytest.mark.parametrize("args,match", [
    (["export", "--method", "nope"], "unknown method 'nope'"),
    (["export", "--method", "schlick", "--n-range", "5", "2"], "bad n range"),
    (["export", "--method", "paper_cubic", "--n-range", "0.5", "2"], "outside [1, 100000]"),
    (["export", "--method", "paper_cubic", "--n-range", "1.5", "20"], "integer n bounds"),
    (["export", "--method", "paper_cubic", "--coefficients", "literal"], "fixed n"),
    (["export", "--coefficients", "table"], "need --method"),
    (["export", "--method", "schlick", "--form", "paper"], "no 'paper' form"),
    (["export", "-o", "/proc/definitely/not/writable"], "cannot"),
    (["coefficients", "0.5"], "outside [1, 100000]"),
])
def test_bad_options_one_line_exit_2(args, match):
    r = run_cli(*args)
    assert r.returncode == 2, r.stdout + r.stderr
    assert match in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 or "usage:" in r.stderr


def test_fitted_members_export_like_registry_methods(tmp_path):
    assert cli.main(["export", "--method", "fit_sq_d3_k3", "--coefficients", "literal",
                     "--n", "1000", "-o", str(tmp_path)]) == 0
    bf = load_file(tmp_path / "fit_sq_d3_k3_literal_n1000.brdf")
    assert "fit_sq_d3_k3" in bf.shader and "n: fixed at 1000.0" in bf.comments


def test_demo_writes_what_it_promises_and_its_summary_is_the_json(tmp_path):
    import json
    import re
    from brdfexplorer_export.analysis import claims as claims_mod
    from brdfexplorer_export.bench import report
    from brdfexplorer_export.views import figures
    out = tmp_path / "demo"
    r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", "demo", "-o", str(out)],
                       capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    promised = ([out / "brdfs" / s.filename for s in export.standard_specs()]
                + [out / "figures" / f"{n}.png" for n in figures.NAMES]
                + [out / "bench" / n for n in report.OUTPUTS]
                + [out / "paper_claims.txt", out / "paper_claims.json"]
                + [out / "scene" / "lit_object.png", out / "scene" / "lit_object.json"])
    missing = [str(p) for p in promised if not p.is_file() or p.stat().st_size == 0]
    assert not missing, missing
    lit = json.loads((out / "scene" / "lit_object.json").read_text())
    assert [r["n"] for r in lit["rows"]] == [25.0, 100.0, 256.0]
    chosen = lit["selection"]["winner"]
    for row in lit["rows"]:      # the paper's glow is seen; the scene's choice is not
        assert row["flip"]["paper_combined.brdf"]["p99"] > lit["selection"]["max_flip"]
        if chosen:
            assert row["flip"][f"{chosen} (chosen)"]["p99"] <= 2 * lit["selection"]["max_flip"]
    for s in export.standard_specs():          # the exported files are the committed ones
        assert (out / "brdfs" / s.filename).read_text() == (BRDFS / s.filename).read_text()
    claims = json.loads((out / "paper_claims.json").read_text())["claims"]
    held = re.search(r"paper's claims: (\d+) of (\d+) hold", r.stdout)
    assert held and (int(held[1]), int(held[2])) == (sum(c["holds"] for c in claims),
                                                       len(claims))
    for c in claims:       # each summary row prints the JSON's measured value
        row = next(ln for ln in r.stdout.splitlines() if ln.startswith(c["id"] + " "))
        assert claims_mod.format_value(c["measured_value"], c["unit"]) in row, row
    # the last words: the recommendation computed from the bench's JSON, then where the
    # pictures are; before them the per-GPU-target table (counted), equal to the JSON's,
    # and no llvmpipe timing table (that one is in timing.txt)
    from brdfexplorer_export.bench import charts, recommend
    bench = json.loads((out / "bench" / "timing.json").read_text())
    words, winners = recommend.recommend(bench, charts.measured_targets(bench))
    tail = r.stdout.strip().splitlines()
    assert tail[-1].startswith("Pictures:") and str(out / "bench" / "pareto.png") in tail[-1]
    assert tail[-1 - len(words):-1] == words and winners["llvmpipe"] in words[1]
    gpus = [t for t in bench["targets"] if t != "llvmpipe"]
    for e in bench["methods"]:
        rows = [ln for ln in tail if ln.startswith(e["id"] + " ")]
        assert len(rows) == (1 if gpus else 0), rows
        for t in gpus:
            c = e["costs"][t]
            assert f"{c['cycles']:g} / {c['vs_pow']:.2f}" in rows[0], (rows[0], t)
    assert "186.014264" in r.stdout            # a of the cubic at n = 25, from closed_forms
    # "x pow" has one meaning: pow (blinn_phong) is 1.00 in every table and the JSON
    pow_ = next(e for e in bench["methods"] if e["id"] == "blinn_phong")
    assert pow_["cost_vs_pow"] == pow_["file_cost_vs_pow"] == 1.0
    assert all(c["vs_pow"] == 1.0 for c in pow_["costs"].values())
    assert not [ln for ln in tail if ln.startswith("blinn_phong ") and "1.00" not in ln]
    # it says what it is doing from the start, and its elapsed time at the end
    assert r.stderr.splitlines()[0].endswith(f"brdfx demo: 6 steps into {out}")
    # the summary's "quick bench (..., N s)" is the step's own time, as its stage lines
    said = float(re.search(r"quick bench \(.*, (\d+) s\): ", r.stdout).group(1))
    stages = dict((m.group(2), float(m.group(1))) for m in re.finditer(
        r"\[\s*([\d.]+)s\] (step 6/6|brdfx demo: done)", r.stderr))
    assert abs(said - (stages["brdfx demo: done"] - stages["step 6/6"])) <= 1.5, said
    assert re.search(r"brdfx demo: done in \d+ s$", r.stderr.strip().splitlines()[-1])
