"""Bounded tables at 1,000 levels: sparse Q rows (q, dyna) and one-weight action templates
(falcon) compute exactly what full rows did, and allocate nothing per (node or state, action)."""

from __future__ import annotations

import numpy as np
import pytest

import cogarch.agents.reinforcement as rl
from cogarch.agents.falcon.fusion_art import FusionART, complement
from cogarch.agents.reinforcement import SparseRow, q_row
from cogarch.run.record import TIMING_KEYS
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario


def test_a_sparse_row_reads_and_writes_like_a_full_one():
    rng = np.random.default_rng(3)
    dense, sparse = np.full(50, 2.5), SparseRow(2.5)
    for _ in range(300):
        a = int(rng.integers(50))
        v = float(rng.random())
        dense[a] = v
        sparse[a] = v
        actions = np.sort(rng.choice(50, size=int(rng.integers(1, 50)), replace=False))
        assert np.array_equal(sparse[actions], dense[actions])
        assert sparse[a] == dense[a] and sparse[int(rng.integers(50))] in set(dense)


def test_rows_are_full_up_to_the_bound_and_sparse_above():
    assert isinstance(q_row(rl.DENSE_ROW_MAX, 1.0), np.ndarray)
    row = q_row(10**6, 1.0)  # a 1,000-level chain's actions: 8 MB a full row
    assert isinstance(row, SparseRow) and row[999_999] == 1.0


def _runs(agent: str, mode: str, **overrides: object) -> tuple[dict, list[dict]]:
    events: list = []
    res = run(
        chain_scenario(6, mode=mode), agent, seed=2, steps=800, emit=events.append,
        overrides=overrides or None,
    )
    record = {k: v for k, v in res.record.items() if k not in TIMING_KEYS}
    return record, [e.to_dict() for e in events]


@pytest.mark.parametrize("mode", ["graded", "normal"])
@pytest.mark.parametrize("agent", ["q", "dyna", "q@cogarch-0.1"])
def test_sparse_rows_give_the_full_rows_run(agent, mode, monkeypatch):
    full = _runs(agent, mode)
    monkeypatch.setattr(rl, "DENSE_ROW_MAX", 0)  # every row sparse, at the paper's size
    assert _runs(agent, mode) == full


def test_falcon_stores_no_row_per_action():
    net = FusionART(state_dim=4, action_dim=10**6, initial_capacity=8)
    rng = np.random.default_rng(0)
    for _ in range(40):
        st = net.state_terms(complement(np.round(rng.random(2), 1)))
        q = float(rng.random())
        net.learn(st, int(rng.integers(10**6)), np.array([q, 1.0 - q]))
    per_node = [v for v in vars(net).values() if isinstance(v, np.ndarray)]
    assert net.n > 1
    # scratch over the actions (two arrays) is all that grows with action_dim, not nodes x actions
    assert sum(a.nbytes for a in per_node) < 3 * 8 * 10**6


def test_falcon_templates_learn_as_full_rows_would():
    """Slow learning (beta < 1) with no action vigilance makes general templates; the stored
    one weight reads back as the full row the textbook rule gives."""
    net = FusionART(state_dim=4, action_dim=3, beta=0.5, rho=(0.0, 0.0, 0.0))
    x = complement(np.array([0.3, 0.6]))
    net.learn(net.state_terms(x), 1, np.array([0.7, 0.3]))
    net.learn(net.state_terms(x), 2, np.array([0.7, 0.3]))  # resonates with node 0: w_A shrinks
    _, wa, _ = net.template(0)
    assert list(wa) == [0.0, 0.5, 0.0] and not net.one_hot
    assert np.array_equal(net.action_weights(np.array([0, 1, 2])), [[0.0, 0.5, 0.0]])


@pytest.mark.parametrize("mode", ["graded", "normal"])
@pytest.mark.parametrize(
    ("agent", "overrides"),
    [("falcon", {}), ("falcon@cogarch-0.1", {}), ("falcon", {"rule": "sarsa"})],
)
def test_falcons_sparse_readout_gives_the_full_readouts_run(agent, overrides, mode, monkeypatch):
    import cogarch.agents.falcon.fusion_art as fa

    full = _runs(agent, mode, **overrides)
    monkeypatch.setattr(fa, "SPARSE_READOUT_MIN", 0)  # every readout sparse, at the paper's size
    assert _runs(agent, mode, **overrides) == full
