"""One reading of --target (bench/targets.py) for bench, select, export --auto, fit and
isa: one default rule, one meaning of `all`, argparse's list, one --regime default."""
import pytest

from brdfexplorer_export import cli
from brdfexplorer_export.backends import isa
from brdfexplorer_export.bench import targets
from brdfexplorer_export.errors import BrdfxError


@pytest.fixture
def only_amd(monkeypatch):
    """AMD targets countable here, NVIDIA's not (a stated reason)."""
    avail = {t: None if t.startswith("gfx") else "NVRTC not installed" for t in isa.TARGETS}
    monkeypatch.setattr(isa, "available_targets", lambda: dict(avail))
    return [t for t in isa.TARGETS if t.startswith("gfx")]


@pytest.fixture
def none_available(monkeypatch):
    monkeypatch.setattr(isa, "available_targets",
                        lambda: {t: "no compiler" for t in isa.TARGETS})


def test_default_is_every_available_gpu_target(only_amd):
    got = targets.parse(None)
    assert got.names == tuple(only_amd) and got.timed == () and got.note is None
    assert got.counted == got.gpu == tuple(only_amd)


def test_all_is_llvmpipe_and_every_available_gpu_target(only_amd):
    assert targets.parse(["all"]).names == ("llvmpipe", *only_amd)
    # the order asked, no repeats
    assert targets.parse(["gfx900", "all", "gfx900"]).names == ("llvmpipe", *only_amd)
    assert targets.parse(["opcount", "llvmpipe"]).names == ("opcount", "llvmpipe")


def test_no_gpu_compiler_falls_back_to_llvmpipe_with_a_note(none_available):
    got = targets.parse(None)
    assert got.names == ("llvmpipe",) and "no compiler" in got.note
    # a command that only counts (isa) has nothing to fall back on
    with pytest.raises(BrdfxError, match="no GPU compiler target"):
        targets.parse(None, allowed=targets.GPU + (targets.ALL,))


def test_unknown_unavailable_and_two_timed_targets_are_errors(only_amd):
    with pytest.raises(BrdfxError, match="unknown target"):
        targets.parse(["nope"])
    with pytest.raises(BrdfxError, match="not available"):
        targets.parse(["sm_90"])
    with pytest.raises(BrdfxError, match="one timed target"):
        targets.parse(["llvmpipe", "numpy"], one_timed=True)
    with pytest.raises(BrdfxError, match="unknown target"):
        targets.parse(["llvmpipe"], allowed=targets.GPU)


def test_bench_always_has_its_timed_target(only_amd):
    got = targets.parse(None, one_timed=True, default_timed="llvmpipe")
    assert got.timed == ("llvmpipe",) and got.counted == tuple(only_amd)
    assert targets.parse(["numpy"], default_timed="llvmpipe").names == ("numpy",)


@pytest.mark.parametrize("command", [["bench"], ["select"], ["export", "--auto"],
                                     ["fit", "--n", "10"], ["isa", "--method", "schlick"]])
def test_every_command_checks_target_names_with_argparse(command, capsys):
    assert cli.main(command + ["--target", "bogus"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("brdfx: error: argument --target: invalid choice: 'bogus'")
    assert err.count("\n") == 1


@pytest.mark.parametrize("command", ["bench", "select", "export", "fit"])
def test_one_regime_default_and_the_list_in_help(command, capsys):
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--regime {issue,trans}" in text and "trans (bound by" in text
    assert "(choices: llvmpipe, gpu, numpy, opcount, gfx1100" in text
    sub = cli.build_parser().parse_args(
        [command] + (["--n", "10"] if command == "fit" else []))
    assert sub.regime == targets.REGIME_DEFAULT == "trans"
