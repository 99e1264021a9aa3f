"""The RL wing (:mod:`cogarch.rl`): a reward that is the score in every world, readings over the
world's caps, state encodings as named choices, and the old clipped reward kept for old presets."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from cogarch.agents import agent_params
from cogarch.agents.dyna import DynaAgent, DynaParams
from cogarch.agents.falcon.agent import TDFalconAgent
from cogarch.agents.falcon.params import FalconParams
from cogarch.agents.qlearning import QLearningAgent, QParams
from cogarch.events import StepEvent
from cogarch.paper import calibrations as cal
from cogarch.rl import (
    ObservationLayout,
    StateEncoding,
    bounded_reward,
    pain_divisors,
    readings,
    reward,
    scaled_reward,
    state_key,
)
from cogarch.run.loop import run
from cogarch.scenario import load_scenario
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import Observation, World
from cogarch.world.seeding import world_and_agent_rngs

ROOT = Path(__file__).resolve().parent.parent
TWO_PAINS = ROOT / "scenarios" / "two-pains.yaml"

#: A world whose pains have caps above 1 (hunger to 3, thirst to 2): summed pain up to 5.
HIGH_CAPS = """
format: 1
name: high-caps
seed: 1
steps: 400
sensors: [Food, Water, Stone]
motors: [Eat, Drink]
pains:
  hunger: {rate: 0.02, threshold: 0.2, max: 3.0}
  thirst: {rate: 0.03, threshold: 0.2, max: 2.0}
resources:
  food: {tau: 4.0}
rules:
  - {sensor: Food,  motor: Eat,   relieves: hunger, consumes: food}
  - {sensor: Water, motor: Drink, relieves: thirst}
"""


Transition = tuple[Observation, int, Observation]


def random_transitions(world: World, steps: int, seed: int) -> list[Transition]:
    """(before, action, after) of a uniformly random run over the visible pairs, the world seeded
    as ``cogarch run --seed SEED`` and the Gymnasium env's ``reset(seed=SEED)`` seed it."""
    world_rng, rng = world_and_agent_rngs(seed)  # as `cogarch run --seed` and the env seed it
    obs = world.reset(rng=world_rng)
    out = []
    for _ in range(steps):
        visible = np.flatnonzero(obs.visible.mask)
        a = int(visible[int(rng.integers(len(visible)))])
        after = world.step(a)
        out.append((obs, a, after))
        obs = after
    return out


def assert_one_affine_function(
    pains: list[float], rewards: list[float], *, slope: Fraction
) -> None:
    """``rewards`` is one decreasing affine function of ``pains``, exactly: a and b are fitted
    from two steps in exact arithmetic, then every step's reward must be the float a + b P."""
    # two steps whose 1 - |b| P is exact in floats (Sterbenz: |b| P in [0.5, 2]), distinct P
    fit = [i for i, p in enumerate(pains) if 0.5 <= abs(float(slope)) * p <= 2.0]
    i = fit[0]
    j = next(k for k in fit if pains[k] != pains[i])
    b = (Fraction(rewards[j]) - Fraction(rewards[i])) / (Fraction(pains[j]) - Fraction(pains[i]))
    a = Fraction(rewards[i]) - b * Fraction(pains[i])
    assert b == slope and b < 0
    assert Fraction(float(a)) == a and Fraction(float(b)) == b  # both are floats
    fa, fb = float(a), float(b)
    pairs = enumerate(zip(pains, rewards, strict=True))
    bad = [(k, p, r) for k, (p, r) in pairs if r != fa + fb * p]
    assert bad == []


@pytest.mark.rl
def test_on_two_pains_every_rl_reward_is_one_affine_function_of_the_summed_pain():
    gym = pytest.importorskip("gymnasium")
    from cogarch.gym import CogarchEnv

    sc = load_scenario(TWO_PAINS)
    steps, seed = 1_200, 4
    world = World(sc)
    trans = random_transitions(world, steps, seed)
    pains = [after.pain for _, _, after in trans]
    assert max(pains) > 1.5 and sum(p > 1 for p in pains) > steps // 4  # the score goes above 1

    shared = [reward(b, a) for b, _, a in trans]
    assert min(shared) < -0.5  # not clipped at 0
    assert_one_affine_function(pains, shared, slope=Fraction(-1))

    # the tabular learners report the reward they learn from in their step events
    for agent in (QLearningAgent(QParams()), DynaAgent(DynaParams())):
        events: list[StepEvent] = []
        agent.reset(knowledge=world.knowledge(), rng=np.random.default_rng(0), emit=events.append)
        for before, action, after in trans:
            agent.learn(before, action, after)
        learned = [e.extra["reward"] for e in events]
        assert_one_affine_function(pains, learned, slope=Fraction(-1))

    # TD-FALCON: the same function scaled by the world's bound (2: two pains of max 1)
    falcon = TDFalconAgent(FalconParams())
    events = []
    falcon.reset(knowledge=world.knowledge(), rng=np.random.default_rng(0), emit=events.append)
    for before, action, after in trans:
        falcon.act(before)
        falcon.learn(before, action, after)
    scaled = [e.extra["reward"] for e in events]
    assert 0.0 <= min(scaled) and max(scaled) <= 1.0
    assert_one_affine_function(pains, scaled, slope=Fraction(-1, 2))

    # the Gymnasium env, driven by the same actions from the same seed
    env = CogarchEnv(sc)
    env.reset(seed=seed)
    env_pains, env_rewards = [], []
    for _, action, _ in trans:
        _, r, _, _, info = env.step(action)
        env_pains.append(info["pain"])
        env_rewards.append(r)
    assert env_pains == pains
    assert_one_affine_function(env_pains, env_rewards, slope=Fraction(-1))
    assert gym is not None


def test_the_old_presets_keep_the_clipped_reward():
    assert agent_params("q", {"preset": "cogarch-0.1"}).reward == "clipped"
    assert agent_params("falcon", {"preset": "cogarch-0.1"}).reward == "clipped"
    for name in ("q", "dyna", "falcon"):
        assert agent_params(name).reward == "level"
    world = World(load_scenario(TWO_PAINS))
    trans = random_transitions(world, 400, 1)
    high = [(b, a) for b, _, a in trans if a.pain > 1.0]
    assert high
    assert all(reward(b, a, "clipped") == 0.0 for b, a in high)  # blind where P_p > 1
    assert all(reward(b, a) == 1.0 - a.pain < 0.0 for b, a in high)


@pytest.mark.parametrize("mode", ["level", "clipped", "change"])
def test_on_the_paper_chains_the_rewards_equal_the_old_clipped_ones_to_the_bit(mode):
    def old(before: Observation, after: Observation, m: str) -> float:  # cogarch before the wing
        drop = before.pain - after.pain
        r = 1.0 - after.pain if m in ("level", "clipped") else 0.5 + 0.5 * drop
        return min(1.0, max(0.0, r))

    world = World(chain_scenario(6))
    bound = world.knowledge().pain_bound
    assert bound == 1.0
    for before, _, after in random_transitions(world, 2_000, 3):
        assert reward(before, after, mode) == old(before, after, mode)
        assert bounded_reward(before, after, mode, bound=bound) == old(before, after, mode)


def test_with_pain_scale_cap_readings_divide_each_pain_by_its_cap(tmp_path):
    path = tmp_path / "high-caps.yaml"
    path.write_text(HIGH_CAPS, encoding="utf-8")
    sc = load_scenario(path)
    world = World(sc)
    k = world.knowledge()
    assert k.pain_max == (3.0, 2.0) and k.pain_bound == 5.0
    assert pain_divisors(k, "cap") == (3.0, 2.0)
    trans = random_transitions(world, 400, 2)
    top = max((a for _, _, a in trans), key=lambda o: o.pains[0])
    assert top.pains[0] > 1.5  # hunger went well above 1
    x = readings(top, k.pain_max)
    assert x[1] == top.pains[0] / 3.0 and x[2] == top.pains[1] / 2.0
    assert (x >= 0).all() and (x <= 1).all()
    # the bins see a difference above 1 that clipping at 1 hid
    enc = StateEncoding.of(k, bins=5, pain_scale="cap")
    keys = {enc.key(a) for _, _, a in trans if a.pains[0] > 1.0}
    hunger_bins = {int(np.frombuffer(key, dtype=np.int16)[1]) for key in keys}
    assert len(hunger_bins) >= 2
    # TD-FALCON's state field: complement-coded readings, in [0, 1]
    falcon = TDFalconAgent(FalconParams(pain_scale="cap"))
    falcon.reset(knowledge=k, rng=np.random.default_rng(0))
    s = falcon.encode(top)
    assert s.tolist() == x.tolist() + (1.0 - x).tolist()


def test_by_default_a_pain_reads_over_what_a_run_reaches_five_thresholds_or_its_cap(tmp_path):
    path = tmp_path / "high-caps.yaml"
    path.write_text(HIGH_CAPS, encoding="utf-8")
    k = World(load_scenario(path)).knowledge()
    assert pain_divisors(k) == (1.0, 1.0) == pain_divisors(k, "reach")  # 5 x 0.2 below the caps
    # The calibration grid's uncapped cells: the cap (1001 + ...) is out of reach, the reading
    # is over 5 thresholds; a capped cell keeps the cap where it is lower.
    uncapped = World(cal.world(6, cal.Calibration(None, 0.05, 0.02))).knowledge()
    assert uncapped.pain_max[0] > 400 and pain_divisors(uncapped) == (0.25,)
    assert pain_divisors(World(chain_scenario(6)).knowledge()) == (1.0,)  # shipped: the cap
    world = World(cal.world(6, cal.Calibration(None, 0.2, 0.02)), mode="graded")
    trans = random_transitions(world, 2_000, 3)
    k = world.knowledge()
    pains = [a.pains[0] for _, _, a in trans]
    assert max(pains) > 1.0  # the random agent goes past the reach: the reading is clipped
    for scale, seen in (("reach", 4), ("cap", 1)):
        enc = StateEncoding.of(k, bins=4, pain_scale=scale)
        got = {int(np.frombuffer(enc.key(a), dtype=np.int16)[-1]) for _, _, a in trans}
        assert len(got) == seen, scale  # cap: every pain below 1001 / 4 is bin 0
    falcon = TDFalconAgent(FalconParams())
    falcon.reset(knowledge=k, rng=np.random.default_rng(0))
    x = falcon.encode(max((a for _, _, a in trans), key=lambda o: o.pains[0]))
    assert x[len(k.resources)] == 1.0 and (x >= 0).all() and (x <= 1).all()
    # TD-FALCON's reward spreads over [0, 1] under reach, and sits near 1 under cap.
    for scale, low in (("reach", 0.0), ("cap", 0.99)):
        falcon = TDFalconAgent(FalconParams(pain_scale=scale))
        events: list[StepEvent] = []
        falcon.reset(knowledge=k, rng=np.random.default_rng(0), emit=events.append)
        for before, action, after in trans:
            falcon.act(before)
            falcon.learn(before, action, after)
        rewards = [e.extra["reward"] for e in events]
        assert min(rewards) == pytest.approx(low, abs=0.01) and max(rewards) <= 1.0, scale


def test_the_deep_learners_read_pains_over_their_reach_unclipped_and_raw_as_before():
    world = World(cal.world(6, cal.Calibration(None, 0.05, 0.02)), mode="graded")
    k = world.knowledge()
    assert pain_divisors(k, "raw") == (1.0,) and pain_divisors(k, "reach") == (0.25,)
    trans = random_transitions(world, 2_000, 3)
    top = max((a for _, _, a in trans), key=lambda o: o.pains[0])
    assert top.pains[0] > 1.0  # far above the reach (0.25): the input still tells how far
    n_r = len(k.resources)
    reach = ObservationLayout(k, pain_divisors=pain_divisors(k, "reach"))
    raw, plain = ObservationLayout(k, pain_divisors=(1.0,)), ObservationLayout(k)
    assert reach.encode(top)[n_r] == np.float32(top.pains[0] / 0.25)
    for _, _, after in trans[:300]:
        assert raw.encode(after).tobytes() == plain.encode(after).tobytes()
    assert reach.bounds(k.pain_max)[1][n_r] == np.float32(k.pain_max[0] / 0.25)
    # the reward: P_p over the scale, unclipped (an affine function of the score still)
    before, _, after = trans[-1]
    assert scaled_reward(before, after, "level", bound=0.25) == 1.0 - after.pain / 0.25
    assert scaled_reward(before, after, "change", bound=0.25) == pytest.approx(
        0.5 + 2.0 * (before.pain - after.pain))
    for mode in ("clipped", "world"):
        assert scaled_reward(before, after, mode, bound=0.25) == reward(before, after, mode)


def test_a_scale_of_one_is_the_shared_reward_bit_for_bit():
    world = World(chain_scenario(6), mode="graded")
    for before, _, after in random_transitions(world, 500, 2):
        for mode in ("level", "clipped", "change", "world"):
            assert scaled_reward(before, after, mode, bound=1.0) == reward(before, after, mode)


def old_state_key(obs: Observation, bins: int) -> bytes:
    """The tabular state key before state encodings were a choice (cogarch <= this change)."""
    x = np.array(obs.availability + obs.pains, dtype=float)
    x *= bins
    return np.minimum(np.maximum(x, 0.0), bins - 1).astype(np.int16).tobytes()


@pytest.mark.parametrize("bins", [2, 5, 7])
def test_the_default_state_encoding_is_the_old_key_bit_for_bit(bins):
    world = World(chain_scenario(10))
    enc = StateEncoding.of(world.knowledge(), bins=bins)
    for _, _, after in random_transitions(world, 1_500, 5):
        assert enc.key(after) == old_state_key(after, bins)
        assert state_key(after, bins=bins) == old_state_key(after, bins)


def test_state_encodings_choose_the_readings():
    world = World(load_scenario(TWO_PAINS), mode="graded")
    k = world.knowledge()
    obs = random_transitions(world, 50, 1)[-1][2]
    n_r, n_p = len(k.resources), len(k.pains)
    every = np.frombuffer(StateEncoding.of(k, bins=4).key(obs), dtype=np.int16)
    pains = np.frombuffer(StateEncoding.of(k, bins=4, readings="pains").key(obs), dtype=np.int16)
    avail = np.frombuffer(
        StateEncoding.of(k, bins=4, readings="availability").key(obs), dtype=np.int16
    )
    assert len(every) == n_r + n_p and len(pains) == n_p and len(avail) == n_r
    assert every.tolist() == avail.tolist() + pains.tolist()


@pytest.mark.parametrize("agent", ["q", "dyna"])
def test_the_state_encoding_is_a_parameter_of_the_tabular_learners(agent):
    with pytest.raises(Exception, match="readings"):
        agent_params(agent, {"readings": "colour"})
    sc = chain_scenario(6)
    default = run(sc, agent, steps=1_500, seed=2).record
    explicit = run(sc, agent, steps=1_500, seed=2, overrides={"bins": 5, "readings": "all"}).record
    assert default["tail_pain"] == explicit["tail_pain"]
    pains_only = run(sc, agent, steps=1_500, seed=2, overrides={"readings": "pains"}).record
    assert pains_only["tail_pain"] != default["tail_pain"]


def test_pain_bins_read_the_pains_in_their_own_bins():
    world = World(chain_scenario(6))
    k = world.knowledge()
    coarse = StateEncoding.of(k, bins=2, pain_bins=5)
    same = StateEncoding.of(k, bins=2, pain_bins=2)
    assert same.key(world.reset(rng=np.random.default_rng(0))) == StateEncoding.of(
        k, bins=2
    ).key(world.reset(rng=np.random.default_rng(0)))
    seen_pain_bins = set()
    for _, _, after in random_transitions(world, 1_500, 6):
        key = np.frombuffer(coarse.key(after), dtype=np.int16)
        avail, pain = key[: len(k.resources)], key[len(k.resources) :]
        assert (avail == np.frombuffer(same.key(after), dtype=np.int16)[: len(k.resources)]).all()
        assert pain[0] == min(4, int(after.pains[0] * 5))
        seen_pain_bins.add(int(pain[0]))
    assert len(seen_pain_bins) > 2  # finer than the stocks' two bins
    assert np.frombuffer(
        StateEncoding.of(k, bins=2, readings="pains", pain_bins=5).key(after), dtype=np.int16
    ).tolist() == [min(4, int(after.pains[0] * 5))]
    assert agent_params("q", {"pain_bins": 5}).pain_bins == 5
    with pytest.raises(Exception, match="pain_bins"):
        agent_params("dyna", {"pain_bins": 0})
