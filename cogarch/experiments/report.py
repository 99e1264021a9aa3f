"""The reproduction's report: the figures and the generated section of ``docs/results.md``.

Reads a finished :class:`~cogarch.experiments.reproduce.Reproduction`; it runs nothing. Numbers
the paper reports come from :mod:`cogarch.experiments.paper`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cogarch.experiments import aggregate, plots
from cogarch.experiments.paper import FIG2_LEARNED_ALL, ratio_text
from cogarch.experiments.provenance import code_revision, cpus, versions
from cogarch.experiments.reproduce import (
    BEGIN,
    COMMAND,
    CONTEXT,
    CONVERGENCE,
    END,
    FIGURES,
    Reproduction,
    Setup,
)
from cogarch.files import write_text_atomic
from cogarch.runner import Record
from cogarch.scenario.model import MODES


def write_figures(rep: Reproduction, folder: Path) -> dict[str, Path]:
    records, setup = rep.records, rep.setup
    scenarios = setup.scenarios
    folder.mkdir(parents=True, exist_ok=True)
    paths = {k: folder / v for k, v in FIGURES.items()}
    thresholds = {
        n: rs[0]["threshold"]
        for n in setup.levels
        if (rs := aggregate.select(records, scenario=scenarios[n]))
    }
    plots.fig2(records, paths["fig2"], scenarios=scenarios, agent="ml")
    plots.fig3(
        records,
        paths["fig3"],
        scenarios=scenarios,
        agents=("ml", setup.baseline),
        thresholds=thresholds,
    )
    plots.fig4(
        records, paths["fig4"], scenarios=scenarios, numerator=setup.baseline, denominator="ml"
    )
    return paths


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------


def _steps(stat: aggregate.Stat) -> str:
    if stat.count == 0:
        return f"never (0/{stat.runs})"
    spread = f" [{stat.lo:,}-{stat.hi:,}]" if stat.count > 1 else ""
    return f"{stat.median:,.0f}{spread} ({stat.count}/{stat.runs})"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def fig2_rows(records: Sequence[Record], setup: Setup) -> list[list[str]]:
    rows = []
    for n, name in setup.scenarios.items():
        stats = {
            m: aggregate.Stat.of(
                [
                    r["learned_all_at"]
                    for r in aggregate.select(records, scenario=name, agent="ml", mode=m)
                ]
            )
            for m in MODES
        }
        normal, graded = stats["normal"], stats["graded"]
        ratio = f"{normal.median / graded.median:.2g}" if normal.median and graded.median else "-"
        last = last_stage_at(n)
        after = "-" if graded.median is None else f"{graded.median - last:,.0f}"
        paper = FIG2_LEARNED_ALL.get(n, {})
        rows.append(
            [
                str(n),
                _steps(normal),
                _steps(graded),
                ratio,
                f"{last:,}",
                after,
                paper.get("normal", "(figure only)"),
                paper.get("graded", "(figure only)"),
            ]
        )
    return rows


def last_stage_at(levels: int) -> int:
    """The step at which the graded built-in chain shows its last level."""
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World

    return World(chain_scenario(levels), mode="graded").rules.stages[-1].at


def fig3_rows(records: Sequence[Record], setup: Setup) -> list[list[str]]:
    rows = []
    for n, name in setup.scenarios.items():
        for agent in dict.fromkeys(("ml", setup.baseline, *CONTEXT)):
            rs = aggregate.select(records, scenario=name, agent=agent, mode="graded")
            if not rs:
                continue
            s = aggregate.summarize(agent, rs)
            rows.append(
                [
                    str(n),
                    plots.label(agent),
                    _steps(s.converged_at),
                    f"{s.tail_pain_mean:.4f} ± {s.tail_pain_sd:.4f}",
                    f"{s.mean_pain:.4f}",
                ]
            )
    return rows


def fig4_rows(records: Sequence[Record], setup: Setup) -> list[list[str]]:
    rows = []
    for n, name in setup.scenarios.items():
        rl = aggregate.select(records, scenario=name, agent=setup.baseline, mode="graded")
        ml = aggregate.select(records, scenario=name, agent="ml", mode="graded")
        if not rl or not ml:
            continue
        tails = aggregate.tail_ratios(rl, ml)
        after = [a for a in aggregate.ratio_after(rl, ml, start=CONVERGENCE) if a.size]
        if after:
            pooled = np.concatenate(after)
            after_text = (
                f"{np.median(pooled):.3g} [{np.percentile(pooled, 5):.3g}-"
                f"{np.percentile(pooled, 95):.3g}] ({len(after)}/{len(ml)})"
            )
        else:
            after_text = f"ML never learned all (0/{len(ml)})"
        before = rl_below_ml_before(rl, ml)
        rl_conv = aggregate.Stat.of([r["converged_at"] for r in rl])
        rows.append(
            [
                str(n),
                f"{aggregate.geometric_mean(tails):.3g} [{np.nanmin(tails):.3g}-"
                f"{np.nanmax(tails):.3g}]",
                after_text,
                "-" if np.isnan(before) else f"{before:.0%}",
                f"{rl_conv.count}/{rl_conv.runs}",
                ratio_bound(records, name, n),
                ratio_text(n),
            ]
        )
    return rows


def ratio_bound(records: Sequence[Record], name: str, levels: int) -> str:
    """The largest RL/ML ratio this world allows: the pain cap over the oracle's tail pain.

    No agent's pain exceeds the cap, and no agent keeps it much below the oracle's (the floor),
    so no pair of agents can show a larger ratio of tail pains.
    """
    from cogarch.scenario.builtin import chain_scenario

    oracle = aggregate.select(records, scenario=name, agent="oracle", mode="graded")
    if not oracle:
        return "-"
    cap = sum(p.max for p in chain_scenario(levels).pains.values())
    return f"{cap / float(np.mean([r['tail_pain'] for r in oracle])):.3g}"


def rl_below_ml_before(rl: Sequence[Record], ml: Sequence[Record]) -> float:
    """Share of curve points before ML learned all (all, if never) where RL's pain is lower."""
    steps, ratio = aggregate.ratio_curves(rl, ml)
    below = total = 0
    for (_, m), row in zip(aggregate.pair(rl, ml), ratio, strict=True):
        at = m[CONVERGENCE]
        mask = steps < at if at is not None else np.ones_like(steps, dtype=bool)
        below += int(np.sum(row[mask] < 1.0))
        total += int(mask.sum())
    return below / total if total else float("nan")


def generated_section(rep: Reproduction, *, docs: Path | None = None) -> str:
    """The generated part of docs/results.md: setup, then one table per figure."""
    setup = rep.setup
    seeds = setup.specs()[0].seed_list()
    steps = {
        n: next((r["steps"] for r in rep.records if r["scenario"] == name), None)
        for n, name in setup.scenarios.items()
    }
    speed: dict[str, float] = {}
    for agent in dict.fromkeys(("ml", setup.baseline, *CONTEXT)):
        rs = [r for r in rep.records if r["agent"] == agent and r.get("steps_per_second")]
        if rs:
            speed[agent] = float(np.median([r["steps_per_second"] for r in rs]))
    base = plots.label(setup.baseline)
    figs = "\n\n".join(f"![{k}](figures/{name})" for k, name in FIGURES.items())
    setup_table = _table(
        ["what", "value"],
        [
            ["command", f"`{setup.command(rep.workers, work=rep.work_dir, docs=docs)}`"],
            [
                "runs",
                f"{len(rep.records)} ({rep.outcome.ran} run by this command, "
                f"{rep.outcome.skipped} resumed from disk)",
            ],
            [
                "seeds",
                f"{len(seeds)}, derived with `SeedSequence({setup.base_seed})`; "
                "seed i is shared by every agent, level and mode",
            ],
            ["steps", ", ".join(f"{n} levels: {s:,}" for n, s in steps.items() if s)],
            ["backend", f"{rep.backend}, {rep.workers} worker(s), {cpus()} CPUs"],
            ["wall time", f"{rep.seconds / 60:.1f} min (load average {rep.load:.1f} at the end)"],
            ["CPU time", f"{rep.cpu_seconds / 60:.1f} min (this process and its pool workers)"],
            ["median steps/s", ", ".join(f"{plots.label(a)} {v:,.0f}" for a, v in speed.items())],
            ["versions", ", ".join(f"{k} {v}" for k, v in versions().items())],
            ["code", code_revision()],
        ],
    )
    return "\n\n".join(
        [
            BEGIN,
            "### Setup of this run\n\n" + setup_table,
            "### Fig. 2: iterations until ML learned every dependency\n\n"
            "Median [min-max] over the runs that learned, then (runs that learned / runs). "
            "Graded after last stage: the graded median minus the step at which the last level "
            "appeared (no rule of that level can be observed before it). "
            "`learned_all_at` is the first step at which the agent's graph holds every rule's "
            "effect and consumption edge and an abstract pain for every consumed resource.\n\n"
            + _table(
                [
                    "levels",
                    "normal (ours)",
                    "graded (ours)",
                    "normal / graded",
                    "last stage at",
                    "graded after last stage",
                    "paper normal",
                    "paper graded",
                ],
                fig2_rows(rep.records, setup),
            ),
            "### Fig. 3: moving average of P_p, graded worlds\n\n"
            "`converged_at`: first step after which the moving average (window 200) stays below "
            "the threshold to the end, median [min-max] (runs that converged / runs). Tail pain: "
            "mean P_p over the last 25 % of steps, mean ± sd over seeds.\n\n"
            + _table(
                ["levels", "agent", "converged_at", "tail pain", "mean pain"],
                fig3_rows(rep.records, setup),
            ),
            f"### Fig. 4: {base} / ML ratio of P_p, graded worlds\n\n"
            f"Tail ratio: {base}'s tail pain over ML's on the same seed, geometric mean "
            "[min-max] over seeds. After ML learned all: the ratio of the two moving averages at "
            "every sampled step from ML's `learned_all_at` on (the paper's convergence point, "
            "'having learned all dependencies'), pooled over seeds, median [5th-95th "
            "percentile] (seeds where ML learned all / seeds). RL below ML before: share of the "
            f"sampled steps before that point where {base}'s moving average was the lower. "
            "Bound on tail ratio: the pain cap over the oracle's mean tail pain, the tail ratio an "
            "agent stuck at the cap would show against one at the floor.\n\n"
            + _table(
                [
                    "levels",
                    "tail ratio RL/ML",
                    "ratio after ML learned all",
                    "RL below ML before",
                    "RL converged",
                    "bound on tail ratio",
                    "paper's ratio",
                ],
                fig4_rows(rep.records, setup),
            ),
            "### Figures\n\n" + figs,
            END,
        ]
    )


TEMPLATE_HEAD = """# Results: reproducing Starzyk, Raif & Tan (2010)

Everything between the markers below is written by `{command}` from the run it just made;
the rest of this page is written by hand.

"""


def update_results(path: Path, section: str) -> None:
    """Replace the generated part of ``path`` (or create the file around it), atomically."""
    text = (
        path.read_text(encoding="utf-8")
        if path.exists()
        else (TEMPLATE_HEAD.format(command=COMMAND) + BEGIN + "\n" + END + "\n")
    )
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        text = head + section + tail
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, text)
