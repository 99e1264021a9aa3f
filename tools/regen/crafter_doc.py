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
    cogarch compare crafter --agents ml,random --seeds 3 --steps 100000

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


def _runs(folder: Path) -> dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]]:
    """Records by (scenario, agent, steps), each with its file."""
    out: dict[tuple[str, str, int], list[tuple[dict[str, Any], Path]]] = defaultdict(list)
    for path in sorted(folder.glob("*.json")):
        record = json.loads(path.read_text(encoding="utf-8"))
        out[(record["scenario"], record["agent"], int(record["steps"]))].append((record, path))
    return dict(out)


def _fmt(value: float | None, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _command(record: dict[str, Any], path: Path) -> str:
    world = record["scenario"].replace("crafter-primitive", "crafter:actions=primitive")
    return (f"`cogarch run {world} --agent {record['agent']} --steps {record['steps']} "
            f"--seed {record['seed']} --out {path.name}`")


def page() -> str:
    lines = [INTRO, "## Results", ""]
    lines += _results(_runs(RUNS), "docs/crafter/runs/")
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
            "| world | learner | steps | seeds | score % | episodes | length | reward |"
            " wall s / run | CPU s / run |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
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
                f"| {scenario} | {agent} | {steps:,} | {len(group)} | {score} | "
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
        lines += ["", "Commands (one per run file):", ""]
        for key in keys:
            for record, path in runs[key]:
                lines.append(f"- {_command(record, path)}")
    return lines


def _tail(lines: list[str]) -> str:
    """The scoreboard, the speed and what is left, after the results."""
    lines += ["", "## The published scoreboard (1M steps)", "",
              "Crafter's README, as quoted in issue 29; not run here.", "",
              "| agent | score % | interface |", "|---|---:|---|"]
    lines += [f"| {name} | {score} | {kind} |" for name, score, kind in PUBLISHED]
    lines += ["", "## Speed", ""]
    if SPEED.exists():
        s = json.loads(SPEED.read_text(encoding="utf-8"))
        run = s["run"]
        load = ", ".join(f"{x:.1f}" for x in s["load"])
        lines += [
            f"Measured in one run, `python tools/bench/crafter_speed.py --steps {run['steps']} "
            f"--seed {run['seed']} --agent {run['agent']}` (load average {load}; noisy):",
            "",
            f"- Crafter's own step with its image (what pixel agents pay): "
            f"{s['crafter_with_image']['step_us']:.0f} us; without the image (what the "
            f"adapter calls): {s['crafter_without_image']['step_us']:.0f} us.",
            f"- In the run: {run['crafter_step_us']:.0f} us per step inside Crafter's step, "
            f"{run['adapter_us_per_step']:.0f} us per step in the adapter and the agent "
            f"(macros, path search, view, observations, learning): "
            f"{100 * run['adapter_overhead']:.0f} % of Crafter's bare step, "
            f"{100 * run['adapter_us_per_step'] / s['crafter_with_image']['step_us']:.0f} % of "
            f"its step with the image (the target was at most 20 %).",
            f"- World generation: {run['crafter_reset_seconds']:.1f} s for "
            f"{run['episodes'] + 1} episodes; the run took {run['wall_seconds']:.0f} s wall, "
            f"{run['cpu_seconds']:.0f} s CPU.",
        ]
    else:
        lines.append("Not measured yet: "
                     "`python tools/bench/crafter_speed.py > docs/crafter/speed.json`.")
    lines += ["", LEFT]
    return "\n".join(lines) + "\n"


LEFT = """\
## Not yet run

The runs above are what one session's CPU share allowed (2 cores shared by several sessions,
load average near 30). Still to run, all resumable with `--checkpoint FILE --checkpoint-every
10000` (then `--resume FILE`; ppo cannot checkpoint its torch generators and runs in one go):
ml, ml@extended and the best RL learner at 1M steps on 3 seeds; dyna, ppo and both random
agents at 100k on 3 seeds where a row above has fewer; q, falcon, dqn and the oracle; the RL
learners with `--set reward=world` (Crafter's own reward) beside the default needs reward
(1 - P_p); tuning by the contest's rule. A 100k-step ml run costs about 70 s of CPU, most of
it Crafter's world generation at every episode's start (an agent that dies every ~170 steps
starts ~600 worlds)."""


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
