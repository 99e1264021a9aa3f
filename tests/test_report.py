"""cogarch report and cogarch graph draw without a browser: content, escaping, bounds, bad input.

The pages' behaviour in a real browser is tests/test_report_browser.py's.
"""

from __future__ import annotations

import json
import re
import sys
from html.parser import HTMLParser
from pathlib import Path

import networkx as nx
import pytest
from cli_helpers import cli
from report_samples import GOAL, HOSTILE, hostile_trace

from cogarch.concepts import abstract_id, add_edge, goal_id, new_graph, pain_id, resource_id
from cogarch.graphio import read_graph, write_graph
from cogarch.trace import StepSelector, read_trace

pytest.importorskip("plotly", reason="the report extra (plotly) is not installed")

ROOT = Path(__file__).resolve().parent.parent


class _Page(HTMLParser):
    """The scripts of a page (their text) and its visible text."""

    def __init__(self) -> None:
        super().__init__()
        self.scripts: list[tuple[dict[str, str | None], str]] = []
        self.text: list[str] = []
        self._in: dict[str, str | None] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "script":
            self._in = dict(attrs)
            self.scripts.append((self._in, ""))

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._in = None

    def handle_data(self, data: str) -> None:
        if self._in is not None:
            attrs, text = self.scripts[-1]
            self.scripts[-1] = (attrs, text + data)
        else:
            self.text.append(data)


def parse(path: Path) -> _Page:
    p = _Page()
    p.feed(path.read_text(encoding="utf-8"))
    return p


@pytest.fixture(scope="module")
def ml_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("trace") / "run.jsonl"
    from cogarch.cli.main import main  # noqa: F401 (the commands register on first use)

    argv = sys.argv
    sys.argv = ["cogarch", "run", "paper-6", "--steps", "800", "--trace-file", str(path),
                "--quiet"]
    try:
        main()
    except SystemExit as exc:
        assert not exc.code
    finally:
        sys.argv = argv
    return path


def run_data(page: Path) -> dict:
    scripts = [t for a, t in parse(page).scripts if a.get("id") == "run-data"]
    assert len(scripts) == 1
    return json.loads(scripts[0])


def test_run_page_holds_every_step_every_event_and_the_graph(ml_trace, tmp_path, capsys):
    out = tmp_path / "run.html"
    code, stdout, err = cli(["report", str(ml_trace), "--out", str(out)], capsys)
    assert code == 0, err
    assert "open it in a browser" in stdout
    data = run_data(out)
    trace = read_trace(ml_trace)
    assert data["n"] == len(trace.events) == 800
    assert len(data["rows"]) == 800
    strings = data["strings"]
    # the scrubber's texts are the trace's, step by step
    for event in (trace.events[0], trace.events[508]):
        row = data["rows"][event.step]
        assert strings[row[0]] == event.action
    selector = StepSelector(level="events")
    want = [e.step for e in trace.events if selector(e)]
    assert [e["step"] for e in data["events"]] == want
    assert 508 in want  # hunger's first win: a planned step
    # the graph grows: at step 0 only hunger, at the end the goals learned so far
    at = dict(zip(data["graph"]["ids"], data["graph"]["at"], strict=True))
    assert at["pain:hunger"] == 0 and at["goal:Eat@Food"] == 1
    assert at["goal:Withdraw@Bank"] == 511
    # the stage changes of graded paper-6, from its rule table
    assert data["stages"] == [500]  # the stage changes within the run's 800 steps
    # a trace that ends with its record: the page reads the run's results, recomputes none
    text = " ".join(parse(out).text)
    assert trace.record is not None
    assert "the trace's record" in text and str(trace.record["tail_pain"]) in text
    assert "tail pain (from the trace)" not in text and "recomputed" not in text


def test_an_older_trace_without_its_record_is_summarised_from_its_steps(ml_trace, tmp_path,
                                                                        capsys):
    lines = ml_trace.read_text().splitlines(keepends=True)
    assert lines[-1].startswith('{"record":')
    old = tmp_path / "old.jsonl"
    old.write_text("".join(lines[:-1]))  # as cogarch wrote traces before they held records
    out = tmp_path / "run.html"
    code, _, err = cli(["report", str(old), "--out", str(out)], capsys)
    assert code == 0, err
    text = " ".join(parse(out).text)
    assert "learned_all_at (from the trace)" in text and "tail pain (from the trace)" in text
    assert "does not end with its run's record" in text and "recomputed" in text
    assert "the trace's record" not in text


def test_run_page_why_line_is_explains(ml_trace, tmp_path, capsys):
    """The why line comes from cogarch.trace.explain.why, as trace show prints it."""
    from cogarch.trace.explain import why

    out = tmp_path / "run.html"
    assert cli(["report", str(ml_trace), "--out", str(out)], capsys)[0] == 0
    data = run_data(out)
    trace = read_trace(ml_trace)
    for event in trace.events[500:520]:
        assert data["strings"][data["rows"][event.step][2]] == why(event)


def test_record_gives_the_exact_summary(ml_trace, tmp_path, capsys):
    record = tmp_path / "r.json"
    record.write_text(json.dumps({"agent": "ml", "tail_pain": 0.123456, "learned_all_at": None,
                                  "converged_at": 7, "overrides": {"eta": 0.3}}))
    out = tmp_path / "run.html"
    code, _, err = cli(["report", str(ml_trace), "--out", str(out), "--record", str(record)],
                       capsys)
    assert code == 0, err
    text = " ".join(parse(out).text)
    assert "0.123456" in text and "eta=0.3" in text and "never" in text


def test_user_strings_are_escaped(tmp_path, capsys):
    trace = hostile_trace(tmp_path / "evil.jsonl")
    out = tmp_path / "evil.html"
    code, _, err = cli(["report", str(trace), "--out", str(out)], capsys)
    assert code == 0, err
    page = parse(out)
    # exactly the page's own three script elements: plotly.js, the data island, the page script
    assert len(page.scripts) == 3
    island = next(t for a, t in page.scripts if a.get("id") == "run-data")
    assert "<" not in island and ">" not in island
    assert GOAL in json.loads(island)["graph"]["ids"]
    html_text = out.read_text(encoding="utf-8")
    assert html_text.count("<script") == 3 and html_text.count("</script>") == 3
    assert "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;" in html_text
    assert HOSTILE in "".join(page.text)  # shown as text, not run


def test_pages_forbid_every_request(tmp_path, capsys):
    out = tmp_path / "evil.html"
    assert cli(["report", str(hostile_trace(tmp_path / "t.jsonl")), "--out", str(out)],
               capsys)[0] == 0
    head = out.read_text(encoding="utf-8")[:2000]
    assert "Content-Security-Policy" in head and "default-src 'none'" in head
    markup = re.sub(r"<script[^>]*>.*?</script>", "", out.read_text(encoding="utf-8"), flags=re.S)
    assert not re.search(r"""(src|href)=["']?(https?:|//)""", markup)  # (plotly.js names
    # its web site in strings; the browser test checks no request is made)


@pytest.mark.parametrize("content, says", [
    ("hello\n", "not JSON"),
    ('{"format": "something-else"}\n', "not a cogarch trace"),
    ("", "empty file"),
])
def test_bad_trace_exits_2(tmp_path, capsys, content, says):
    bad = tmp_path / "bad.jsonl"
    bad.write_text(content)
    out = tmp_path / "out.html"
    code, _, err = cli(["report", str(bad), "--out", str(out)], capsys)
    assert code == 2 and "Traceback" not in err
    assert str(bad) in err and (says in err or "not" in err), err
    assert not out.exists()


def test_truncated_trace_exits_2_naming_the_line(ml_trace, tmp_path, capsys):
    raw = ml_trace.read_bytes()
    cut = tmp_path / "cut.jsonl"
    cut.write_bytes(raw[: len(raw) // 2])  # ends in the middle of an event
    out = tmp_path / "out.html"
    code, _, err = cli(["report", str(cut), "--out", str(out)], capsys)
    assert code == 2 and "Traceback" not in err
    assert re.search(rf"{re.escape(str(cut))}:\d+:", err), err
    assert not out.exists()


def test_trace_with_a_gap_exits_2(ml_trace, tmp_path, capsys):
    lines = ml_trace.read_text().splitlines(keepends=True)
    gap = tmp_path / "gap.jsonl"
    gap.write_text("".join(lines[:10] + lines[20:]))
    code, _, err = cli(["report", str(gap), "--out", str(tmp_path / "o.html")], capsys)
    # The trace reader names the line and the step that breaks the order.
    assert code == 2 and "gap.jsonl:11: step 19 where step 9 belongs" in err
    assert not (tmp_path / "o.html").exists()


def test_folder_that_is_not_a_compare_exits_2(tmp_path, capsys):
    (tmp_path / "some").mkdir()
    (tmp_path / "some" / "x.txt").write_text("hi")
    out = tmp_path / "o.html"
    code, _, err = cli(["report", str(tmp_path / "some"), "--out", str(out)], capsys)
    assert code == 2 and "not a compare or sweep folder" in err and not out.exists()
    (tmp_path / "some" / "manifest.json").write_text('{"kind": "other"}')
    code, _, err = cli(["report", str(tmp_path / "some"), "--out", str(out)], capsys)
    assert code == 2 and "not a cogarch sweep manifest" in err


def test_a_fifo_in_a_folder_is_refused_at_once_not_read(tmp_path, capsys):
    """The folder page reads its files as every cogarch reader does: regular files only."""
    import os

    (tmp_path / "some" / "runs").mkdir(parents=True)
    os.mkfifo(tmp_path / "some" / "manifest.json")  # a plain read would block forever
    out = tmp_path / "o.html"
    code, _, err = cli(["report", str(tmp_path / "some"), "--out", str(out)], capsys)
    assert code == 2 and "manifest.json: cannot read: is a FIFO" in err and not out.exists()


@pytest.fixture(scope="module")
def compare_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from cogarch.experiments.compare import compare
    from cogarch.scenario.builtin import builtin_scenario

    out = tmp_path_factory.mktemp("cmp") / "cmp"
    compare(builtin_scenario("paper-6"), agents=["ml", "random"], seeds=2, steps=400,
            out_dir=out)
    return out


def test_compare_page_has_every_agent_band_table_and_links(compare_dir, tmp_path, capsys):
    out = tmp_path / "pages" / "cmp.html"
    out.parent.mkdir()
    code, _, err = cli(["report", str(compare_dir), "--out", str(out)], capsys)
    assert code == 0, err
    page = parse(out)
    charts = json.loads(next(t for a, t in page.scripts if a.get("id") == "compare-data"))
    assert [c["id"] for c in charts] == ["pain0", "ratio0"]
    names = [t.get("name", "") for t in charts[0]["traces"]]
    assert any(n.startswith("ml ") for n in names) and any(n.startswith("random ") for n in names)
    assert any("random / ml" == t.get("name") for t in charts[1]["traces"])
    html_text = out.read_text(encoding="utf-8")
    links = re.findall(r'href="([^"]+\.json)"', html_text)
    assert len(links) == 4
    for link in links:  # relative to the page, so they open from disk
        assert (out.parent / link).resolve().is_file()
    assert "tail / ml" in html_text


def test_damaged_record_exits_2(compare_dir, tmp_path, capsys):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(compare_dir, copy)
    run = sorted((copy / "runs").glob("*.json"))[0]
    data = json.loads(run.read_text())
    data["tail_pain"] = 0.0001
    run.write_text(json.dumps(data))
    out = tmp_path / "o.html"
    code, _, err = cli(["report", str(copy), "--out", str(out)], capsys)
    assert code == 2 and run.name in err and "checksum" in err and not out.exists()


def test_missing_extra_exits_2_with_the_hint(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "plotly", None)  # import plotly raises ImportError
    trace = hostile_trace(tmp_path / "t.jsonl")
    code, _, err = cli(["report", str(trace), "--out", str(tmp_path / "o.html")], capsys)
    assert code == 2 and "pip install 'cogarch[report]'" in err


# -- graph draw ---------------------------------------------------------------------------------


def test_draw_paper18_in_every_format(tmp_path, capsys):
    graph = ROOT / "knowledge" / "paper-18.json"
    for suffix, magic in ((".svg", b"<?xml"), (".png", b"\x89PNG"), (".html", b"<!DOCTYPE")):
        out = tmp_path / f"g{suffix}"
        code, stdout, err = cli(["graph", "draw", str(graph), str(out)], capsys)
        assert code == 0, err
        assert out.read_bytes().startswith(magic)
        assert "53 of 53 nodes, 18 goal levels in 36 rows" in stdout
    svg = (tmp_path / "g.svg").read_text()
    assert "Build@Workshop" in svg or "Build@Workshop" in (tmp_path / "g.html").read_text()


def test_draw_is_deterministic(tmp_path, capsys):
    graph = ROOT / "knowledge" / "paper-6.json"
    for name in ("a.svg", "b.svg", "a.png", "b.png"):
        assert cli(["graph", "draw", str(graph), str(tmp_path / name)], capsys)[0] == 0
    assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def chain(levels: int) -> nx.DiGraph:
    """A chain of ``levels`` rules: hunger <- M0@S0 -consumes-> r0 <- M1@S1 -consumes-> r1 ..."""
    g = new_graph(scenario=f"chain-{levels}")
    add_edge(g, goal_id("M0", "S0"), pain_id("hunger"), "relieves", weight=1.0)
    for i in range(levels - 1):
        res = f"r{i}"
        add_edge(g, goal_id(f"M{i}", f"S{i}"), resource_id(res), "consumes", weight=1.0)
        add_edge(g, abstract_id(res), resource_id(res), "about", weight=1.0)
        add_edge(g, goal_id(f"M{i + 1}", f"S{i + 1}"), resource_id(res), "restores", weight=1.0)
    return g


def test_hierarchy_levels_follow_the_dependencies():
    from cogarch.report.hierarchy import layout, levels

    g = chain(4)
    lv = levels(g)
    assert lv[pain_id("hunger")] == 0
    assert lv[goal_id("M0", "S0")] == 1
    assert lv[resource_id("r0")] == lv[abstract_id("r0")] == 2
    assert lv[goal_id("M1", "S1")] == 3
    lay = layout(g)
    ys = {n: y for n, (_, y) in lay.pos.items()}
    assert ys[pain_id("hunger")] < ys[goal_id("M0", "S0")] < ys[resource_id("r0")]
    assert lay.note == ""


def test_large_graph_is_capped_with_a_note(tmp_path, capsys):
    big = tmp_path / "big.json"
    write_graph(chain(1000), big)
    out = tmp_path / "big.png"
    code, stdout, err = cli(["graph", "draw", str(big), str(out), "--max-nodes", "120"], capsys)
    assert code == 0, err
    assert "not drawn" in stdout and "of 2,999 nodes" in stdout
    from cogarch.report.hierarchy import layout

    lay = layout(read_graph(big), max_nodes=120)
    assert len(lay.pos) <= 120 and "not drawn" in lay.note


def test_wide_level_collapses_into_more():
    from cogarch.report.hierarchy import MORE, layout

    g = new_graph()
    for i in range(100):
        add_edge(g, goal_id(f"M{i}", "S"), pain_id("hunger"), "relieves", weight=0.5)
    lay = layout(g, max_row=10)
    stand_ins = [n for n in lay.pos if n.startswith(MORE)]
    assert len(stand_ins) == 1 and lay.more[stand_ins[0]] == 90


def test_draw_bad_input_exits_2(tmp_path, capsys):
    graph = ROOT / "knowledge" / "paper-6.json"
    code, _, err = cli(["graph", "draw", str(graph), str(tmp_path / "g.jpg")], capsys)
    assert code == 2 and "unknown picture format" in err
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    code, _, err = cli(["graph", "draw", str(bad), str(tmp_path / "g.svg")], capsys)
    assert code == 2 and str(bad) in err and not (tmp_path / "g.svg").exists()


def test_window_shows_its_steps_with_the_graph_learned_before(ml_trace, tmp_path, capsys):
    out = tmp_path / "w.html"
    code, _, err = cli(["report", str(ml_trace), "--out", str(out), "--steps", "500:510"], capsys)
    assert code == 0, err
    data = run_data(out)
    assert data["first"] == 500 and data["n"] == 10 and len(data["rows"]) == 10
    assert [e["step"] for e in data["events"]] == [507, 508]  # as over the whole run
    at = dict(zip(data["graph"]["ids"], data["graph"]["at"], strict=True))
    assert at["goal:Eat@Food"] == 1 and "goal:Withdraw@Bank" not in at  # learned at 511
    assert data["stages"] == [500]
    code, _, err = cli(["report", str(ml_trace), "--out", str(out), "--steps", "900:"], capsys)
    assert code == 2 and "no step of the trace" in err


def test_too_long_a_run_asks_for_a_window(ml_trace, tmp_path, capsys, monkeypatch):
    from cogarch.report import run_page

    monkeypatch.setattr(run_page, "MAX_PAGE_STEPS", 300)
    out = tmp_path / "o.html"
    code, _, err = cli(["report", str(ml_trace), "--out", str(out)], capsys)
    assert code == 2 and "--steps A:B" in err and not out.exists()
    code, _, err = cli(["report", str(ml_trace), "--out", str(out), "--steps", "100:350"], capsys)
    assert code == 0, err


def test_unfinished_sweep_is_reported_with_a_note(compare_dir, tmp_path, capsys):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(compare_dir, copy)
    sorted((copy / "runs").glob("*random*.json"))[0].unlink()
    out = tmp_path / "o.html"
    code, _, err = cli(["report", str(copy), "--out", str(out)], capsys)
    assert code == 0, err
    text = " ".join(parse(out).text)
    assert "1 of 4 planned runs have no record yet" in text


def test_draw_without_matplotlib_exits_2_with_the_hint(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.backends.backend_agg", None)
    graph = ROOT / "knowledge" / "paper-6.json"
    code, _, err = cli(["graph", "draw", str(graph), str(tmp_path / "g.png")], capsys)
    assert code == 2 and "pip install 'cogarch[report]'" in err
    assert not (tmp_path / "g.png").exists()
    code, _, err = cli(["graph", "draw", str(graph), str(tmp_path / "g.html")], capsys)
    assert code == 0, err  # the html picture needs neither matplotlib nor plotly


def test_agent_without_a_graph_says_so(tmp_path, capsys):
    trace = tmp_path / "falcon.jsonl"
    code, _, err = cli(["run", "paper-6", "--agent", "falcon", "--steps", "60", "--trace-file",
                        str(trace), "--quiet"], capsys)
    assert code == 0, err
    out = tmp_path / "f.html"
    assert cli(["report", str(trace), "--out", str(out)], capsys)[0] == 0
    text = " ".join(parse(out).text)
    assert "this agent keeps no concept graph (it made" in text
    data = run_data(out)
    assert data["abstract"] is False and data["rows"][0][6]  # its Q values are shown


def test_curves_stay_bounded_without_a_step_count(ml_trace, tmp_path, capsys, monkeypatch):
    from cogarch.report import run_page

    monkeypatch.setattr(run_page, "MAX_POINTS", 50)
    lines = ml_trace.read_text().splitlines(keepends=True)
    header = json.loads(lines[0])
    del header["steps"]  # a hand-made header: the length is known only at the end
    bare = tmp_path / "bare.jsonl"
    bare.write_text(json.dumps(header) + "\n" + "".join(lines[1:]))
    out = tmp_path / "o.html"
    assert cli(["report", str(bare), "--out", str(out)], capsys)[0] == 0
    data = run_data(out)
    assert all(len(t["x"]) <= 50 for t in data["traces"])
    assert max(len(t["x"]) for t in data["traces"]) > 25
    empty = tmp_path / "empty.jsonl"
    empty.write_text(lines[0])
    code, _, err = cli(["report", str(empty), "--out", str(out)], capsys)
    assert code == 2 and "holds no steps" in err


def test_sweep_page_has_one_section_per_scenario(tmp_path, capsys):
    folder = tmp_path / "sw"
    code, _, err = cli(["sweep", "--levels", "2,3", "--agents", "ml,random", "--seeds", "2",
                        "--steps", "300", "--out", str(folder), "--quiet"], capsys)
    assert code == 0, err
    out = tmp_path / "sw.html"
    assert cli(["report", str(folder), "--out", str(out)], capsys)[0] == 0
    page = parse(out)
    charts = json.loads(next(t for a, t in page.scripts if a.get("id") == "compare-data"))
    assert [c["id"] for c in charts] == ["pain0", "ratio0", "pain1", "ratio1"]
    text = " ".join(page.text)
    assert "cogarch sweep" in text and "paper-2 (graded)" in text and "paper-3 (graded)" in text


def _own_pain_names(trace: Path, out: Path) -> None:
    """``trace`` with its primitive pains named as a plug-in may name them: not node ids."""
    lines = trace.read_text(encoding="utf-8").splitlines()
    events = []
    for line in lines[1:]:
        event = json.loads(line)
        for p in event.get("pains", ()):  # the run's record, the last line, has none
            if p["primitive"]:
                p["name"] = p["name"].removeprefix("pain:")
        events.append(json.dumps(event))
    out.write_text("\n".join([lines[0], *events]) + "\n", encoding="utf-8")


def test_a_trace_whose_pains_are_not_node_ids_gets_a_page(ml_trace, tmp_path, capsys):
    """Issue 32 A2: pain names outside the concept schema are charted, not a traceback."""
    trace = tmp_path / "own.jsonl"
    _own_pain_names(ml_trace, trace)
    page = tmp_path / "p.html"
    code, _, err = cli(["report", str(trace), "--out", str(page)], capsys)
    assert code == 0, err
    data = run_data(page)
    assert "hunger" in [t["name"] for t in data["traces"]]  # the plug-in's name, charted


def test_report_warns_when_a_custom_scenario_is_not_given(ml_trace, tmp_path, capsys):
    """Issue 32: the command line says what the page says when --scenario is missing."""
    header, *rest = ml_trace.read_text(encoding="utf-8").splitlines()
    own = tmp_path / "own.jsonl"
    own.write_text("\n".join([header.replace('"paper-6"', '"my-world"'), *rest]) + "\n")
    code, _, err = cli(["report", str(own), "--out", str(tmp_path / "p.html")], capsys)
    assert code == 0, err
    assert "note: scenario 'my-world' is not built in" in err and "--scenario FILE" in err
    code, _, err = cli(["report", str(ml_trace), "--out", str(tmp_path / "q.html")], capsys)
    assert code == 0 and "not built in" not in err


# -- charts -------------------------------------------------------------------------------------


def test_ratio_axis_labels_ticks_on_both_sides_of_one():
    from cogarch.report.charts import ratio_axis

    axis = ratio_axis([0.43, 0.8, 1.3, None, float("inf")])
    assert axis["type"] == "log"
    ticks = dict(zip(axis["tickvals"], axis["ticktext"], strict=True))
    assert ticks[1.0] == "1" and ticks[0.5] == "0.5" and ticks[2.0] == "2"
    assert ratio_axis([0.15, 9.0])["ticktext"] == ["0.1", "0.2", "0.5", "1", "2", "5", "10"]
    lo, hi = axis["range"]
    assert 10 ** lo < 0.43 and 10 ** hi > 1.0  # the values and 1 are in view
    wide = ratio_axis([0.001, 1000.0])
    assert "0.001" in wide["ticktext"] and "1000" in wide["ticktext"] and "1" in wide["ticktext"]


def test_palette_does_not_repeat_for_twelve_series():
    from cogarch.report.charts import color, dash

    assert len({color(i) for i in range(12)}) == 12
    assert len({(color(i), dash(i)) for i in range(40)}) == 40


def test_moving_average_is_trailing():
    from cogarch.report.charts import moving_average

    assert moving_average([1.0, 3.0, 5.0, 7.0], 2) == [1.0, 2.0, 4.0, 6.0]


def test_run_chart_has_a_moving_average_over_the_faint_curve(ml_trace, tmp_path, capsys):
    out = tmp_path / "run.html"
    assert cli(["report", str(ml_trace), "--out", str(out)], capsys)[0] == 0
    traces = run_data(out)["traces"]
    hunger = [t for t in traces if t["name"] == "hunger"]
    raw, smooth = hunger
    assert raw["opacity"] < 0.5 and raw["showlegend"] is False and raw["x"] == smooth["x"]
    assert smooth.get("showlegend", True) and smooth["line"]["width"] > raw["line"]["width"]
    jumps = lambda ys: sum(abs(a - b) for a, b in zip(ys, ys[1:]))  # noqa: E731
    assert jumps(smooth["y"]) < jumps(raw["y"]) / 3
    colours = [t["line"]["color"] for t in traces if t.get("showlegend", True)]
    assert len(colours) == len(set(colours))
    assert "moving average over 40 steps" in " ".join("".join(parse(out).text).split())


def test_chart_names_are_plotly_text(tmp_path, capsys):
    from report_samples import BOLD, LINK, markup_folder, markup_trace

    run = tmp_path / "run.html"
    assert cli(["report", str(markup_trace(tmp_path / "t.jsonl")), "--out", str(run)],
               capsys)[0] == 0
    names = [t["name"] for t in run_data(run)["traces"]]
    assert "&lt;a href=\"https://evil.example/x\"&gt;CLICK&lt;/a&gt;" in names
    assert "lack of &lt;b&gt;x&lt;/b&gt; (abstract)" in names
    cmp = tmp_path / "cmp.html"
    assert cli(["report", str(markup_folder(tmp_path / "cmp")), "--out", str(cmp)],
               capsys)[0] == 0
    charts = json.loads(next(t for a, t in parse(cmp).scripts if a.get("id") == "compare-data"))
    texts = [t.get("name", "") for c in charts for t in c["traces"]] + [c["y"] for c in charts]
    assert all("<" not in t and ">" not in t for t in texts)
    assert any(LINK.replace("<", "&lt;").replace(">", "&gt;") in t for t in texts)
    assert BOLD not in " ".join(texts)
    ratio = next(c for c in charts if c["id"].startswith("ratio"))
    assert ratio["one"] and min(ratio["axis"]["tickvals"]) < 1 < max(ratio["axis"]["tickvals"])
