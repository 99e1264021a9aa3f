"""The README and docs/cli.md are the user's manual: the synopsis matches ``--help``, and the
README's commands run as written.

The synopsis is the code block under docs/cli.md's "## Synopsis": one entry per command, starting
``cogarch NAME``, continued on indented lines; ``graph show | check | export`` lists
subcommands. Each entry must name exactly the options its ``--help`` lists (``--help`` aside).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from cli_helpers import cli

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
CLI_DOC = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def synopsis() -> dict[tuple[str, ...], set[str]]:
    """``("graph", "show")`` -> the options the README's synopsis gives it."""
    section = CLI_DOC.split("## Synopsis", 1)[1]
    block = section.split("```", 2)[1]
    entries: list[str] = []
    for line in block.splitlines():
        if line.startswith("cogarch "):
            entries.append(line)
        elif line.startswith(" ") and entries:
            entries[-1] += " " + line.strip()
    out: dict[tuple[str, ...], set[str]] = {}
    for entry in entries:
        entry = entry.split("#", 1)[0]
        words = entry.split()
        if words[1].startswith("-"):  # cogarch --version: an option of the program itself
            continue
        if words[1] in ("graph", "trace"):
            for part in " ".join(words[2:]).split("|"):
                sub = part.split()
                out[(words[1], sub[0])] = set(OPTION.findall(part))
        else:
            out[(words[1],)] = set(OPTION.findall(entry))
    return out


def help_options(command: tuple[str, ...], capsys) -> set[str]:
    code, text, _ = cli([*command, "--help"], capsys)
    assert code == 0
    options = text.split("\nOptions:\n", 1)[1] if "\nOptions:\n" in text else ""
    found = set()
    for line in options.splitlines():
        m = re.match(r"  (?:-\w, )?(--[a-z][a-z0-9-]*)", line)  # not a wrapped help line
        if m:
            found.add(m[1])
    return found - {"--help"}


def all_commands(capsys) -> set[tuple[str, ...]]:
    text = cli(["--help"], capsys)[1]
    names = re.findall(r"^  (\w[\w-]*)\s", text.split("\nCommands:\n", 1)[1], re.M)
    out = set()
    for name in names:
        sub = cli([name, "--help"], capsys)[1]
        if "\nCommands:\n" in sub:
            out |= {(name, s) for s in
                    re.findall(r"^  (\w[\w-]*)\s", sub.split("\nCommands:\n", 1)[1], re.M)}
        else:
            out.add((name,))
    return out


def test_the_synopsis_names_every_command(capsys):
    assert set(synopsis()) == all_commands(capsys)
    assert "\ncogarch --version\n" in CLI_DOC.split("## Synopsis", 1)[1]


@pytest.mark.parametrize("command", sorted(synopsis()))
def test_the_synopsis_of_each_command_matches_its_help(command, capsys):
    assert synopsis()[command] == help_options(command, capsys)


def readme_commands() -> list[str]:
    """Every line of the README's ``bash`` blocks, except installing (the suite runs installed)
    and the test suite itself."""
    blocks = re.findall(r"```bash\n(.*?)```", README, re.S)
    lines = [ln.strip() for b in blocks for ln in b.splitlines() if ln.strip()]
    return [ln for ln in lines if not ln.startswith(("pip install", "pytest"))]


def test_the_readme_gives_the_test_commands_as_the_project_runs_them():
    blocks = re.findall(r"```bash\n(.*?)```", README, re.S)
    lines = {ln.strip() for b in blocks for ln in b.splitlines()}
    assert 'pip install -e ".[dev]" && pytest' in lines
    assert 'pytest -m "not slow" -n 2' in lines


def test_every_relative_link_of_the_readme_and_docs_exists():
    for page in (ROOT / "README.md", *(ROOT / "docs").glob("*.md")):
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if "://" in target:
                continue
            assert (page.parent / target).exists(), f"{page.name}: {target}"


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    """A folder laid out like the repository's root: what the commands read, nothing written."""
    root = tmp_path_factory.mktemp("clone")
    for name in ("scenarios", "knowledge", "examples", "tools"):
        (root / name).symlink_to(ROOT / name)
    return root


def test_the_readme_has_commands_to_run():
    assert len(readme_commands()) >= 10


WRITES = re.compile(r"--(?:out|save-graph|trace-file) (\S+)")


def prerequisites(command: str, commands: list[str] | None = None) -> list[str]:
    """The earlier commands (the README's by default) that write a file ``command`` reads, and
    theirs, in order: a test may run alone or on another worker than the command it follows."""
    commands = readme_commands() if commands is None else commands
    earlier = commands[: commands.index(command)]
    words = set(command.split())
    needed = {c for c in earlier if words & set(WRITES.findall(c))}
    for c in list(needed):
        needed |= set(prerequisites(c, commands))
    return [c for c in earlier if c in needed]


def test_a_command_that_reads_a_file_runs_after_the_ones_that_write_it():
    commands = ["cogarch run paper-6 --save-graph a.json", "cogarch run paper-6 --out b.json",
                "cogarch run paper-10 --load-graph a.json --trace-file c.jsonl",
                "cogarch report c.jsonl --out c.html", "cogarch run paper-6"]
    assert prerequisites(commands[3], commands) == [commands[0], commands[2]]
    assert prerequisites(commands[2], commands) == [commands[0]]
    assert prerequisites(commands[4], commands) == []


def _takes_seconds(command: str) -> bool:
    """The multi-run commands (outside the fast loop; no later command reads what they write)."""
    return command.split()[1:2] in (["compare"], ["sweep"])


@pytest.mark.parametrize(
    "command",
    [
        # the multi-run commands take seconds each: outside the fast loop
        pytest.param(c, marks=pytest.mark.slow) if _takes_seconds(c) else c
        for c in readme_commands()
    ],
)
def test_every_readme_command_runs_as_written(command, clone):
    import os
    import subprocess
    import sys

    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "COLUMNS": "80"}
    for before in prerequisites(command):  # once per clone: a worker has its own
        if not all((clone / name).exists() for name in WRITES.findall(before)):
            made = subprocess.run(["bash", "-c", before], cwd=clone, env=env,
                                  capture_output=True, text=True, timeout=300)
            assert made.returncode == 0, f"{before}\n{made.stdout}\n{made.stderr}"
    done = subprocess.run(["bash", "-c", command], cwd=clone, env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
    assert "Traceback" not in done.stderr


def test_the_library_example_runs(clone):
    import os
    import subprocess
    import sys

    (code,) = re.findall(r"```python\n(.*?)```", README.split("## The library", 1)[1], re.S)[:1]
    done = subprocess.run([sys.executable, "-c", code], cwd=clone, capture_output=True,
                          text=True, timeout=300, env={**os.environ})
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) > 0


@pytest.mark.slow
def test_the_tours_sweep_shows_ml_learning_everything(tmp_path, clone):
    """With 2,000 steps it showed ML ``never 0/2``: paper-6's last stage appears at step 2,000."""
    import csv
    import os
    import subprocess
    import sys

    (line,) = [c for c in readme_commands() if c.startswith("cogarch sweep")]
    command = line.replace("--out runs/try", f"--out {tmp_path / 'try'}")
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(["bash", "-c", command], cwd=clone, env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "try" / "summary.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["agent"] == "ml"]
    assert rows and all(r["learned_all_at"] not in ("", "None") for r in rows), rows


def test_the_layout_table_names_every_package():
    """Each folder of cogarch/ with an __init__.py has its row in the README's layout table."""
    packages = sorted(p.parent.name for p in (ROOT / "cogarch").glob("*/__init__.py"))
    rows = [ln for ln in README.splitlines() if ln.startswith("| `cogarch/")]
    missing = [name for name in packages if not any(f"`cogarch/{name}`" in r for r in rows)]
    assert missing == []


def test_the_files_the_tour_writes_are_git_ignored():
    """Issue 32: running the tour in a clone leaves ``git status`` clean."""
    import shutil
    import subprocess

    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    written = sorted({w for c in readme_commands() for w in WRITES.findall(c)})
    assert {"run.jsonl", "run.html", "six.json"} <= set(written)
    ignored = subprocess.run(["git", "check-ignore", "--no-index", *written], cwd=ROOT,
                             capture_output=True, text=True, check=False).stdout.split()
    assert sorted(ignored) == written


@pytest.mark.slow
def test_the_readme_says_how_many_tests_are_slow():
    """Issue 32: the README's count is what ``pytest --co -m slow -q`` collects (it said 46
    when 48 were)."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "pytest", "--co", "-q", "-m", "slow", "-p", "no:cacheprovider"],
        cwd=ROOT, capture_output=True, text=True, timeout=600, check=False,
    )
    counts = re.findall(r"^tests/\S+\.py: (\d+)$", done.stdout, re.M)
    assert counts, done.stdout[-2000:] + done.stderr[-2000:]
    said = re.search(r"leaves out the (\d+) tests marked `slow`", README)
    assert said is not None and int(said[1]) == sum(map(int, counts))
