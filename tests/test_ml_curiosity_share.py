"""``curiosity_share``: curiosity given a share of the decisions a pain above threshold wins.

The paper's agent is curious only when every pain is below its threshold; in a world whose
need never falls below it (here a threshold of 0, in Crafter needs that fall every few dozen
steps) it never is, and a pair that relieves no pain is never tried. The option lets curiosity
take a share of those decisions; its default, 0, is the paper's rule and draws nothing.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from cogarch.agents import agent_params
from cogarch.events import StepEvent
from cogarch.run.loop import run
from cogarch.run.record import TIMING_KEYS
from cogarch.scenario import load_scenario

#: Hunger is at or above its threshold (0) at every step; the tree, whose chopping relieves
#: nothing, comes into view at step 300, when the agent already knows how to eat.
ALWAYS_HUNGRY = """\
format: 1
name: always-hungry
description: Hunger always wins; a tree that relieves nothing appears at step 300.
seed: 1
steps: 1500
sensors: [Food, Tree]
motors: [Eat, Chop]
pains:
  hunger: {rate: 0.05, threshold: 0.0}
resources:
  wood: {tau: 4.0, initial_used: 8}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger}
  - {sensor: Tree, motor: Chop, restores: wood}
environment:
  mode: graded
  stages:
    - {at: 0, add: [Food, Eat, Chop]}
    - {at: 300, add: [Tree]}
"""


@pytest.fixture
def always_hungry(tmp_path: Path):
    path = tmp_path / "always-hungry.yaml"
    path.write_text(ALWAYS_HUNGRY, encoding="utf-8")
    return load_scenario(path)


def _run(sc, share: float | None, seed: int = 3):
    events: list[StepEvent] = []
    overrides = None if share is None else {"curiosity_share": share}
    result = run(sc, "ml", seed=seed, overrides=overrides, emit=events.append)
    return result, events


def _chops(result) -> bool:
    graph = result.graph
    return graph.has_edge("goal:Chop@Tree", "resource:wood")


def test_the_paper_agent_is_never_curious_while_a_pain_wins(always_hungry):
    result, events = _run(always_hungry, None)
    assert {e.reason for e in events} <= {"planned", "exploring"}
    assert not _chops(result)  # nothing ever made it try the tree
    assert "curiosity_share" not in result.record["params"]  # the record reads as before


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_share_of_curiosity_tries_what_relieves_nothing(always_hungry, seed):
    result, events = _run(always_hungry, 0.25, seed=seed)
    curious = sum(e.reason == "curious" for e in events)
    assert 0.18 * len(events) < curious < 0.32 * len(events)
    assert _chops(result)
    learned = min(e.step for e in events if e.action == "Chop@Tree")
    assert 300 <= learned < 340  # the new stage's pairs go first in curiosity's pass
    assert result.record["params"]["curiosity_share"] == 0.25
    # the other decisions still serve hunger: it is eaten away as before
    assert result.graph.has_edge("goal:Eat@Food", "pain:hunger")


def test_share_zero_is_the_paper_run_bit_for_bit(always_hungry):
    a, _ = _run(always_hungry, None)
    b, _ = _run(always_hungry, 0.0)
    strip = lambda r: {k: v for k, v in r.record.items() if k not in {*TIMING_KEYS, "overrides"}}  # noqa: E731
    assert strip(a) == strip(b)


def test_share_one_is_always_curious(always_hungry):
    _, events = _run(always_hungry, 1.0)
    assert {e.reason for e in events} == {"curious"}


@pytest.mark.parametrize("bad", [-0.1, 1.5, "some"])
def test_the_share_is_validated(bad):
    with pytest.raises(ValidationError):
        agent_params("ml", {"curiosity_share": bad})


def test_bored_curiosity_hands_the_decision_back_to_the_winning_pain(always_hungry):
    # extended: curiosity tires after 2 passes that taught nothing; its share then goes back to
    # the pain that won, which is served as the paper's agent serves it
    events: list[StepEvent] = []
    result = run(always_hungry, "ml@extended", seed=1, overrides={"curiosity_share": 1.0},
                 emit=events.append)
    reasons = [e.reason for e in events]
    assert "curious" in reasons and "planned" in reasons
    assert reasons[-1] == "planned"  # bored by the end: nothing new to learn in this world
    assert result.graph.has_edge("goal:Eat@Food", "pain:hunger")
