"""The reproduction's report: the figures and the generated section of ``docs/results.md``.

Reads a finished :class:`~cogarch.paper.reproduce.Reproduction`; it runs nothing. Numbers
the paper reports come from :mod:`cogarch.paper.published`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cogarch.experiments import aggregate
from cogarch.paper import budget as bc
from cogarch.paper import figures
from cogarch.paper.floors import FloorResult
from cogarch.paper.claims import ML_AGENTS, label, sections, seeds_text, table, tuned_label
from cogarch.paper.published import FIG2_LEARNED_ALL, ratio_text
from cogarch.experiments.provenance import code_revision, cpus, versions
from cogarch.paper.reproduce import (
    BEGIN,
    COMMAND,
    CONTEXT,
    END,
    FIGURES,
    SURFACE_FIGURE,
    Reproduction,
)
from cogarch.paper.surface import Cell, SurfaceSpec, cells, decided_grid, ratio_grid
from cogarch.files.atomic import write_text_atomic
from cogarch.scenario.builtin import CHAIN_DEFAULTS


def write_figures(rep: Reproduction, folder: Path) -> dict[str, Path]:
    """Figs. 2-4 (both ML presets, the first RL agent), Fig. 3 with every agent, and the
    surface."""
    records, setup = rep.records, rep.setup
    scenarios = setup.scenarios
    folder.mkdir(parents=True, exist_ok=True)
    paths = {k: folder / v for k, v in FIGURES.items()}
    thresholds = {
        n: rs[0]["threshold"]
        for n in setup.levels
        if (rs := aggregate.select(records, scenario=scenarios[n]))
    }
    figures.fig2(records, paths["fig2"], scenarios=scenarios, agents=ML_AGENTS)
    figures.fig3(
        records,
        paths["fig3"],
        scenarios=scenarios,
        agents=(*ML_AGENTS, setup.baseline),
        thresholds=thresholds,
    )
    figures.fig3(
        records,
        paths["fig3-all"],
        scenarios=scenarios,
        agents=tuple(dict.fromkeys((*ML_AGENTS, *setup.rl_agents, *CONTEXT))),
        thresholds=thresholds,
        title="Fig. 3, every agent: moving average of $P_p$ (mean over seeds, band = min..max)",
    )
    figures.fig4(
        records, paths["fig4"], scenarios=scenarios, numerator=setup.baseline,
        denominators=ML_AGENTS,
    )
    panels = []
    for spec, cell_list in surface_cells(rep):
        for preset in spec.presets:
            ratio = spec.distractor_ratio
            extra = f", {ratio:g} distractor per level" if ratio else ""
            panels.append((f"ML {preset}{extra}", spec.levels, spec.intervals,
                           ratio_grid(cell_list, spec, preset),
                           decided_grid(cell_list, spec, preset)))
    if panels:
        paths["surface"] = folder / SURFACE_FIGURE
        figures.surface_heatmap(panels, paths["surface"])
    if rep.calibrations:
        from cogarch.paper import calibrations as cal

        paths["calibrations"] = folder / CALIBRATION_FIGURE
        cal.heatmap(list(rep.calibrations), paths["calibrations"])
    if rep.budget_curves and rep.budget is not None:
        for n in sorted({n for _, n in rep.budget_curves}):
            paths[f"budget-{n}"] = folder / budget_figure(n)
            bc.budget_figure({k: v for k, v in rep.budget_curves.items() if k[1] == n},
                             rep.budget.records, paths[f"budget-{n}"], label=tuned_label)
    if rep.experience_params and rep.experience is not None:
        paths["experience"] = folder / EXPERIENCE_FIGURE
        experience_figure(rep, paths["experience"])
    return paths


#: The experience curves' figure; the budget curves' figure of one size.
EXPERIENCE_FIGURE = "fig7_experience.png"


def budget_figure(levels: int) -> str:
    return f"fig6_budget_paper-{levels}.png"


def _experience_table(rep: Reproduction) -> tuple[list[int], dict[tuple[str, int],
                                                                   dict[int, float]]]:
    """The multiples run at any size, and per (agent, size) the mean tail per multiple."""
    assert rep.experience_params is not None and rep.experience is not None
    per_size = rep.setup.experience_multiples()
    multiples = sorted({m for ms in per_size.values() for m in ms})
    tails = {}
    for (agent, n), over in rep.experience_params.items():
        tails[(agent, n)] = bc.experience_tails(rep.experience.records, agent, n, over,
                                                base=_chain_steps(rep, n),
                                                multiples=per_size.get(n, ()))
    return multiples, tails


def experience_figure(rep: Reproduction, path: Path) -> None:
    """The reproduction's experience curves drawn by :func:`draw_experience`."""
    draw_experience(_experience_table(rep)[1], path)


def draw_experience(tails: dict[tuple[str, int], dict[int, float]], path: Path) -> None:
    """Tail pain against the multiple of the chain's steps, one panel per size, one line per
    learner (the best tuned RL agent and both ML presets); ``tails`` as
    :func:`experience_text` takes them."""
    from cogarch.experiments.plots import new_figure, save

    sizes = sorted({n for _, n in tails})
    # one colour per learner on every panel: the ML presets fixed, the RL learners in turn
    rl = sorted({a for a, _ in tails if a not in ML_AGENTS})
    colour = {ML_AGENTS[0]: "C2", ML_AGENTS[1]: "C1",
              **{a: f"C{(0, 3, 4, 5, 6, 7, 8, 9)[i % 8]}" for i, a in enumerate(rl)}}
    fig = new_figure(width=4.2 * max(1, len(sizes)), height=3.4)
    for j, n in enumerate(sizes):
        ax = fig.add_subplot(1, len(sizes), j + 1)
        for (agent, m), row in sorted(tails.items()):
            if m == n:
                xs = sorted(row)
                ax.plot(xs, [row[x] for x in xs], marker="o", label=label(agent),
                        color=colour[agent])
        ax.set_xscale("log", base=2)
        ax.set_xlabel("x the chain's steps")
        ax.set_ylabel("tail pain, evaluation seeds")
        ax.set_title(f"{n} levels (graded)", fontsize="medium")
        ax.legend(fontsize="small")
    save(fig, path)


def budget_section(rep: Reproduction) -> tuple[str, list[str]]:
    """The budget curves' section (table, sentences, one figure per size) and its sentences
    for the conclusions; empty without curves."""
    if not rep.budget_curves or rep.budget is None:
        return "", []
    said = bc.budget_sentences(rep.budget_curves, rep.budget.records, tuned_label)
    sizes = sorted({n for _, n in rep.budget_curves})
    text = (
        "### Budget curves: what more search buys\n\n"
        "Each contest study's best trial among those a study of budget k runs (its sequence; "
        "a completed trial uses 1 of the budget, a pruned one the share of its runs it ran), "
        f"for k in {', '.join(map(str, rep.setup.budgets))} where the study used k up, run on the "
        "evaluation seeds, graded worlds (`cogarch/paper/budget.py`). A learner has flattened "
        f"when its last doubling improves the tuning-seed objective by under "
        f"{bc.SATURATED:.0%}; the verdict is given at the largest budget, chosen on the tuning "
        "seeds.\n\n".replace("%", " %")
        + "\n".join(f"- {x}" for x in said)
        + "\n\n" + table(bc.BUDGET_HEADER, bc.budget_rows(rep.budget_curves,
                                                          rep.budget.records, tuned_label))
        + "\n\n" + "\n\n".join(f"![budget curves, {n} levels](figures/{budget_figure(n)})"
                               for n in sizes)
    )
    return text, said


def experience_section(rep: Reproduction) -> tuple[str, list[str]]:
    """The experience curves' section and its sentences (:func:`experience_text`)."""
    if not rep.experience_params or rep.experience is None:
        return "", []
    _, tails = _experience_table(rep)
    body, said = experience_text(tails, base={n: _chain_steps(rep, n) for _, n in tails})
    text = (
        "### Experience curves: RL given more steps\n\n"
        "Per tuned size the best tuned RL agent (by its study's tuning-seed value) and both "
        "tuned ML presets, each run for multiples of the chain's steps in graded worlds (the "
        "stages appear at the same steps; a longer run only adds steps after the last), on the "
        "evaluation seeds. The paper's claim both ways: at equal experience (1x), and as the "
        "experience the RL agent needs to reach ML's tail pain at 1x.\n\n"
        + body + f"\n\n![experience curves](figures/{EXPERIENCE_FIGURE})"
    )
    return text, said


def experience_text(
    tails: dict[tuple[str, int], dict[int, float]], *, base: dict[int, int],
) -> tuple[str, list[str]]:
    """The experience section's body (its sentences as a list, then the table; markdown) and
    the sentences alone: per size (``base``: its steps at 1x) the RL agent and both ML presets
    after each multiple (``tails``: per (agent, size) the mean tail per multiple), and the
    steps the RL agent needs to reach each ML preset's tail at 1x (if it does within the
    multiples run)."""
    multiples = sorted({m for row in tails.values() for m in row})
    header = ("levels", "learner", *(f"{m}x: tail pain" for m in multiples),
              "steps to reach ML paper (1x)", "steps to reach ML extended (1x)")
    rows, said = [], []
    for n in sorted({n for _, n in tails}):
        ml = {a: tails.get((a, n), {}).get(1, float("nan")) for a in ML_AGENTS}
        for (agent, m), row in sorted(tails.items()):
            if m != n:
                continue
            rl = agent not in ML_AGENTS
            reach = [bc.steps_to_reach(row, ml[a], base=base[n]) if rl else None
                     for a in ML_AGENTS]
            rows.append([str(n), label(agent),
                         *(f"{row[x]:.4f}" if x in row else "-" for x in multiples),
                         *(("-" if not rl else "not within the runs" if r is None else f"{r:,}")
                           for r in reach)])
            if rl:
                top = max(row)
                said.append(
                    f"At {n} levels the best tuned RL agent ({label(agent)}) at equal "
                    f"experience ({base[n]:,} steps) has tail pain "
                    f"{row.get(1, float('nan')):.4f} against tuned ML paper's "
                    f"{ml[ML_AGENTS[0]]:.4f} and ML extended's {ml[ML_AGENTS[1]]:.4f}; after "
                    f"{top}x the steps, {row[top]:.4f}; it "
                    + " and ".join(
                        f"{'never reaches' if r is None else f'reaches {label(a)} at {r:,} steps'}"
                        + ("" if r is not None else f" {label(a)}'s within {top}x")
                        for a, r in zip(ML_AGENTS, reach, strict=True))
                    + ".")
    body = "\n".join(f"- {x}" for x in said) + "\n\n" + table(header, rows)
    return body, said


def surface_cells(rep: Reproduction) -> list[tuple[SurfaceSpec, list[Cell]]]:
    return [(spec, cells(out.records, spec)) for spec, out in rep.surfaces]


def last_stage_at(levels: int) -> int:
    """The step at which the graded built-in chain shows its last level."""
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World

    return World(chain_scenario(levels), mode="graded").rules.stages[-1].at


#: The calibration grid's heatmap (best RL / ML paper per calibration and size).
CALIBRATION_FIGURE = "fig5_calibrations.png"


def calibration_section(rep: Reproduction) -> tuple[str, list[str]]:
    """The calibration grid's section (its sentences, table and heatmap) and its one sentence
    for the conclusions; empty without a grid."""
    from cogarch.paper import calibrations as cal

    cells = list(rep.calibrations)
    if not cells:
        return "", []
    sizes = ", ".join(str(n) for n in sorted({c.levels for c in cells}))
    tuned_sizes = set() if rep.contest is None else {n for _, n in rep.contest.studies}
    tuned = bool(tuned_sizes & {c.levels for c in cells})
    text = (
        "### The claim across world calibrations\n\n"
        "The paper states no pain cap, threshold or growth rate, and the largest ratio a world "
        "allows depends on them (`cogarch/paper/calibrations.py`). Each cell runs both ML "
        "presets and TD-FALCON, Q and Dyna-Q on the graded chain recalibrated "
        f"({sizes} levels, the chain's own steps, the first {cal.GRID_SEEDS} evaluation "
        "seeds), every learner with "
        + ("the parameters the contest above tuned for that size (at the shipped calibration: "
           "a learner tuned per calibration might do better)" if tuned else
           "its defaults (the contest tuned nothing at these sizes)")
        + ". The best RL agent of a cell is the one of lowest mean tail pain on the tuning "
        "seeds at that size (its study's best value; for an agent the contest did not tune "
        f"there, its defaults on tuning seeds 1001-{1000 + cal.GRID_SEEDS}, shipped "
        "calibration): the evaluation seeds only report. Ratios: its tail pain over ML's "
        "on the same seed, geometric mean [min-max]; after ML learned all: the ratio of the "
        "moving averages from ML paper's `learned_all_at` on, pooled over seeds. The deep "
        "learners are left out (their 48 runs per size would cost as much as the rest of the "
        "reproduction).\n\n"
        + "\n".join(f"- {x}" for x in cal.conclusions(cells))
        + "\n\n" + table(cal.HEADER, cal.rows(cells))
        + f"\n\n![calibrations](figures/{CALIBRATION_FIGURE})"
    )
    said = cal.summary(cells)
    return text, [said] if said else []


def contest_section(rep: Reproduction) -> tuple[str, list[str]]:
    """The contest's section (its tables) and its sentences for the conclusions; empty when
    the reproduction tuned nothing."""
    from cogarch.paper.tuned import CONTEST_HEADER, VERDICT_HEADER, contest_rows
    from cogarch.paper.tuned import contest_sentences, deep_budget, verdict_rows, verdicts

    c = rep.contest
    if c is None or not c.studies:
        return "", []
    vs = verdicts(c, rep.records, ml_agents=ML_AGENTS, rl_agents=rep.setup.rl_agents,
                  label=label)
    said = contest_sentences(vs, c.budget)
    steps = ", ".join(f"{n} levels {s:,}" for n, s in sorted(c.steps.items()))
    cpu = sum(st.cpu_seconds for st in c.studies.values()) / 60
    text = (
        "### The contest: every learner tuned with one budget\n\n"
        f"Each learner below got one `cogarch tune` study per size with the same budget: "
        f"{c.budget.trials} trials' worth of runs (a pruned trial counting the share of its "
        "runs it ran), each trial run on tuning seeds "
        f"{', '.join(str(1001 + i) for i in range(c.budget.seeds))} (never an evaluation "
        f"seed) for the chain's own steps ({steps}) in graded worlds, TPE sampling with a "
        "seed of its own per learner and size (a grid for the oracle), trials pruned against "
        "the median of the completed ones "
        "(docs/tuning.md). The best trial's parameters then ran on the evaluation seeds of the "
        "tables above, graded worlds, so *tuned / defaults* pairs the two seed by seed "
        "(geometric mean); what the contest concludes is in the conclusions above. The deep "
        f"agents (DQN, PPO), whose trials cost minutes, get a smaller budget: "
        f"{deep_budget(c.budget)} (the *trials x seeds* column says each row's budget); "
        "where a size is not tuned, every agent runs at its defaults. The studies cost "
        f"{cpu:.0f} CPU minutes in all "
        "(their trials' run time, whichever invocation ran them); each lives in "
        "`tune/AGENT-paper-N/study.db` under the work folder.\n\n"
        + table(CONTEST_HEADER, contest_rows(c, rep.records, tuned_label))
        + "\n\nThe best RL agent at each tuned size, at defaults and tuned, chosen by its "
        "mean tail pain on the tuning seeds (its study's defaults trial and best trial; an agent "
        "not tuned at a size cannot be chosen there); the ratios, on the evaluation seeds, only "
        "report (geometric mean over paired seeds of the tail pains):\n\n"
        + table(VERDICT_HEADER, verdict_rows(vs, ratio_text))
    )
    return text, said


def generated_section(rep: Reproduction, *, command: str) -> str:
    """The generated part of docs/results.md: setup, conclusions, then one table per claim."""
    parts = [BEGIN, "### Setup of this run\n\n" + setup_table(rep, command=command)]
    contest_part, contest_said = contest_section(rep)
    calibration_part, calibration_said = calibration_section(rep)
    budget_part, budget_said = budget_section(rep)
    experience_part, _ = experience_section(rep)  # its sentences: both ways, above
    if rep.floors is not None and rep.surfaces:
        parts += claim_sections(
            rep,
            floors=rep.floors,
            more=[*contest_said, *budget_said, *calibration_said],
        )
    if contest_part:
        parts.append(contest_part)
    for part in (budget_part, experience_part, calibration_part):
        if part:
            parts.append(part)
    figs = figure_names(rep)
    parts += ["### Figures\n\n" + "\n\n".join(f"![{n}](figures/{n})" for n in figs), END]
    return "\n\n".join(parts)


def figure_names(rep: Reproduction) -> list[str]:
    """The figures the reproduction drew, in the order the page shows them."""
    return [*FIGURES.values(), *([SURFACE_FIGURE] if rep.surfaces else []),
            *([CALIBRATION_FIGURE] if rep.calibrations else []),
            *(budget_figure(n) for n in sorted({n for _, n in rep.budget_curves or {}})
              if rep.budget is not None),
            *([EXPERIENCE_FIGURE] if rep.experience_params and rep.experience else [])]


def claim_sections(
    rep: Reproduction, *, floors: FloorResult, more: Sequence[str]
) -> list[str]:
    """The paper's claims (:func:`~cogarch.paper.claims.sections`) on a reproduction with
    floors and surfaces; ``more``: the other sections' conclusions."""
    setup = rep.setup
    surf = surface_cells(rep)
    return sections(
        rep.records,
        setup.scenarios,
        rl_agents=setup.rl_agents,
        floors=floors,
        surface=(surf[0][1], surf[0][0]),
        distracted=None if len(surf) < 2 else (surf[1][1], surf[1][0]),
        last_stage={n: last_stage_at(n) for n in setup.levels},
        every=int(CHAIN_DEFAULTS["every"]),
        paper_fig2=FIG2_LEARNED_ALL,
        paper_ratio=ratio_text,
        surface_figure=SURFACE_FIGURE,
        more_conclusions=more,
        tuning={} if rep.contest is None else {
            key: st.default_value for key, st in rep.contest.studies.items()
            if st.default_value is not None},
        experience=experience_claims(rep),
    )


def experience_claims(rep: Reproduction) -> list[bc.Experience]:
    """The experience curves as the conclusions state the claim both ways (none when the
    reproduction ran none): per size the best tuned RL agent's tails, both presets' at 1x,
    and whose budget curves still improve."""
    if not rep.experience_params or rep.experience is None:
        return []
    _, tails = _experience_table(rep)
    return bc.experience_claims(tails, base={n: _chain_steps(rep, n) for _, n in tails},
                                ml_agents=ML_AGENTS, curves=rep.budget_curves, label=label)


def _chain_steps(rep: Reproduction, levels: int) -> int:
    """A chain's steps at 1x in the reproduction: ``--steps`` if given, else the chain's own."""
    from cogarch.scenario.builtin import chain_scenario

    return chain_scenario(levels).steps if rep.setup.steps is None else rep.setup.steps


def setup_table(rep: Reproduction, *, command: str) -> str:
    """The setup of this run: command, runs, seeds, steps, agents, machine, cost, versions."""
    setup = rep.setup
    seeds = setup.specs()[0].seed_list()
    steps = {
        n: next((r["steps"] for r in rep.records if r["scenario"] == name), None)
        for n, name in setup.scenarios.items()
    }
    cost = run_cost(rep)
    return table(
        ["what", "value"],
        [
            ["command", f"`{command}`"],
            ["runs", runs_text(rep)],
            [
                "seeds",
                f"{len(seeds)}, derived with `SeedSequence({setup.base_seed})`; "
                "seed i is shared by every agent, level and mode (the surface: seeds "
                f"{seeds_text(setup.surface_seeds)})",
            ],
            ["steps", ", ".join(f"{n} levels: {s:,}" for n, s in steps.items() if s)],
            ["RL agents", ", ".join(f"`{a}`" for a in setup.rl_agents)],
            ["backend", f"{rep.backend}, {rep.workers} worker(s), {cpus()} CPUs"],
            ["wall time", f"{rep.seconds / 60:.1f} min (load average {rep.load:.1f} at the end)"],
            ["CPU time", f"{rep.cpu_seconds / 60:.1f} min (this process and its pool workers)"],
            [
                "run time in the records",
                f"{sum(cost.values()) / 60:.1f} min for the paper's experiments, whichever "
                "invocation made them (" + ", ".join(
                    f"{label(a)} {v / 60:.1f}" for a, v in sorted(cost.items(), key=lambda x: -x[1])
                ) + ")",
            ],
            [
                "median steps/s",
                ", ".join(f"{label(a)} {v:,.0f}" for a, v in median_speeds(rep).items()),
            ],
            ["versions", ", ".join(f"{k} {v}" for k, v in versions().items())],
            ["code", code_revision()],
        ],
    )


def runs_text(rep: Reproduction) -> str:
    """How many runs, how many this command made, and what each group of them was for."""
    total = len(rep.records) + rep.ran + rep.resumed - rep.outcome.ran - rep.outcome.skipped
    return (
        f"{total} ({rep.ran} run by this command, {rep.resumed} resumed from disk): "
        f"{len(rep.records)} of the paper's experiments, "
        f"{0 if rep.floors is None else rep.floors.ran + rep.floors.skipped} for the "
        f"floors, {sum(len(o.records) for _, o in rep.surfaces)} for the Fig. 2 surface"
        + (f", {rep.calibration_ran + rep.calibration_skipped} for the calibration grid"
           if rep.calibrations else "")
        + ("" if rep.contest is None else (
            f", {rep.contest.ran + rep.contest.skipped} of tuned parameters; besides "
            f"these, {rep.setup.search_runs()} runs of the floors' search studies and "
            f"{sum(st.trials for st in rep.contest.studies.values())} trials of the "
            "contest's studies"))
    )


def median_speeds(rep: Reproduction) -> dict[str, float]:
    """Each agent's median steps/s over its runs of the paper's experiments that say it."""
    speed: dict[str, float] = {}
    for agent in dict.fromkeys((*ML_AGENTS, *rep.setup.rl_agents, *CONTEXT)):
        rs = [r for r in rep.records if r["agent"] == agent and r.get("steps_per_second")]
        if rs:
            speed[agent] = float(np.median([r["steps_per_second"] for r in rs]))
    return speed


def run_cost(rep: Reproduction) -> dict[str, float]:
    """Seconds each agent's runs of the paper's experiments took, from their own records:
    unlike the wall time, this counts runs made by earlier (resumed) invocations too."""
    cost: dict[str, float] = {}
    for r in rep.records:
        cost[r["agent"]] = cost.get(r["agent"], 0.0) + float(r.get("elapsed_seconds") or 0.0)
    return cost


TEMPLATE_HEAD = """# Results: reproducing Starzyk, Raif & Tan (2010)

`{command}` wrote this page from the run it just made. When it runs again it rewrites only the
part between the two markers below: text you add outside them stays.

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
