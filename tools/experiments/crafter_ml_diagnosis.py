"""Why the ML agent stops at the table on Crafter: what it decides, and when, counted.

    python tools/experiments/crafter_ml_diagnosis.py --steps 100000 --seed 1 [--set K=V ...]
        [--agent ml] [--json out.json]

Runs the agent as ``cogarch run crafter`` does (the same spec, seed and steps: the same game;
the trace's event sink is attached, which reads the agent's decisions and changes none) and
counts, per decision (one macro-action):

- *why* it acted: ``planned`` (a pain above its threshold served by a known goal),
  ``exploring`` (a pain above its threshold with no known goal: trying pairs for it) or
  ``curious`` (every pain below its threshold), in decisions and in primitive steps, and
  which pain won (a primitive need, or an abstract pain ``abstract:X``);
- how often every primitive pain was below its threshold (the only time the paper's agent is
  curious);
- the tries of the first chain's goals (``Do@tree``, ``PlaceTable@*``, ``MakeWoodPickaxe@*``,
  ``Do@stone``, ``MakeStonePickaxe@*``), by reason, with the inputs Crafter's rules need held
  (wood for a table or a pickaxe; a wood pickaxe for stone; wood and stone for a stone
  pickaxe), and how many of them worked (the item's count rose; a table: 2 wood used);
- the decisions in which a wood pickaxe could have been made (wood held, a table in view) and
  in which stone could have been mined (a wood pickaxe held, stone in view), and what the
  agent did in them;
- the abstract pains the run created (step, bias, importance), read from its graph, and
  ``graph check``'s verdict on the first chain's rules;
- the most frequent actions and plans (the winner, then each goal serving the one before).

Every count reads only the observations and the trace events the agent emits; Crafter's own
state is read only to say whether the player stood next to a table when it tried to make.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

from cogarch.concepts.evaluation import coverage
from cogarch.events import StepEvent
from cogarch.run.callbacks import Callback, RunState
from cogarch.run.loop import run_spec
from cogarch.run.overrides import parse_overrides
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import resolve_scenario
from cogarch.scenario.crafter import ITEM_MAX, RESOURCES

#: Goal motors of the first chain, and the resource each one's success restores.
CHAIN_GOALS = {
    "Do@tree": "wood",
    "PlaceTable": "table",
    "MakeWoodPickaxe": "wood_pickaxe",
    "Do@stone": "stone",
    "MakeStonePickaxe": "stone_pickaxe",
}
#: The first chain's rules as ``graph check`` names them (tools/regen/crafter_doc.py's CHAIN).
CHAIN_RULES = ("Do@tree", "PlaceTable@grass", "PlaceTable@sand", "PlaceTable@path",
               "MakeWoodPickaxe@table", "Do@stone", "MakeStonePickaxe@table")
_IX = {name: i for i, name in enumerate(RESOURCES)}


def _chain_goal(action: str) -> str | None:
    """The chain goal an action label belongs to (``MakeWoodPickaxe@cow`` is MakeWoodPickaxe)."""
    if action in CHAIN_GOALS:
        return action
    motor = action.partition("@")[0]
    return motor if motor in CHAIN_GOALS and "@" not in motor else None


def _count(avail: tuple[float, ...], item: str) -> int:
    return round(avail[_IX[item]] * ITEM_MAX)


def _inputs_held(goal: str, avail: tuple[float, ...]) -> bool:
    """Whether Crafter's rule for ``goal`` has what it uses or requires in the inventory."""
    wood, stone = _count(avail, "wood"), _count(avail, "stone")
    if goal == "PlaceTable":
        return wood >= 2  # data.yaml: a table uses 2 wood
    if goal == "MakeWoodPickaxe":
        return wood >= 1
    if goal == "Do@stone":
        return _count(avail, "wood_pickaxe") >= 1
    if goal == "MakeStonePickaxe":
        return wood >= 1 and stone >= 1
    return True


class Diagnosis(Callback):
    """Counts decisions, reasons and the chain goals' tries (see the module docstring)."""

    stops = False

    def __init__(self) -> None:
        self.events: list[StepEvent] = []
        self.decisions = 0
        self.by_reason: Counter[str] = Counter()
        self.steps_by_reason: Counter[str] = Counter()
        self.winners: Counter[str] = Counter()
        self.actions: Counter[str] = Counter()
        self.plans: Counter[str] = Counter()
        self.all_below = 0
        self.tries: dict[str, Counter[str]] = defaultdict(Counter)
        #: Chain goal -> the sensor of each try (``MakeWoodPickaxe@table``: ``table``).
        self.tried_at: dict[str, Counter[str]] = defaultdict(Counter)
        self.could_make: Counter[str] = Counter()
        self.could_mine: Counter[str] = Counter()
        self._before: tuple[tuple[float, ...], tuple[float, ...], int, set[str]] | None = None

    def on_act(self, run: RunState, action: object) -> None:
        obs = run.obs
        near = False
        world: Any = run.world
        player = getattr(world, "_player", None)
        if player is not None:  # Crafter's own rule for make: a table within distance 1
            nearby, _ = player.world.nearby(player.pos, 1)
            near = "table" in nearby
        names = run.world.knowledge().sensors
        seen = {names[s] for s in obs.visible.sensors}
        self._before = (obs.pains, obs.availability, int(near), seen)

    def on_step(self, run: RunState) -> None:
        assert self._before is not None
        event = self.events.pop()
        self.events.clear()
        pains, avail, near, seen = self._before
        after = run.obs.availability
        reason = event.reason
        self.decisions += 1
        self.by_reason[reason] += 1
        self.steps_by_reason[reason] += 1 + event.extra_steps
        self.winners[event.winner or "(curious)"] += 1
        thresholds = run.world.knowledge().pain_thresholds
        if all(p < t for p, t in zip(pains, thresholds, strict=True)):
            self.all_below += 1
        action = event.action
        self.actions[action] += 1
        if event.plan:
            self.plans[" <- ".join(node.partition(":")[2] for node in event.plan)] += 1
        goal = _chain_goal(action)
        wood, table = _count(avail, "wood"), avail[_IX["table"]] > 0.0
        if wood >= 1 and table:
            self.could_make["decisions"] += 1
            self.could_make["reason " + reason] += 1
            self.could_make["action " + action] += 1
        if _count(avail, "wood_pickaxe") >= 1 and "stone" in seen:
            self.could_mine["decisions"] += 1
            self.could_mine["reason " + reason] += 1
            self.could_mine["action " + action] += 1
        if goal is None:
            return
        made = CHAIN_GOALS[goal]
        c = self.tries[goal]
        c["tries"] += 1
        self.tried_at[goal][action.partition("@")[2]] += 1
        c["reason " + reason] += 1
        held = _inputs_held(goal, avail)
        c["inputs held"] += held
        if goal.startswith("Make") and held:
            c["inputs held, table in view"] += table
            c["inputs held, next to a table before"] += near
        if made == "table":  # placed: its 2 wood used (a table in view reads 1 already)
            rose = _count(after, "wood") <= _count(avail, "wood") - 2
        else:
            rose = _count(after, made) > _count(avail, made)
        c["worked"] += rose
        if rose:
            c["worked by " + action] += 1


def diagnose(*, agent: str, steps: int, seed: int, overrides: dict[str, Any]) -> dict[str, Any]:
    """Run the agent on crafter with the counters attached; the counts as plain data."""
    scenario = resolve_scenario("crafter")
    spec = RunSpec.build(scenario, agent=agent, seed=seed, steps=steps, overrides=overrides)
    diag = Diagnosis()
    result = run_spec(spec, scenario=scenario, emit=diag.events.append,
                      callbacks=[diag])
    graph = result.graph
    abstract = {}
    if graph is not None:
        for node, data in graph.nodes(data=True):
            if str(node).startswith("abstract:"):
                abstract[str(node)] = {
                    "created_at": data.get("created_at"), "bias": round(data["bias"], 3),
                    "importance": data.get("importance"), "difficulty": data.get("difficulty")}
    record = result.record
    chain: dict[str, Any] = {}
    if graph is not None:  # graph check's verdict on the first chain's rules (data.yaml)
        for rc in coverage(graph, result.world.rules).rules:
            if rc.rule in CHAIN_RULES:
                chain[rc.rule] = rc.status if rc.status == "learned" else {
                    "status": rc.status, "missing": list(rc.missing), "wrong": list(rc.wrong)}
    return {
        "agent": spec.label, "steps": steps, "seed": seed, "overrides": overrides,
        "decisions": diag.decisions,
        "all_pains_below_threshold": diag.all_below,
        "by_reason": dict(diag.by_reason),
        "steps_by_reason": dict(diag.steps_by_reason),
        "winners": dict(diag.winners.most_common()),
        "top_actions": dict(diag.actions.most_common(8)),
        "top_plans": dict(diag.plans.most_common(5)),
        "chain_tries": {g: {**c, "at": dict(diag.tried_at[g].most_common())}
                        for g, c in sorted(diag.tries.items())},
        "could_make_wood_pickaxe": _top(diag.could_make),
        "could_mine_stone": _top(diag.could_mine),
        "abstract_pains": abstract,
        "chain_rules": chain,
        "mean_pain": record.get("mean_pain"),
        "score": (record.get("world") or {}).get("score"),
        "success_rates": {k: v for k, v in ((record.get("world") or {}).get("success_rates")
                                            or {}).items() if v},
    }


def _top(counts: Counter[str], actions: int = 8) -> dict[str, int]:
    """The counts, with only the ``actions`` most common actions (the rest summed)."""
    out = {k: v for k, v in counts.most_common() if not k.startswith("action ")}
    acts = [(k, v) for k, v in counts.most_common() if k.startswith("action ")]
    out |= dict(acts[:actions])
    if len(acts) > actions:
        out["other actions"] = sum(v for _, v in acts[actions:])
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="ml")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--set", action="append", default=[], metavar="K=V")
    parser.add_argument("--json", type=Path, help="write the counts here too")
    args = parser.parse_args(argv)
    name = args.agent.partition("@")[0]
    out = diagnose(agent=args.agent, steps=args.steps, seed=args.seed,
                   overrides=parse_overrides(args.set, [name])[name])
    text = json.dumps(out, indent=1)
    if args.json:
        args.json.write_text(text + "\n", encoding="utf-8")
    sys.stdout.write(text + "\n")


if __name__ == "__main__":
    main()
