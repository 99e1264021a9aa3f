"""cogarch graph show|check|export, and bad graph files through the CLI: exit 2, one message."""

from __future__ import annotations

import json

import pytest
from cli_helpers import cli
from graph_samples import learned_sample, paper6_truth

from cogarch.graphio import FORMATS, read_graph, write_graph


@pytest.fixture
def learned(tmp_path):
    path = tmp_path / "learned.json"
    write_graph(learned_sample(), path)
    return path


def test_show_is_a_tree_from_the_pain_down_to_the_resources(tmp_path, capsys):
    path = tmp_path / "truth.json"
    write_graph(paper6_truth(), path)
    code, out, _ = cli(["graph", "show", str(path)], capsys)
    assert code == 0
    assert "paper-6, 17 nodes, 16 edges" in " ".join(out.split())
    chain = ["Eat@Food relieves w=1.00 | consumes food w=1.00 | lack of food b=0.00",
             "Buy@Grocery restores w=1.00 | consumes money", "Withdraw@Bank restores",
             "Work@Office restores", "Study@School restores", "Play@Sandbox restores w=1.00"]
    lines = out.splitlines()
    rows = [next(i for i, ln in enumerate(lines) if key.split()[0] in ln) for key in chain]
    # One tree level per chain level: each goal sits below, and right of, the one it serves.
    assert rows == sorted(rows)
    cols = [lines[i].index(key.split()[0]) for i, key in zip(rows, chain, strict=True)]
    assert cols == [4 * (k + 2) for k in range(len(chain))]
    assert any(ln.endswith("└── pain hunger") for ln in lines[:3])
    flat = " ".join(out.replace("│", " ").replace("└──", " ").split())
    for key in chain:
        assert key in flat
    assert "not reached" not in out


def test_show_lists_what_no_pain_reaches(learned, capsys):
    code, out, _ = cli(["graph", "show", str(learned)], capsys)
    assert code == 0
    assert "Withdraw@Bank" not in out.split("not reached from a pain:")[0]
    assert "goal:Withdraw@Bank" in out.split("not reached from a pain:")[1]
    assert "nothing known restores money" in out  # money: only consumed in the sample


def test_check_a_complete_graph_exits_0(tmp_path, capsys):
    path = tmp_path / "truth.graphml"
    write_graph(paper6_truth(), path)
    code, out, _ = cli(["graph", "check", str(path), "paper-6"], capsys)
    assert code == 0
    assert "6 of 6 rules learned" in out
    assert "extra" not in out


def test_check_reports_learned_missing_wrong_and_extra(learned, capsys):
    code, out, _ = cli(["graph", "check", str(learned), "paper-6"], capsys)
    assert code == 1
    rows = {ln.split("│")[1].strip(): ln for ln in out.splitlines() if ln.count("│") >= 3}
    assert "learned" in rows["Eat@Food"] and "learned" in rows["Buy@Grocery"]
    # The sample's Withdraw@Bank consumes money, where the rule restores it.
    assert "wrong" in rows["Withdraw@Bank"]
    assert "expected restores" in " ".join(out.split())
    assert "missing" in rows["Work@Office"] and "missing" in rows["Play@Sandbox"]
    assert "2 of 6 rules learned" in out
    assert "1 extra edge (match no rule):\n  goal:Play@Food -restores-> resource:food" in out


def test_check_notes_a_graph_from_another_scenario(learned, capsys):
    code, out, err = cli(["graph", "check", str(learned), "paper-10"], capsys)
    assert code == 1
    assert "learned on 'paper-6', checked against 'paper-10'" in err
    assert "2 of 10 rules learned" in out


@pytest.mark.parametrize("suffix", list(FORMATS))
def test_export_to_every_format(learned, tmp_path, suffix, capsys):
    out_path = tmp_path / f"out{suffix}"
    code, out, _ = cli(["graph", "export", str(learned), str(out_path)], capsys)
    assert code == 0
    assert f"wrote {out_path}" in out
    if FORMATS[suffix].readable:
        back = read_graph(out_path)
        assert set(back.edges) == set(learned_sample().edges)
    else:
        assert out_path.read_text(encoding="utf-8").count("goal:Eat@Food") >= 1


def _bad_files(tmp_path):
    """(path, expected message) for each way a graph file can be bad."""
    good = json.loads((lambda p: (write_graph(paper6_truth(), p), p.read_text())[1])(
        tmp_path / "good.json"))
    cases = []

    def add(name: str, content: bytes | str, message: str) -> None:
        p = tmp_path / name
        p.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
        cases.append((p, message))

    add("wrong-format.json", json.dumps({**good, "graph": {**good["graph"], "format": "x"}}),
        "format is 'x', expected 'cogarch-concepts'")
    add("wrong-version.json", json.dumps({**good, "graph": {**good["graph"], "version": 7}}),
        "format version 7 is not supported (this cogarch reads version 1)")
    no_weight = json.loads(json.dumps(good))
    del no_weight["edges"][0]["weight"]
    add("missing-weight.json", json.dumps(no_weight), "missing field 'weight'")
    add("no-nodes.json", json.dumps({"graph": {}, "edges": []}), "missing field 'nodes'")
    add("latin1.json", json.dumps(good).replace("hunger", "hunger\u00e9").encode("latin-1"),
        "not UTF-8 text")
    add("truncated.json", json.dumps(good)[:200], "not valid JSON")
    add("not-xml.graphml", "this is not xml", "not valid XML")
    add("other.gexf", "<gexf><graph/></gexf>", "not a readable GEXF graph")
    add("picture.png", b"\x89PNG\r\n", "unknown graph format '.png'")
    add("drawing.dot", "digraph {}", "written, not read")
    return cases


@pytest.mark.parametrize("command", ["show", "check", "export"])
def test_bad_graph_files_exit_2_with_a_clear_message(tmp_path, capsys, command):
    for path, message in _bad_files(tmp_path):
        argv = {"show": ["graph", "show", str(path)],
                "check": ["graph", "check", str(path), "paper-6"],
                "export": ["graph", "export", str(path), str(tmp_path / "o.json")]}[command]
        code, out, err = cli(argv, capsys)
        assert code == 2, (path.name, out, err)
        assert message in err, (path.name, err)
        assert err.startswith("error: ") and "Traceback" not in err
        assert not (tmp_path / "o.json").exists()


def test_export_refuses_an_unknown_output_suffix_before_reading(learned, tmp_path, capsys):
    code, _, err = cli(["graph", "export", str(learned), str(tmp_path / "g.txt")], capsys)
    assert code == 2 and "unknown graph format '.txt'" in err
    code, _, err = cli(["graph", "export", str(learned), str(tmp_path / "no" / "g.json")], capsys)
    assert code == 2 and "does not exist" in err


def test_subprocess_gives_no_traceback(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe")
    proc = subprocess.run([sys.executable, "-m", "cogarch", "graph", "show", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "not UTF-8 text" in proc.stderr and "Traceback" not in proc.stderr
