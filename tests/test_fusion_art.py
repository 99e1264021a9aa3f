"""Fusion ART on hand-computed examples: choice, match, reset and match tracking, overwrite,
template learning (beta < 1 and = 1), growth and capacity, and fast vs general readout."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.agents.falcon import fusion_art
from cogarch.agents.falcon.fusion_art import (
    FusionART,
    choice_values,
    complement,
    learn_template,
    match_values,
)

ALPHA = (0.1, 0.1, 0.1)
GAMMA = (1.0, 1.0, 1.0)


def onehot(a: int, n: int = 3) -> np.ndarray:
    x = np.zeros(n)
    x[a] = 1.0
    return x


def net_with(nodes, *, state_dim=2, action_dim=3, **kw) -> FusionART:
    """A network whose committed nodes are ``(w_S, action, w_R)`` triples, in order."""
    net = FusionART(state_dim=state_dim, action_dim=action_dim, **kw)
    for ws, a, wr in nodes:
        net._commit(np.asarray(ws, float), a, np.asarray(wr, float))
    return net


# -- textbook functions -------------------------------------------------------------------------


def test_choice_values_by_hand():
    w_s = np.array([[0.6, 0.4], [1.0, 1.0]])  # a committed node and the uncommitted node
    w_a = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    x_s = np.array([0.5, 0.5])
    t0 = choice_values([x_s, onehot(0), None], [w_s, w_a, None], alpha=ALPHA, gamma=GAMMA)
    # node 0: 0.9 / 1.1 + 1 / 1.1 ; uncommitted: 1.0 / 2.1 + 1 / 3.1
    assert t0 == pytest.approx([0.9 / 1.1 + 1 / 1.1, 1.0 / 2.1 + 1 / 3.1])
    t1 = choice_values([x_s, onehot(1), None], [w_s, w_a, None], alpha=ALPHA, gamma=GAMMA)
    assert t1 == pytest.approx([0.9 / 1.1, 1.0 / 2.1 + 1 / 3.1])
    half = choice_values([x_s, None, None], [w_s, w_a, None], alpha=ALPHA, gamma=(0.5, 1, 1))
    assert half == pytest.approx([0.45 / 1.1, 0.5 / 2.1])


def test_match_values_by_hand():
    m = match_values(
        [np.array([0.5, 0.5]), onehot(0), np.array([0.3, 0.7])],
        [np.array([0.6, 0.4]), onehot(0), np.array([0.8, 0.2])],
    )
    assert m == pytest.approx([0.9, 1.0, 0.5])
    assert match_values([np.zeros(2)], [np.array([0.3, 0.3])]) == [1.0]  # all-zero input


def test_learn_template_fast_and_slow():
    w, x = np.array([0.6, 0.4]), np.array([0.5, 0.5])
    assert learn_template(w, x, 1.0) == pytest.approx([0.5, 0.4])
    assert learn_template(w, x, 0.5) == pytest.approx([0.55, 0.4])


def test_complement_coding():
    assert complement(np.array([0.25, 1.0])) == pytest.approx([0.25, 1.0, 0.75, 0.0])


# -- the network --------------------------------------------------------------------------------


def test_network_readout_matches_hand_values():
    net = net_with([([0.6, 0.4], 0, [0.8, 0.2])])
    st = net.state_terms(np.array([0.5, 0.5]))
    assert st.choice == pytest.approx([0.9 / 1.1])
    assert st.uncommitted == pytest.approx(1.0 / 2.1)
    ro = net.readout(st, np.array([0, 1, 2]))
    # Node 0 wins action 0 (1.727) and also 1 and 2 (0.818 > 0.476 + 0.323 = 0.799).
    assert list(ro.winners) == [0, 0, 0]
    assert ro.q == pytest.approx([0.8, 0.8, 0.8])
    # A weaker node loses the other actions to the uncommitted node, whose Q is the default.
    weak = net_with([([0.1, 0.1], 0, [0.8, 0.2])])  # S term 0.2 / 0.3 = 0.667 < 0.799
    ro = weak.readout(weak.state_terms(np.array([0.5, 0.5])), np.array([0, 1]), default=0.5)
    assert list(ro.winners) == [0, 1] and ro.q == pytest.approx([0.8, 0.5])


def test_resonance_updates_with_fast_learning():
    net = net_with([([0.6, 0.4], 0, [0.8, 0.2])])
    st = net.state_terms(np.array([0.5, 0.5]))
    j, kind = net.learn(st, 0, np.array([0.7, 0.3]))  # m = (0.9, 1, 0.9): resonance
    assert (j, kind) == (0, "updated")
    ws, wa, wr = net.template(0)
    assert ws == pytest.approx([0.5, 0.4]) and wr == pytest.approx([0.7, 0.2])
    assert list(wa) == [1.0, 0.0, 0.0] and net.n == 1


def test_resonance_updates_with_slow_learning_and_commit_copies_input():
    net = net_with([([0.6, 0.4], 0, [0.8, 0.2])], beta=0.5)
    assert net.template(0)[0] == pytest.approx([0.6, 0.4])  # commit: w = x even with beta < 1
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 0, np.array([0.7, 0.3]))
    assert (j, kind) == (0, "updated")
    ws, _, wr = net.template(0)
    assert ws == pytest.approx([0.55, 0.4]) and wr == pytest.approx([0.75, 0.2])


def test_reset_and_match_tracking_reach_the_uncommitted_node():
    # Node 0 is chosen first (T = 0.95/1.05 + 1/1.1) but fails on reward (m_R = 0.4 < 0.5):
    # rho_S rises to 0.951, so node 1 (m_S = 0.7, reward fine) is reset too; a node is created.
    nodes = [([0.5, 0.45], 0, [0.8, 0.2]), ([0.6, 0.2], 0, [0.3, 0.6])]
    net = net_with(nodes)
    st = net.state_terms(np.array([0.5, 0.5]))
    assert st.choice == pytest.approx([0.95 / 1.05, 0.7 / 0.9])
    j, kind = net.learn(st, 0, np.array([0.2, 0.8]))
    assert (j, kind) == (2, "created") and net.n == 3
    # Without node 0 there is no tracking and node 1 resonates at the base vigilance 0.2.
    net = net_with(nodes[1:])
    assert net.learn(net.state_terms(np.array([0.5, 0.5])), 0, np.array([0.2, 0.8])) == (
        0,
        "updated",
    )


def test_match_tracking_step_decides_the_next_candidate():
    # Node 0 fails on reward at m_S = 0.9; node 1 has m_S = 0.9005: it passes rho = 0.9 + 0.0001
    # but not rho = 0.9 + 0.001.
    nodes = [([0.5, 0.4], 0, [0.9, 0.1]), ([0.8, 0.4005], 0, [0.3, 0.6])]
    for step, expected in ((0.0001, (1, "updated")), (0.001, (2, "created"))):
        net = net_with(nodes, track_step=step)
        st = net.state_terms(np.array([0.5, 0.5]))
        assert st.choice[0] > st.choice[1]
        assert net.learn(st, 0, np.array([0.2, 0.8])) == expected


def test_exact_state_match_with_failing_reward_overwrites():
    net = net_with([([0.5, 0.5], 0, [0.8, 0.2])])
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 0, np.array([0.2, 0.8]))
    assert (j, kind) == (0, "overwritten") and net.n == 1
    assert net.template(0)[2] == pytest.approx([0.2, 0.8])


def test_overwrite_rule_on_a_failing_action_channel():
    # The reference rule overwrites on any failing channel, the action too; state_action
    # only overwrites a node of the same action.
    net = net_with([([0.5, 0.5], 0, [0.8, 0.2])])
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 2, np.array([0.8, 0.2]))
    assert (j, kind) == (0, "overwritten") and net.acts[0] == 2
    net = net_with([([0.5, 0.5], 0, [0.8, 0.2])], overwrite="state_action")
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 2, np.array([0.8, 0.2]))
    assert (j, kind) == (1, "created") and net.acts[0] == 0


def _sequential_search(net, st, action, reward, rho):
    """The textbook search, one candidate at a time (the reference for the vectorised one)."""
    n = net.n
    m_a = net.action_weight(action)
    t = st.choice + net.gamma[1] * m_a / (net.alpha[1] + net.norm_a[:n])
    m_s = st.overlap / st.norm
    m_r = np.minimum(net.wr_t[:, :n].T, reward).sum(axis=1) / reward.sum()
    t_unc = st.uncommitted + net.uncommitted_action_term()
    rho_s, rho_a, rho_r = rho
    while True:
        j = int(t.argmax())
        if not t[j] >= t_unc:
            return None
        if m_s[j] >= rho_s and m_a[j] >= rho_a and m_r[j] >= rho_r:
            return j, "updated"
        if m_s[j] == 1.0:
            return j, "overwritten"
        rho_s = max(rho_s, min(m_s[j] + net.track_step, 1.0))
        t[j] = -np.inf


@pytest.mark.parametrize("visit", [0, 3, 10**9])  # sorted path, mixed, stopper walk only
def test_vectorised_search_equals_the_sequential_one(visit, monkeypatch):
    monkeypatch.setattr(fusion_art, "_VISIT", visit)
    rng = np.random.default_rng(7)
    for trial in range(40):
        net = FusionART(state_dim=6, action_dim=5, rho=(0.2, 0.2, 0.5))
        base = rng.random((40, 3))
        for i in range(60):  # many near-duplicates so long searches and ties occur
            s = base[rng.integers(len(base))] if i % 2 else rng.random(3)
            q = rng.random()
            net._commit(
                complement(np.round(s, 1)), int(rng.integers(5)), np.array([q, 1 - q])
            )
        for _ in range(10):
            x = complement(np.round(rng.random(3), 1))
            st = net.state_terms(x)
            a, q = int(rng.integers(5)), float(rng.random())
            r = np.array([q, 1 - q])
            n = net.n
            m_a = (net.acts[:n] == a).astype(float)
            t = st.choice + net._c * m_a
            m_r = np.minimum(net.wr_t[:, :n].T, r).sum(axis=1)
            got = net._search(
                t,
                st.uncommitted + net.uncommitted_action_term(),
                st.overlap / st.norm,
                m_a,
                m_r,
                net.rho,
            )
            assert got == _sequential_search(net, st, a, r, net.rho), trial


def test_arrays_grow_geometrically_and_keep_weights():
    net = FusionART(state_dim=2, action_dim=3, initial_capacity=2)
    for i in range(5):
        net._commit(np.array([0.1 * i, 0.9]), i % 3, np.array([0.5, 0.5]))
    assert net.n == 5 and net.allocated == 8
    assert [net.template(i)[0][0] for i in range(5)] == pytest.approx([0, 0.1, 0.2, 0.3, 0.4])
    assert list(net.acts[:5]) == [0, 1, 2, 0, 1]


def test_capacity_replaces_the_least_recently_learned_node():
    net = FusionART(state_dim=2, action_dim=3, capacity=2)
    st = net.state_terms(np.array([0.1, 0.9]))
    assert net.learn(st, 0, np.array([0.5, 0.5])) == (0, "created")
    st = net.state_terms(np.array([0.9, 0.1]))
    assert net.learn(st, 1, np.array([0.5, 0.5])) == (1, "created")
    net.learn(net.state_terms(np.array([0.1, 0.9])), 0, np.array([0.5, 0.5]))  # node 0 again
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 2, np.array([0.5, 0.5]))
    assert (j, kind) == (1, "replaced") and net.n == 2 and net.acts[1] == 2


def test_refresh_keeps_state_terms_in_step_with_the_network():
    rng = np.random.default_rng(3)
    net = FusionART(state_dim=4, action_dim=4)
    x_next = complement(rng.random(2))
    st_next = net.state_terms(x_next)
    for _ in range(50):
        x = complement(np.round(rng.random(2), 1))
        q = float(rng.random())
        j, _ = net.learn(net.state_terms(x), int(rng.integers(4)), np.array([q, 1 - q]))
        net.refresh(st_next, j)
        fresh = net.state_terms(x_next)
        assert np.array_equal(st_next.overlap, fresh.overlap)
        assert np.array_equal(st_next.choice, fresh.choice)


def _random_net(rng, *, n, action_dim, ties):
    net = FusionART(state_dim=8, action_dim=action_dim)
    states = [complement(np.round(rng.random(4), 1)) for _ in range(max(1, n // 4))]
    for _ in range(n):
        x = states[rng.integers(len(states))] if ties else complement(rng.random(4))
        q = float(rng.random())
        net._commit(
            x.copy(), int(rng.integers(action_dim)), np.array([q, 1 - q])
        )
    return net, states


@pytest.mark.parametrize("ties", [False, True])
@pytest.mark.parametrize("vigilance", [(0.0, 0.0, 0.0), (0.6, 0.0, 0.3), (0.0, 0.5, 0.0)])
def test_grouped_readout_equals_general_readout(ties, vigilance):
    rng = np.random.default_rng(11)
    for n in (1, 2, 7, 60, 300):
        net, states = _random_net(rng, n=n, action_dim=12, ties=ties)
        assert net.one_hot
        for _ in range(5):
            x = states[rng.integers(len(states))] if ties else complement(rng.random(4))
            st = net.state_terms(x)
            actions = np.sort(rng.choice(12, size=int(rng.integers(1, 13)), replace=False))
            fast = net.readout(st, actions, vigilance=vigilance)
            slow = net.readout(st, actions, vigilance=vigilance, general=True)
            assert np.array_equal(fast.winners, slow.winners)
            assert np.array_equal(fast.q, slow.q)


def test_general_path_with_non_one_hot_action_templates_matches_brute_force():
    # With action vigilance 0 a node resonates with another action; beta < 1 then leaves a
    # scaled action template, so the grouped shortcut no longer applies.
    net = net_with([([0.5, 0.5], 0, [0.6, 0.4])], beta=0.5, rho=(0.2, 0.0, 0.5))
    j, kind = net.learn(net.state_terms(np.array([0.5, 0.5])), 1, np.array([0.6, 0.4]))
    assert (j, kind) == (0, "updated")
    assert net.template(0)[1] == pytest.approx([0.5, 0.0, 0.0]) and not net.one_hot
    net._commit(np.array([0.4, 0.6]), 2, np.array([0.9, 0.1]))
    x = np.array([0.47, 0.53])
    st = net.state_terms(x)
    ro = net.readout(st, np.array([0, 1, 2]))
    w_s = np.vstack([net.template(i)[0] for i in range(2)] + [np.ones(2)])
    w_a = np.vstack([net.template(i)[1] for i in range(2)] + [np.ones(3)])
    for a in range(3):
        t = choice_values([x, onehot(a), None], [w_s, w_a, None], alpha=ALPHA, gamma=GAMMA)
        assert ro.winners[a] == int(np.argmax(t))


def test_direct_access_reads_the_action_of_the_best_rewarded_node():
    net = net_with([([0.5, 0.5], 0, [0.2, 0.8]), ([0.5, 0.5], 2, [0.9, 0.1])], alpha=(0.001,) * 3)
    a, q, j = net.direct_access(net.state_terms(np.array([0.5, 0.5])), np.array([0, 1, 2]))
    assert (a, j) == (2, 1) and q == pytest.approx(0.9)
    # Node 1's action is not visible: node 0 wins on the action channel and names action 0.
    a, q, j = net.direct_access(net.state_terms(np.array([0.5, 0.5])), np.array([0, 1]))
    assert (a, j) == (0, 0) and q == pytest.approx(0.2)


def test_textbook_operations_agree_with_artlib_fuzzy_art():
    """Cross-check against artlib's FuzzyART (one channel), where the peer is installed."""
    artlib = pytest.importorskip("artlib")
    art = artlib.FuzzyART(rho=0.2, alpha=0.1, beta=0.5)
    art.dim_original = 3  # what set_data_bounds would set for 3 complement-coded readings
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = complement(rng.random(3))
        w = complement(rng.random(3)) * rng.random(6)
        t, _ = art.category_choice(x, w, art.params)
        m, _ = art.match_criterion(x, w, art.params)
        ours_t = choice_values([x], [w[None]], alpha=[0.1], gamma=[1.0])[0]
        assert ours_t == pytest.approx(t, rel=1e-12)
        assert match_values([x], [w])[0] == pytest.approx(m, rel=1e-12)
        assert learn_template(w, x, 0.5) == pytest.approx(art.update(x, w, art.params))
