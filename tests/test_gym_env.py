"""The Gymnasium environment: API checks, one life, and the same world as ``cogarch run``."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.rl  # every test here needs the rl extra

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import cogarch.gym as cgym  # noqa: E402
from cogarch.gym import ENV_IDS, CogarchEnv, env_id  # noqa: E402
from cogarch.rl import reward as shared_reward  # noqa: E402
from cogarch.world.seeding import world_and_agent_rngs  # noqa: E402
from cogarch.run.loop import run  # noqa: E402
from cogarch.scenario.builtin import BUILTIN, builtin_scenario, chain_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TWO_PAINS = ROOT / "scenarios" / "two-pains.yaml"


def test_every_builtin_chain_is_registered_in_both_modes():
    assert len(ENV_IDS) == 2 * len(BUILTIN)
    assert "cogarch/paper-6-graded-v0" in ENV_IDS
    for i in ENV_IDS:
        assert i in gym.registry


@pytest.mark.parametrize("name", ENV_IDS)
def test_check_env_passes_without_a_warning(name):
    env = gym.make(name)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize(
    ("name", "kwargs"),
    [
        ("cogarch/paper-6-graded-v0", {}),
        (cgym.PAPER_ID, {"levels": 7, "mode": "graded"}),
        (cgym.SCENARIO_ID, {"scenario": str(TWO_PAINS), "mode": "normal"}),
    ],
)
def test_check_env_of_gymnasium_make_itself_gives_no_warning(name, kwargs):
    # Before: make wrapped the env (OrderEnforcing, PassiveEnvChecker) and check_env warned that
    # the env "is different from the unwrapped version"; the ids now register no wrappers.
    env = gym.make(name, **kwargs)
    assert env is env.unwrapped and isinstance(env, CogarchEnv)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    with pytest.raises(gym.error.ResetNeeded):
        CogarchEnv("paper-6").step(0)  # the order the wrapper enforced, enforced by the env


@pytest.mark.parametrize("mode", ["normal", "graded"])
def test_any_chain_size_by_keyword_is_the_cogarch_run_of_that_chain(mode):
    env = gym.make(cgym.PAPER_ID, levels=7, mode=mode)
    assert env.unwrapped.scenario.name == "paper-7" and env.unwrapped.mode == mode
    seed, steps = 3, 1_500
    expected = run(chain_scenario(7), "random", mode=mode, steps=steps, seed=seed,
                   keep_pain=True).pain
    np.testing.assert_array_equal(random_loop(env.unwrapped, seed, steps), expected)
    default = gym.make(cgym.PAPER_ID)
    assert default.unwrapped.scenario.name == "paper-6"
    assert default.unwrapped.mode == CogarchEnv("paper-6").mode  # the chain's own mode


@pytest.mark.parametrize("levels", [0, 201, "7", 7.0, True])
def test_a_chain_size_out_of_range_is_a_clear_error(levels):
    with pytest.raises(ValueError, match="levels must be an int from 1 to 200"):
        gym.make(cgym.PAPER_ID, levels=levels)


def test_make_from_a_yaml_path(tmp_path):
    env = gym.make(cgym.SCENARIO_ID, scenario=str(TWO_PAINS), mode="graded")
    assert env.unwrapped.scenario.name == "two-pains"
    direct = CogarchEnv(str(TWO_PAINS), mode="graded")
    np.testing.assert_array_equal(env.reset(seed=2)[0], direct.reset(seed=2)[0])
    for a in (0, 8, 3):
        np.testing.assert_array_equal(env.step(a)[0], direct.step(a)[0])
    # a file's agents block is checked only when the caller passes the agents' models
    bad = tmp_path / "bad-agents.yaml"
    bad.write_text(
        TWO_PAINS.read_text(encoding="utf-8") + "agents:\n  q: {bins: 0}\n", encoding="utf-8"
    )
    CogarchEnv(str(bad))  # the env runs no agent
    from cogarch.agents import parameter_models
    from cogarch.errors import ScenarioError

    with pytest.raises(ScenarioError, match="bins"):
        gym.make(cgym.SCENARIO_ID, scenario=str(bad), agent_models=parameter_models)


def test_the_info_keys_are_the_documented_ones():
    env = CogarchEnv("paper-6", mode="graded")
    _, info = env.reset(seed=1)
    assert set(info) == {"step", "pain", "stage", "action_mask"}
    _, _, _, _, info = env.step(0)
    assert info["step"] == 1 and info["pain"] == env.observation.pain
    assert info["stage"] == 0 and info["action_mask"].tolist() == env.action_masks().tolist()
    docs = (ROOT / "docs" / "deep-rl.md").read_text(encoding="utf-8")
    for key in info:
        assert f"`info[\"{key}\"]`" in docs


def random_loop(env: CogarchEnv, seed: int, steps: int) -> np.ndarray:
    """A gymnasium random-agent loop drawing as cogarch's random agent draws."""
    _, agent_rng = world_and_agent_rngs(seed)
    env.reset(seed=seed)
    pains = []
    for _ in range(steps):
        visible = np.flatnonzero(env.action_masks())
        action = visible[int(agent_rng.integers(len(visible)))]
        _, _, terminated, _, info = env.step(action)
        assert not terminated
        pains.append(info["pain"])
    return np.array(pains)


@pytest.mark.parametrize("mode", ["normal", "graded"])
@pytest.mark.parametrize("levels", [6, 10])
def test_seeded_env_reproduces_a_cogarch_run(levels, mode):
    sc = chain_scenario(levels)
    seed, steps = 7, 3_000
    expected = run(sc, "random", mode=mode, steps=steps, seed=seed, keep_pain=True).pain
    got = random_loop(CogarchEnv(sc, mode=mode), seed, steps)
    np.testing.assert_array_equal(got, expected)
    other = random_loop(CogarchEnv(sc, mode=mode), seed + 1, steps)
    assert not np.array_equal(other, expected)


def test_reset_without_seed_continues_the_life_and_a_seed_starts_a_new_one():
    env = CogarchEnv("paper-6", mode="graded")
    first, _ = env.reset(seed=3)
    for _ in range(40):
        obs, *_ = env.step(0)  # Eat@Food: hunger relieved while food lasts
    again, info = env.reset()
    np.testing.assert_array_equal(again, obs)
    assert info["step"] == 40
    restarted, info = env.reset(seed=3)
    np.testing.assert_array_equal(restarted, first)
    assert info["step"] == 0


def test_truncation_only_and_vector_autoreset_keeps_one_life():
    env = CogarchEnv("paper-6", episode_steps=5)
    env.reset(seed=1)
    flags = [env.step(7)[2:4] for _ in range(12)]
    assert [t for t, _ in flags] == [False] * 12
    assert [tr for _, tr in flags] == ([False] * 4 + [True]) * 2 + [False] * 2  # every 5 steps
    vec = gym.vector.SyncVectorEnv([lambda: CogarchEnv("paper-6", episode_steps=5)])
    vec.reset(seed=2)
    steps = []
    for _ in range(13):
        _, _, term, trunc, info = vec.step(np.array([0]))
        assert not term[0]
        steps.append(int(info["step"][0]))
    # Autoreset after each truncation repeats the observation: the world's clock never restarts.
    assert steps == [1, 2, 3, 4, 5, 5, 6, 7, 8, 9, 10, 10, 11]


def test_reward_is_the_rl_agents_signal_and_the_observation_is_documented():
    env = CogarchEnv("paper-6", mode="graded")
    x, _ = env.reset(seed=5)
    names = env.layout.names
    assert len(names) == env.observation_space.shape[0] == 5 + 1 + 6 + 6
    assert names[0] == "availability:food" and names[5] == "pain:hunger"
    assert names[6] == "sensor:Food" and names[-1] == "motor:Play"
    field = dict(zip(names, x))
    assert field["availability:food"] == 1.0
    assert field["availability:money"] == 0.0  # its restorer (Bank) is not visible yet
    assert field["sensor:Grocery"] == 1.0 and field["sensor:Bank"] == 0.0
    assert field["motor:Buy"] == 1.0 and field["motor:Withdraw"] == 0.0
    before = env.observation
    _, r, *_ = env.step(1)  # Buy@Food: no rule, nothing happens; hunger grows
    assert r == pytest.approx(1.0 - env.observation.pain)
    assert r == shared_reward(before, env.observation, "level")
    change = CogarchEnv("paper-6", reward="change")
    change.reset(seed=5)
    assert change.step(1)[1] == pytest.approx(0.5 - 0.5 * 0.02)


def test_the_env_reads_pains_on_the_deep_agents_scale_in_every_world():
    """In a world of threshold 0.05 the deep agents read each pain over 0.25 (``reach``): the
    env gives an SB3 learner the same inputs and reward; ``raw`` is the pain as it is."""
    from cogarch.paper import calibrations as cal
    from cogarch.rl import ObservationLayout, pain_divisors, scaled_reward

    sc = cal.world(6, cal.Calibration(None, 0.05, 0.02))
    env, raw = CogarchEnv(sc, mode="graded"), CogarchEnv(sc, mode="graded", pain_scale="raw")
    assert env.layout.pain_divisors == pain_divisors(env.knowledge, "reach") == (0.25,)
    agent_layout = ObservationLayout(env.knowledge, pain_divisors=(0.25,))
    x, _ = env.reset(seed=5)
    raw.reset(seed=5)
    for _ in range(30):
        before = env.observation
        x, r, *_ = env.step(1)
        xr, rr, *_ = raw.step(1)
        after = env.observation
        np.testing.assert_array_equal(x, agent_layout.encode(after))
        assert r == scaled_reward(before, after, "level", bound=0.25)
        assert rr == shared_reward(before, after, "level") and r != rr
    pain = env.layout.names.index("pain:hunger")
    assert x[pain] == pytest.approx(after.pains[0] / 0.25) and xr[pain] == after.pains[0]
    assert env.observation_space.contains(x) and raw.observation_space.contains(xr)
    with pytest.raises(ValueError, match="pain_scale must be 'reach' or 'raw'"):
        CogarchEnv(sc, pain_scale="cap")


def test_action_masks_are_the_visible_pairs_and_an_invisible_pair_does_nothing():
    env = CogarchEnv("paper-6", mode="graded")
    env.reset(seed=1)
    mask = env.action_masks()
    assert mask.dtype == bool and mask.sum() == 4  # Food, Grocery x Eat, Buy
    assert list(np.flatnonzero(mask)) == [0, 1, 6, 7]
    assert not mask[35]
    before = env.observation.availability
    env.step(35)  # Play@Sandbox is not visible yet
    assert env.observation.availability == before
    mask[:] = False
    assert env.action_masks().sum() == 4  # a copy, not the world's own array


def test_builtin_scenario_object_and_name_make_the_same_env():
    a = CogarchEnv(builtin_scenario("paper-10"), mode="normal")
    b = gym.make(env_id("paper-10", "normal")).unwrapped
    np.testing.assert_array_equal(a.reset(seed=1)[0], b.reset(seed=1)[0])
    assert cgym.MODES == ("normal", "graded")


@pytest.mark.parametrize("action", [1.5, "0", True, np.bool_(False), -1, 36, None])
def test_a_value_that_is_not_an_action_id_is_refused(action):
    """Issue 32 A10: the env refuses what the plug-in guard refuses, instead of int()-ing it."""
    env = CogarchEnv("paper-6")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action .*(expected an action id|not an action id)"):
        env.step(action)
    assert env.observation.step == 0  # nothing was stepped


@pytest.mark.parametrize("action", [3, np.int64(3), np.array(3)])
def test_ints_numpy_ints_and_0d_int_arrays_are_action_ids(action):
    env = CogarchEnv("paper-6")
    env.reset(seed=0)
    env.step(action)
    assert env.observation.step == 1
