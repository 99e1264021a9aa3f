"""Agents of one's own (cogarch.agents.custom): the guard that holds them to the protocol."""

from __future__ import annotations

import pytest

from cli_helpers import cli


@pytest.mark.parametrize(
    ("cls", "said"),
    [
        ("ClosesInAct", "act raised GeneratorExit: closed (at step 0)"),
        ("OwnBaseExceptionInLearn", "learn raised Escape: out (at step 0)"),
    ],
)
def test_a_plugin_raising_a_base_exception_is_an_agent_error(capsys, cls, said):
    """Issue 32 A7: GeneratorExit and other BaseExceptions are the agent's failure, exit 2."""
    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet"], capsys)
    assert code == 2, err
    assert err.startswith(f"error: agent {name!r}") and said in err
    assert "Traceback" not in err


def test_the_guard_lets_a_stop_request_pass():
    """A signal's stop request (and Ctrl-C) raised inside an agent is not its failure."""
    import numpy as np

    from cogarch.agents.custom import GuardedAgent
    from cogarch.errors import StopRequest
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.world import World

    class Stopped(StopRequest):
        pass

    class Agent:
        name = "stops"

        def __init__(self, raises):
            self.raises = raises

        def reset(self, *, knowledge, rng, emit=None):
            pass

        def act(self, observation):
            raise self.raises

        def learn(self, before, action, after):
            pass

    world = World(resolve_scenario("paper-6"))
    obs = world.reset(rng=np.random.default_rng(0))
    for raised in (Stopped(), KeyboardInterrupt()):
        guard = GuardedAgent(Agent(raised), "x:Y")
        guard.reset(knowledge=world.knowledge(), rng=np.random.default_rng(0))
        with pytest.raises(type(raised)):
            guard.act(obs)
