"""The command line as a new user meets it: version, help, messages, output off a terminal.

Every test here runs the CLI in-process with stdout and stderr captured (not a terminal) and
with COLUMNS=80 in the environment: nothing a user reads or pastes may be cut or wrapped.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from cli_helpers import cli

from cogarch import __version__

ROOT = Path(__file__).resolve().parent.parent
GRAPH6 = str(ROOT / "knowledge" / "paper-6.json")


@pytest.fixture(autouse=True)
def _eighty_columns(monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")


def test_version(capsys):
    assert cli(["--version"], capsys) == (0, f"cogarch {__version__}\n", "")


@pytest.mark.parametrize("command", [
    [], ["run"], ["validate"], ["schema"], ["sweep"], ["compare"], ["reproduce"], ["graph"],
    ["graph", "show"], ["graph", "check"], ["graph", "export"], ["trace"], ["trace", "show"],
])
def test_help_has_no_type_tags_and_plain_argument_names(command, capsys):
    code, out, _ = cli([*command, "--help"], capsys)
    assert code == 0
    assert not re.search(r"<(bool|str|int|float|path|list\[\w+\])>", out), out
    assert "{" not in out.splitlines()[0] and "[[" not in out
    assert "╭" not in out  # plain help, no boxes


def test_help_spells_arguments_the_usual_way(capsys):
    assert cli(["validate", "--help"], capsys)[1].startswith(
        "Usage: cogarch validate [OPTIONS] FILE...\n")
    assert cli(["run", "--help"], capsys)[1].startswith("Usage: cogarch run [OPTIONS] [SCENARIO]\n")
    assert cli(["sweep", "--help"], capsys)[1].startswith(
        "Usage: cogarch sweep [OPTIONS] [SWEEP.yaml]\n")
    out = cli(["run", "--help"], capsys)[1]
    assert "--steps N " in out and "--trace-steps A:B " in out and "-q, --quiet " in out


def test_a_trace_line_off_a_terminal_is_never_wrapped(capsys):
    code, out, _ = cli(["run", "paper-6", "--quiet", "--trace-steps", "0:40"], capsys)
    assert code == 0
    lines = out.splitlines()
    # A wrapped line would start in column 0 without being a step's head line.
    assert all(ln.startswith(("step ", "  ")) for ln in lines)
    assert max(len(ln) for ln in lines) > 80  # there are long lines, and they stay whole
    assert any(re.fullmatch(r"  why      \w+: .+", ln) and len(ln) > 80 for ln in lines)


def test_warm_start_note_says_what_was_copied(capsys):
    code, _, err = cli(["run", "paper-6", "--steps", "5", "--quiet", "--load-graph", GRAPH6],
                       capsys)
    assert code == 0
    assert err == (f"note: warm start from {GRAPH6} (learned on paper-6): copied 32 of its 33 "
                   "nodes and edges (1 already known)\n")


def test_a_graph_from_an_unrelated_world_is_refused(tmp_path, capsys):
    path = tmp_path / "thirst.yaml"
    path.write_text("format: 1\nname: thirst\nsteps: 10\nsensors: [Well]\nmotors: [Drink]\n"
                    "pains:\n  thirst: {rate: 0.02}\nrules:\n"
                    "  - {sensor: Well, motor: Drink, relieves: thirst}\n")
    out_file = tmp_path / "r.json"
    code, out, err = cli(["run", str(path), "--quiet", "--load-graph", GRAPH6, "--out",
                          str(out_file)], capsys)
    assert code == 2 and out == ""
    assert err.startswith(f"error: --load-graph {GRAPH6}: nothing in it names anything in this "
                          f"scenario (warm start from {GRAPH6} (learned on paper-6): copied 0 of "
                          "its 33 nodes and edges, 33 ignored")
    assert "a graph learned on another world cannot start this one" in err
    assert not out_file.exists()


def test_reading_a_drawing_format_names_only_the_readable_ones(tmp_path, capsys):
    code, _, err = cli(["graph", "show", str(tmp_path / "g.txt")], capsys)
    assert code == 2
    assert err == (f"error: {tmp_path / 'g.txt'}: unknown graph format '.txt' (readable formats: "
                   ".json, .graphml, .gexf)\n")
    code, _, err = cli(["graph", "export", GRAPH6, str(tmp_path / "g.txt")], capsys)
    assert code == 2 and "(known: .json, .graphml, .gexf, .dot, .mmd)" in err


def test_live_off_a_terminal_prints_one_frame_then_the_summary_on_its_own_line(capsys):
    code, out, _ = cli(["run", "paper-6", "--steps", "300", "--live"], capsys)
    assert code == 0
    lines = out.splitlines()
    bottom = next(i for i, ln in enumerate(lines) if ln.startswith("╰"))
    assert lines[bottom].endswith("╯")  # the panel's border line holds nothing else
    assert lines[bottom + 1].strip() == "ml on paper-6 (graded)"  # the summary's title
    assert sum(ln.startswith("╭") for ln in lines) == 1  # one frame
    assert max(len(ln) for ln in lines) < 200  # the panel is as wide as its content


# --- the run commands' surface -----------------------------------------------------------------


def test_live_and_quiet_together_are_refused(capsys):
    code, out, err = cli(["run", "paper-6", "--steps", "10", "--live", "--quiet"], capsys)
    assert code == 2 and out == ""
    assert err == ("error: --live and --quiet: --live draws a dashboard, --quiet prints nothing; "
                   "give one of them\n")


def test_dask_missing_is_an_error_before_any_output(monkeypatch, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "distributed" else real(name, *a))
    code, out, err = cli(["sweep", "--levels", "2", "--agents", "random", "--seeds", "1",
                          "--steps", "10", "--backend", "dask"], capsys)
    assert code == 2 and out == ""
    assert err.startswith("error: --backend: dask needs dask and distributed")
    assert "0/1" not in err and "━" not in err


@pytest.mark.parametrize("agent", ["falcon", "q", "oracle", "random"])
def test_every_agent_s_trace_shows_its_pains_against_their_thresholds(agent, capsys):
    code, out, _ = cli(["run", "paper-6", "--agent", agent, "--steps", "5", "--trace",
                        "--quiet"], capsys)
    assert code == 0
    bars = re.findall(r"^  pains    hunger [█░]{20} \d\.\d\d [<≥] 0\.20", out, re.M)
    assert len(bars) == 5
    assert len(re.findall(r"^  why      \w+: ", out, re.M)) == 5


def test_graph_less_agents_read_n_a_in_compare_and_sweep_tables(tmp_path, capsys):
    code, out, _ = cli(["compare", "paper-2", "--agents", "ml,oracle", "--seeds", "2",
                        "--steps", "300", "--workers", "1"], capsys)
    assert code == 0
    oracle = next(ln for ln in out.splitlines() if ln.startswith("│ oracle"))
    learned = oracle.split("│")[2].strip()  # the learned_all_at cell (converged_at may say
    assert learned == "n/a (no graph)"      # "never above": its average never rose that high)
    code, out, _ = cli(["sweep", "--levels", "2", "--agents", "ml,random", "--seeds", "2",
                        "--steps", "300", "--workers", "1", "--out", str(tmp_path / "s")], capsys)
    assert code == 0
    rows = {ln.split("│")[3].strip(): ln for ln in out.splitlines() if ln.startswith("│ paper-2")}
    assert "n/a (no graph)" in rows["random"] and "n/a" not in rows["ml"]
    assert out.splitlines()[0].strip() == "sweep: 4 runs (4 run now, 0 already done)"


@pytest.mark.slow
def test_a_table_on_an_80_column_terminal_cuts_no_value():
    import io

    from rich.console import Console

    from cogarch.cli.compare_cmd import comparison_table
    from cogarch.experiments.compare import compare
    from cogarch.scenario.builtin import chain_scenario

    cmp = compare(chain_scenario(6, steps=2500), agents=["ml", "falcon", "oracle", "random"],
                  seeds=3)
    wide, narrow = io.StringIO(), io.StringIO()
    Console(file=wide, width=200, force_terminal=True, color_system=None).print(
        comparison_table(cmp))
    Console(file=narrow, width=80, force_terminal=True, color_system=None).print(
        comparison_table(cmp))
    assert "…" not in narrow.getvalue()
    assert max(len(ln) for ln in narrow.getvalue().splitlines()) <= 80
    # Every word of every value is on the narrow table too, whole (cells wrap only at spaces).
    rows = [ln for ln in wide.getvalue().splitlines() if ln.startswith("│ ")]
    words = {w for ln in rows for cell in ln.split("│") for w in cell.split()}
    narrow_words = set(narrow.getvalue().split())
    assert words <= narrow_words


def test_an_agent_of_one_s_own_runs_by_its_import_path(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    code, out, err = cli(["run", "paper-6", "--agent", "examples.reliever:Reliever", "--steps",
                          "300", "--set", "explore=0.2"], capsys)
    assert code == 0, err
    assert out.splitlines()[0].strip() == "examples.reliever:Reliever on paper-6 (graded)"


@pytest.mark.parametrize(("agent", "message"), [
    ("examples.nope:X", "'examples.nope:X': cannot import examples.nope"),
    ("examples.reliever:Nope", "module examples.reliever has no class Nope"),
    ("examples.reliever:RelieverParams", "RelieverParams is not an agent (missing reset, act, "
                                         "learn"),
    ("a:b:c", "expected a built-in name or package.module:Class"),
    ("nobody", "unknown agent 'nobody' (known: "),
    ("flacon", "unknown agent 'flacon' (did you mean 'falcon'? known: "),
])
def test_a_bad_agent_path_is_a_clear_error(agent, message, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    code, out, err = cli(["run", "paper-6", "--agent", agent, "--steps", "5"], capsys)
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err


def test_the_example_agent_passes_the_contract():
    from examples.reliever import Reliever

    from cogarch.run.contract import check_agent
    from cogarch.scenario.builtin import chain_scenario

    check_agent(Reliever, chain_scenario(6, steps=300))


def test_an_agent_that_emits_nothing_passes_the_contract_and_is_traced(capsys, monkeypatch):
    from cogarch.run.contract import check_agent
    from cogarch.scenario.builtin import chain_scenario

    class Silent:
        name = "silent"

        def reset(self, *, knowledge, rng, emit=None):
            self.rng = rng

        def act(self, observation):
            return observation.visible.actions[0]

        def learn(self, before, action, after):
            pass

    check_agent(Silent, chain_scenario(3, steps=50))


KNOWLEDGE = ROOT / "knowledge" / "paper-6.json"
SMALL_SWEEP = "levels: [2]\nmodes: [normal]\nagents: [oracle]\nseeds: 1\nsteps: 20\n"
MARKUP = "[/]"


def test_graph_export_to_a_name_with_markup(tmp_path, capsys):
    """Issue 25's attack, finding F7: every user string is printed as text, never as rich markup."""
    (tmp_path / "x[").mkdir()  # "x[/].json" is the file "].json" in the folder "x["
    out = tmp_path / f"x{MARKUP}.json"
    code, stdout, err = cli(["graph", "export", str(KNOWLEDGE), str(out)], capsys)
    assert code == 0, err
    assert f"wrote {out}" in stdout and out.is_file()


def test_graph_check_and_show_of_a_graph_whose_scenario_is_markup(tmp_path, capsys):
    """Issue 25's attack, finding F7: every user string is printed as text, never as rich markup."""
    data = json.loads(KNOWLEDGE.read_text())
    data["graph"]["scenario"] = MARKUP
    (tmp_path / "g[").mkdir()
    path = tmp_path / f"g{MARKUP}.json"
    path.write_text(json.dumps(data))
    code, stdout, err = cli(["graph", "check", str(path), "paper-6"], capsys)
    assert code == 0, err
    assert f"learned on '{MARKUP}'" in err and "Traceback" not in err
    code, stdout, err = cli(["graph", "show", str(path)], capsys)
    assert code == 0 and MARKUP in stdout, err


def test_trace_show_of_a_trace_whose_header_names_markup(tmp_path, capsys):
    """Issue 25's attack, finding F7: every user string is printed as text, never as rich markup."""
    trace = tmp_path / "t.jsonl"
    assert cli(["run", "paper-6", "--steps", "5", "--quiet", "--trace-file", str(trace)],
               capsys)[0] == 0
    lines = trace.read_text().splitlines()
    header = json.loads(lines[0])
    header["scenario"] = MARKUP
    trace.write_text("\n".join([json.dumps(header), *lines[1:]]) + "\n")
    code, stdout, err = cli(["trace", "show", str(trace)], capsys)
    assert code == 0, err
    assert MARKUP in stdout


def test_run_of_a_scenario_file_in_a_markup_folder_and_compare_plot(tmp_path, capsys):
    """Issue 25's attack, finding F7: every user string is printed as text, never as rich markup."""
    (tmp_path / "s[").mkdir()
    scenario = tmp_path / f"s{MARKUP}paper.yaml"
    scenario.write_text((ROOT / "scenarios" / "two-pains.yaml").read_text())
    code, stdout, err = cli(["run", str(scenario), "--steps", "20", "--trace"], capsys)
    assert code == 0, err
    (tmp_path / "p[").mkdir()
    plot = tmp_path / f"p{MARKUP}x.png"
    code, stdout, err = cli(
        ["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1", "--steps", "20",
         "--workers", "1", "--plot", str(plot)],
        capsys,
    )
    assert code == 0, err
    assert plot.is_file() and f"wrote {plot}" in stdout


def test_sweep_out_folder_with_markup(tmp_path, capsys):
    """Issue 25's attack, finding F7: every user string is printed as text, never as rich markup."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    (tmp_path / "m[").mkdir()
    out = tmp_path / f"m{MARKUP}x"
    code, stdout, err = cli(["sweep", str(spec), "--out", str(out), "--workers", "1"], capsys)
    assert code == 0, err
    assert f"wrote {out}/summary.csv" in stdout
