"""The rule table is sealed while a learner runs: reading it from agent code fails at run time."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from cogarch.agents.random import RandomAgent
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import RuleTable, RulesSealedError, World, sealed_rules


class _Peeker(RandomAgent):
    """A learner that looks for the rule table in memory, as cheating exploration would."""

    def act(self, observation):
        tables = [o for o in gc.get_objects() if type(o).__name__ == "RuleTable"]
        assert tables, "the world's table should be in memory"
        return next(iter(tables[0].by_action))


def test_a_learner_reading_the_rules_fails_at_run_time():
    with pytest.raises(RulesSealedError, match="RuleTable.by_action"):
        run(chain_scenario(3, steps=20), _Peeker())


def test_rules_read_inside_the_seal_fail_and_outside_work():
    table = World(chain_scenario(3)).rules
    rule = table.rules[0]
    with sealed_rules():
        with pytest.raises(RulesSealedError):
            table.rules  # noqa: B018
        with pytest.raises(RulesSealedError):
            rule.consumes  # noqa: B018
        assert isinstance(table, RuleTable)  # the type itself is no secret
    assert table.rules[0] is rule and rule.consumes == (0,)


def test_learners_run_inside_the_seal_and_privileged_agents_outside():
    sc = chain_scenario(4, steps=3_000)
    for agent in ("ml", "q", "random", "falcon"):
        assert run(sc, agent, seed=1).record["steps"] == 3_000
    assert run(sc, "oracle", seed=1).record["tail_pain"] < 0.1


def test_the_world_steps_inside_the_seal():
    world = World(chain_scenario(3, mode="graded", every=5))
    obs = world.reset(rng=np.random.default_rng(0))
    with sealed_rules():
        for _ in range(20):
            obs = world.step(obs.visible.actions[0])
    assert obs.visible.stage == 1


def test_ml_explores_and_is_curious_inside_the_seal():
    # Without curiosity every pain is served by exploring for it: the explorer's whole code runs
    # inside the seal; with either preset, curiosity's does, and with explore: context, the
    # context probes'.
    sc = chain_scenario(4, steps=3_000)
    for block in ({"boredom_passes": 0}, {"preset": "paper"}, {"preset": "extended"},
                  {"preset": "extended", "explore": "context"}):
        result = run(sc.model_copy(update={"agents": {"ml": block}}), "ml", seed=2)
        assert result.record["learned_all_at"] is not None
