"""Outputs that could not be written within stated limits are refused up front, naming
the limit and the option that changes it: a coefficient table brdfx's own loader could
not read back, a page over --max-page-mb, more samples than --max-samples, arrays
beyond the evaluator's limit; printed indentation stays bounded. Work is bounded by
CPU time (time.process_time), never a clock."""
from __future__ import annotations

import os
import time

import pytest

from brdfexplorer_export import BrdfxError, loads
from brdfexplorer_export.cli import main
from brdfexplorer_export.glsl.emit import glsles
from brdfexplorer_export.glsl.emit.base import MAX_INDENT
from brdfexplorer_export.glsl.resolve import MAX_ARRAY_ELEMENTS

from test_work_budget import nested_loops, text

BLINN = os.path.join(os.path.dirname(__file__), "..", "brdfs", "blinn_phong.brdf")


def test_a_table_the_loader_cannot_read_back_is_refused_before_it_is_built(tmp_path,
                                                                            capsys):
    t = time.process_time()
    assert main(["export", "--method", "paper_combined", "--n-range", "1", "1e5",
                 "-o", str(tmp_path)]) == 2
    assert time.process_time() - t < 30   # CPU incl. imports; building took 261 s
    err = capsys.readouterr().err
    assert "400000" in err and "--n-range" in err and len(err.splitlines()) == 1
    assert os.listdir(tmp_path) == []


def test_a_table_that_fits_the_loader_loads_back(tmp_path, capsys):
    assert main(["export", "--method", "paper_combined", "--n-range", "1", "5000",
                 "-o", str(tmp_path)]) == 0
    (path,) = [os.path.join(tmp_path, f) for f in os.listdir(tmp_path)]
    from brdfexplorer_export import load
    assert load(path).parameters


def test_huge_arrays_are_refused_at_load_with_their_place():
    with pytest.raises(BrdfxError, match=f"more than {MAX_ARRAY_ELEMENTS} elements") as e:
        loads(text("return vec3(a[0] + n);", "float a[100000000];\n"), "a.brdf")
    assert (e.value.file, e.value.line, e.value.column) == ("a.brdf", 6, 7)
    with pytest.raises(BrdfxError, match="elements in all"):   # many arrays count too
        loads(text("return vec3(n);", "float a[100000], b[100000];\n"))


def test_printed_indentation_is_bounded():
    es = glsles.emit(loads(nested_loops(3000)))
    source = es.source
    lines = [ln for ln in source.splitlines() if ln.strip()]
    widest = max(len(ln) - len(ln.lstrip()) for ln in lines)
    assert widest <= 4 * (MAX_INDENT + 2)
    quarter = len(glsles.emit(loads(nested_loops(750))).source)
    assert len(source) < 4.2 * quarter        # linear in depth (was 253 MB as a page)


def test_a_page_over_the_limit_is_refused(tmp_path, capsys):
    out = tmp_path / "v.html"
    assert main(["view", BLINN, "--html", str(out), "--max-page-mb", "0.01"]) == 2
    err = capsys.readouterr().err
    assert "--max-page-mb" in err and not out.exists()
    assert main(["view", BLINN, "--html", str(out)]) == 0 and out.exists()


def test_a_sample_count_over_the_limit_is_refused_up_front(capsys):
    t = time.process_time()
    assert main(["eval", BLINN, "--samples", "hemisphere:10000000"]) == 2
    assert time.process_time() - t < 5
    err = capsys.readouterr().err
    assert "--max-samples" in err and "1000000" in err
    assert main(["eval", BLINN, "--samples", "hemisphere:20", "--max-samples", "10"]) == 2
    assert main(["eval", BLINN, "--samples", "hemisphere:20", "--max-samples", "20"]) == 0
