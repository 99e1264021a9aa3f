"""The ML agent's per-pair structures at 1,000 levels: computed or sparse, the same answers."""

from __future__ import annotations

import tracemalloc

from cogarch.agents.ml.memory import ConceptMemory, GoalIds, _ranks
from cogarch.concepts import goal_id
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World

SENSORS = ("Food", "Food2", "Foo", "F-1", "F_1", "F1", "a", "A", "Zz", "Z-")
MOTORS = ("Eat", "Ea", "Eat2", "Eat-", "Eat_", "E", "eat", "Go1", "Go", "Go-x")


def test_goal_ids_and_ranks_are_the_sorted_strings():
    ids = GoalIds(SENSORS, MOTORS)
    names = [goal_id(m, s) for s in SENSORS for m in MOTORS]
    assert list(ids) == names and [ids[a] for a in range(len(ids))] == names
    assert ids[-1] == names[-1]
    ranks = ids.ranks()
    want = _ranks(names)
    assert [ranks[a] for a in range(len(names))] == want
    for a, name in enumerate(names):
        assert ids.action(name) == a
    for bad in ("goal:Eat", "goal:@Food", "goal:Eat@Nowhere", "pain:hunger", "goal:Eat@Food@x"):
        assert ids.action(bad) is None


def test_memory_holds_nothing_per_pair_before_learning():
    world = World(chain_scenario(300, mode="normal"))  # 90,000 pairs
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        mem = ConceptMemory(world.knowledge())
        used = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert len(mem.goal_ids) == 90_000 and mem.edges[89_999] == () and not mem.edge_to[5]
    assert used < 2_000_000, used  # per-pair lists, dicts and names took about 30 MB here
