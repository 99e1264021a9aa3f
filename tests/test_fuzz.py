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
from tests.fuzz_corpus import check, mutate, seeds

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
        data = mutate(rng.choice(files), rng)
        try:
            check(read, data, tmp)
        except Exception as exc:  # pragma: no cover - the failure message is the point
            raise AssertionError(f"{reader} mutation {i}: {type(exc).__name__}: {exc}") from exc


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
