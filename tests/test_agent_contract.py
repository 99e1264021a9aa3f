"""Every registered agent meets the agent contract (cogarch.run.contract) on shipped worlds."""

from __future__ import annotations

import pytest

from cogarch.agents import AGENTS, agent_params, make_agent
from cogarch.run.contract import ContractError, check_agent, check_graph
from cogarch.events import StepEvent
from cogarch.run.loop import run
from cogarch.concepts.evaluation import truth_graph
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World
from tests.cli_helpers import cli


def _agent_cases() -> list:
    """Every registered agent; the deep ones are marked ``rl`` (they need the rl extra)."""
    return [
        pytest.param(name, marks=pytest.mark.rl)
        if AGENTS[name].module.startswith("cogarch.agents.deep.")
        else name
        for name in sorted(AGENTS)
    ]


@pytest.mark.parametrize("mode", ["normal", "graded"])
@pytest.mark.parametrize("name", _agent_cases())
def test_registered_agent_meets_the_contract(name, mode):
    if AGENTS[name].module.startswith("cogarch.agents.deep."):
        pytest.importorskip("sb3_contrib")  # the rl extra
    sc = chain_scenario(6, mode=mode)
    rules = World(sc).rules
    check_agent(lambda: make_agent(name, params=agent_params(name), rules=rules), sc,
                steps=300, seed=4)


class _Cheater:
    """Picks an action that is not visible in graded worlds."""

    name = "cheater"

    def reset(self, *, knowledge, rng, emit=None):
        self.n = knowledge.n_actions

    def act(self, observation):
        return self.n - 1

    def learn(self, before, action, after):
        pass


def test_checker_catches_invisible_actions():
    with pytest.raises(ContractError, match="not visible"):
        check_agent(_Cheater, chain_scenario(6, mode="graded"), steps=5)


class _Silent:
    """Emits no events at all: the runner fills in a plain event for each step."""

    name = "silent"

    def reset(self, *, knowledge, rng, emit=None):
        self.rng = rng

    def act(self, observation):
        actions = observation.visible.actions
        return actions[int(self.rng.integers(len(actions)))]

    def learn(self, before, action, after):
        pass


class _Chatty(_Silent):
    """Emits two events in one step."""

    name = "chatty"

    def reset(self, *, knowledge, rng, emit=None):
        self.rng, self.emit = rng, emit

    def learn(self, before, action, after):
        if self.emit is not None:
            self.emit(StepEvent(reason="random"))
            self.emit(StepEvent(reason="random"))


def test_an_agent_that_emits_no_events_passes():
    check_agent(_Silent, chain_scenario(6, mode="graded"), steps=50)
    events = []
    run(chain_scenario(6), _Silent(), steps=3, seed=1, emit=events.append)
    assert [(e.step, e.agent, e.reason) for e in events] == [
        (0, "silent", "unstated"), (1, "silent", "unstated"), (2, "silent", "unstated")]
    assert [p.name for p in events[0].pains][0] == "pain:hunger"
    assert all(e.action and e.outcome for e in events)


def test_checker_catches_two_events_in_one_step():
    with pytest.raises(ContractError, match="emitted 2 events at step 0"):
        check_agent(_Chatty, chain_scenario(6, mode="normal"), steps=5)


def test_truth_graph_follows_the_schema():
    g = truth_graph(World(chain_scenario(6)).rules)
    check_graph(g)
    assert g.number_of_nodes() == 1 + 5 + 6 + 5  # pains, resources, goals, abstract pains
    g.edges["goal:Eat@Food", "pain:hunger"]["weight"] = 1.5
    with pytest.raises(ContractError, match="weight"):
        check_graph(g)


@pytest.mark.parametrize(
    ("cls", "said"),
    [
        ("MinusOne", "returned -1 from act at step 0: not an action id (0..35)"),
        ("Huge", "returned 1000000000000000000000000000000 from act at step 0"),
        ("Text", "returned '0' (str) from act at step 0: expected an action id"),
        ("Nothing", "returned None (NoneType) from act"),
        ("Float", "returned 0.0 (float) from act"),
        ("Bool", "returned True (bool) from act"),
        ("RaisesInAct", "act raised ValueError: boom (at step 0)"),
        ("RaisesInLearn", "learn raised KeyError: 'missing' (at step 0)"),
        ("RaisesInReset", "reset raised RuntimeError: no reset"),
        ("ExitsInAct", "act raised SystemExit: 3 (at step 0)"),
    ],
)
def test_a_plugin_that_breaks_the_protocol_is_an_agent_error(capsys, cls, said):
    """Issue 25's attack, finding F17 and issue 22 item 4:
    agents of one's own held to the protocol."""
    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet"], capsys)
    assert code == 2, err
    assert err.startswith(f"error: agent {name!r}") and said in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("cls", "said"),
    [("EmitsTwice", "emitted more than one event at step 0 (at most one per step)"),
     ("EmitsText", "emitted 'explore' (str) at step 0: expected a cogarch.events.StepEvent")],
)
def test_a_plugin_that_emits_bad_events_is_an_agent_error(tmp_path, capsys, cls, said):
    """Issue 25's attack, finding F17 and issue 22 item 4:
    agents of one's own held to the protocol."""
    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet",
                        "--trace-file", str(tmp_path / "t.jsonl")], capsys)
    assert code == 2, err
    assert err.startswith(f"error: agent {name!r} {said}"), err
    assert not (tmp_path / "t.jsonl").exists()


@pytest.mark.parametrize(
    ("module", "said"),
    [("exits_on_import", "SystemExit: 7"), ("interrupts_on_import", "KeyboardInterrupt")],
)
def test_a_plugin_that_exits_while_imported_is_an_error(capsys, module, said):
    """Issue 25's attack, finding F17 and issue 22 item 4:
    agents of one's own held to the protocol."""
    code, _, err = cli(
        ["run", "paper-6", "--agent", f"tests.plugins.{module}:X", "--steps", "20", "--quiet"],
        capsys,
    )
    assert code == 2, err
    assert err.startswith("error: --agent: ") and f"importing tests.plugins.{module} failed" in err
    assert said in err


def test_invisible_actions_are_counted_and_reported_at_the_end(capsys):
    """Issue 25's attack, finding F17 and issue 22 item 4:
    agents of one's own held to the protocol."""
    code, _, err = cli(
        ["run", "paper-6", "--agent", "tests.plugins.broken:Invisible", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 0, err
    assert "chose an action that was not visible 20 times (first at step 0)" in err
    code, _, err = cli(
        ["run", "paper-6", "--agent", "tests.plugins.broken:NumpyVisible", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 0 and "not visible" not in err, err


def test_a_sweep_of_a_broken_plugin_exits_2(tmp_path, capsys):
    """Issue 25's attack, finding F17 and issue 22 item 4:
    agents of one's own held to the protocol."""
    code, _, err = cli(
        ["sweep", "--levels", "2", "--modes", "normal", "--agents", "tests.plugins.broken:Float",
         "--seeds", "1", "--steps", "20", "--workers", "1", "--quiet",
         "--out", str(tmp_path / "o")],
        capsys,
    )
    assert code == 2, err
    assert "error: agent 'tests.plugins.broken:Float' returned 0.0 (float)" in err
