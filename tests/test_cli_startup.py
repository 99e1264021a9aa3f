"""``cogarch --version`` and ``--help`` start without the library: commands load on first use."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from cogarch.cli.app import COMMANDS, load_command
from cogarch.cli.helptext import summary
from tests.cli_helpers import cli

#: What a start-up must not pay for (each takes tens of milliseconds to import).
HEAVY = ("numpy", "networkx", "pydantic", "pydantic_core", "rich.table", "yaml")

PROBE = """
import json, sys
sys.argv = ["cogarch", *json.loads(sys.argv[1])]
from cogarch.cli.main import main
try:
    main()
except SystemExit:
    pass
print("MODULES", json.dumps(sorted(sys.modules)))
"""


def _modules(*argv: str) -> tuple[set[str], str]:
    import json

    proc = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps(list(argv))],
        capture_output=True, text=True, timeout=60, env={**os.environ, "COLUMNS": "80"},
    )
    assert proc.returncode == 0, proc.stderr
    out, _, listed = proc.stdout.rpartition("MODULES ")
    return set(json.loads(listed)), out


@pytest.mark.parametrize("argv", [["--version"], ["--help"]])
def test_version_and_help_import_no_library(argv):
    modules, out = _modules(*argv)
    assert out.strip()
    heavy = sorted(m for m in modules if m.split(".")[0] in HEAVY or m in HEAVY)
    assert heavy == []
    assert not [m for m in modules if m.endswith("_cmd")]


def test_importtime_of_version_shows_no_numpy_networkx_or_pydantic():
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "cogarch", "--version"],
        capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 0 and proc.stdout.startswith("cogarch ")
    imported = {line.rsplit("|", 1)[-1].strip() for line in proc.stderr.splitlines()}
    roots = {name.split(".")[0] for name in imported}
    assert roots.isdisjoint({"numpy", "networkx", "pydantic", "pydantic_core"})


def test_root_help_lists_every_command_whole_without_loading_it():
    modules, out = _modules("--help")
    for name, (_module, line) in COMMANDS.items():
        assert f"  {name} " in out
        # The one-line help is shown whole (wrapped, never cut with "...").
        assert " ".join(line.split()) in " ".join(out.split())
    assert "..." not in out.replace("[ARGS]...", "")


@pytest.mark.parametrize("name", list(COMMANDS))
def test_each_registered_line_is_the_commands_own_first_sentence(name):
    command = load_command(name)
    assert command.name == name
    assert COMMANDS[name][1] == summary(command.help or "")


@pytest.mark.parametrize("group", ["graph", "trace"])
def test_a_groups_help_does_not_cut_its_commands_help(group):
    proc = subprocess.run(
        [sys.executable, "-m", "cogarch", group, "--help"],
        capture_output=True, text=True, timeout=60, env={**os.environ, "COLUMNS": "80"},
    )
    assert proc.returncode == 0, proc.stderr
    assert "..." not in proc.stdout.replace("[ARGS]...", "")


def test_each_command_still_runs_and_unknown_ones_suggest(capsys):
    code, out, _ = cli(["schema"], capsys)
    assert code == 0 and '"$schema"' in out or '"title"' in out
    code, _, err = cli(["valdate"], capsys)
    assert code == 2 and "validate" in err
