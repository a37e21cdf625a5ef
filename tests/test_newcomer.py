"""A newcomer's small stumbles, each fixed and kept fixed: one install hint, the
demo's stage times true (tests/test_export.py's demo test), one progress line per stage without repeats, opcount said to
be counted from the GLSL, `brdfx paper` finding ./brdfs after any install, .venv/
ignored, --no-cache wherever the cache is read."""
import os
import shutil
import subprocess
import sys

import pytest

from brdfexplorer_export import cli
from brdfexplorer_export.analysis import measure
from brdfexplorer_export.backends import isa
from brdfexplorer_export.bench import targets

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_missing_gpu_compilers_are_said_with_one_install_hint(monkeypatch):
    monkeypatch.setattr(isa, "available_targets", lambda: {
        **{t: "NVRTC not found (pip install nvidia-cuda-nvrtc-cu12, or the extra "
              "brdfexplorer_export[isa])" for t in isa.TARGETS if t.startswith("sm_")},
        **{t: "the Vulkan binding is missing (pip install vulkan, or the extra [isa])"
           for t in isa.TARGETS if t.startswith("gfx")}})
    gpus, why = targets.available_gpus()
    assert gpus == ()
    assert why.count("pip install") == 1 and why.endswith('(pip install ".[isa]")'), why
    assert "NVRTC not found" in why and "Vulkan binding is missing" in why


def test_a_progress_line_names_each_compiler_once():
    line = "; ".join(dict.fromkeys(targets.compiler(t) for t in targets.GPU))
    assert line.count("glslang + Mesa RADV/ACO") == 1 and line.count("NVRTC") == 1


def test_opcount_is_counted_from_the_glsl(tmp_path):
    r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", "select",
                        "--n-range", "1", "256", "--target", "opcount", "--quick"],
                       capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "PYTHONPATH": ROOT})
    assert r.returncode == 0, r.stderr
    last = r.stdout.strip().splitlines()[-1]
    assert "(counted from the GLSL)" in last and "compiler" not in last, last


def test_paper_finds_brdfs_here_after_a_plain_install(tmp_path, monkeypatch):
    monkeypatch.setattr(measure, "REPO_BRDFS", str(tmp_path / "no-such-folder"))
    shutil.copytree(os.path.join(ROOT, "brdfs"), tmp_path / "brdfs")
    monkeypatch.chdir(tmp_path)
    assert measure.source().folder == str(tmp_path / "brdfs")
    (tmp_path / "brdfs").rename(tmp_path / "elsewhere")
    assert measure.source().folder is None        # then rendered by the exporter


def test_a_virtual_environment_is_ignored():
    if not shutil.which("git") or not os.path.isdir(os.path.join(ROOT, ".git")):
        pytest.skip("not a git checkout")
    for name in (".venv/bin/python", "venv/lib/x.py"):
        r = subprocess.run(["git", "check-ignore", "-q", name], cwd=ROOT)
        assert r.returncode == 0, name


def test_every_command_that_reads_the_cache_takes_no_cache():
    parser = cli.build_parser(full=True)
    sub = parser._subparsers._group_actions[0].choices
    for name in cli.CACHED:
        opts = {o for a in sub[name]._actions for o in a.option_strings}
        assert "--no-cache" in opts, name


@pytest.mark.parametrize("args", [
    ("view", "{blinn}", "-o", "{out}/v.html"),
    ("coefficients", "25"),
    ("eval", "{blinn}"),
    ("polar", "{blinn}", "-o", "{out}/p.png"),
    ("translate", "{blinn}", "--to", "cuda"),
])
def test_no_cache_means_no_cache_file(args, tmp_path):
    """Commands outside cli.CACHED write no cache; those in it, with --no-cache, none
    either: a command that reads the cache is one that offers --no-cache."""
    blinn = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")
    argv = [a.format(blinn=blinn, out=tmp_path) for a in args]
    if argv[0] in cli.CACHED:
        argv.append("--no-cache")
    env = {**os.environ, "PYTHONPATH": ROOT, "BRDFX_CACHE_DIR": str(tmp_path / "cache")}
    r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", *argv],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-1000:]
    assert not os.path.exists(tmp_path / "cache" / "results.sqlite"), argv
