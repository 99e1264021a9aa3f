"""The Crafter adapter: its view and macros on hand-made maps, its metrics against Crafter's own
analysis, determinism and bad options. Skipped without the crafter extra."""

from __future__ import annotations

import math
from pathlib import Path
import subprocess
import sys
import warnings

import numpy as np
import pytest

pytest.importorskip("crafter")

from cogarch.run.loop import run  # noqa: E402
from cogarch.scenario.builtin import resolve_scenario  # noqa: E402
from cogarch.scenario.crafter import ACHIEVEMENTS, SENSORS, read_rules  # noqa: E402
from cogarch.world import WorldProtocol, open_world  # noqa: E402
from cogarch.world.crafter import CrafterWorld, crafter_metrics, crafter_score  # noqa: E402


def _world(options: str = "area=16,length=10000") -> CrafterWorld:
    world = open_world(resolve_scenario(f"crafter:{options}"))
    assert isinstance(world, CrafterWorld)
    world.reset(rng=np.random.default_rng(0))
    return world


def _flat(world: CrafterWorld) -> tuple[int, int]:
    """Make the map all grass with only the player on it; its position."""
    w = world._env._world
    w._mat_map[:, :] = w._mat_ids["grass"]
    for obj in list(w.objects):
        if obj is not world._player:
            w.remove(obj)
    world._player.facing = (0, 1)
    return int(world._player.pos[0]), int(world._player.pos[1])


def _put(world: CrafterWorld, x: int, y: int, material: str) -> None:
    w = world._env._world
    w._mat_map[x, y] = w._mat_ids[material]


def _sensors(world: CrafterWorld) -> set[str]:
    return {SENSORS[i] for i in world._visible_kinds()}


def test_the_adapter_meets_the_world_protocol():
    world = _world()
    assert isinstance(world, WorldProtocol)
    k = world.knowledge()
    assert k.pains == ("hunger", "thirst", "fatigue", "injury")
    assert len(k.sensors) * len(k.motors) == k.n_actions


def test_sensors_are_the_kinds_in_the_9_by_7_view_only():
    world = _world()
    x, y = _flat(world)
    _put(world, x + 4, y + 3, "tree")  # the view's corner: seen
    _put(world, x - 4, y - 3, "water")  # the opposite corner: seen
    _put(world, x + 5, y, "stone")  # one column past the view: not seen
    _put(world, x, y + 4, "coal")  # one row past the view (9 x 7, not 9 x 9): not seen
    assert _sensors(world) == {"grass", "tree", "water", "player"}


def test_do_at_a_tree_walks_a_shortest_path_faces_it_and_collects_wood():
    world = _world()
    x, y = _flat(world)
    _put(world, x + 3, y, "tree")
    do_tree = SENSORS.index("tree") * len(world.knowledge().motors)  # Do is motor 0
    wood = world.knowledge().resources.index("wood")
    after = world.step(do_tree)
    assert len(after.path) == 3  # right, right (now facing the tree), do
    assert after.step == 3
    assert tuple(world._player.pos) == (x + 2, y)
    assert world._player.inventory["wood"] == 1
    assert dict(after.changed)[wood] == pytest.approx(1 / 9)
    assert after.reward == 1.0  # Crafter's own: collect_wood unlocked, health unchanged


def test_facing_a_walkable_kind_turns_without_stepping_onto_it():
    world = _world()
    x, y = _flat(world)
    for cx in range(x - 4, x + 5):
        for cy in range(y - 3, y + 4):
            _put(world, cx, cy, "sand")
    _put(world, x - 1, y, "grass")  # the only grass in view, left of the player
    place = (SENSORS.index("grass") * len(world.knowledge().motors)
             + world.knowledge().motors.index("PlaceStone"))
    world._player.inventory["stone"] = 1
    after = world.step(place)
    # a move left onto grass would step onto it: the search goes round to face it instead
    assert world._env._world[(x - 1, y)][0] == "stone"
    assert len(after.path) >= 2
    assert world._player.inventory["stone"] == 0


def test_a_kind_out_of_view_costs_one_noop():
    world = _world()
    x, y = _flat(world)
    after = world.step(SENSORS.index("diamond") * len(world.knowledge().motors))
    assert len(after.path) == 1 and tuple(world._player.pos) == (x, y)


def test_a_macro_stops_when_the_episode_ends_and_the_next_starts_a_new_world():
    world = _world("area=16,length=2")
    x, y = _flat(world)
    _put(world, x + 3, y, "tree")
    after = world.step(SENSORS.index("tree") * len(world.knowledge().motors))
    assert len(after.path) == 2  # Crafter ended the episode after 2 steps: no do
    assert world._player.inventory["wood"] == 0
    world.step(SENSORS.index("player") * len(world.knowledge().motors)
               + world.knowledge().motors.index("Noop"))
    assert len(world._episodes) == 2
    assert world.summary()["episodes"] == 1


def test_the_run_never_passes_its_budget():
    sc = resolve_scenario("crafter:area=16")
    result = run(sc, "random", steps=150, seed=3, keep_pain=True)
    assert result.record["steps"] == 150 and len(result.pain) == 150


def test_same_seed_same_run_bit_for_bit_and_another_seed_another_run():
    sc = resolve_scenario("crafter:area=16,length=100")
    a = run(sc, "random", steps=300, seed=7, keep_pain=True)
    b = run(sc, "random", steps=300, seed=7, keep_pain=True)
    c = run(sc, "random", steps=300, seed=8, keep_pain=True)
    assert a.pain.tobytes() == b.pain.tobytes()
    assert a.record["world"] == b.record["world"]
    assert a.pain.tobytes() != c.pain.tobytes()


# -- Crafter's own analysis (analysis/common.py), verbatim in logic, for the comparison --------


def _their_success_rates(runs, budget=1e6):
    methods = sorted(set(run["method"] for run in runs))
    seeds = sorted(set(run["seed"] for run in runs))
    tasks = sorted(key for key in runs[0] if key.startswith("achievement_"))
    percents = np.empty((len(methods), len(seeds), len(tasks)))
    percents[:] = np.nan
    for r in runs:
        episodes = (np.array(r["xs"]) <= budget).sum()
        i = methods.index(r["method"])
        j = seeds.index(r["seed"])
        for key, values in r.items():
            if key in tasks:
                k = tasks.index(key)
                percents[i, j, k] = 100 * (np.array(values[:episodes]) >= 1).mean()
    return percents, tasks


def _their_scores(percents):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        return np.exp(np.nanmean(np.log(1 + percents), -1)) - 1


def test_success_rates_and_score_match_crafters_own_analysis():
    rng = np.random.default_rng(11)
    episodes = [
        {name: int(rng.integers(0, 3)) if rng.random() < 0.4 else 0 for name in ACHIEVEMENTS}
        for _ in range(37)
    ]
    ours = crafter_metrics(episodes, lengths=[100] * 37, rewards=[1.0] * 37)
    stats = {"method": "m", "seed": 0, "xs": list(range(100, 3800, 100))}
    stats |= {f"achievement_{n}": [ep[n] for ep in episodes] for n in ACHIEVEMENTS}
    percents, tasks = _their_success_rates([stats])
    for k, task in enumerate(tasks):
        assert ours["success_rates"][task.removeprefix("achievement_")] == pytest.approx(
            percents[0, 0, k])
    assert ours["score"] == pytest.approx(float(_their_scores(percents)[0, 0]))


def test_the_score_formula_on_known_values():
    assert crafter_score([0.0] * 22) == 0.0
    assert crafter_score([100.0] * 22) == pytest.approx(100.0)
    assert crafter_score([3.0, 0.0]) == pytest.approx(math.sqrt(4.0) - 1.0)


def test_a_record_holds_the_22_achievements_and_the_score():
    sc = resolve_scenario("crafter:area=16,length=60")
    world = run(sc, "random", steps=200, seed=1).record["world"]
    assert set(world["success_rates"]) == set(ACHIEVEMENTS) == set(read_rules()["achievements"])
    assert world["episodes"] >= 1 and world["score"] is not None


@pytest.mark.parametrize(
    ("name", "says"),
    [
        ("crafter:length=0", "crafter option length: expected 1 to"),
        ("crafter:area=8", "crafter option area: expected 16 to 256, got 8"),
        ("crafter:area=big", "crafter option area: expected an integer, got 'big'"),
        ("crafter:speed=2", "crafter option 'speed=2': expected one of area=N, length=N"),
        ("crafter:area=32,area=16", "crafter option area given twice"),
    ],
)
def test_bad_world_options_exit_2_with_one_line(name, says):
    done = subprocess.run(
        [sys.executable, "-m", "cogarch", "run", name, "--steps", "10", "-q"],
        capture_output=True, text=True,
    )
    assert done.returncode == 2, done.stderr
    assert says in done.stderr and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_the_gymnasium_env_exposes_crafter_and_sb3_trains_on_it():
    pytest.importorskip("gymnasium")
    from cogarch.gym.env import CogarchEnv

    env = CogarchEnv("crafter:area=16,length=100", episode_steps=40)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and info["step"] == 0
    mask = env.action_masks()
    action = int(np.flatnonzero(mask)[0])
    obs, reward, terminated, truncated, info = env.step(action)
    assert info["step"] >= 1 and not terminated  # one macro, its primitive steps counted
    sb3 = pytest.importorskip("stable_baselines3")
    model = sb3.PPO("MlpPolicy", env, n_steps=16, batch_size=8, n_epochs=1, seed=0,
                    device="cpu")
    model.learn(32)


class _Stop(Exception):
    pass


def test_a_run_stopped_mid_way_resumes_from_its_checkpoint_bit_for_bit(tmp_path):
    from cogarch.run.callbacks import CheckAction
    from cogarch.run.checkpointing import Checkpoints
    from cogarch.run.loop import run_spec
    from cogarch.run.record import TIMING_KEYS
    from cogarch.run.spec import RunSpec

    sc = resolve_scenario("crafter:area=16,length=120")
    spec = RunSpec.build(sc, agent="ml", steps=400, seed=5)
    whole = run_spec(spec, scenario=sc, keep_pain=True)
    ck = tmp_path / "ck"

    def stop_at_250(t, obs, action):
        if t >= 250:  # a macro may pass over step 250 itself
            raise _Stop

    first = Checkpoints.at(ck, spec, every=100)
    with pytest.raises(_Stop):
        run_spec(spec, scenario=sc, callbacks=[CheckAction(stop_at_250), first],
                 keep_pain=True)  # the checkpoint keeps the series for the resumed run
    from cogarch.run.checkpoint import read_checkpoint

    assert read_checkpoint(ck, binding=first.binding).step >= 200  # saved past two multiples
    resumed = run_spec(spec, scenario=sc, keep_pain=True,
                       callbacks=[Checkpoints.at(ck, spec, every=100, resume=ck)])
    assert resumed.pain.tobytes() == whole.pain.tobytes()
    strip = lambda r: {k: v for k, v in r.items() if k not in TIMING_KEYS}  # noqa: E731
    assert strip(resumed.record) == strip(whole.record)


def test_compare_shows_crafters_score_and_success_rates():
    done = subprocess.run(
        [sys.executable, "-m", "cogarch", "compare", "crafter:area=16,length=100",
         "--agents", "random,ml", "--seeds", "1", "--steps", "250"],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "Crafter's metrics" in done.stdout and "score %" in done.stdout
    assert "collect_wood %" in done.stdout


def test_seeds_are_averaged_as_crafters_scoreboard_does():
    from cogarch.experiments.crafter import summarize_crafter

    def record(rate: float) -> dict:
        rates = dict.fromkeys(ACHIEVEMENTS, 0.0) | {"collect_wood": rate}
        return {"world": crafter_metrics([], lengths=[], rewards=[]) | {
            "episodes": 2, "success_rates": rates, "score": crafter_score(list(rates.values())),
            "episode_reward": 1.0, "episode_length": 10.0}}

    s = summarize_crafter("x", [record(50.0), record(100.0)])
    assert s.success_rates["collect_wood"] == 75.0 and s.episodes == 4
    assert s.score_mean == pytest.approx((crafter_score([50.0] + [0.0] * 21)
                                          + crafter_score([100.0] + [0.0] * 21)) / 2)


def test_primitive_actions_take_one_step_each_and_keep_the_truth_in_their_names():
    sc = resolve_scenario("crafter:area=16,actions=primitive")
    assert sc.name == "crafter-primitive-area16" and len(sc.motors) == 17
    assert {(r.sensor, r.motor) for r in sc.rules} >= {("tree", "do"),
                                                        ("table", "make_wood_pickaxe")}
    result = run(sc, "random", steps=120, seed=2)
    assert result.record["steps"] == 120
    world = open_world(sc)
    world.reset(rng=np.random.default_rng(0))
    assert len(world.step(0).path) == 1  # noop@water: one primitive step


def test_explore_never_walks_into_lava():
    world = _world()
    x, y = _flat(world)
    for cx in range(x - 4, x + 5):
        for cy in range(y - 3, y + 4):
            if (cx, cy) != (x, y):
                _put(world, cx, cy, "lava")
    explore = (SENSORS.index("player") * len(world.knowledge().motors)
               + world.knowledge().motors.index("Explore"))
    for _ in range(5):
        after = world.step(explore)
        assert len(after.path) == 1  # blocked at once: the one noop of a macro that cannot go
    assert world._player.health > 0 and tuple(world._player.pos) == (x, y)


@pytest.mark.parametrize("agent", ["q", "dyna"])
def test_rl_learners_take_crafters_own_reward_as_a_named_option(agent):
    sc = resolve_scenario("crafter:area=16,length=100")
    a = run(sc, agent, steps=200, seed=4, overrides={"reward": "world"})
    b = run(sc, agent, steps=200, seed=4)
    assert a.record["params"]["reward"] == "world" and b.record["params"]["reward"] == "level"
    assert a.record["overrides"] == {"reward": "world"}


def test_a_crafter_trace_holds_each_macro_once_and_reads_back(tmp_path):
    from cogarch.trace.jsonl import read_trace

    trace = tmp_path / "t.jsonl"
    done = subprocess.run(
        [sys.executable, "-m", "cogarch", "run", "crafter:area=16,length=100", "--agent", "ml",
         "--steps", "200", "--seed", "1", "-q", "--trace-file", str(trace)],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    events = list(read_trace(trace).events)
    assert any(e.extra_steps > 0 for e in events)  # macros of several primitive steps
    last = events[-1]
    assert last.step + last.extra_steps == 199  # the run's last primitive step


def test_a_file_claiming_a_crafter_world_must_use_the_adapters_names(tmp_path):
    from cogarch.errors import ScenarioError
    from cogarch.scenario import parse_scenario

    text = (Path(__file__).resolve().parent.parent / "scenarios" / "tech-tree.yaml").read_text()
    with pytest.raises(ScenarioError, match="a crafter world's sensors are the adapter's"):
        parse_scenario(text + "world: {kind: crafter}\n", source="s.yaml")


def test_two_processes_given_one_seed_play_the_same_game(tmp_path):
    # Crafter keeps creatures in sets ordered by memory address; the adapter's world keeps
    # them in insertion order, so a run does not depend on the process that plays it.
    from cogarch.run.record import TIMING_KEYS

    records = []
    for name in ("a", "b"):
        out = tmp_path / f"{name}.json"
        done = subprocess.run(
            [sys.executable, "-m", "cogarch", "run", "crafter:area=16,length=100", "--agent",
             "random", "--steps", "400", "--seed", "3", "-q", "--out", str(out)],
            capture_output=True, text=True,
        )
        assert done.returncode == 0, done.stderr
        import json

        record = json.loads(out.read_text())
        records.append({k: v for k, v in record.items() if k not in TIMING_KEYS})
    assert records[0] == records[1]


# -- the path search, against the plain search it replaced (same answer on every state) -------


def _reference_next_move(world: CrafterWorld, kind: str) -> str | None:
    """The (cell, facing) breadth-first search as first written: tuples, a dict, one call per
    cell; the fast one in the adapter must return the same move on every state."""
    from collections import deque

    w, p = world._env._world, world._player

    def free(x: int, y: int) -> bool:
        if not (0 <= x < w.area[0] and 0 <= y < w.area[1]):
            return False
        i = int(w._obj_map[x, y])
        return (i == 0 or w._objects[i] is p) and (
            w._mat_names[int(w._mat_map[x, y])] in ("grass", "sand", "path"))

    def kinds_at(x: int, y: int) -> tuple[str, ...]:
        if not (0 <= x < w.area[0] and 0 <= y < w.area[1]):
            return ()
        material = w._mat_names[int(w._mat_map[x, y])]
        obj = w._objects[w._obj_map[x, y]] if w._obj_map[x, y] else None
        return ((material,) if material else ()) + (
            (type(obj).__name__.lower(),) if obj is not None else ())

    moves = ((-1, 0), (1, 0), (0, -1), (0, 1))
    names = ("move_left", "move_right", "move_up", "move_down")
    px, py = int(p.pos[0]), int(p.pos[1])
    width, height = 9, 7
    grid_free = [[free(px - 4 + i, py - 3 + j) for j in range(height)] for i in range(width)]
    holds = [[kind in kinds_at(px - 4 + i, py - 3 + j) for j in range(height)]
             for i in range(width)]
    start = (4, 3, int(p.facing[0]), int(p.facing[1]))
    first: dict = {start: None}
    queue = deque([start])
    while queue:
        x, y, fx, fy = state = queue.popleft()
        tx, ty = x + fx, y + fy
        if state != start and 0 <= tx < width and 0 <= ty < height and holds[tx][ty]:
            return names[first[state]]
        came = first[state]
        for m, (dx, dy) in enumerate(moves):
            nx, ny = x + dx, y + dy
            nxt = (nx, ny, dx, dy) if (
                0 <= nx < width and 0 <= ny < height and grid_free[nx][ny]) else (x, y, dx, dy)
            if nxt not in first:
                first[nxt] = m if came is None else came
                queue.append(nxt)
    return None


STATES = 120


def test_the_path_search_answers_as_the_plain_search_on_every_state_of_a_game():
    # Small worlds put the player near the edge, where the view leaves the map.
    for area, seed in ((16, 1), (64, 2)):
        world = _world(f"area={area},length=10000")
        world._env._seed = seed
        world._start_episode()
        rng = np.random.default_rng(seed)
        env = world._env
        asked = 0
        for _ in range(STATES):
            for kind in SENSORS:
                if kind != "player":
                    assert world._next_move(kind) == _reference_next_move(world, kind), kind
                    asked += 1
            _, _, done, _ = env.step(int(rng.integers(17)))
            if done:
                world._start_episode()
        assert asked == STATES * (len(SENSORS) - 1)


def test_the_adapters_material_ids_are_crafters_own():
    from cogarch.world.crafter import _MATERIAL_IDS

    world = _world()
    assert {k: v for k, v in world._env._world._mat_ids.items() if k is not None} == (
        _MATERIAL_IDS)


def test_a_world_checkpointed_before_the_adapter_kept_its_caches_plays_on_the_same():
    import pickle

    world = _world("area=16,length=60")
    for action in (0, 5, 17, 30):
        world.step(action)
    old = pickle.loads(pickle.dumps(world))
    state = dict(old.__dict__)
    for key in ("_kind_ix", "_seen"):  # what an older adapter's checkpoint does not hold
        del state[key]
    for episode in state["_episodes"]:
        del episode.__dict__["unlocked"], episode.__dict__["end"]
    restored = CrafterWorld.__new__(CrafterWorld)
    restored.__setstate__(state)
    for action in (3, 44, 0, 9, 5):
        a, b = world.step(action), restored.step(action)
        assert (a.step, a.pains, a.availability, a.path, a.visible.stage) == (
            b.step, b.pains, b.availability, b.path, b.visible.stage)
