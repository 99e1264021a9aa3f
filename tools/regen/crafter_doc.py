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
from collections import defaultdict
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
    files = sorted(GRAPHS.glob("*.json"))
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
            f"{len(status)}: {', '.join(learned) or 'none'}. " + _chain_text(status),
        ]
        svg = path.with_suffix(".svg")
        if svg.exists():
            lines += ["", f"![the concept graph of {path.stem}](crafter/graphs/{svg.name})", "",
                      f"Drawn by `cogarch graph draw {rel} docs/crafter/graphs/{svg.name}`: the "
                      "pains on top, the goals that relieve them below, the resources they "
                      "restore or consume under those (line width: the edge's weight)"
                      + _width_note(svg) + "."]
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
    return "\n".join(lines) + "\n"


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
