"""`brdfx --help`, `--version` and each command import only what they need (counted
as modules imported, never timed), and the lazy parser says what the full one says."""
import os
import subprocess
import sys

import pytest

from brdfexplorer_export import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_PROBE = """
import sys
from brdfexplorer_export import cli
try:
    cli.main(sys.argv[1:])
except SystemExit:
    pass
print("MODULES", " ".join(sorted(m for m in sys.modules if m.startswith(("numpy",
      "matplotlib", "moderngl", "brdfexplorer_export")))))
"""


def imported(*args) -> set:
    r = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True,
                       text=True, env={**os.environ, "PYTHONPATH": ROOT})
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("MODULES")][-1]
    return set(line.split()[1:])


@pytest.mark.parametrize("args", [["--version"], ["--help"], []])
def test_help_and_version_import_no_numpy(args):
    mods = imported(*args)
    assert not {m for m in mods if m.startswith(("numpy", "matplotlib", "moderngl"))}
    assert mods <= {"brdfexplorer_export", "brdfexplorer_export.cli",
                    "brdfexplorer_export.cli.process",   # signals: stdlib only
                    "brdfexplorer_export.version",
                    "brdfexplorer_export.errors"}, mods


def test_a_command_imports_its_own_module_only():
    mods = imported("cache", "--help")
    assert "brdfexplorer_export.cli.cache" in mods
    others = {f"brdfexplorer_export.cli.{m}" for m in cli.COMMAND_MODULES} - \
        {"brdfexplorer_export.cli.cache"}
    assert not mods & others
    assert not {m for m in mods if m.startswith(("matplotlib", "moderngl"))}


def _commands(parser):
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return {a.dest: a.help for a in sub._choices_actions}, sub.choices


def test_the_table_of_commands_is_the_modules_own():
    full, _ = _commands(cli.build_parser(full=True))
    assert {c: h for c, (_, h) in cli.COMMANDS.items()} == \
        {c: h for c, h in full.items() if c != "demo"}
    lazy, _ = _commands(cli.build_parser(["--help"], full=False))
    assert lazy == full
    for command, (module, _) in cli.COMMANDS.items():
        _, choices = _commands(cli.build_parser([command], full=False))
        real = choices[command]
        assert real.get_default("func") is not None, command


def test_cache_options_on_the_commands_that_cache():
    _, choices = _commands(cli.build_parser(full=True))
    for command in cli.CACHED:
        opts = {o for a in choices[command]._actions for o in a.option_strings}
        assert {"--no-cache", "--reuse-timings", "--jobs"} <= opts, command
