"""cogarch run's trace and graph flags, and cogarch trace show, end to end on the ML agent."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from cli_helpers import cli
from graph_samples import paper6_truth

from cogarch.graphio import read_graph, write_graph
from cogarch.trace import StepSelector, read_trace

ROOT = Path(__file__).resolve().parent.parent
HEAD = re.compile(r"^step (\d+)  ml  \S+  (planned|exploring|curious|bored)$", re.M)
ML = ["run", "paper-6", "--agent", "ml", "--quiet"]


def heads(text: str) -> list[int]:
    return [int(m[1]) for m in HEAD.finditer(text)]


def test_trace_prints_every_step(capsys):
    code, out, _ = cli([*ML, "--steps", "30", "--trace"], capsys)
    assert code == 0
    assert heads(out) == list(range(30))
    assert "hunger" in out and "learned  + " in out


def test_trace_steps_windows_and_implies_trace(capsys):
    code, out, _ = cli([*ML, "--steps", "30", "--trace-steps", "5:9"], capsys)
    assert code == 0 and heads(out) == [5, 6, 7, 8]


def test_events_level_shows_exactly_the_selected_steps(tmp_path, capsys):
    trace_file = tmp_path / "run.jsonl"
    code, out, _ = cli([*ML, "--steps", "400", "--trace-level", "events", "--trace-file",
                        str(trace_file)], capsys)
    assert code == 0
    events = read_trace(trace_file).events
    assert len(events) == 400  # the file keeps every step
    select = StepSelector(level="events")
    expected = [e.step for e in events if select(e)]
    assert heads(out) == expected
    assert 0 < len(expected) < 400


def test_trace_show_renders_a_saved_trace_like_the_run(tmp_path, capsys):
    trace_file = tmp_path / "run.jsonl"
    code, live_out, _ = cli([*ML, "--steps", "60", "--trace", "--trace-file", str(trace_file)],
                            capsys)
    assert code == 0
    code, shown, _ = cli(["trace", "show", str(trace_file)], capsys)
    assert code == 0
    first, rest = shown.split("\n", 1)
    assert first == "trace of ml on paper-6 (graded, seed 1): 60 steps"
    assert rest == live_out
    code, shown, _ = cli(["trace", "show", str(trace_file), "--events", "--steps", "10:"], capsys)
    assert code == 0 and all(s >= 10 for s in heads(shown))


def test_trace_show_counts_events_where_they_are_not_the_runs_steps(tmp_path, capsys):
    # A Crafter macro runs several primitive steps as one event, and a stopped run ends early:
    # the first line must not call the events steps (a 300-step macro run said "104 steps").
    trace_file = tmp_path / "run.jsonl"
    assert cli([*ML, "--steps", "20", "--trace-file", str(trace_file)], capsys)[0] == 0
    lines = trace_file.read_text().splitlines()
    header = json.loads(lines[0])
    trace_file.write_text("\n".join([json.dumps({**header, "steps": 50}), *lines[1:]]) + "\n")
    code, shown, _ = cli(["trace", "show", str(trace_file)], capsys)
    assert code == 0, shown
    assert shown.splitlines()[0].endswith(
        ": 20 events (one per decision; the run was given 50 steps)")


def test_live_dashboard_off_a_terminal_prints_its_last_frame(capsys):
    code, out, _ = cli(["run", "paper-6", "--agent", "ml", "--steps", "500", "--live"], capsys)
    assert code == 0
    assert "ml on paper-6 (graded)" in out
    assert "500 / 500" in out
    assert re.search(r"graph\s+\d+ nodes, \d+ edges", out)
    assert "\x1b[" not in out


def test_save_graph_in_each_format_matches_the_reference_run(tmp_path, capsys):
    # knowledge/paper-6.json is this same run (file defaults), saved by
    # tools/regen/make_knowledge.py.
    reference = read_graph(ROOT / "knowledge" / "paper-6.json")
    for suffix in (".json", ".graphml", ".gexf"):
        path = tmp_path / f"g{suffix}"
        code, _, _ = cli([*ML, "--save-graph", str(path)], capsys)
        assert code == 0
        g = read_graph(path)
        assert dict(g.nodes(data=True)) == dict(reference.nodes(data=True))
        assert {(u, v): d for u, v, d in g.edges(data=True)} == {
            (u, v): d for u, v, d in reference.edges(data=True)}
    for suffix in (".dot", ".mmd"):
        path = tmp_path / f"g{suffix}"
        assert cli([*ML, "--steps", "100", "--save-graph", str(path)], capsys)[0] == 0
        assert "Eat@Food" in path.read_text(encoding="utf-8")


def test_warm_start_is_applied_before_the_first_step(tmp_path, capsys):
    out = tmp_path / "r.json"
    code, _, err = cli(["run", "paper-6", "--agent", "ml", "--mode", "normal", "--steps", "50",
                        "--quiet", "--load-graph", str(ROOT / "knowledge/paper-6.json"),
                        "--out", str(out)], capsys)
    assert code == 0
    assert json.loads(out.read_text())["learned_all_at"] == 0  # complete before the first step
    assert "note: warm start from" in err and "(learned on paper-6)" in err
    assert "ignored" not in err


def test_warm_start_from_another_scenario_ignores_unknown_names(tmp_path, capsys):
    g = paper6_truth()
    g.add_node("goal:Fly@Moon", kind="goal", motor="Fly", sensor="Moon", label="Fly@Moon",
               created_at=-1)
    g.add_edge("goal:Fly@Moon", "pain:hunger", kind="relieves", weight=0.5, tries=0,
               successes=0, created_at=-1)
    path = tmp_path / "foreign.graphml"
    write_graph(g, path)
    code, _, err = cli(["run", "paper-10", "--agent", "ml", "--steps", "20", "--quiet",
                        "--load-graph", str(path)], capsys)
    assert code == 0
    assert "ignored (not in this scenario): " in err
    assert "goal:Fly@Moon" in err and "goal:Fly@Moon -relieves-> pain:hunger" in err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--trace-level", "some"], "--trace-level 'some': expected all or events"),
        (["--trace-steps", "9:3"], "--trace-steps '9:3': B must be greater than A"),
        (["--trace-steps", "x"], "--trace-steps 'x': expected A:B"),
        (["--live", "--trace"], "--live draws a dashboard"),
        (["--trace-file", "{tmp}/run.txt"], "expected a .jsonl file"),
        (["--trace-file", "{tmp}/no/run.jsonl"], "folder {tmp}/no does not exist"),
        (["--save-graph", "{tmp}/g.txt"], "unknown graph format '.txt'"),
        (["--save-graph", "{tmp}/no/g.json"], "does not exist"),
        (["--load-graph", "{tmp}/missing.json"], "missing.json: no such file"),
        (["--load-graph", "{tmp}/bad.json"], "format version 2 is not supported"),
        (["--agent", "random", "--load-graph", "{tmp}/good.json"], "cannot start from a concept"),
        (["--agent", "random", "--save-graph", "{tmp}/g.json"], "keeps no concept graph"),
    ],
)
def test_bad_flags_exit_2_before_the_run_and_write_nothing(tmp_path, capsys, extra, message):
    write_graph(paper6_truth(), tmp_path / "good.json")
    bad = json.loads((tmp_path / "good.json").read_text())
    bad["graph"]["version"] = 2
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    before = set(tmp_path.iterdir())
    argv = ["run", "paper-6", "--agent", "ml", "--steps", "20", "--quiet", "--out",
            str(tmp_path / "r.json"), "--trace-file", str(tmp_path / "t.jsonl")]
    argv += [x.format(tmp=tmp_path) for x in extra]
    code, out, err = cli(argv, capsys)
    assert code == 2, err
    assert message.format(tmp=tmp_path) in err
    assert "Traceback" not in err and out == ""
    assert set(tmp_path.iterdir()) == before


def test_td_falcon_steps_render_q_values_and_td_error(capsys):
    code, out, _ = cli(["run", "paper-6", "--agent", "falcon", "--steps", "20", "--quiet",
                        "--trace"], capsys)
    assert code == 0
    assert len(re.findall(r"^step \d+  falcon  \S+  (exploit|explore)$", out, re.M)) == 20
    assert re.search(r"^  Q        \S+ -?\d\.\d{3}", out, re.M)
    assert re.search(r"^  TD       error [+-]\d\.\d{4}, \d+ categories$", out, re.M)


@pytest.mark.parametrize(
    ("name", "content", "what"),
    [
        ("graph.json", '{\n "directed": true,\n "graph": {"format": "cogarch-concepts"},\n'
         ' "nodes": [\n', "a concept graph"),
        ("graph.graphml", "<?xml version='1.0'?>\n<graphml xmlns='x'>\n", "a concept graph"),
        ("result.json", '{"agent": "ml", "learned_all_at": 3, "mean_pain": 0.1}',
         "a run's result file"),
        ("s.yaml", "format: 1\nname: s\nrules:\n  - {}\n", "a scenario file"),
    ],
)
def test_another_cogarch_file_is_named_for_what_it_is(tmp_path, capsys, name, content, what):
    path = tmp_path / name
    path.write_text(content)
    for extra in ([], ["--steps", "0:5"]):
        code, out, err = cli(["trace", "show", str(path), *extra], capsys)
        assert code == 2 and out == ""
        assert err == (f"error: {path}: this is not a trace (it looks like {what}); a trace is the "
                       "JSON-lines file cogarch run --trace-file writes\n")
