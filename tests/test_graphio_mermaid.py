"""The .mmd format, checked line by line against a strict grammar of the Mermaid we emit.

Mermaid has no Python parser; this grammar is the subset of flowchart syntax documented by
Mermaid (node shapes, piped quoted edge labels, classDef/class, %% comments), so a line outside
it fails the test.
"""

from __future__ import annotations

import re

import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.graphio.mermaid_io import dumps

ID = r"n\d+"
LABEL = r'"(?:[^"#]|#quot;|#35;)*"'
NODE = re.compile(
    rf"^    (?P<id>{ID})(?:\(\[(?P<a>{LABEL})\]\)|\[/(?P<b>{LABEL})/\]|\[\((?P<c>{LABEL})\)\]"
    rf"|\[(?P<d>{LABEL})\])$"
)
ARROW = r"==>|-->|-\.->|--o"
EDGE = re.compile(rf"^    (?P<u>{ID}) (?P<arrow>{ARROW})\|(?P<label>{LABEL})\| (?P<v>{ID})$")
COMMENT = re.compile(r"^ *%% [^\n]*$")
STYLE = r"[a-z-]+:[#\w]+"
CLASSDEF = re.compile(rf"^    classDef (pain|abstract|resource|goal) {STYLE}(,{STYLE})*$")
CLASS = re.compile(rf"^    class {ID}(,{ID})* (pain|abstract|resource|goal)$")
MAPPING = re.compile(rf"^    %% (?P<id>{ID}) = (?P<node>\S+)$")


def parse(text: str) -> tuple[dict[str, str], dict[str, str], list[tuple[str, str, str, str]]]:
    """(short id -> label, short id -> concept id, edges) of a Mermaid text; fails on bad lines."""
    lines = text.splitlines()
    assert lines[1] == "flowchart BT"
    labels: dict[str, str] = {}
    concept: dict[str, str] = {}
    edges = []
    for n, line in enumerate(lines, 1):
        if n == 2:
            continue
        if m := MAPPING.match(line):
            concept[m["id"]] = m["node"]
        elif m := NODE.match(line):
            assert m["id"] not in labels, f"line {n}: node declared twice"
            labels[m["id"]] = next(x for x in m.group("a", "b", "c", "d") if x)[1:-1]
        elif m := EDGE.match(line):
            assert m["u"] in labels and m["v"] in labels, f"line {n}: edge to an undeclared node"
            edges.append((m["u"], m["v"], m["arrow"], m["label"][1:-1]))
        elif not (COMMENT.match(line) or CLASSDEF.match(line) or CLASS.match(line)):
            raise AssertionError(f"line {n} is not valid Mermaid: {line!r}")
    return labels, concept, edges


@pytest.mark.parametrize("make", [paper6_truth, learned_sample])
def test_every_line_is_valid_and_carries_the_same_graph(make):
    g = make()
    labels, concept, edges = parse(dumps(g))
    assert set(concept.values()) == set(g.nodes)
    by_concept = {concept[k]: v for k, v in labels.items()}
    assert by_concept == {n: d["label"] for n, d in g.nodes(data=True)}
    got = {(concept[u], concept[v]): label for u, v, _, label in edges}
    assert set(got) == set(g.edges)
    for u, v, data in g.edges(data=True):
        assert got[u, v] == f"{data['kind']} {data['weight']:.2f}"


def test_arrow_style_follows_the_edge_kind():
    _, concept, edges = parse(dumps(paper6_truth()))
    arrows = {(concept[u], concept[v]): a for u, v, a, _ in edges}
    assert arrows["goal:Eat@Food", "pain:hunger"] == "==>"
    assert arrows["goal:Buy@Grocery", "resource:food"] == "-->"
    assert arrows["goal:Eat@Food", "resource:food"] == "-.->"
    assert arrows["abstract:food", "resource:food"] == "--o"


def test_shapes_follow_the_node_kind():
    text = dumps(paper6_truth())
    assert '(["hunger"])' in text
    assert '[/"lack of food"/]' in text
    assert '[("food")]' in text
    assert '["Eat@Food"]' in text


def test_quotes_and_hashes_in_labels_are_escaped():
    g = paper6_truth()
    g.nodes["pain:hunger"]["label"] = 'the "big" #1'
    labels, concept, _ = parse(dumps(g))
    node = next(k for k, v in concept.items() if v == "pain:hunger")
    assert labels[node] == "the #quot;big#quot; #35;1"
