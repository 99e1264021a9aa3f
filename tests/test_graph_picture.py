"""``cogarch graph draw`` pictures that read right, checked on the drawn coordinates: no edge
passes through a node box other than its two ends, each abstract pain sits right beside the
resource it is about, every edge has an arrowhead (and a weight unless it is an ``about``), the
picture has a legend; on the household and two-pain worlds, a branching world with long and
wrapped edges, a learned graph with unreached nodes and a capped 1,000-level chain."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import networkx as nx
import pytest
from cli_helpers import cli
from graph_samples import learned_sample
from picture_checks import svg_problems

from cogarch.concepts import abstract_id, add_edge, goal_id, new_graph, pain_id, resource_id
from cogarch.concepts.evaluation import truth_graph
from cogarch.graphio import write_graph
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.loader import load_scenario
from cogarch.world.rules import compile_rules

ROOT = Path(__file__).resolve().parent.parent
NS = {"s": "http://www.w3.org/2000/svg"}


def world(name: str) -> nx.DiGraph:
    g = truth_graph(compile_rules(load_scenario(ROOT / "scenarios" / f"{name}.yaml")))
    g.graph["scenario"] = name
    return g


def branching() -> nx.DiGraph:
    """Two pains; hunger's chain is 14 rules deep (the picture wraps into columns), five goals
    relieve thirst, the deepest goal also consumes the first resource (an edge across 26 rows
    and a column), and two goals no pain reaches share a resource (edges within one row)."""
    g = new_graph(scenario="branching")
    add_edge(g, goal_id("M0", "S0"), pain_id("hunger"), "relieves", weight=0.9)
    for i in range(13):
        res = f"r{i}"
        add_edge(g, goal_id(f"M{i}", f"S{i}"), resource_id(res), "consumes", weight=0.5)
        add_edge(g, abstract_id(res), resource_id(res), "about", weight=1.0)
        add_edge(g, goal_id(f"M{i + 1}", f"S{i + 1}"), resource_id(res), "restores", weight=0.7)
    add_edge(g, goal_id("M13", "S13"), resource_id("r0"), "consumes", weight=0.2)
    for k in range(5):
        add_edge(g, goal_id(f"Drink{k}", "Spring"), pain_id("thirst"), "relieves", weight=0.3)
        add_edge(g, goal_id(f"Drink{k}", "Spring"), resource_id(f"w{k}"), "consumes", weight=0.4)
    add_edge(g, goal_id("Drink4", "Spring"), resource_id("r1"), "consumes", weight=0.6)
    add_edge(g, goal_id("Kick", "Rock"), resource_id("pebbles"), "consumes", weight=0.1)
    add_edge(g, goal_id("Toss", "Rock"), resource_id("pebbles"), "consumes", weight=0.1)
    add_edge(g, goal_id("Toss", "Rock"), resource_id("dust"), "consumes", weight=0.1)
    add_edge(g, goal_id("Kick", "Rock"), resource_id("dust"), "consumes", weight=0.1)
    return g


def chain_1000() -> nx.DiGraph:
    g = truth_graph(compile_rules(chain_scenario(1000)))
    g.graph["scenario"] = "chain-1000"
    return g


GRAPHS = {"household": lambda: world("household"), "two-pains": lambda: world("two-pains"),
          "branching": branching, "learned-sample": learned_sample, "chain-1000": chain_1000}


@pytest.mark.parametrize("name", list(GRAPHS))
def test_no_edge_passes_through_a_node_box(name, tmp_path, capsys):
    graph = GRAPHS[name]()
    src = tmp_path / "g.json"
    write_graph(graph, src)
    out = tmp_path / "g.svg"
    extra = ["--max-nodes", "150"] if name == "chain-1000" else []
    code, stdout, err = cli(["graph", "draw", str(src), str(out), *extra], capsys)
    assert code == 0, err
    found, boxes, edges = svg_problems(out)
    assert found == []
    assert boxes >= (150 if name == "chain-1000" else graph.number_of_nodes()) - 1
    assert edges >= (100 if name == "chain-1000" else graph.number_of_edges())
    root = ET.parse(out).getroot()
    groups = root.findall(".//s:g[@class='e']", NS)
    assert all(g.find("s:polygon[@class='a']", NS) is not None for g in groups)  # arrowheads
    weights = root.findall(".//s:g[@class='e']/s:text[@class='w']", NS)
    about = sum(1 for u, v, d in graph.edges(data=True) if d["kind"] == "about")
    assert len(weights) == edges - about or name == "chain-1000"
    legend = " ".join(t.text or "" for t in root.findall(".//s:g[@class='legend']/s:text", NS))
    for words in ("primitive pain", "abstract pain", "resource", "goal", "relieves",
                  "restores", "consumes", "about", "weight"):
        assert words in legend


def _boxes(path: Path) -> dict[str, tuple[float, float, float, float]]:
    root = ET.parse(path).getroot()
    out = {}
    for g in root.iterfind(".//s:g[@class='n']", NS):
        r = g.find("s:rect", NS)
        assert r is not None
        out[g.find("s:title", NS).text] = tuple(  # type: ignore[union-attr]
            float(r.attrib[k]) for k in ("x", "y", "width", "height"))
    return out


@pytest.mark.parametrize("name", ["household", "two-pains", "branching"])
def test_each_abstract_pain_sits_beside_its_resource(name, tmp_path, capsys):
    graph = GRAPHS[name]()
    src, out = tmp_path / "g.json", tmp_path / "g.svg"
    write_graph(graph, src)
    assert cli(["graph", "draw", str(src), str(out)], capsys)[0] == 0
    boxes = _boxes(out)
    pairs = [(u, v) for u, v, d in graph.edges(data=True) if d["kind"] == "about"]
    assert pairs
    for a, r in pairs:
        ax, ay, aw, _ = boxes[a]
        rx, ry, rw, _ = boxes[r]
        assert ay == ry, (a, r)  # one row
        lo, hi = min(ax + aw, rx + rw), max(ax, rx)
        between = [n for n, (x, y, w, _) in boxes.items()
                   if y == ay and n not in (a, r) and x < hi and x + w > lo]
        assert between == [], (a, r, between)  # neighbours: the about edge passes nothing


def test_the_household_picture_is_what_the_issue_asked(tmp_path, capsys):
    """The shipped household world: lack of water beside water, not across money."""
    src, out = tmp_path / "g.json", tmp_path / "g.svg"
    write_graph(world("household"), src)
    code, stdout, _ = cli(["graph", "draw", str(src), str(out)], capsys)
    assert code == 0
    assert "4 goal levels in 8 rows" in stdout
    boxes = _boxes(out)
    water, lack, money = (boxes[n] for n in
                          ("resource:water", "abstract:water", "resource:money"))
    assert water[1] == lack[1] == money[1]
    assert not (min(water[0], lack[0]) < money[0] < max(water[0], lack[0]))


def test_png_is_the_same_picture_and_deterministic(tmp_path, capsys):
    from cogarch.report.geometry import picture
    from cogarch.report.hierarchy import layout

    src = tmp_path / "g.json"
    write_graph(branching(), src)
    for name in ("a.png", "b.png"):
        assert cli(["graph", "draw", str(src), str(tmp_path / name)], capsys)[0] == 0
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    import matplotlib.image as mpimg

    pic = picture(branching(), layout(branching()), title="t")
    height, width = mpimg.imread(tmp_path / "a.png").shape[:2]
    assert (width, height) == (round(pic.width), round(pic.height))


def test_a_long_chain_wraps_into_columns_that_use_the_width():
    from cogarch.report.hierarchy import layout

    lay = layout(truth_graph(compile_rules(chain_scenario(18))))
    assert lay.rows == 36 and lay.goal_levels == 18
    assert len(lay.columns) >= 2 and lay.rows_per_column < 36
    short = layout(truth_graph(compile_rules(chain_scenario(4))))
    assert len(short.columns) == 1


def test_the_check_finds_a_line_through_a_box():
    from picture_checks import problems

    boxes = {"a": (0.0, 0.0, 40.0, 20.0), "b": (100.0, 0.0, 40.0, 20.0),
             "c": (200.0, 0.0, 40.0, 20.0)}
    # a -> c straight along the row: through b (the picture the issue showed)
    found = problems(boxes, [("a", "c", [(40.0, 10.0), (190.0, 10.0)],
                              [(200.0, 10.0), (191.0, 6.0), (191.0, 14.0)])])
    assert found == ["a->c passes through b's box: (40.0, 10.0) to (190.0, 10.0)"]
    # a -> b under the row: clear of every box
    assert problems(boxes, [("a", "b", [(20.0, 20.0), (20.0, 40.0), (120.0, 40.0),
                                        (120.0, 29.0)],
                             [(120.0, 20.0), (116.0, 29.0), (124.0, 29.0)])]) == []
