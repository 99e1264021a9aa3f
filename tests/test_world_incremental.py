"""The world keeps availabilities, pains and visibility incrementally: the same observations as
recomputing them every step, sharing what did not change."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cogarch.scenario import load_scenario
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World
from cogarch.world.rules import Rule, Stage, compile_rules, rule_depths, sealed_rules

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = [
    chain_scenario(6),
    chain_scenario(10),
    load_scenario(ROOT / "scenarios" / "household.yaml"),
    load_scenario(ROOT / "scenarios" / "two-pains.yaml"),
]


@pytest.mark.parametrize("mode", ["normal", "graded"])
@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda s: s.name)
def test_observations_equal_recomputed_ones_and_share_what_did_not_change(scenario, mode):
    world = World(scenario, mode=mode)
    obs = world.reset(rng=np.random.default_rng(4))
    rng = np.random.default_rng(5)
    pains = list(obs.pains)
    rates = [scenario.pains[p].rate for p in world.rules.pains]
    tops = [scenario.pains[p].max for p in world.rules.pains]
    shared = 0
    with sealed_rules():
        for _ in range(3000):
            acts = obs.visible.actions
            after = world.step(acts[int(rng.integers(len(acts)))])
            for p, amount in after.relieved:
                pains[p] -= amount
            pains = [min(top, p + r) for p, r, top in zip(pains, rates, tops)]
            assert after.pains == pytest.approx(pains, abs=1e-12)
            want = tuple(f if i in after.visible.resources else 0.0
                         for i, f in enumerate(world._f))
            assert after.availability == want
            if not after.changed and after.visible is obs.visible:
                assert after.availability is obs.availability
                shared += 1
            obs = after
    assert shared > 100


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda s: s.name)
def test_stage_visibility_is_the_stage_pairs(scenario):
    rules = compile_rules(scenario, mode="graded")
    world = World(scenario, mode="graded")
    for i, stage in enumerate(rules.stages):
        vis = world._visibility(i)
        assert vis.actions == stage.actions
        assert np.array_equal(np.flatnonzero(vis.mask), np.array(stage.actions))


def _old_stages(groups, rules: tuple[Rule, ...], sensors, motors) -> tuple[Stage, ...]:
    """The per-stage scan over every rule that compile_rules used before (the reference)."""
    s_ix = {n: i for i, n in enumerate(sensors)}
    m_ix = {n: i for i, n in enumerate(motors)}
    restorable = {r.restores for r in rules if r.restores is not None}
    vis_s: set[int] = set()
    vis_m: set[int] = set()
    out = []
    for n, (at, s_names, m_names) in enumerate(groups):
        vis_s |= {s_ix[x] for x in s_names}
        vis_m |= {m_ix[x] for x in m_names}
        if n == len(groups) - 1:
            vis_s, vis_m = set(range(len(sensors))), set(range(len(motors)))
        vis_m |= {r.motor for r in rules if r.sensor in vis_s}
        visible = [r for r in rules if r.sensor in vis_s]
        introduced = {r.restores for r in visible if r.restores is not None} | {
            c for r in visible for c in r.consumes if c not in restorable
        }
        out.append(Stage(at, frozenset(vis_s), frozenset(vis_m),
                         frozenset(x for x in introduced if x is not None), len(motors)))
    return tuple(out)


def _old_depths(rules: tuple[Rule, ...]) -> dict[int, int]:
    depth: dict[int, int] = {}
    frontier = [r for r in rules if r.relieves is not None]
    d, seen = 0, set()
    while frontier:
        consumed = set()
        for r in frontier:
            if r.action in seen:
                continue
            seen.add(r.action)
            depth.setdefault(r.sensor, d)
            consumed.update(r.consumes)
        frontier = [r for r in rules if r.restores in consumed and r.action not in seen]
        d += 1
    return depth


@pytest.mark.parametrize("scenario", [*SCENARIOS, chain_scenario(40)], ids=lambda s: s.name)
def test_compiled_stages_and_depths_match_the_per_stage_scan(scenario):
    from cogarch.world import rules as mod

    table = compile_rules(scenario, mode="graded")
    assert rule_depths(table.rules) == _old_depths(table.rules)
    assert list(rule_depths(table.rules).items()) == list(_old_depths(table.rules).items())
    if scenario.environment.stages is not None:
        groups = mod._explicit_groups(scenario, {n: i for i, n in enumerate(table.sensors)})
    else:
        groups = mod._default_groups(table.rules, table.sensors, scenario.environment.every)
    assert table.stages == _old_stages(groups, table.rules, table.sensors, table.motors)
