"""The ML agent end to end: planning through learned chains, alternatives, events, warm start,
parameters, determinism, and never reading the rule table."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from cogarch.agents import agent_params, make_agent
from cogarch.agents.ml import MLAgent, WarmStart
from cogarch.concepts import add_edge, add_node, new_graph
from cogarch.run.record import TIMING_KEYS
from cogarch.world.seeding import world_and_agent_rngs
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import Observation, RuleTable, World
from ml_helpers import Driver, chain, scenario

ROOT = Path(__file__).resolve().parents[1]


def _decide(d: Driver, pains, availability):
    """Let the agent decide on a crafted observation; return (action label, plan, reason)."""
    obs = Observation(d.obs.step, tuple(pains), tuple(availability), d.obs.visible)
    a = d.agent.act(obs)
    after = Observation(obs.step + 1, obs.pains, obs.availability, obs.visible, a)
    d.agent.learn(obs, a, after)
    d.envelope.send(obs, a, after)
    ev = d.events[-1]
    return ev.action, ev.plan, ev.reason


def test_backward_chaining_through_three_levels_after_learning():
    d = Driver(scenario(chain(4), steps=3000), seed=3, mode="normal")
    d.run(1500)
    action, plan, reason = _decide(d, [0.9], [0.1, 0.1, 0.1])
    assert reason == "planned"
    assert plan == ("pain:hunger", "goal:Eat@Food", "goal:Buy@Shop", "goal:Work@Office",
                    "goal:Play@Park")
    assert action == "Play@Park"
    # Inputs that are not scarce stop the chain early.
    assert _decide(d, [0.9], [0.1, 0.9, 0.1])[1] == ("pain:hunger", "goal:Eat@Food",
                                                      "goal:Buy@Shop")
    assert _decide(d, [0.9], [0.9, 0.1, 0.1])[0] == "Eat@Food"


def _household_graph(w_buy: float, w_pick: float):
    g = new_graph()
    add_node(g, "abstract:food", bias=1.0, importance=50, difficulty=0)
    add_edge(g, "abstract:food", "resource:food", "about", weight=1.0)
    add_edge(g, "goal:Eat@Food", "pain:hunger", "relieves", weight=0.9)
    add_edge(g, "goal:Eat@Food", "resource:food", "consumes", weight=0.9)
    add_edge(g, "goal:Buy@Grocery", "resource:food", "restores", weight=w_buy)
    add_edge(g, "goal:Buy@Grocery", "resource:money", "consumes", weight=w_buy)
    add_edge(g, "goal:Pick@Garden", "resource:food", "restores", weight=w_pick)
    add_edge(g, "goal:Pick@Garden", "resource:water", "consumes", weight=w_pick)
    add_edge(g, "goal:Juggle@Circus", "resource:food", "restores", weight=1.0)  # not here
    return g


def test_choosing_between_two_alternatives_by_weight_and_availability():
    from cogarch.scenario import load_scenario

    d = Driver(load_scenario(ROOT / "scenarios" / "household.yaml"), mode="normal")
    ws = d.agent.warm_start(_household_graph(0.9, 0.6))
    assert isinstance(ws, WarmStart)
    assert ws.ignored == ("goal:Juggle@Circus", "goal:Juggle@Circus -restores-> resource:food")
    # resources: food, money, water, limit. abstract:food (bias 1) = 0.9 beats hunger 0.1.
    assert _decide(d, [0.1], [0.1, 0.9, 0.9, 1.0])[1] == ("abstract:food", "goal:Buy@Grocery")
    assert _decide(d, [0.1], [0.1, 0.2, 0.9, 1.0])[1] == ("abstract:food", "goal:Pick@Garden")
    # Eating is planned for hunger when it is the stronger pain.
    assert _decide(d, [0.95], [0.9, 0.9, 0.9, 1.0])[1] == ("pain:hunger", "goal:Eat@Food")


def test_one_event_per_step_with_the_whole_decision():
    d = Driver(chain_scenario(6, mode="normal"), seed=1)
    events = d.run(400)
    assert [e.step for e in events] == list(range(400))
    assert {e.reason for e in events} == {"planned", "exploring", "curious"}
    kinds = {x.kind for e in events for x in e.learned}
    assert kinds == {"node", "edge", "abstract_pain", "weight", "bias"}
    for e in events:
        assert e.agent == "ml"
        if e.reason == "planned":
            assert e.plan[0] == e.winner and e.plan[-1] == f"goal:{e.action}"
        if e.reason == "curious":
            assert e.winner is None
        assert any(p.name == "pain:hunger" and p.primitive for p in e.pains)
    assert any(p.name == "abstract:food" and not p.primitive for p in events[-1].pains)
    assert any(e.outcome != "nothing" for e in events)


def test_same_seed_same_run_with_or_without_events():
    sc = chain_scenario(6, mode="normal", steps=3000)
    a = run(sc, "ml", seed=7, keep_pain=True)
    b = run(sc, "ml", seed=7, emit=lambda ev: None, keep_pain=True)
    strip = lambda r: {k: v for k, v in r.record.items() if k not in TIMING_KEYS}  # noqa: E731
    assert strip(a) == strip(b)
    assert np.array_equal(a.pain, b.pain)
    assert run(sc, "ml", seed=8).record["learned_all_at"] is not None


def test_parameters_are_validated_and_read_from_the_scenario():
    assert agent_params("ml", {"eta": 0.3}).eta == 0.3
    with pytest.raises(ValidationError):
        agent_params("ml", {"learning_rate": 0.3})
    with pytest.raises(ValidationError):
        agent_params("ml", {"eta": 1.5})
    sc = scenario(chain(2), agents={"ml": {"boredom_passes": 0}})
    reasons = set()
    run(sc, "ml", steps=200, seed=1, emit=lambda ev: reasons.add(ev.reason))
    assert "curious" not in reasons
    assert isinstance(make_agent("ml", rules=World(sc).rules), MLAgent)


def test_warm_start_copies_what_matches_and_ignores_the_rest():
    small = run(chain_scenario(6, mode="normal", steps=3000), "ml", seed=2)
    g6 = small.graph
    assert small.record["learned_all_at"] is not None
    agent = MLAgent()
    world = World(chain_scenario(10, mode="normal"))
    agent.reset(knowledge=world.knowledge(), rng=np.random.default_rng(0))
    ws = agent.warm_start(g6)
    assert ws.ignored == ()
    assert ws.matched == g6.number_of_nodes() + g6.number_of_edges() - 1  # pain:hunger exists
    for u, v, data in g6.edges(data=True):
        assert agent.concept_graph.edges[u, v]["weight"] == data["weight"]
    assert agent.concept_graph.nodes["abstract:food"]["bias"] == g6.nodes["abstract:food"]["bias"]
    # Into a world with other names: only Eat@Food's knowledge fits.
    tiny = World(scenario([{"sensor": "Food", "motor": "Eat", "relieves": "hunger",
                            "consumes": "food"}, {"sensor": "Shop", "motor": "Buy",
                                                  "restores": "food"}]))
    agent.reset(knowledge=tiny.knowledge(), rng=np.random.default_rng(0))
    ws = agent.warm_start(g6)
    assert "goal:Buy@Grocery" in ws.ignored and "resource:money" in ws.ignored
    assert "goal:Eat@Food -relieves-> pain:hunger" not in ws.ignored
    assert agent.concept_graph.has_edge("goal:Eat@Food", "resource:food")
    assert "abstract:food" in agent.concept_graph


def test_a_warm_started_agent_plans_at_once_and_learns_the_bigger_world_sooner():
    g6 = run(chain_scenario(6, mode="normal", steps=3000), "ml", seed=2).graph
    sc = chain_scenario(10, mode="normal", steps=4000)
    events = []
    warm = run(sc, "ml", seed=5, prepare=lambda a: a.warm_start(g6), emit=events.append)
    cold = run(sc, "ml", seed=5)
    assert not any(e.reason == "exploring" and e.winner == "pain:hunger" for e in events)
    assert warm.record["learned_all_at"] < cold.record["learned_all_at"]


# -- the agent never reads the rule table -------------------------------------------------------

_FORBIDDEN_MODULES = ("cogarch.world.rules", "cogarch.concepts.evaluation", "cogarch.agents.oracle")
_FORBIDDEN_NAMES = ("RuleTable", "Rule", "compile_rules", "truth_graph", "World")


def _imports(path: Path) -> list[tuple[str, str]]:
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            out += [(node.module or "", a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            out += [(a.name, "") for a in node.names]
    return out


@pytest.mark.parametrize("package", ["cogarch/agents/ml", "cogarch/deliberation"])
def test_agent_code_imports_nothing_that_holds_the_rules(package):
    files = sorted((ROOT / package).glob("*.py"))
    assert files
    for f in files:
        for module, name in _imports(f):
            assert module not in _FORBIDDEN_MODULES, f"{f.name} imports {module}"
            assert name not in _FORBIDDEN_NAMES, f"{f.name} imports {name} from {module}"


class _GuardedRules:
    """The world's rule table, refusing any read made while agent code is on the stack."""

    def __init__(self, rules: RuleTable) -> None:
        object.__setattr__(self, "_rules", rules)

    def __getattr__(self, name):
        frame = sys._getframe(1)
        while frame is not None:
            mod = frame.f_globals.get("__name__", "")
            if mod.startswith(("cogarch.agents.ml", "cogarch.deliberation")):
                raise AssertionError(f"agent code read the rule table ({name})")
            frame = frame.f_back
        return getattr(object.__getattribute__(self, "_rules"), name)


def _reaches(obj, cls, seen=None, depth=0) -> bool:
    seen = set() if seen is None else seen
    if id(obj) in seen or depth > 6:
        return False
    seen.add(id(obj))
    if isinstance(obj, cls):
        return True
    if isinstance(obj, dict):
        return any(_reaches(v, cls, seen, depth + 1) for v in obj.values())
    if isinstance(obj, list | tuple | set | frozenset):
        return any(_reaches(v, cls, seen, depth + 1) for v in obj)
    if hasattr(obj, "__dict__"):
        return _reaches(vars(obj), cls, seen, depth + 1)
    return False


def test_a_run_works_with_the_rules_behind_a_guard():
    sc = chain_scenario(6, mode="graded", steps=3000)
    world = World(sc)
    rules = world.rules
    world.rules = _GuardedRules(rules)  # type: ignore[assignment]
    world_rng, agent_rng = world_and_agent_rngs(1)
    obs = world.reset(rng=world_rng)
    agent = MLAgent()
    agent.reset(knowledge=world.knowledge(), rng=agent_rng, emit=lambda ev: None)
    for _ in range(3000):
        a = agent.act(obs)
        after = world.step(a)
        agent.learn(obs, a, after)
        obs = after
    assert agent.concept_graph.number_of_edges() >= 10
    assert not _reaches(agent, RuleTable)
    assert not _reaches(agent, World)


def test_warm_start_ignores_malformed_edges_and_clamps_weights():
    g = new_graph()
    add_edge(g, "goal:Eat@Food", "pain:hunger", "relieves", weight=1.0)
    g.edges["goal:Eat@Food", "pain:hunger"]["weight"] = "heavy"  # as a sloppy file may hold
    add_edge(g, "goal:Eat@Food", "resource:food", "consumes", weight=1.0)
    g.edges["goal:Eat@Food", "resource:food"]["weight"] = 7.0
    add_edge(g, "goal:Buy@Shop", "pain:hunger", "restores", weight=0.5)  # wrong kind for a pain
    agent = MLAgent()
    world = World(scenario(chain(2)))
    agent.reset(knowledge=world.knowledge(), rng=np.random.default_rng(0))
    ws = agent.warm_start(g)
    assert set(ws.ignored) == {"goal:Eat@Food -relieves-> pain:hunger",
                               "goal:Buy@Shop -restores-> pain:hunger"}
    assert agent.concept_graph.edges["goal:Eat@Food", "resource:food"]["weight"] == 1.0
