"""Careless input at the command line: one line, the right exit status, no warnings."""
import os
import signal
import subprocess
import sys
import time

import pytest

from brdfexplorer_export.cli import main

BRDFS = os.path.join(os.path.dirname(__file__), "..", "brdfs")
BLINN = os.path.join(BRDFS, "blinn_phong.brdf")


def run(*argv):
    return subprocess.run([sys.executable, "-m", "brdfexplorer_export", *argv],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("argv, match", [
    (["eval", BLINN, "--param", "n=nan"], "not finite"),
    (["eval", BLINN, "--param", "n=inf"], "not finite"),
    (["eval", BLINN, "--param", "use_RdotV=2"], "check box"),
    (["eval", BLINN, "--theta-in", "nan"], "not a finite number"),
    (["sphere", BLINN, "--exposure", "nan"], "not a finite number"),
    (["sphere", BLINN, "--gamma", "0"], "outside [0.1, 10]"),
    (["sphere", BLINN, "--size", "3"], "--size"),
    (["eval", BLINN, "--samples", "hemisphere:0"], "--samples"),
    (["eval", "--json", BLINN], "is a .brdf file"),
    (["polar", BLINN, "--param", "nosuch=1"], "no file has a parameter"),
])
def test_bad_values_are_one_line_exit_2(tmp_path, capsys, argv, match):
    argv = argv + (["-o", str(tmp_path / "x.png")] if argv[0] == "sphere" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1, err
    assert not os.listdir(tmp_path)


def test_param_outside_the_slider_warns_once_and_proceeds(capsys):
    assert main(["eval", BLINN, "--param", "n=5000", "--samples", "hemisphere:4"]) == 0
    cap = capsys.readouterr()
    warnings = [ln for ln in cap.err.splitlines() if "warning" in ln]
    assert len(warnings) == 1 and "1 .. 256" in warnings[0], cap.err
    assert "nan" not in cap.out.lower()


def test_check_with_a_negative_exponent_prints_no_numpy_warning():
    r = run("check", BLINN, "--param", "n=-5")
    assert r.returncode in (0, 1), r.stderr
    assert "RuntimeWarning" not in r.stderr and "Warning:" not in r.stderr, r.stderr


@pytest.mark.parametrize("delay", [0.3, 1.0, 3.0])
def test_ctrl_c_exits_130_with_one_line(tmp_path, delay):
    p = subprocess.Popen([sys.executable, "-m", "brdfexplorer_export", "demo", "-o",
                          str(tmp_path / "out")], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, (p.returncode, err[-2000:])
    assert err.strip().splitlines()[-1] == "brdfx: interrupted"
    assert "Traceback" not in err, err
    leftovers = [f for _, _, fs in os.walk(tmp_path) for f in fs if f.startswith(".brdfx-")]
    assert not leftovers, leftovers


def test_an_interrupt_during_the_imports_waits_for_them():
    """Ctrl-C while the command's modules load is raised when they have loaded, as the
    KeyboardInterrupt it is (inside an extension's import it became an ImportError)."""
    from brdfexplorer_export.cli import process
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    reached = []
    try:
        with process.guarded():
            with pytest.raises(KeyboardInterrupt):
                with process.deferred():
                    os.kill(os.getpid(), signal.SIGINT)
                    reached.append(sum(range(1000)))   # the handler has run by now
            # one interrupt per run: a second is ignored
            assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        for s, h in saved.items():
            signal.signal(s, h)
    assert reached == [499500]
