"""The one output policy (outputs.py) and every writing command under it."""
import json
import os
import signal
import stat
import subprocess
import sys
import time

import pytest

from brdfexplorer_export import BrdfxError, outputs
from brdfexplorer_export.brdf import export
from brdfexplorer_export.cli import main

ROOT = os.path.join(os.path.dirname(__file__), "..")
BRDFS = os.path.join(ROOT, "brdfs")
BLINN = os.path.join(BRDFS, "blinn_phong.brdf")

# the two user files: one imports the package, one mentions it
MY_PY = 'import brdfexplorer_export\nprint("my script")\n'
NOTES = "notes on brdfexplorer_export\n"


def test_write_replaces_own_file_and_leaves_no_temp(tmp_path):
    path = tmp_path / "f.txt"
    outputs.write(path, outputs.table("old\n"))
    outputs.write(path, "new text\n")
    assert path.read_text() == "new text\n"
    assert os.listdir(tmp_path) == ["f.txt"]


def test_foreign_file_needs_force(tmp_path):
    path = tmp_path / "mine.txt"
    path.write_text("a user's notes\n")
    with pytest.raises(BrdfxError, match="not written by brdfx .*; use --force"):
        outputs.write(path, "x")
    assert path.read_text() == "a user's notes\n"
    outputs.write(path, "x", force=True)
    assert path.read_text() == "x"


# ---------------------------------------------------------------- the marker, per format

def _own_and_foreign_images(tmp_path):
    import matplotlib.pyplot as plt
    from brdfexplorer_export.views import plots
    own, foreign = [], []
    for ext, key in ((".png", "Software"), (".svg", "Creator"), (".pdf", "Creator")):
        fig = plt.figure(figsize=(1, 1))
        own.append(plots.save(fig, tmp_path / f"own{ext}"))
        fig = plt.figure(figsize=(1, 1))
        fig.text(0.1, 0.5, "brdfexplorer_export 0.1.0")    # quoted in the picture itself
        path = tmp_path / f"user{ext}"
        fig.savefig(path, metadata={key: "made from brdfexplorer_export's output"})
        plt.close(fig)
        foreign.append(path)
    return own, foreign


def test_each_format_has_one_marker_at_one_place(tmp_path):
    own, foreign = _own_and_foreign_images(tmp_path)
    table = tmp_path / "t.txt"
    table.write_text(outputs.table("a b\n1 2\n", "brdfx test"))
    js = tmp_path / "r.json"
    js.write_text(outputs.to_json({"x": 1}))
    brdf = tmp_path / "f.brdf"
    brdf.write_text(export.render(export.standard_specs()[0]))
    own += [table, js, brdf]
    for path in own:
        assert outputs.written_by_brdfx(path), path
    svg = (tmp_path / "own.svg").read_text()
    foreign.append(tmp_path / "comment.svg")      # the marker's words, not at its place
    foreign[-1].write_text(svg.replace("<metadata>", "<!-- brdfexplorer_export -->"
                                       "<metadata>", 1).replace("brdfexplorer_export 0",
                                                                "someone else 0"))
    for path in foreign:
        assert not outputs.written_by_brdfx(path), path


def test_a_user_json_with_its_own_generator_key_is_foreign(tmp_path):
    for data in ({"generator": "my tool 1.0"}, {"generator": outputs.GENERATOR},
                 {"note": 1, "generator": json.loads(outputs.to_json({}))["generator"]}):
        path = tmp_path / "user.json"
        path.write_text(json.dumps(data))
        assert not outputs.written_by_brdfx(path)
        assert main(["eval", BLINN, "--json", str(path)]) == 2
        assert json.loads(path.read_text()) == data


def test_an_edited_brdfx_file_counts_as_the_users(tmp_path):
    cases = {"t.txt": outputs.table("a b\n1 2\n"), "r.json": outputs.to_json({"x": 1}),
             "f.brdf": export.render(export.standard_specs()[0])}
    for name, text in cases.items():
        path = tmp_path / name
        path.write_text(text)
        assert outputs.written_by_brdfx(path)
        path.write_text(text.replace("1", "7", 1) if name != "f.brdf"
                        else text.replace("float n 1 256 100", "float n 1 256 50"))
        assert not outputs.written_by_brdfx(path), name


def test_a_user_brdf_that_copies_our_header_into_its_text_is_foreign(tmp_path):
    ours = export.render(export.standard_specs()[0]).splitlines(keepends=True)
    mine = tmp_path / "mine.brdf"
    mine.write_text("analytic\n# my own lobe\n" + "".join(ours[1:3]) + "".join(ours[3:]))
    assert not outputs.written_by_brdfx(mine)
    before = mine.read_text()
    assert main(["export", "--method", "blinn_phong", "--name", "mine",
                 "-o", str(tmp_path)]) == 2
    assert mine.read_text() == before


# ---------------------------------------------------------------- every writing command

# (argv, the path the command would write, whether the forced run is quick enough)
WRITERS = [
    (["eval", BLINN, "-o", "{d}/my.py"], "my.py", True),
    (["eval", BLINN, "--csv", "-o", "{d}/notes.txt"], "notes.txt", True),
    (["eval", BLINN, "--json", "{d}/r.json"], "r.json", True),
    (["polar", BLINN, "-o", "{d}/p.png"], "p.png", True),
    (["sphere", BLINN, "--size", "32", "-o", "{d}/s.svg"], "s.svg", True),
    (["cartesian", BLINN, "-o", "{d}/c.pdf"], "c.pdf", True),
    (["lobe3d", BLINN, "-o", "{d}/l.png"], "l.png", False),
    (["coefficients", "--json", "{d}/c.json"], "c.json", True),
    (["check", BLINN, "--json", "{d}/c.json"], "c.json", True),
    (["view", BLINN, "--html", "{d}/v.html"], "v.html", True),
    (["export", "--method", "schlick", "-o", "{d}"], "schlick.brdf", True),
    (["translate", BLINN, "--to", "cuda", "--host", "-o", "{d}/b.cpp"], "b.cpp", True),
    (["translate", BLINN, "--to", "glsles", "-o", "{d}/b.glsl"], "b.glsl", True),
    (["export", "-o", "{d}"], "blinn_phong.brdf", False),
    (["paper", "--json", "{d}/p.json"], "p.json", False),
    (["isa", BLINN, "--target", "gfx1100", "--json", "{d}/i.json"], "i.json", False),
    (["select", "--n-range", "1", "256", "--quick", "--json", "{d}/s.json"], "s.json", False),
    (["export", "--auto", "--n-range", "1", "256", "-o", "{d}"], "exp2_log2.brdf", False),
    (["figures", "-o", "{d}"], "figure2_cubic_n25.png", False),
    (["bench", "--quick", "-o", "{d}"], "stability.txt", False),
    (["fit", "--target", "opcount", "--n", "100", "--json", "{d}/f.json", "-o", "{d}"],
     "f.json", False),
    (["demo", "-o", "{d}"], "view.html", False),
]


@pytest.mark.parametrize("content", [MY_PY, NOTES], ids=["my.py", "notes.txt"])
@pytest.mark.parametrize("argv,target,quick", WRITERS, ids=[" ".join(w[0][:2]) for w in WRITERS])
def test_every_writing_command_keeps_a_users_file(tmp_path, capsys, argv, target, quick,
                                                  content):
    argv = [a.replace("{d}", str(tmp_path)) for a in argv]
    path = tmp_path / target
    path.write_text(content)
    cpu = time.process_time()
    assert main(argv) == 2
    assert time.process_time() - cpu < 5.0          # refused before the work (CPU time)
    assert "not written by brdfx" in capsys.readouterr().err
    assert path.read_text() == content
    assert os.listdir(tmp_path) == [target]          # nothing else written, no folder left
    if quick and content is NOTES:
        assert main(argv + ["--force"]) in (0, 1)    # check may exit 1 on its findings
        assert outputs.written_by_brdfx(path)
        assert main(argv) in (0, 1)                  # brdfx's own file: replaced silently


def test_fit_checks_every_file_it_might_write_before_the_work(tmp_path, capsys):
    from brdfexplorer_export.bench import choose
    from brdfexplorer_export.cli import fit
    cand = next(c for c in choose.candidate_variants(100, 100, unique=False)
                if c.variant is not None)
    brdf, txt = fit._paths(str(tmp_path), cand.label)
    with open(txt, "w") as fh:
        fh.write(NOTES)
    cpu = time.process_time()
    assert main(["fit", "--target", "opcount", "--n", "100", "-o", str(tmp_path)]) == 2
    assert time.process_time() - cpu < 5.0
    assert open(txt).read() == NOTES and not os.path.exists(brdf)


def test_demo_fails_at_once_writing_nothing(tmp_path, capsys):
    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "timing.txt").write_text("x\n")
    cpu = time.process_time()
    assert main(["demo", "-o", str(tmp_path)]) == 2
    assert time.process_time() - cpu < 5.0
    assert capsys.readouterr().err.count("\n") == 1
    found = [os.path.relpath(os.path.join(d, f), tmp_path)
             for d, _, fs in os.walk(tmp_path) for f in fs]
    assert found == [os.path.join("bench", "timing.txt")]
    assert sorted(os.listdir(tmp_path)) == ["bench"]


def test_force_approves_within_one_plan_only(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text(NOTES)
    with outputs.Plan(force=True) as plan:
        plan.check(path)
        outputs.write(path, "replaced\n")            # approved by this plan's check
    path.write_text(NOTES)
    with pytest.raises(BrdfxError, match="not written by brdfx"):
        outputs.write(path, "x")                     # the plan is over: no approval left
    with outputs.Plan() as other, pytest.raises(BrdfxError, match="not written by brdfx"):
        other.write(path, "x")
    assert path.read_text() == NOTES


# ---------------------------------------------------------------- inputs, modes, names

def test_no_command_writes_over_its_input(tmp_path, capsys):
    mine = tmp_path / "mine.brdf"
    mine.write_text(export.render(export.standard_specs()[0]))   # brdfx-written, even
    before = mine.read_text()
    (tmp_path / "link.png").symlink_to(mine)
    os.link(mine, tmp_path / "hard.json")
    (tmp_path / "figs").mkdir()
    (tmp_path / "figs" / "figure2_cubic_n25.png").symlink_to(mine)
    for argv in (["eval", str(mine), "-o", str(mine)],
                 ["eval", str(mine), "--json", str(tmp_path / "hard.json")],
                 ["view", str(mine), "--html", str(mine)],
                 ["view", BLINN, str(mine), "--html", str(tmp_path / "hard.json")],
                 ["polar", str(mine), "-o", str(tmp_path / "link.png")],
                 ["check", str(mine), "--json", str(tmp_path / "hard.json")],
                 ["figures", "--brdfs", str(tmp_path), "-o", str(tmp_path / "figs")]):
        assert main(argv + ["--force"]) == 2, argv
        assert "is an input of this command" in capsys.readouterr().err
        assert mine.read_text() == before


def test_modes_kept_umask_honoured_read_only_refused(tmp_path, capsys):
    kept = tmp_path / "r.json"
    kept.write_text(outputs.to_json({"x": 1}))
    kept.chmod(0o600)
    assert main(["eval", BLINN, "--json", str(kept)]) == 0
    assert stat.S_IMODE(kept.stat().st_mode) == 0o600
    old = os.umask(0o077)
    try:
        assert main(["eval", BLINN, "--json", str(tmp_path / "new.json")]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o600
    kept.chmod(0o444)
    assert main(["eval", BLINN, "--json", str(kept)]) == 2
    assert "read-only" in capsys.readouterr().err
    assert main(["eval", BLINN, "--json", str(kept), "--force"]) == 0
    assert stat.S_IMODE(kept.stat().st_mode) == 0o444


@pytest.mark.parametrize("name", ["../../escape", "a/b", "..", ""])
def test_a_name_is_a_name_never_a_path(tmp_path, capsys, name):
    out = tmp_path / "x" / "a"
    assert main(["export", "--method", "schlick", "--name", name, "-o", str(out)]) == 2
    assert "must be a file name" in capsys.readouterr().err
    assert os.listdir(tmp_path) == []


def test_missing_folder_is_a_project_error(tmp_path):
    with pytest.raises(BrdfxError, match="folder does not exist"):
        outputs.write(tmp_path / "missing" / "f.brdf", "x")


def test_fifo_and_folder_are_refused(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(BrdfxError, match="not a regular file"):
        outputs.write(fifo, "x", force=True)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    with pytest.raises(BrdfxError, match="is a folder"):
        outputs.write(tmp_path, "x", force=True)


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_device_node_is_refused_even_with_force(tmp_path):
    dev = tmp_path / "null"
    os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    assert main(["eval", BLINN, "-o", str(dev), "--force"]) == 2
    assert stat.S_ISCHR(os.lstat(dev).st_mode)


def test_symlink_target_is_replaced_and_link_kept(tmp_path):
    target = tmp_path / "real.json"
    target.write_text(outputs.to_json({"x": 1}))
    link = tmp_path / "link.json"
    link.symlink_to(target)
    outputs.write(link, "{}\n")
    assert os.path.islink(link) and target.read_text() == "{}\n"
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    with pytest.raises(BrdfxError, match="symlink to a missing file"):
        outputs.write(dangling, "x")


def test_failed_plan_removes_the_folders_it_created(tmp_path):
    deep = tmp_path / "a" / "b"
    with pytest.raises(RuntimeError):
        with outputs.Plan() as plan:
            plan.folder(deep)
            raise RuntimeError("boom")
    assert os.listdir(tmp_path) == []


def test_json_has_one_form_for_non_finite_numbers():
    text = outputs.to_json({"a": float("nan"), "b": [float("inf"), -float("inf"), 1.5]})
    data = json.loads(text)
    assert list(data) == ["generator", "a", "b"]
    assert data["a"] == "NaN" and data["b"] == ["Infinity", "-Infinity", 1.5]
    assert [float(x) for x in data["b"][:2]] == [float("inf"), -float("inf")]


# ---------------------------------------------------------------- signals, HOME

# main() in a child whose every fsync (inside a write, the temporary file open) waits
_SLOW_WRITE = """
import os, sys, time
os.fsync = lambda fd: (print("writing", file=sys.stderr, flush=True), time.sleep(30))
from brdfexplorer_export.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _child_writing(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.abspath(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_WRITE, "eval", BLINN, "--json",
                             str(tmp_path / "r.json")], env=env, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stderr.readline() == "writing\n"      # its temporary file exists now
    assert [f for f in os.listdir(tmp_path) if f.startswith(".brdfx-")]
    return proc


@pytest.mark.parametrize("signals,status,line", [
    ((signal.SIGTERM,), 143, "brdfx: terminated\n"),
    ((signal.SIGINT, signal.SIGINT), 130, "brdfx: interrupted\n"),    # Ctrl-C twice
])
def test_a_signal_during_a_write_is_one_line_and_leaves_nothing(tmp_path, signals,
                                                                status, line):
    proc = _child_writing(tmp_path)
    for s in signals:
        proc.send_signal(s)
        time.sleep(0.005)
    assert proc.wait(timeout=60) == status
    assert proc.stderr.read() == line
    assert os.listdir(tmp_path) == []


def test_an_unwritable_home_keeps_the_one_line_promise(tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME")}
    env.update(HOME="/dev/null", PYTHONPATH=os.path.abspath(ROOT))   # no folder below it
    run = lambda *a: subprocess.run([sys.executable, "-m", "brdfexplorer_export", *a],
                                    env=env, capture_output=True, text=True, cwd=tmp_path)
    ok = run("polar", BLINN, "-o", "p.png")        # matplotlib imported, and drawing
    assert (ok.returncode, ok.stderr) == (0, "")
    assert os.listdir(tmp_path) == ["p.png"]
