"""README and the manual in docs/ say only what is true: every `brdfx ...` command line
they show runs, and their counts and lists of files come from the tree; README stays a
landing page (its length, the quick start and its figures near the top, every manual
page linked).

README and docs/*.md are parsed when the test runs (as one text, README first), so
whatever commands they hold are the ones run.
What counts as a command line (README's conventions):
- a code span or a line of a ```sh block that starts with `brdfx ` (a shell line is
  split at `&&`; `python ...` parts after it run too);
- a span with synopsis notation (`[ ] | { } ...`, an upper-case placeholder such as
  FILE, DIR, N, T) is a synopsis, and a span of `brdfx COMMAND` alone names the
  command: for both, `brdfx COMMAND --help` must work;
- a command line must exit 0, unless the text right after it says `(exit N)` or
  `exits N`; it runs in a temporary folder holding a copy of brdfs/, in-process through
  brdfexplorer_export.cli.main, with `--quick` added where the command has that flag
  (export: with --auto) and a small `--samples` where it takes one;
- SLOW names the commands that take minutes on a 2-core box: they run only with
  BRDFX_README_SLOW=1 (the default suite runs the same work elsewhere, named there).
"""
import contextlib
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys

import pytest

from brdfexplorer_export import cli

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
LANDING = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
PAGES = sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
README = "\n".join([LANDING] + [open(p, encoding="utf-8").read() for p in PAGES])
BRDFS = sorted(os.path.basename(p) for p in glob.glob(os.path.join(ROOT, "brdfs", "*.brdf")))
CORPUS = glob.glob(os.path.join(ROOT, "tests", "glsl_corpus", "*.brdf"))

# a minute or more each; where the default suite does the same work instead
SLOW = {
    "brdfx demo": "tests/test_export.py runs `brdfx demo` in full and checks its output",
    "brdfx bench --target gfx1100 --target sm_90": "the demo's bench step is this quick "
    "bench (llvmpipe timed, gfx1100 and sm_90 counted)",
    "brdfx bench --json bench.json && python tools/comparison_table.py bench.json":
    "a quick bench, as in the demo; tests/test_bench.py covers the bench's JSON",
    "brdfx fit --target gfx1100 --n-range 16 1000 --quick --regime trans": "every "
    "candidate's file through RADV; tests/test_fit.py runs fit and these counts",
    "brdfx fit --target sm_90 --n-range 16 1000 --quick": "every candidate's file "
    "through NVRTC and ptxas; tests/test_fit.py runs fit (opcount, as README's too)",
    "brdfx select --n-range 16 256 --scene teapot:sky --max-flip 0.02 --target gfx1100":
    "every candidate rendered at 256 x 256; tests/test_scene.py runs select --scene at "
    "32 x 32 and checks its winner",
}
_SYNOPSIS = re.compile(r"[\[\]|{}]|\.\.\.|(?<![\w.-])[A-Z][A-Z_0-9]*(?![\w])")
_EXIT = re.compile(r"\A[^.;`]{0,60}?\(?exits? (?:status )?(\d+)")


def _spans():
    """(command text, the README text right after it) of every brdfx code span and
    ```sh block line."""
    out = []
    for block in re.finditer(r"```sh\n(.*?)```", README, re.S):
        for line in block.group(1).splitlines():
            line = line.split("#")[0]
            for part in line.split("&&"):
                if part.strip().startswith("brdfx "):
                    out.append((part.strip(), ""))
    text = re.sub(r"```.*?```", "", README, flags=re.S)
    # a code span as Markdown reads it: a run of backticks to the next run as long, so
    # a double-backtick span holding a backtick does not shift every span after it
    for m in re.finditer(r"(?<!`)(`+)(?!`)(.+?)(?<!`)\1(?!`)", text, re.S):
        span = " ".join(m.group(2).split())
        if span.startswith("brdfx "):
            out.append((span.replace("\\|", "|"), text[m.end():m.end() + 80]))
    return out


def _classify():
    runs, helps = {}, set()
    for span, after in _spans():
        shell = [p.strip() for p in span.split("&&")]
        words = shell[0].split()
        if len(words) == 2 or _SYNOPSIS.search(shell[0]):
            if not words[1].startswith("-"):    # `brdfx --help`, `--version`: run
                helps.add(words[1])
                continue
        m = _EXIT.match(after)
        runs.setdefault(span, int(m.group(1)) if m else 0)
    return runs, sorted(helps)


RUNS, HELPS = _classify()


def _quick(argv):
    """--quick where the command has it; a small --samples where it takes one."""
    commands = next(a for a in cli.build_parser()._actions if a.dest == "command").choices
    if argv[0] not in commands:        # `brdfx --help`
        return argv
    sub = commands[argv[0]]
    opts = {o for a in sub._actions for o in a.option_strings}
    only_auto = argv[0] == "export" and "--auto" not in argv    # export's --quick is --auto's
    if "--quick" in opts and "--quick" not in argv and not only_auto:
        argv = argv + ["--quick"]
    if "--samples" in opts and "--samples" not in argv:   # eval's directions, a scene's
        argv = argv + ["--samples", "hemisphere:64" if argv[0] == "eval" else "256"]
    return argv


@contextlib.contextmanager
def _in_copy(tmp_path):
    shutil.copytree(os.path.join(ROOT, "brdfs"), tmp_path / "brdfs")
    shutil.copytree(os.path.join(ROOT, "tools"), tmp_path / "tools")
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        yield
    finally:
        os.chdir(old)


def test_readme_shows_commands():
    assert len(RUNS) >= 5 and "eval" in HELPS     # the parse found what README holds


@pytest.mark.parametrize("command", sorted(RUNS))
def test_every_readme_command_runs(command, tmp_path, capsys, monkeypatch):
    if command in SLOW and not os.environ.get("BRDFX_README_SLOW"):
        pytest.skip(f"slow; BRDFX_README_SLOW=1 runs it ({SLOW[command]})")
    expected = RUNS[command]
    parts = [shlex.split(p) for p in command.split("&&")]
    if parts[0][:2] == ["brdfx", "cache"]:
        # a cache of its own (one entry in it): `cache clear` must not empty the test
        # run's cache, which the other commands share (conftest.result_cache)
        from brdfexplorer_export import cache
        monkeypatch.setenv("BRDFX_CACHE_DIR", str(tmp_path / "cache"))
        monkeypatch.setattr(cache, "_STORE", None)
        cache.store().put("fit", ("readme",), 1.0)
    with _in_copy(tmp_path):
        for i, words in enumerate(parts):
            words = [w for x in words for w in (sorted(glob.glob(x)) or [x])]
            if words[0] == "brdfx":
                status = cli.main(_quick(words[1:]))
                err = capsys.readouterr().err
            else:
                r = subprocess.run([sys.executable] + words[1:], capture_output=True,
                                   text=True, env=dict(os.environ, PYTHONPATH=ROOT))
                status, err = r.returncode, r.stderr
            assert status == (expected if i == len(parts) - 1 else 0), (command, err)


@pytest.mark.parametrize("command", HELPS)
def test_every_command_readme_names_exists(command, capsys):
    assert cli.main([command, "--help"]) == 0
    assert capsys.readouterr().out.startswith(f"usage: brdfx {command}")


# ---------------------------------------------------------------- counts and lists

_WORDS = {"two": 2, "three": 3, "four": 4, "five": 5}


def _counts(pattern):
    return [int(_WORDS.get(m.group(1), m.group(1)))
            for m in re.finditer(pattern, " ".join(README.split()))]


def test_readme_counts_of_brdfs_are_the_tree():
    said = _counts(r"\b(\d+|two|three|four|five) files (?:of|in) `brdfs/`")
    assert said, "README states how many files brdfs/ holds"
    assert set(said) == {len(BRDFS)}, said


def test_readme_count_of_the_test_corpus_is_the_tree():
    said = _counts(r"\b(\d+) test shaders written for this project \(`tests/glsl_corpus/`")
    assert said == [len(CORPUS)]


def test_readme_file_table_lists_brdfs_exactly():
    section = README.split("## The files in `brdfs/`")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    named = [n for row in rows for n in re.findall(r"`([^`]+\.brdf)`", row.split("|")[1])]
    patterns = [re.compile("^" + re.escape(n).replace(r"\*", ".*") + "$") for n in named]
    unlisted = [f for f in BRDFS if not any(p.match(f) for p in patterns)]
    assert unlisted == []
    missing = [n for n, p in zip(named, patterns) if not any(p.match(f) for f in BRDFS)]
    assert missing == []


def test_readme_output_blocks_are_what_the_command_prints(capsys):
    """A fenced block right after "`brdfx ...`:" is that command's output."""
    blocks = re.findall(r"`(brdfx [^`]+)`:\n\n```\n(.*?)```", README, re.S)
    assert blocks
    for command, shown in blocks:
        assert cli.main(shlex.split(command)[1:]) == 0
        assert capsys.readouterr().out == shown, command


# ---------------------------------------------------------------- the landing page

def test_readme_is_a_landing_page():
    lines = LANDING.splitlines()
    assert len(lines) <= 250, len(lines)
    first40, first60 = "\n".join(lines[:40]), "\n".join(lines[:60])
    assert "```sh\npip install . && brdfx demo" in first40
    assert 'pip install ".[test]" && pytest' in first40
    assert re.search(r"`brdfx demo`: [\d.]+ s with every cache empty", first60)
    assert re.search(r"`pytest`: \d+ tests in \d+ s", first60)
    assert re.search(r"downloads \d+ MB", first60)


def test_every_manual_page_is_linked_and_every_link_exists():
    linked = set(re.findall(r"\]\(docs/([\w.-]+\.md)\)", LANDING))
    assert linked == {os.path.basename(p) for p in PAGES}
    for path, text in [(os.path.join(ROOT, "README.md"), LANDING)] + [
            (p, open(p, encoding="utf-8").read()) for p in PAGES]:
        for target in re.findall(r"\]\(([^)#:]+)\)", text):
            assert os.path.exists(os.path.join(os.path.dirname(path), target)), \
                (path, target)


def test_the_suite_size_readme_states_is_the_tree():
    said = [int(n) for n in re.findall(r"`pytest`: (\d+) tests", LANDING)]
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-n", "0",
                        "-p", "no:cacheprovider", os.path.join(ROOT, "tests")],
                       capture_output=True, text=True, cwd=ROOT)
    m = re.search(r"(\d+) tests? collected", r.stdout)
    assert m, r.stdout[-2000:]
    assert said == [int(m.group(1))], (said, m.group(1))
