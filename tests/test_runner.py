"""The runner: determinism, the result record, metrics, learned_all_at."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from cogarch.concepts.evaluation import truth_graph
from cogarch.metrics import converged_at, moving_average, sample_curve, tail_pain
from cogarch.run.record import TIMING_KEYS
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario

RECORD_KEYS = {
    "scenario", "agent", "mode", "seed", "steps", "learned_all_at", "converged_at", "tail_pain",
    "mean_pain", "steps_per_second", "pain_moving_average", "graph", "version",
}


def _untimed(record):
    return {k: v for k, v in record.items() if k not in TIMING_KEYS}


@pytest.mark.parametrize("agent", ["random", "oracle"])
def test_same_seed_same_record(agent):
    sc = chain_scenario(6, steps=3000)
    a, b = run(sc, agent, seed=5, keep_pain=True), run(sc, agent, seed=5, keep_pain=True)
    assert _untimed(a.record) == _untimed(b.record)
    assert np.array_equal(a.pain, b.pain)
    assert not np.array_equal(a.pain, run(sc, agent, seed=6, keep_pain=True).pain)


def test_record_has_every_contract_key():
    r = run(chain_scenario(6, steps=1234), "random", mode="normal", seed=1).record
    assert RECORD_KEYS <= set(r)
    assert r["steps"] == 1234 and r["mode"] == "normal" and r["graph"] is None
    assert r["learned_all_at"] is None
    assert r["pain_moving_average"][-1][0] == 1234
    assert all(b[0] - a[0] <= 100 for a, b in zip(r["pain_moving_average"],
                                                   r["pain_moving_average"][1:]))


def test_oracle_is_far_below_random():
    sc = chain_scenario(6, steps=4000)
    assert run(sc, "oracle").record["tail_pain"] < 0.5 * run(sc, "random").record["tail_pain"]


class _Knower:
    """An agent that 'learns' the true graph at step 10 (for learned_all_at)."""

    name = "knower"

    def __init__(self, graph):
        self._truth, self.concept_graph, self.graph_revision = graph, nx.DiGraph(), 0

    def reset(self, *, knowledge, rng, emit=None):
        self.t = 0

    def act(self, observation):
        return observation.visible.actions[0]

    def learn(self, before, action, after):
        self.t += 1
        if self.t == 10:
            self.concept_graph, self.graph_revision = self._truth.copy(), 1


def test_learned_all_at_is_the_first_step_the_graph_holds_every_rule():
    from cogarch.world import World

    sc = chain_scenario(6, steps=50)
    result = run(sc, _Knower(truth_graph(World(sc).rules)))
    # Its graph is complete in learn() of step index 9 (the tenth step): the trace's "step 9".
    assert result.record["learned_all_at"] == 9


def test_metrics_by_hand():
    pain = np.array([1.0, 0.0, 0.5, 0.1, 0.1])
    assert moving_average(pain, window=2).tolist() == pytest.approx([1.0, 0.5, 0.25, 0.3, 0.1])
    assert converged_at(np.array([0.5, 0.1, 0.3, 0.1, 0.1]), 0.2) == 3
    assert converged_at(np.array([0.5, 0.5]), 0.2) is None
    assert converged_at(np.array([0.1, 0.1]), 0.2) == 0
    assert tail_pain(np.arange(8.0)) == pytest.approx(6.5)
    assert sample_curve(np.arange(250.0))[-1] == [250, 249.0]
    assert [p[0] for p in sample_curve(np.arange(250.0))] == [100, 200, 250]


def test_learned_all_at_is_the_trace_step_that_completed_the_graph():
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.trace.select import is_new

    events = []
    r = run(resolve_scenario("paper-6"), "ml", mode="normal", steps=600, emit=events.append)
    at = r.record["learned_all_at"]
    assert at is not None and events[at].step == at
    assert any(is_new(x) for x in events[at].learned)  # that step learned the last item


def test_a_plugins_why_is_stored_as_one_line_of_at_most_300_characters(tmp_path, capsys):
    """Issue 32 A9: a 100,000-character why is cut to 300 in the trace, controls escaped."""
    from cli_helpers import cli

    from cogarch.trace import read_trace

    out = tmp_path / "t.jsonl"
    code, _, err = cli(["run", "paper-6", "--agent", "tests.plugins.broken:LongWhy",
                        "--steps", "5", "--quiet", "--trace-file", str(out)], capsys)
    assert code == 0, err
    events = read_trace(out).events
    assert len(events) == 5
    for e in events:
        assert len(e.why) == 300 and e.why.endswith("…")
        assert e.why.startswith("\\x1b[31mbecause because") and "\n" not in e.why
    assert out.stat().st_size < 5 * 2_000
