"""Write docs/crafter.md from the run files in docs/crafter/runs/ (and docs/crafter/speed.json).

Each run file is the ``--out`` record of one ``cogarch run crafter...`` (named
``LEARNER.STEPS.sSEED.json``, the command in the table below it); beside it, ``.time`` holds
GNU time's ``%e wall %U user %S sys`` of that command. The page is regenerated, never edited:

    python tools/regen/crafter_doc.py            # writes docs/crafter.md
    python tools/regen/crafter_doc.py --check    # exit 1 when docs/crafter.md is stale
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RUNS = ROOT / "docs" / "crafter" / "runs"
#: Runs made before the adapter iterated Crafter's creatures in a deterministic order: valid
#: samples of the same game, but a rerun of their command does not repeat them bit for bit.
PRE_FIX = ROOT / "docs" / "crafter" / "runs-pre-fix"
SPEED = ROOT / "docs" / "crafter" / "speed.json"
#: Learned graphs (``--save-graph`` of a run in RUNS, named as its run file) and their drawings.
GRAPHS = ROOT / "docs" / "crafter" / "graphs"
#: The tech tree's first chain (issue 29's "done when": wood -> table -> wood pickaxe -> stone
#: -> stone pickaxe): each link and the rules, as ``graph check`` names them, that make it
#: (``data.yaml`` lets a table stand on grass, sand or path: any of the three is the link).
CHAIN = (
    ("wood", ("Do@tree",)),
    ("table", ("PlaceTable@grass", "PlaceTable@sand", "PlaceTable@path")),
    ("wood pickaxe", ("MakeWoodPickaxe@table",)),
    ("stone", ("Do@stone",)),
    ("stone pickaxe", ("MakeStonePickaxe@table",)),
)
PAGE = ROOT / "docs" / "crafter.md"
#: The counts of ``tools/experiments/crafter_ml_diagnosis.py`` (``--json``), named as run files:
#: why the ML agent acts as it does on Crafter ("Why ML stops at the table").
DIAGNOSIS = ROOT / "docs" / "crafter" / "diagnosis"
#: The graph whose learned inputs of need-relieving goals the diagnosis quotes.
DIAGNOSED_GRAPH = "ml.100k.s1.json"
#: The saved graphs of the option's runs (``--set curiosity_share=0.25``).
OPTION_GRAPHS = "ml-curious25.*.json"

#: Crafter's README scoreboard at 1M steps, as issue 29 quotes it (score in %).
PUBLISHED = (
    ("Random (17 primitive actions)", 1.6, "pixels"),
    ("PPO (SB3)", 4.6, "pixels"),
    ("Rainbow", 4.3, "pixels"),
    ("DreamerV2", 10.0, "pixels"),
    ("DreamerV3", 14.5, "pixels"),
    ("PPO-ResNet", 15.6, "pixels"),
    ("Curious Replay", 19.4, "pixels"),
    ("Achievement Distillation", 21.8, "external knowledge"),
    ("SPRING (an LLM given the Crafter paper)", 27.3, "external knowledge"),
    ("Human experts", 50.5, "human"),
)

INTRO = """\
# Crafter: every learner on one interface

[Crafter](https://github.com/danijar/crafter) (Hafner, "Benchmarking the Spectrum of Agent
Capabilities", 2021) is an open-world survival benchmark whose structure is the paper's own:
needs that grow over time (food, drink, energy; health falls while one is empty) and a
resource hierarchy (tree -> wood -> table -> wood pickaxe -> stone -> stone pickaxe -> iron ->
iron pickaxe -> diamond). cogarch runs it as a built-in world for every agent:

    pip install -e ".[crafter]"
    cogarch run crafter --agent ml --steps 100000 --seed 1 --out r.json --save-graph g.json
    cogarch graph check g.json crafter        # against the rules of Crafter's data.yaml
    cogarch graph draw g.json g.svg           # the learned graph drawn (.svg, .png, .html)
    cogarch compare crafter --agents ml,random --seeds 3 --steps 100000
    cogarch run crafter --agent ml --steps 20000 --trace-file t.jsonl
    cogarch report t.jsonl --out run.html     # pains and achievements over time, the graph

## The interface

The adapter lives in the world layer, beside the resource world: `cogarch/world/crafter.py`
(the simulation through Crafter's own `Env`, every rule and dynamic unchanged, the image not
drawn) and `cogarch/scenario/crafter.py` (the names, the options and the true rules read from
the installed Crafter's `data.yaml`). Both worlds meet one contract,
`cogarch.world.WorldProtocol`; the runner, the agents, traces, checkpoints and the Gymnasium
env (`cogarch.gym.CogarchEnv("crafter")`) take either.

- **Sensors**: the kinds of things in the player's own 9 x 7 view (Crafter's 9 x 9 image less
  its two inventory rows): the 12 materials, cow, zombie, skeleton, arrow, plant, and `player`.
  Nothing outside the view.
- **Motors** (macro-actions): `Motor@Sensor` goes to the nearest visible cell of that kind and
  faces it, by a breadth-first search over (cell, facing) states of the view (a move into a
  free grass / sand / path cell steps there; into anything else it only turns; lava is never
  entered), searched again before every primitive step; then `Do` (`do` until the inventory or
  the achievements change, at most 5 times), `PlaceX`, `MakeX`, `Sleep` (until the player
  wakes), `Noop`, or `Explore` (up to 4 cells in a random direction, stopping before anything
  it cannot enter and before lava, which Crafter lets a player walk into). A macro spends the
  primitive steps it takes (at most 200) and stops early when health drops, the episode ends
  or the run's budget is spent; one that cannot start spends a `noop`.
  `crafter:actions=primitive` replaces the motors with Crafter's 17 primitive actions.
- **Pains**: hunger, thirst, fatigue and injury = (9 - food, drink, energy, health) / 9, moved
  by Crafter's own dynamics only. **Resources**: the 12 inventory items (availability =
  count / 9) and two places, table and furnace (1 while one is in view).
- **Episodes**: Crafter ends one on death or after `length` steps; the next starts in a new
  world and the agents keep what they learned. Every budget and metric counts primitive steps.
- **Options**: `crafter:area=N` (16-256, Crafter's default 64), `crafter:length=N` (Crafter's
  default 10,000), `crafter:actions=macro|primitive`; a bad one exits 2 with one line.
- **Metrics** (in the record's `world` and in `compare`'s table), as Crafter's
  `analysis/common.py` computes them: an achievement's success rate is the % of the run's
  finished episodes that unlocked it; the score is exp(mean(ln(1 + rate %))) - 1 over the 22;
  the mean episode reward (Crafter's: +1 per first unlock, +-0.1 per health point) and length.
  Over seeds, rates and scores are averaged.
- The ML agent is given none of `data.yaml`: it learns its concept graph from experience. Only
  the oracle reads the rules.

**How to read the numbers.** Our agents see the symbolic local view and act through macros
that walk and face for them: that is the scoreboard's *external knowledge* category, not its
pixel rows (those agents learn from 64 x 64 images and 17 primitive actions). Only the random
agent on `crafter:actions=primitive` is on the pixel agents' action interface, a check of the
adapter against the published random 1.6 %. The published scores are at 1M steps.

**Two rows to read with care.** *ml@extended* plays exactly ml's game on Crafter, bit for bit
(its seeds' records equal ml's but for the preset's name): the extended preset differs from
the paper's only in that curiosity tires after 2 passes over the visible pairs that taught
nothing, and a new stage renews it; the adapter makes every distinct set of kinds in view a
stage of its own, so the view changes every few macros and curiosity never tires. *The oracle*
plans with `data.yaml`'s rules to keep the four needs low, as it does on our chains: it is
this interface's reference for the needs (its mean pain is in the table below the success
rates), not a ceiling of the score, because it seeks no achievement that relieves no need.
"""


def _time(path: Path) -> tuple[float, float] | None:
    """(wall, user + sys) seconds from GNU time's ``%e wall %U user %S sys``."""
    if not path.exists():
        return None
    words = path.read_text(encoding="utf-8").split()
    try:
        return float(words[0]), float(words[2]) + float(words[4])
    except (IndexError, ValueError):
        return None


def _sets(record: dict[str, Any]) -> dict[str, Any]:
    """The parameters the run's command set (``--set``), less the preset its agent name says."""
    overrides = dict(record.get("overrides") or {})
    if "@" in record["agent"]:
        overrides.pop("preset", None)
    return dict(sorted(overrides.items()))


def _learner(record: dict[str, Any]) -> str:
    """The agent and the parameters its command set: ``dyna reward=world``."""
    return " ".join([record["agent"], *(f"{k}={v}" for k, v in _sets(record).items())])


def _signal(record: dict[str, Any]) -> str:
    """What an RL learner was rewarded with: the needs (1 - P_p, the contest's) or Crafter's
    own reward; '-' for a learner without a reward."""
    reward = (record.get("params") or {}).get("reward")
    return {"level": "needs", "world": "Crafter's"}.get(reward, "-") if reward else "-"


def _runs(folder: Path) -> dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]:
    """Records by (scenario, learner, steps), each with its file."""
    out: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]] = defaultdict(list)
    for path in sorted(folder.glob("*.json"), key=_by_seed):
        record = json.loads(path.read_text(encoding="utf-8"))
        out[(record["scenario"], _learner(record), int(record["steps"]))].append((record, path))
    return dict(out)


def _by_seed(path: Path) -> tuple[str, int]:
    """Run files in order of learner, then seed as a number (s10 after s9)."""
    stem, _, seed = path.stem.rpartition(".s")
    return stem, int(seed) if seed.isdigit() else 0


def _fmt(value: float | None, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _command(record: dict[str, Any], path: Path, *, graph: Path | None = None) -> str:
    world = record["scenario"].replace("crafter-primitive", "crafter:actions=primitive")
    sets = "".join(f" --set {k}={v}" for k, v in _sets(record).items())
    saved = f" --save-graph {graph.name}" if graph is not None else ""
    return (f"`cogarch run {world} --agent {record['agent']} --steps {record['steps']} "
            f"--seed {record['seed']}{sets} --out {path.name}{saved}`")


def page() -> str:
    lines = [INTRO, "## Results", ""]
    runs = _runs(RUNS)
    lines += _results(runs, "docs/crafter/runs/")
    lines += _same_game(runs, "ml", "ml@extended")
    lines += _claim(runs)
    lines += _graphs()
    lines += _why(runs)
    if (pre := _runs(PRE_FIX)):
        lines += [
            "", "## Earlier runs, not repeatable bit for bit", "",
            "These were made before the adapter ordered Crafter's creatures deterministically",
            "(Crafter keeps each chunk's creatures in a set ordered by memory address and picks",
            "one to despawn by its index there, so two processes given one seed played different",
            "games). They are fair samples of the same game with the same interface; rerunning",
            "their commands now gives other, reproducible runs of it.", "",
        ]
        lines += _results(pre, "docs/crafter/runs-pre-fix/")
    return _tail(lines)


def _results(
    runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]], where: str
) -> list[str]:
    """The tables of one folder of run files."""
    lines: list[str] = []
    if not runs:
        lines.append("No run files yet.")
    else:
        lines += [
            "Per learner: the Crafter score (per seed, then mean +- sd over seeds), finished",
            "episodes, mean episode length and reward, and the wall and CPU time of one run",
            "(mean over seeds; niced, on a 2-core machine shared with other work). Run files:",
            f"`{where}`; each row's commands are listed below the tables.",
            "",
            "| world | learner | RL reward | steps | seeds | score % | episodes | length |"
            " episode reward | wall s / run | CPU s / run |",
            "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for (scenario, agent, steps), group in sorted(runs.items()):
            worlds = [r["world"] for r, _ in group]
            scores = [w["score"] for w in worlds if w["score"] is not None]
            score = _fmt(float(np.mean(scores))) if scores else "-"
            if len(scores) > 1:
                score += f" +- {float(np.std(scores, ddof=1)):.2f}"
            times = [t for _, p in group if (t := _time(p.with_suffix(".time"))) is not None]
            lengths = [w["episode_length"] for w in worlds if w["episode_length"] is not None]
            rewards = [w["episode_reward"] for w in worlds if w["episode_reward"] is not None]
            lines.append(
                f"| {scenario} | {agent} | {_signal(group[0][0])} | {steps:,} | {len(group)} | "
                f"{score} | "
                f"{sum(w['episodes'] for w in worlds):,} | "
                f"{_fmt(float(np.mean(lengths)) if lengths else None, 0)} | "
                f"{_fmt(float(np.mean(rewards)) if rewards else None)} | "
                f"{_fmt(float(np.mean([t[0] for t in times])) if times else None, 0)} | "
                f"{_fmt(float(np.mean([t[1] for t in times])) if times else None, 0)} |"
            )
        names = list(next(iter(runs.values()))[0][0]["world"]["success_rates"])
        keys = sorted(runs)
        lines += ["", "Success rate of each achievement, % of finished episodes, mean over seeds:",
                  "", "| achievement | " + " | ".join(f"{a} ({s})" for s, a, _ in keys) + " |",
                  "|---|" + "---:|" * len(keys)]
        for name in names:
            cells = []
            for key in keys:
                rates = [r["world"]["success_rates"][name] for r, _ in runs[key]
                         if r["world"]["success_rates"][name] is not None]
                cells.append(_fmt(float(np.mean(rates)) if rates else None, 1))
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines += _pains(runs)
        lines += ["", "Commands (one per run file):", ""]
        for key in keys:
            for record, path in runs[key]:
                graph = GRAPHS / path.name
                shown = graph if where.endswith("/runs/") and graph.exists() else None
                lines.append(f"- {_command(record, path, graph=shown)}")
        cpu = [t[1] for group in runs.values() for _, p in group
               if (t := _time(p.with_suffix(".time"))) is not None]
        if cpu:
            lines += ["", f"CPU time of these {len(cpu)} runs: {sum(cpu) / 60:.0f} minutes "
                      f"(user + system, GNU time), {sum(cpu) / len(cpu):.0f} s a run."]
    return lines


def _same_game(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]],
               a: str, b: str) -> list[str]:
    """Whether learners ``a`` and ``b`` played the same game on each seed both ran: their
    records equal but for the agent's name, parameters and timing (checked here)."""
    skip = {"agent", "params", "overrides", "elapsed_seconds", "steps_per_second", "version"}

    def by_seed(learner: str) -> dict[int, dict[str, Any]]:
        return {r["seed"]: {k: v for k, v in r.items() if k not in skip}
                for (sc, name, _), group in runs.items() if name == learner and sc == "crafter"
                for r, _ in group}

    left, right = by_seed(a), by_seed(b)
    both = sorted(set(left) & set(right))
    if not both:
        return []
    same = [seed for seed in both if left[seed] == right[seed]]
    return ["", f"{b} and {a} on seeds {', '.join(map(str, both))}: the records of "
            f"{len(same)} of the {len(both)} seeds are equal but for the agent's name and "
            "parameters (checked when this page is generated)."]


#: The RL learners (their records carry a ``reward`` parameter).
RL = ("q", "dyna", "falcon", "dqn", "ppo")


def _claim(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]) -> list[str]:
    """The paper's claim on Crafter at each budget: ML's pain and score against the best RL
    learner's on the same interface and steps (means over seeds), as the runs say."""
    lines: list[str] = []
    budgets = sorted({k[2] for k in runs})
    for steps in budgets:
        def mean(learner: str, key: str, steps: int = steps) -> float | None:
            group = runs.get(("crafter", learner, steps), [])
            values = [r[key] if key != "score" else r["world"]["score"] for r, _ in group]
            return float(np.mean(values)) if values else None

        rl = [k[1] for k in runs if k[0] == "crafter" and k[2] == steps
              and k[1].split()[0] in RL]
        ml_pain, ml_score = mean("ml", "mean_pain"), mean("ml", "score")
        if not rl or ml_pain is None or ml_score is None:
            continue
        by_pain = min(rl, key=lambda k: mean(k, "mean_pain") or 0.0)
        by_score = max(rl, key=lambda k: mean(k, "score") or 0.0)
        lower = "below" if ml_pain < (mean(by_pain, "mean_pain") or 0.0) else "above"
        lines += ["", f"**The paper's claim at {steps:,} steps** (ML's pain below the best RL "
                  f"learner's at equal experience, on the same interface): ml's mean pain "
                  f"{ml_pain:.3f} is {lower} the lowest RL learner's, {by_pain}'s "
                  f"{mean(by_pain, 'mean_pain'):.3f}; its score {ml_score:.2f} % against the "
                  f"best RL score, {by_score}'s {mean(by_score, 'score'):.2f} % (means over "
                  f"the seeds above{_claim_scope(rl, steps, budgets)})."]
    return lines


def _claim_scope(rl: list[str], steps: int, budgets: list[int]) -> str:
    """What a claim's budget leaves out: the RL learners not run that long, the 1M steps."""
    if steps < 1_000_000 and budgets[-1] < 1_000_000:
        return "; the 1M-step budget of the scoreboard is not run yet"
    if steps == budgets[-1] and steps != budgets[0]:
        return (f"; at this budget only {', '.join(sorted(rl))} of the RL learners was run, "
                f"the best score at {budgets[0]:,} steps")
    return ""


def _pains(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]) -> list[str]:
    """The mean primitive pain per learner: what the needs-driven agents minimise."""
    lines = ["", "Mean primitive pain P_p over the run (the sum of the four needs' pains, 0 to 4; "
             "`mean_pain` of the record), mean over seeds:", "",
             "| world | learner | mean pain | tail pain |", "|---|---|---:|---:|"]
    for (scenario, learner, _), group in sorted(runs.items()):
        mean = float(np.mean([r["mean_pain"] for r, _ in group]))
        tail = float(np.mean([r["tail_pain"] for r, _ in group]))
        lines.append(f"| {scenario} | {learner} | {mean:.3f} | {tail:.3f} |")
    return lines


def _graphs() -> list[str]:
    """Each saved graph: how much of Crafter's rules it holds, the first chain's rules, and
    its drawing."""
    lines = ["", "## The learned graph", ""]
    # the paper's agent's graphs first, then the options', each by seed
    files = sorted(GRAPHS.glob("*.json"), key=lambda p: (p.stem.split(".")[0] != "ml",
                                                        _by_seed(p)))
    if not files:
        return lines + ["No graph saved yet."]
    sys.path.insert(0, str(ROOT))
    from cogarch.concepts.evaluation import coverage
    from cogarch.graphio import read_graph
    from cogarch.scenario.crafter import crafter_scenario
    from cogarch.world.rules import compile_rules

    rules = compile_rules(crafter_scenario())
    for path in files:
        graph = read_graph(path)
        status = {rc.rule: rc.status for rc in coverage(graph, rules).rules}
        learned = sorted(r for r, st in status.items() if st == "learned")
        rel = f"docs/crafter/graphs/{path.name}"
        lines += [
            f"`{rel}`, saved by the run's `--save-graph` (its command above): "
            f"{graph.number_of_nodes()} nodes, {graph.number_of_edges()} edges. Against "
            f"Crafter's rules (`cogarch graph check {rel} crafter`) it holds {len(learned)} of "
            f"{len(status)}: {', '.join(learned) or 'none'}. " + _chain_text(status), "",
        ]
        svg = path.with_suffix(".svg")
        if svg.exists():
            lines += [f"![the concept graph of {path.stem}](crafter/graphs/{svg.name})", "",
                      f"Drawn by `cogarch graph draw {rel} docs/crafter/graphs/{svg.name}`: the "
                      "pains on top, the goals that relieve them below, the resources they "
                      "restore or consume under those (line width: the edge's weight)"
                      + _width_note(svg) + ".", ""]
    return lines


def _chain_text(status: dict[str, str]) -> str:
    """Which links of the first chain the graph holds (a link: any of its rules learned), and
    whether the whole chain is there."""
    links = []
    held = 0
    for link, names in CHAIN:
        got = [r for r in names if status.get(r) == "learned"]
        held += bool(got)
        links.append(f"{link} ({', '.join(got or names[:1])}) "
                     + ("learned" if got else status.get(names[0], "not a rule")))
    whole = ("holds the whole chain" if held == len(CHAIN) else
             f"holds {held} of its {len(CHAIN)} links")
    return f"The first chain of the tech tree: {', '.join(links)}; the graph {whole}."


WHY_INTRO = """\
Issue 29 asks that after 1M steps the ML agent's graph hold the dependencies of the first
chain, wood -> table -> wood pickaxe -> stone -> stone pickaxe. The paper's agent does not (the
graphs above). Why, counted per decision (one macro) by
`tools/experiments/crafter_ml_diagnosis.py`, which plays a run exactly as `cogarch run
crafter` does (the same spec, seed and steps; its score and mean pain equal the run file's)
with the trace's event sink attached, and counts why the agent acted (`planned`: a pain at or
above its threshold served by a known goal; `exploring`: such a pain with no known goal;
`curious`), which pain won, the first chain's goals' tries with the inputs Crafter's rules
need, and the abstract pains the run created. The decisions in which a wood pickaxe could be
made are those with wood held and a table in view; stone could be mined with a wood pickaxe
held and stone in view. Percentages are of the run's decisions."""

WHY_MECHANISM = """\
What the counts say, in the order the agent meets it:

1. **The needs are above threshold almost always, so the paper's agent is almost never
   curious.** A need's pain is (9 - value) / 9 and its threshold 0.2: it wins as soon as the
   need is at 7 of 9. Crafter lowers drink by one every 21 steps, food every 26 and energy
   every 31 while awake (the counters of its `objects.py`), so thirst is at its threshold 42
   steps into every episode, and stays there unless served. The paper's agent is curious only
   when no pain, primitive or abstract, is above its threshold (column *curious*), and so it
   almost never tries a goal that serves no pain, such as making a pickaxe at a table.
2. **Abstract pains made by coincidences then win most decisions.** By the paper's rule an
   abstract pain exists for a resource once a goal that reduced a pain used it (consumed or
   required it). In Crafter's rules no goal that relieves a need uses any item (the list
   above), so every abstract pain the agent holds stands on an edge that is not in Crafter's
   rules (the edges quoted above): a `requires` edge is learned from a try that changed
   nothing while an item was absent followed by one that worked while it was held
   (`cogarch/agents/ml/learning.py`), and a `Do@water` changes nothing when drink is full or
   the macro stops because health fell. An item's abstract pain, b (1 - f) with f = count /
   9, is then near 1 with none held (its bias saturates, point 3): above every need's pain
   but an empty one's, whose tie goes to the need. Which item's pain wins depends on the
   seed's coincidences (wood's or the sapling's: column *winner*).
3. **The plan it serves is a loop that stands still.** The planner scores a goal by its
   weight times the availability of its inputs, and an input counts by its availability
   whatever its edge's weight (`cogarch/deliberation/index.py`), so a goal that once seemed to
   need something absent (a learned edge at its floor weight, `min_weight` 0.01) scores 0; when
   every goal serving the winner scores 0, the tie goes to one of them, and the planner plans
   back from it through more such edges to a pair that does nothing here. The try weakens
   edges already at their floor, so the plan never changes, and counts one more failure for
   the winner's resource, which keeps its bias at the maximum (columns *most frequent
   action* and *plan*). The agent stands there until a need is empty, and then serves the
   need by the same kind of plan; its mean pain is above the random agent's (the results
   above). One such decision in the trace of seed 1 (`cogarch run crafter --agent ml --steps
   20000 --seed 1 --trace-file t.jsonl`, then `cogarch trace show t.jsonl --steps
   15600:15601`; step counts primitive steps): thirst is at 1, yet `Do@water` ties with
   `Do@player` at 0, and the plan ends at `MakeWoodPickaxe@sand`, which needs a table:

   ```
   step 15600  ml  MakeWoodPickaxe@sand  planned
     pains    hunger               0.89 >= 0.20
              thirst               1.00 >= 0.20  <- winner
              fatigue              0.67 >= 0.20
              injury               0.67 >= 0.20
              lack of sapling      1.00 >= 0.40
              lack of wood         0.89 >= 0.40
              lack of table        1.00 >= 0.40
              lack of wood_pickaxe 0.93 >= 0.40
              lack of wood_sword   0.93 >= 0.40
     why      planned: thirst 1.00 >= 0.20 is the strongest of 9 pains at their thresholds;
              it weighed the goals serving it (weight x availability): Do@player 0.000,
              ahead of Do@water 0.000
     plan     thirst <- Do@player <- Do@grass <- Explore@tree <- MakeWoodPickaxe@sand
     did      MakeWoodPickaxe@sand (planned) -> nothing
     learned  ~ weight goal:MakeWoodPickaxe@sand -consumes-> resource:wood w=0.01 (weakened)
              ~ weight goal:MakeWoodPickaxe@sand -restores-> resource:wood_pickaxe w=0.01 (weakened)
              ~ weight goal:MakeWoodPickaxe@sand -relieves-> pain:injury w=0.01 (weakened)
   ```
4. **Nothing it needs makes it climb.** Under the paper's rule an abstract pain for the wood
   pickaxe or for stone can only come from a goal that reduced a pain while using it, and
   Crafter has none (the list above): stone, pickaxes, iron and diamonds serve only Crafter's
   achievements, not the four needs. `graph check` counts `Do@stone` learned only with an
   abstract pain about the wood pickaxe it requires, and the stone pickaxe only with one about
   stone, so the paper's agent can hold the chain only by coincidence.
5. **The adapter blocks none of it, but three of its readings feed the coincidences.** A goal
   is offered only while its kind is in view (`Do@stone` with stone in view), as every pair
   is, and the macros reach what they face (the column of pickaxes made at a table once tried
   there with wood). But an item's availability is count / 9, so one kept tool reads 0.11, below
   `scarce` (0.5), and the abstract pain of a held tool stays at 0.89 of its bias; a table or
   furnace reads 1 only while in view, so walking away from one reads as consuming it (the
   graph's `Do@tree -consumes-> table`), and a table placed while another is in view, after a
   try that failed with none in view, reads as needing one (`PlaceTable@grass -requires->
   table`; a goal holds one edge per resource, so that rule stays *wrong* in `graph check`);
   and a macro that changes nothing for reasons of its own (full drink, a stop when health
   falls) reads as a try that lacked an item. They are left as they are: changing them
   changes every learner's game and every record above.

**A named option: `curiosity_share`.** The first point is the one the paper's own mechanism
leaves open: curiosity is its only way to try what serves no pain, and Crafter's needs never
let it run. `--set curiosity_share=S` (an ML parameter, default 0: the paper's rule, nothing
drawn; docs/ml-agent.md) gives curiosity a share S of the decisions a pain above threshold
wins, each drawn from the agent's generator; the rest are the paper's. S = 0.25 was chosen
before any run (a quarter of the decisions, a round share) and is the only value run. It
changes no pain, no bias and no learning rule: the agent still creates abstract pains only by
the paper's rule, so the chain's abstract pains (wood pickaxe, stone) still come only from
coincidences; curiosity only makes the tries, and the coincidences, happen. The counts of its
runs are in the table above (`ml curiosity_share=0.25`); beside ml's:"""


WHY_TAKES = """\
**What it would take.** Three things stand between the paper's agent and the chain, and the
option removes only the first:

- *Tries of what serves no need*: `curiosity_share` gives them, and with them come the wood
  pickaxe's rule and, on some seeds, stone's with the abstract pains the chain's rules need
  (the counts and links above).
- *A stone pickaxe*: it needs wood and stone held next to a table, and under the paper's rule
  nothing makes the agent gather stone or keep wood for it (no need uses either), so it waits
  for curiosity to pick `MakeStonePickaxe@table` among the table's 14 pairs in an episode that
  happened to collect stone; the counts above say how rarely that was. Once stone has an
  abstract pain (by a coincidence) the plan for it ends at `Do@stone` without a pickaxe
  whenever no table is in view to make one: another plan scored 0 acted on (the tries
  above). A motive to climb is outside the paper's needs-only rule in Crafter: an abstract
  pain for what restores a resource that has one (the paper's recursion) bottoms out at the
  needs, which use nothing.
  What would reach it is a named change of what creates an abstract pain (for instance for
  the inputs of any goal that worked, not only of one that reduced a pain) or a pain for
  Crafter's achievements; both are changes of the paper's motivation, not of its curiosity, and
  neither is made here.
- *The standing loop* (point 3): `curiosity_share` interrupts it a quarter of the time but
  leaves it in place; a planner that explores instead of acting on a plan scored 0 is the
  candidate to end it, a change of the deliberation layer, neither made nor measured here.

The adapter's readings (point 5) feed the coincidences; the one of places (1 only while in
view) can also keep a table rule *wrong* for good (`cogarch graph check` on the option's
graphs: `PlaceTable@grass -requires-> table`)."""


def _why(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]) -> list[str]:
    """The section "Why ML stops at the table": the diagnosis counts, the needs' rules, the
    coincidental inputs of a learned graph, and the option's runs beside ml's."""
    # the paper's agent first, then the options, each by seed
    files = sorted(DIAGNOSIS.glob("*.json"), key=lambda p: (p.stem.split(".")[0] != "ml",
                                                           _by_seed(p)))
    if not files:
        return []
    lines = ["", "## Why ML stops at the table", "", WHY_INTRO, "",
             "| learner | seed | steps | decisions | planned % | exploring % | curious % | "
             "needs all below threshold % | winner of most decisions | most frequent action | "
             "most frequent plan (winner <- goals) | "
             "decisions that could make a wood pickaxe | MakeWoodPickaxe tries: in those, "
             "worked | Do@stone tries: with a wood pickaxe, worked | "
             "abstract pains (step created) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---|---|---|---|---|---|---|"]
    commands = []
    for path in files:
        d = json.loads(path.read_text(encoding="utf-8"))
        n = d["decisions"]
        pct = {k: f"{100 * d['by_reason'].get(k, 0) / n:.1f}"
               for k in ("planned", "exploring", "curious")}
        winner, wins = next(iter(d["winners"].items()))
        action, times = next(iter(d["top_actions"].items()))
        plan, planned = next(iter(d["top_plans"].items()))
        make = d["chain_tries"].get("MakeWoodPickaxe", {})
        stone = d["chain_tries"].get("Do@stone", {})
        could = d["could_make_wood_pickaxe"]
        abstract = ", ".join(f"{k.partition(':')[2]} ({v['created_at']:,})" for k, v in
                             sorted(d["abstract_pains"].items(),
                                    key=lambda kv: kv[1]["created_at"]))
        learner = " ".join([d["agent"], *(f"{k}={v}" for k, v in sorted(d["overrides"].items()))])
        lines.append(
            f"| {learner} | {d['seed']} | {d['steps']:,} | {n:,} | {pct['planned']} | "
            f"{pct['exploring']} | {pct['curious']} | "
            f"{100 * d['all_pains_below_threshold'] / n:.1f} | {winner} "
            f"({100 * wins / n:.0f} %) | {action} ({100 * times / n:.0f} %) | "
            f"{plan} ({100 * planned / n:.0f} %) | "
            f"{could.get('decisions', 0):,} | "
            f"{make.get('tries', 0):,}: {make.get('inputs held, table in view', 0)}, "
            f"{make.get('worked', 0)} | {stone.get('tries', 0):,}: "
            f"{stone.get('inputs held', 0)}, {stone.get('worked', 0)} | "
            f"{abstract or 'none'} |")
        sets = "".join(f" --set {k}={v}" for k, v in sorted(d["overrides"].items()))
        commands.append(f"- `python tools/experiments/crafter_ml_diagnosis.py --steps "
                        f"{d['steps']} --seed {d['seed']}{sets} --json "
                        f"docs/crafter/diagnosis/{path.name}`")
    lines += ["", "Commands (one per file in `docs/crafter/diagnosis/`):", "", *commands]
    lines += ["", *_needs_inputs(), "", *_coincidences(), "", WHY_MECHANISM, ""]
    lines += _option(runs)
    return lines


def _needs_inputs() -> list[str]:
    """Crafter's rules that relieve a need and what each uses (read from data.yaml)."""
    sys.path.insert(0, str(ROOT))
    from cogarch.scenario.crafter import crafter_scenario

    relief = [r for r in crafter_scenario().rules if r.relieves is not None]
    text = "; ".join(
        f"`{r.motor}@{r.sensor}` relieves {r.relieves}, uses "
        + (", ".join([*r.uses(), *r.needs()]) or "nothing") for r in relief)
    users = [f"`{r.motor}@{r.sensor}`" for r in relief if r.uses() or r.needs()]
    verdict = (f"The goals that use an item while relieving a need: {', '.join(users)}."
               if users else "No goal that relieves a need uses an item, so by the paper's "
               "rule none of the tech tree's items is ever due an abstract pain.")
    return [f"**What relieves a need in Crafter's rules** (`cogarch/scenario/crafter.py`, from "
            f"`data.yaml` and `objects.py`): {text}. {verdict}"]


def _coincidences() -> list[str]:
    """The inputs a learned graph gives its need-relieving goals, none in Crafter's rules."""
    path = GRAPHS / DIAGNOSED_GRAPH
    if not path.exists():
        return []
    from cogarch.graphio import read_graph

    graph = read_graph(path)
    relieving = {u for u, _, d in graph.edges(data=True) if d.get("kind") == "relieves"}
    inputs = sorted(
        ((d.get("created_at", 0), u, v, d["kind"]) for u, v, d in graph.edges(data=True)
         if u in relieving and d.get("kind") in ("consumes", "requires")), key=lambda e: e[0])
    abstract = sorted((d.get("created_at", 0), n) for n, d in graph.nodes(data=True)
                      if str(n).startswith("abstract:"))
    shown = ", ".join(f"`{u.partition(':')[2]} -{k}-> {v.partition(':')[2]}` (step {t:,})"
                      for t, u, v, k in inputs[:6])
    made = ", ".join(f"{n.partition(':')[2]} (step {t:,})" for t, n in abstract)
    return [f"**The coincidences of one run** (`docs/crafter/graphs/{DIAGNOSED_GRAPH}`, "
            f"`cogarch graph show docs/crafter/graphs/{DIAGNOSED_GRAPH}`): its goals that "
            f"relieve a pain hold {len(inputs)} input edges (consumes or requires), none in "
            f"Crafter's rules; the first ones learned: {shown}. Its abstract pains: {made}."]


def _option(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]) -> list[str]:
    """ml and ml with curiosity_share, side by side: score, pain, the chain's achievements and
    the chain's links in each saved graph (graph check against data.yaml)."""
    rows = sorted(k for k in runs if k[0] == "crafter" and k[1].split()[0] == "ml"
                  and "@" not in k[1])
    if not any("curiosity_share" in k[1] for k in rows):
        return []
    sys.path.insert(0, str(ROOT))
    from cogarch.concepts.evaluation import coverage
    from cogarch.graphio import read_graph
    from cogarch.scenario.crafter import crafter_scenario
    from cogarch.world.rules import compile_rules

    rules = compile_rules(crafter_scenario())
    out = ["| learner | steps | seeds | score % | mean pain | make_wood_pickaxe % | "
           "collect_stone % | make_stone_pickaxe % | chain links held (graph check), per "
           "seed saved |", "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for key in rows:
        group = runs[key]
        rate = {a: _fmt(float(np.mean([r["world"]["success_rates"][a] or 0.0
                                          for r, _ in group])), 1)
                for a in ("make_wood_pickaxe", "collect_stone", "make_stone_pickaxe")}
        links = []
        for record, path in group:
            graph = GRAPHS / path.name
            if graph.exists():
                status = {rc.rule: rc.status for rc in coverage(read_graph(graph), rules).rules}
                held = sum(any(status.get(r) == "learned" for r in names) for _, names in CHAIN)
                links.append(f"s{record['seed']}: {held} of {len(CHAIN)}")
        out.append(
            f"| {key[1]} | {key[2]:,} | {len(group)} | "
            f"{_fmt(float(np.mean([r['world']['score'] for r, _ in group])))} | "
            f"{float(np.mean([r['mean_pain'] for r, _ in group])):.3f} | "
            f"{rate['make_wood_pickaxe']} | {rate['collect_stone']} | "
            f"{rate['make_stone_pickaxe']} | {', '.join(links) or '-'} |")
    return out + ["", *_verdict(runs, rows, rules), "", *_most_tried(), WHY_TAKES]


def _most_tried() -> list[str]:
    """The most tried edges of the option's longest saved graph: where its loops are."""
    graphs = sorted(GRAPHS.glob(OPTION_GRAPHS), key=_by_seed)
    if not graphs:
        return []
    from cogarch.graphio import read_graph

    path = max(graphs, key=lambda p: ("1m" in p.stem, -_by_seed(p)[1]))
    graph = read_graph(path)
    best: dict[str, tuple[int, int, str, str]] = {}  # goal -> its most tried edge
    for u, v, d in graph.edges(data=True):
        if d.get("kind") in ("relieves", "restores"):
            edge = (int(d.get("tries", 0)), int(d.get("successes", 0)), v, d["kind"])
            best[u] = max(best.get(u, edge), edge)
    top = sorted(best.items(), key=lambda kv: kv[1], reverse=True)[:5]
    text = "; ".join(f"`{u.partition(':')[2]}` {t:,} tries for `{k} {v.partition(':')[2]}`, "
                     f"{ok:,} with it" for u, (t, ok, v, k) in top)
    return [f"Where the option's agent spends its tries (`docs/crafter/graphs/{path.name}`: "
            f"the goals whose relieving or restoring edge has the most tries): {text}.", ""]


def _verdict(runs: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]],
             rows: list[tuple[str, str, int]], rules: Any) -> list[str]:
    """Issue 29's done-when on the longest runs: per learner, the seeds whose saved graph holds
    the whole chain, the links the others miss, and the episodes that got stone and made a
    stone pickaxe (a success rate times the finished episodes)."""
    from cogarch.concepts.evaluation import coverage
    from cogarch.graphio import read_graph

    longest = max(k[2] for k in rows)
    parts = []
    for key in (k for k in rows if k[2] == longest):
        whole: list[int] = []
        missing: Counter[str] = Counter()
        stone = made = episodes = 0
        for record, path in runs[key]:
            w = record["world"]
            episodes += w["episodes"]
            stone += round(w["success_rates"]["collect_stone"] * w["episodes"] / 100)
            made += round(w["success_rates"]["make_stone_pickaxe"] * w["episodes"] / 100)
            graph = GRAPHS / path.name
            if not graph.exists():
                continue
            status = {rc.rule: rc.status for rc in coverage(read_graph(graph), rules).rules}
            lost = [link for link, names in CHAIN
                    if not any(status.get(r) == "learned" for r in names)]
            if lost:
                missing.update(lost)
            else:
                whole.append(record["seed"])
        seeds = len(runs[key])
        others = "they lack" if not whole else "the others lack"
        lacks = f"; {others} " + ", ".join(
            f"{link} ({missing[link]} of {seeds})" for link, _ in CHAIN if missing[link]
        ) if missing else ""
        plural = "s" if seeds != 1 else ""
        parts.append(
            f"`{key[1]}` at {longest:,} steps: the graphs of {len(whole)} of its {seeds} "
            f"seed{plural} hold the whole chain{lacks}; {stone:,} of its {episodes:,} "
            f"finished episodes collected stone and {made:,} made a stone pickaxe")
    return ["**Issue 29's done-when** (the first chain in the graph after 1M steps, `graph "
            "check` against `data.yaml`): " + ". ".join(parts) + "."]


def _width_note(svg: Path) -> str:
    """A note when the drawing is wider than a page shows it at full size."""
    m = re.search(r'<svg[^>]* width="(\d+)"', svg.read_text(encoding="utf-8"))
    width = int(m.group(1)) if m else 0
    return (f"; it is {width:,} px wide (every goal of one level in one row): open it at full "
            "size to read its labels") if width > 1200 else ""


def _tail(lines: list[str]) -> str:
    """The scoreboard, the speed and what is left, after the results."""
    lines += ["", "## The published scoreboard (1M steps)", "",
              "Crafter's README, as quoted in issue 29; not run here.", "",
              "| agent | score % | interface |", "|---|---:|---|"]
    lines += [f"| {name} | {score} | {kind} |" for name, score, kind in PUBLISHED]
    lines += ["", "## Speed", ""]
    if SPEED.exists():
        lines += _speed(json.loads(SPEED.read_text(encoding="utf-8")))
    else:
        lines.append("Not measured yet: `python tools/bench/crafter_speed.py`.")
    lines += _cost()
    lines += ["", LEFT]
    return re.sub(r"\n{3,}", "\n\n", "\n".join(lines)) + "\n"  # one blank line between parts


def _speed(s: dict[str, Any]) -> list[str]:
    """The adapter's cost over Crafter's step, this commit's and main's, from speed.json."""
    single, paired = s["single"], s["paired"]
    loads = [r[t]["load"][0] for p in paired.values() for r in p["rounds"] for t in r]
    lines = [
        "Per primitive step, in CPU time of the run's thread (so other work on the machine does "
        "not land in either figure), from `tools/bench/crafter_speed.py`: Crafter's own "
        "`Env.step` (without its image, as the adapter calls it), the adapter (macros, path "
        "search, view, observations; world generation excluded), and the agent with the run "
        f"loop. Each row is the median of 3 rounds, each round commit {s['this']}'s adapter and "
        f"{s['other']}'s in fresh processes one after the other "
        f"(`python tools/bench/crafter_speed.py --steps {s['steps']} --agent AGENT "
        "[--options O] --compare-tree MAIN --repeat 3`); load average "
        f"{min(loads):.1f} to {max(loads):.1f} (2 cores).",
        "",
        "| agent (world) | Crafter's step us | adapter us | adapter / Crafter's step | "
        "agent + loop us | before: adapter us | before: adapter / Crafter's step |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for label, p in paired.items():
        this, other = p["median"]["this"], p["median"]["other"]
        lines.append(
            f"| {label} | {this['crafter_step_us']:.0f} | {this['adapter_us']:.1f} | "
            f"{100 * this['adapter_overhead']:.0f} % | {this['agent_loop_us']:.1f} | "
            f"{other['adapter_us']:.1f} | {100 * other['adapter_overhead']:.0f} % |")
    run = single["run"]
    lines += [
        "",
        f"The target was at most 20 % of Crafter's step. Crafter's own step with its image "
        f"(what pixel agents pay) costs {single['crafter_with_image']['step_us']:.0f} us, "
        f"without it {single['crafter_without_image']['step_us']:.0f} us (random primitive "
        f"actions, `python tools/bench/crafter_speed.py --steps {run['steps']} --agent "
        f"{run['agent']}`, load average {run['load'][0]:.1f}); one world generation (each "
        f"episode's start) {run['reset_ms_per_episode']:.0f} ms of CPU.",
    ]
    return lines


def _cost() -> list[str]:
    """What a 1M-step run costs, from the 100k-step runs' CPU time."""
    cpu: dict[str, list[float]] = defaultdict(list)
    for (_, learner, steps), group in _runs(RUNS).items():
        for _, path in group:
            if (t := _time(path.with_suffix(".time"))) is not None:
                cpu[learner].append(t[1] * 1_000_000 / steps)
    if not cpu:
        return []
    means = {k: float(np.mean(v)) / 60 for k, v in cpu.items()}
    low, high = min(means, key=means.__getitem__), max(means, key=means.__getitem__)
    return ["", f"A 1M-step run costs, ten times a 100k-step run's CPU time above, from about "
            f"{means[low]:.0f} CPU minutes ({low}) to {means[high]:.0f} ({high})."]


LEFT = """\
## Not yet run

The runs above are what three sessions' CPU share allowed (2 cores shared by several
sessions): every learner at 100k steps on 3 to 5 seeds, the RL learners with either reward
(ml@extended stops at 3 seeds because its game is ml's, see above), and at the scoreboard's
1M steps both ML presets and the RL learner of the best 100k score (dqn on Crafter's reward)
on 3 seeds. Still to run: the other learners at 1M steps (resumable with `--checkpoint FILE
--checkpoint-every 10000`, then `--resume FILE`; ppo cannot checkpoint its torch generators
and runs in one go), and tuning by the contest's rule, one budget for every learner on seeds
the evaluation never uses (`cogarch tune` runs on a crafter name:
tests/test_crafter_sweep_tune.py)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when the page is stale")
    args = parser.parse_args()
    text = page()
    if args.check:
        stale = not PAGE.exists() or PAGE.read_text(encoding="utf-8") != text
        sys.exit(1 if stale else 0)
    PAGE.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
