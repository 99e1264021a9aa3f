"""Fuzzing every reader in-process and through the CLI: no traceback, only exit 0 or 2.

Bounded for CI (a few hundred seeded mutations, hypothesis at a fixed example count); larger
runs: ``python tests/fuzz.py --count 20000``.
"""

from __future__ import annotations

import json
import math
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from cogarch.agents import AGENTS, agent_params
from cogarch.errors import ScenarioError
from cogarch.agents import parameter_models
from cogarch.scenario.loader import parse_scenario
from tests.cli_helpers import cli
from tests.fuzz_corpus import check, mutate, mutate_for, path_readers, seeds, special_files

PER_READER = 40


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fuzz")
    return tmp, seeds(tmp)


@pytest.mark.parametrize(
    "reader",
    ["scenario", "sweep", "graph-json", "graph-graphml", "graph-gexf", "trace", "run-file"],
)
def test_seeded_mutations_give_only_domain_errors(corpus, reader):
    tmp, table = corpus
    read, files = table[reader]
    rng = random.Random(f"cogarch-fuzz-{reader}")
    for i in range(PER_READER):
        data = mutate_for(reader, rng.choice(files), rng)
        try:
            check(read, data, tmp)
        except Exception as exc:  # pragma: no cover - the failure message is the point
            raise AssertionError(f"{reader} mutation {i}: {type(exc).__name__}: {exc}") from exc


def test_special_files_are_refused_at_once_by_every_path_reader(tmp_path):
    import signal
    import time

    from cogarch.errors import CogarchError

    readers = path_readers()

    def hung(_signum: int, _frame: object) -> None:
        raise AssertionError("a reader blocked on a special file")

    old = signal.signal(signal.SIGALRM, hung)
    try:
        for path in special_files(tmp_path):
            start = time.monotonic()
            signal.alarm(10)
            with pytest.raises(CogarchError):
                readers[path.suffix](path)
            signal.alarm(0)
            assert time.monotonic() - start < 1.0, path
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_graphs_with_markup_in_every_string_print_through_the_cli(corpus, capsys, tmp_path):
    import json as json_module

    from cogarch.graphio import read_graph, write_graph

    _, table = corpus
    _, files = table["graph-json"]
    data = json_module.loads(files[0])
    rng = random.Random("cogarch-fuzz-markup")
    for node in data["nodes"]:
        if "label" in node:
            node["label"] = rng.choice(["[/]", "[bold]x", "a[/bold]", "[link=x]y[/link]"])
    data["graph"]["scenario"] = "[/]"
    path = tmp_path / "markup.json"
    path.write_text(json_module.dumps(data))
    write_graph(read_graph(path), tmp_path / "markup.gexf")
    for args in (["graph", "show", str(path)], ["graph", "check", str(path), "paper-6"],
                 ["graph", "show", str(tmp_path / "markup.gexf")]):
        code, out, err = cli(args, capsys)
        assert code in (0, 1), err
        assert "Traceback" not in err and "MarkupError" not in err


def test_mutated_scenarios_through_the_cli_exit_0_or_2(corpus, capsys):
    tmp, table = corpus
    _, files = table["scenario"]
    rng = random.Random("cogarch-fuzz-cli")
    paths = []
    for i in range(12):
        path = tmp / f"cli-{i}.yaml"
        path.write_bytes(mutate(rng.choice(files), rng))
        paths.append(str(path))
    code, out, err = cli(["validate", *paths], capsys)
    assert code in (0, 2) and "Traceback" not in err
    assert out.count(": ok (") + len({ln.split(":")[0] for ln in err.splitlines()}) >= len(paths)


JSONISH = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4)
    | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=20,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(AGENTS)), data=st.data())
def test_agent_parameters_validate_or_refuse_never_crash(name, data):
    _, cls = AGENTS[name].classes()
    fields = sorted(cls.model_fields) or ["anything"]
    block = data.draw(st.dictionaries(st.sampled_from(fields + ["unknown"]), JSONISH, max_size=4))
    try:
        params = agent_params(name, block)
    except ValidationError:
        return
    for value in params.model_dump().values():
        items = value if isinstance(value, tuple) else (value,)
        assert all(not isinstance(v, float) or math.isfinite(v) for v in items)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(["steps", "seed", "sensors", "pains", "rules", "environment",
                            "resources", "agents", "name", "format"]), value=JSONISH)
def test_any_value_in_any_scenario_field_is_accepted_or_located(key, value):
    doc = {"format": 1, "name": "f", "steps": 10, "sensors": ["Food"], "motors": ["Eat"],
           "pains": {"hunger": {"rate": 0.1}},
           "rules": [{"sensor": "Food", "motor": "Eat", "relieves": "hunger"}], key: value}
    try:
        text = json.dumps(doc, allow_nan=True)
    except ValueError:
        return
    try:
        parse_scenario(text, source="h.yaml", agent_models=parameter_models)
    except ScenarioError as exc:
        assert all(p.line is not None for p in exc.problems)
