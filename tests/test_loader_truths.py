"""What the loader refuses at load, with the file's line and column: parameter names
BRDF Explorer's templates declare or GLSL reserves, numbers C++ would not read whole,
impossible slider ranges; a default outside its range loads with one warning; errors
without a place in a file carry no `<input>:` prefix."""
from __future__ import annotations

import warnings

import pytest

from brdfexplorer_export import BrdfxError, loads
from brdfexplorer_export.brdf.file import OutOfRangeDefault, loads_file
from brdfexplorer_export.cli import main


def text(param_line, body="return vec3(1.0);"):
    return ("analytic\n::begin parameters\n" + param_line + "\n::end parameters\n"
            "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { "
            + body + " }\n::end shader\n")


@pytest.mark.parametrize("name", ["return", "if", "vec3", "main", "incidentTheta",
                                  "gamma", "normalize", "gl_Foo", "a__b"])
def test_reserved_and_template_names_are_refused_at_load(name):
    with pytest.raises(BrdfxError, match="reserved in GLSL|templates declare") as e:
        loads_file(text(f"float {name} 0 1 0.5"), "r.brdf")
    assert (e.value.file, e.value.line, e.value.column) == ("r.brdf", 3, 7)


@pytest.mark.parametrize("field", ["1_0", "0x10", "1.0f", "1e5_0", "1..0"])
def test_numbers_cpp_would_not_read_whole_are_syntax_errors(field):
    with pytest.raises(BrdfxError, match="syntax error") as e:
        loads_file(text(f"float n 0 {field} 0"), "n.brdf")
    assert (e.value.line, e.value.column) == (3, 11)


def test_glsl_digit_separators_are_syntax_errors_in_the_shader():
    with pytest.raises(BrdfxError, match="syntax error: invalid number '1_0'") as e:
        loads(text("float n 0 1 0.5", "return vec3(1_0);"), "s.brdf")
    assert e.value.line == 6


def test_inverted_range_is_refused_and_out_of_range_default_warns_once(capsys):
    with pytest.raises(BrdfxError, match="minimum 10 is above maximum 1") as e:
        loads_file(text("float n 10 1 5"), "i.brdf")
    assert (e.value.line, e.value.column) == (3, 9)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        for _ in range(3):
            bf = loads_file(text("float n 0 1 5"), "d.brdf")
    assert [str(w.message) for w in seen if w.category is OutOfRangeDefault] == [
        "d.brdf:3:13: float n: default 5 is outside [0, 1]; BRDF Explorer's slider "
        "clamps it"]
    assert bf.parameters[0].default == 5.0


def test_errors_without_a_file_have_no_input_prefix(tmp_path, capsys):
    f = tmp_path / "ok.brdf"
    f.write_text(text("float n 0 1 0.5"))
    assert main(["eval", str(f), "--samples", "hemisphere:0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("brdfx: error: --samples") and "<input>" not in err
    brdf = loads(text("float n 0 1 0.5"), "x.brdf")
    with pytest.raises(BrdfxError) as e:
        brdf.evaluate([[0, 0, 1]], [[0, 0]])
    assert str(e.value).startswith("x.brdf: ")
