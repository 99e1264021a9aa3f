"""The deep RL peers (dqn: SB3 DQN, ppo: sb3-contrib MaskablePPO): online, seeded, traced."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

import torch  # noqa: E402

from cogarch.agents import agent_params, make_agent  # noqa: E402
from cogarch.agents.deep import torchutil  # noqa: E402
from cogarch.agents.deep.dqn import DQNAgent, DQNParams  # noqa: E402
from cogarch.agents.deep.ppo import PPOAgent, PPOParams  # noqa: E402
from cogarch.errors import UsageError  # noqa: E402
from cogarch.events import StepEvent  # noqa: E402
from cogarch.run.record import TIMING_KEYS  # noqa: E402
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario  # noqa: E402

pytestmark = pytest.mark.rl  # every test here needs the rl extra

# Small enough for CI, long enough that both learners update several times.
SMOKE = {"dqn": DQNParams(), "ppo": PPOParams(n_steps=64, batch_size=32, n_epochs=2)}
STEPS = 400


def smoke_run(name: str, *, seed: int = 1, mode: str = "graded", emit=None):
    sc = chain_scenario(6)
    agent = DQNAgent(SMOKE["dqn"]) if name == "dqn" else PPOAgent(SMOKE["ppo"])
    return run(sc, agent, mode=mode, steps=STEPS, seed=seed, emit=emit, keep_pain=True)


def stable(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in TIMING_KEYS}


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_smoke_run_learns_online_and_is_deterministic(name):
    np_state, torch_state = np.random.get_state()[1].copy(), torch.get_rng_state().clone()
    first = smoke_run(name)
    assert first.record["steps"] == STEPS and first.record["agent"] == name
    assert first.agent.model._n_updates > 0  # it trained during the run
    assert first.agent.model.num_timesteps == STEPS
    # The process's global generators are left as they were.
    np.testing.assert_array_equal(np.random.get_state()[1], np_state)
    assert torch.equal(torch.get_rng_state(), torch_state)
    again = smoke_run(name)
    assert stable(again.record) == stable(first.record)
    np.testing.assert_array_equal(again.pain, first.pain)
    other = smoke_run(name, seed=2)
    assert not np.array_equal(other.pain, first.pain)


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_trace_events_say_why_and_give_value_estimates(name):
    events: list[StepEvent] = []
    traced = smoke_run(name, emit=events.append)
    assert len(events) == STEPS
    np.testing.assert_array_equal(traced.pain, smoke_run(name).pain)  # tracing changes nothing
    reasons = {e.reason for e in events}
    assert reasons <= {"explore", "exploit"} and "explore" in reasons
    assert all(e.q_values for e in events)
    assert all(e.q_values[0][0] for e in events)
    assert all(0.0 <= e.extra["reward"] <= 1.0 for e in events)
    if name == "dqn":
        assert all(isinstance(e.td_error, float) for e in events)
        assert events[0].extra["epsilon"] == 1.0 and events[-1].extra["epsilon"] < 1.0
        late = [e for e in events if e.step >= SMOKE["dqn"].learning_starts]
        assert any(e.reason == "exploit" for e in late)
    else:
        assert all(0.0 < e.extra["probability"] <= 1.0 for e in events)
        assert all(np.isfinite(e.extra["value"]) for e in events)
        probs = [q for _, q in events[0].q_values]
        assert probs == sorted(probs, reverse=True)


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_actions_stay_on_visible_pairs(name):
    events: list[StepEvent] = []
    smoke_run(name, emit=events.append)
    early = {e.action for e in events if e.step < 500}
    assert early <= {"Eat@Food", "Buy@Food", "Eat@Grocery", "Buy@Grocery"}


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_where_every_divisor_is_1_reach_is_the_old_raw_run_bit_for_bit(name):
    reach = smoke_run(name)
    assert reach.agent.params.pain_scale == "reach"
    sc = chain_scenario(6)
    params = SMOKE[name].model_copy(update={"pain_scale": "raw"})
    agent = DQNAgent(params) if name == "dqn" else PPOAgent(params)
    raw = run(sc, agent, mode="graded", steps=STEPS, seed=1, keep_pain=True)
    np.testing.assert_array_equal(raw.pain, reach.pain)
    assert stable(raw.record) == stable(reach.record)


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_in_a_world_of_low_thresholds_reach_scales_inputs_and_reward(name):
    from cogarch.paper import calibrations as cal

    sc = cal.world(6, cal.Calibration(None, 0.05, 0.02))
    rewards, pains = {}, {}
    for scale in ("reach", "raw"):
        params = SMOKE[name].model_copy(update={"pain_scale": scale})
        agent = DQNAgent(params) if name == "dqn" else PPOAgent(params)
        events: list[StepEvent] = []
        result = run(sc, agent, mode="graded", steps=STEPS, seed=1, emit=events.append,
                     keep_pain=True)
        rewards[scale] = np.array([e.extra["reward"] for e in events])
        pains[scale] = result.pain
        assert agent.layout.pain_divisors == ((0.25,) if scale == "reach" else (1.0,))
    # the first step's reward is the same pain on two scales: 1 - P vs 1 - P / 0.25
    p0 = 1.0 - rewards["raw"][0]
    assert rewards["reach"][0] == pytest.approx(1.0 - p0 / 0.25)
    assert not np.array_equal(pains["reach"], pains["raw"])  # a different learner's run


def test_parameters_come_from_the_registry_and_are_strict():
    assert agent_params("dqn", {"learning_starts": 10}).learning_starts == 10
    assert agent_params("ppo", {}).n_steps == 2048
    with pytest.raises(ValueError, match="nosuch"):
        agent_params("ppo", {"nosuch": 1})
    agent = make_agent("dqn", params=agent_params("dqn", {"net_arch": [32]}), rules=None)
    assert agent.params.net_arch == (32,)
    for bad in ({"net_arch": [0]}, {"net_arch": []}, {"learning_rate": float("nan")}):
        with pytest.raises(ValueError):
            agent_params("dqn", bad)


def test_library_defaults_are_the_published_ones():
    d, p = DQNParams(), PPOParams()
    assert (d.learning_rate, d.buffer_size, d.learning_starts) == (1e-4, 10**6, 100)
    assert d.batch_size == 32
    assert (d.train_freq, d.target_update_interval, d.exploration_final_eps) == (4, 10_000, 0.05)
    assert (p.learning_rate, p.n_steps, p.batch_size, p.n_epochs) == (3e-4, 2048, 64, 10)
    assert (p.gamma, p.gae_lambda, p.clip_range, p.ent_coef) == (0.99, 0.95, 0.2, 0.0)


def test_missing_extra_is_a_usage_error(monkeypatch):
    real = torchutil.importlib.util.find_spec
    monkeypatch.setattr(
        torchutil.importlib.util, "find_spec", lambda n: None if n == "torch" else real(n)
    )
    with pytest.raises(UsageError, match=r"--agent dqn needs torch: pip install 'cogarch\[rl\]'"):
        DQNAgent()


def _dqn_run(monkeypatch, rows_from: int, *, levels: int, mode: str, steps: int, **params):
    """A dqn run with the touched-rows training from ``rows_from`` actions (huge: SB3's)."""
    from cogarch.agents.deep import rowtrain

    monkeypatch.setattr(rowtrain, "ROWS_FROM", rows_from)
    actions: list[int] = []

    class Recording(DQNAgent):
        def act(self, observation):
            actions.append(super().act(observation))
            return actions[-1]

    result = run(chain_scenario(levels), Recording(DQNParams(**params)), mode=mode, steps=steps,
                 seed=3, keep_pain=True)
    return result, actions


def _bits(t: torch.Tensor) -> torch.Tensor:
    return t.detach().view(torch.int32)  # -0.0 and 0.0, NaNs: compared as bits


@pytest.mark.parametrize(
    ("levels", "mode", "params"),
    [(10, "normal", {}), (12, "graded", {}), (10, "normal", {"max_grad_norm": 1e-3})],
)
def test_touched_rows_training_is_sb3s_bit_for_bit(monkeypatch, levels, mode, params):
    """RowTrain (cogarch/agents/deep/rowtrain.py) gives SB3's weights, Adam moments and run,
    bit for bit; max_grad_norm=1e-3 clips every step, so its dense fallback is checked too."""
    fast, fast_actions = _dqn_run(monkeypatch, 0, levels=levels, mode=mode, steps=360, **params)
    ref, ref_actions = _dqn_run(monkeypatch, 10**9, levels=levels, mode=mode, steps=360, **params)
    last = fast.agent.model.q_net.q_net[-1]
    # The row path ran (SB3's train leaves the dense gradient of the last layer behind).
    assert last.weight.grad is None
    assert ref.agent.model.q_net.q_net[-1].weight.grad is not None
    assert fast.agent.model._n_updates == ref.agent.model._n_updates > 50
    assert fast_actions == ref_actions
    np.testing.assert_array_equal(fast.pain, ref.pain)
    fm, rm = fast.agent.model, ref.agent.model
    for a, b in zip(
        [*fm.q_net.parameters(), *fm.q_net_target.parameters()],
        [*rm.q_net.parameters(), *rm.q_net_target.parameters()],
        strict=True,
    ):
        assert torch.equal(_bits(a), _bits(b))
    for a, b in zip(fm.q_net.parameters(), rm.q_net.parameters(), strict=True):
        sa, sb = fm.policy.optimizer.state[a], rm.policy.optimizer.state[b]
        assert float(sa["step"]) == float(sb["step"])
        assert torch.equal(_bits(sa["exp_avg"]), _bits(sb["exp_avg"]))
        assert torch.equal(_bits(sa["exp_avg_sq"]), _bits(sb["exp_avg_sq"]))


def test_wide_worlds_train_on_touched_rows_small_ones_with_sb3():
    from cogarch.agents.deep import rowtrain

    for levels, wide in ((18, False), (65, True)):  # 324 and 4,225 actions
        agent = DQNAgent()
        sc = chain_scenario(levels)
        from dataclasses import replace

        from cogarch.world import World

        world = World(sc, mode="normal")
        agent.reset(knowledge=replace(world.knowledge(), steps=10),
                    rng=np.random.default_rng(0))
        assert isinstance(getattr(agent._train, "__self__", None), rowtrain.RowTrain) is wide


def test_factored_head_is_off_by_default_and_named():
    assert DQNParams().head == "pairs"
    with pytest.raises(ValueError):
        DQNParams(head="other")


def test_factored_head_has_sensors_plus_motors_outputs_and_spreads_them_to_pairs():
    """head=factored: Q(s, sensor@motor) = u_sensor + v_motor, at action id s * motors + m."""
    result = run(chain_scenario(10), DQNAgent(DQNParams(head="factored")), steps=300, seed=1,
                 keep_pain=True)
    qnet = result.agent.model.q_net
    last, spread = qnet.q_net[-2], qnet.q_net[-1]
    assert last.out_features == 10 + 10  # 10 sensors, 10 motors: 20 outputs for 100 pairs
    assert result.agent.model._n_updates > 0
    x = torch.rand(2, 20)
    q = spread(x)
    assert q.shape == (2, 100)
    assert torch.equal(q[1, 3 * 10 + 7], x[1, 3] + x[1, 10 + 7])
    again = run(chain_scenario(10), DQNAgent(DQNParams(head="factored")), steps=300, seed=1,
                keep_pain=True)
    np.testing.assert_array_equal(again.pain, result.pain)
    pairs = run(chain_scenario(10), DQNAgent(DQNParams()), steps=300, seed=1)
    assert pairs.agent.model.q_net.q_net[-1].out_features == 100


def test_factored_training_is_sb3s_train_on_that_network_bit_for_bit(monkeypatch):
    """FactoredTrain never spreads the batch to every pair; SB3's train on the same network does:
    the same weights, moments and actions, bit for bit."""
    from cogarch.agents.deep import factored

    runs = []
    for own in (True, False):
        if not own:  # SB3's own train on the factored network
            monkeypatch.setattr(factored, "FactoredTrain",
                                lambda model: type("T", (), {"train": model.train})())
        runs.append(_dqn_run(monkeypatch, 10**9, levels=12, mode="normal", steps=360,
                             head="factored"))
    (fast, fast_actions), (ref, ref_actions) = runs
    assert fast.agent._train.__self__.__class__.__name__ == "FactoredTrain"
    assert fast.agent.model._n_updates == ref.agent.model._n_updates > 50
    assert fast_actions == ref_actions
    fm, rm = fast.agent.model, ref.agent.model
    for a, b in zip(fm.q_net.parameters(), rm.q_net.parameters(), strict=True):
        assert torch.equal(_bits(a), _bits(b))
        sa, sb = fm.policy.optimizer.state[a], rm.policy.optimizer.state[b]
        assert torch.equal(_bits(sa["exp_avg_sq"]), _bits(sb["exp_avg_sq"]))
