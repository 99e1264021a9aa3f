"""The reproduction's tables for the paper's claims: both ML presets, every RL agent, the floors.

The reproduction runs the ML agent with both presets (:data:`ML_AGENTS`; the headline tables use
:data:`HEADLINE_ML`, the paper's rules) and every RL agent of :data:`RL_AGENTS`; each RL agent
gets its RL/ML ratio beside the paper's. Each table names the floor it uses and its kind, with
``rate`` (the hard bound) beside it. The functions read records; they run nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from cogarch.experiments import aggregate
from cogarch.run.record import Record
from cogarch.paper.budget import Experience
from cogarch.paper.conclusions import Numbers, conclusions
from cogarch.paper.floors import FLOOR_HEADER, FloorResult, floor_of, floor_rows, largest_ratio_text
from cogarch.paper.surface import ALPHA, Cell, SurfaceSpec, surface_header, surface_rows

#: The ML agent as the reproduction runs it: the paper's rules, then cogarch's extension.
ML_AGENTS = ("ml@paper", "ml@extended")
HEADLINE_ML = ML_AGENTS[0]
#: The RL agents set against ML, one RL/ML ratio each; the first is the one drawn in Figs. 3-4.
#: TD-FALCON with its defaults and with cogarch 0.1's settings, tabular Q, Dyna-Q, and the deep
#: learners DQN and maskable PPO (extra ``rl``; about a minute per run on one idle core).
RL_AGENTS: tuple[str, ...] = ("falcon", "falcon@cogarch-0.1", "q", "dyna", "dqn", "ppo")
#: The ratio after ML "converged" starts at ML's ``learned_all_at``: the paper's convergence
#: point is "having learned all dependencies" (section IV.C).
CONVERGENCE = "learned_all_at"
#: Agents shown for scale: the oracle (backward planning on the true rules) and random.
SCALE = ("oracle", "random")
LABELS = {
    "ml@paper": "ML paper",
    "ml@extended": "ML extended",
    "falcon": "TD-FALCON",
    "falcon@cogarch-0.1": "TD-FALCON (cogarch 0.1)",
    "q": "Q-learning",
    "dyna": "Dyna-Q",
    "dqn": "DQN",
    "ppo": "maskable PPO",
    "oracle": "oracle (scarce 0.5)",
    "random": "random",
}


def label(agent: str) -> str:
    return LABELS.get(agent, agent)


def tuned_label(agent: str) -> str:
    """A tuned learner's label: the oracle's without the scarce of its default (a tuned
    oracle's is its best trial's, given in its row)."""
    return "oracle" if agent == "oracle" else label(agent)


def steps_text(stat: aggregate.Stat) -> str:
    if stat.count == 0:
        return f"never (0/{stat.runs})"
    return f"{stat.spread_text()} ({stat.count}/{stat.runs})"


def seeds_text(seeds: Sequence[int]) -> str:
    """Seeds as text, a run of consecutive ones as ``first-last`` (``1-20``, ``1, 3, 5``)."""
    seeds = list(seeds)
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))


#: Sentinel of :func:`recovered_at` for a run whose moving average never reached the threshold.
NEVER_ABOVE = "never above"


def recovered_at(record: Record) -> int | None | str:
    """``recovered_at``: the first sampled step from which the moving average of P_p (window
    200, the record's curve, sampled every 100 steps) stays below the threshold to the end,
    counted only once it has been at or above the threshold.

    ``converged_at`` (reference section 6) is 0 for any run whose pain starts below the
    threshold and stays there, as ML's and the oracle's do, so it cannot tell them from an agent
    that recovers; this measure has no value for such a run (:data:`NEVER_ABOVE`) and is None
    for a run that rose above the threshold and was still there at its end.
    """
    threshold = float(record["threshold"])
    curve = record.get("pain_moving_average") or []
    above = [i for i, (_, v) in enumerate(curve) if v >= threshold]
    if not above:
        return NEVER_ABOVE
    last = above[-1]
    return int(curve[last + 1][0]) if last + 1 < len(curve) else None


def recovered_text(records: Sequence[Record]) -> str:
    """``recovered_at`` over runs: median [min-max] (runs that recovered / runs that rose above
    the threshold), then how many never rose above it."""
    values = [recovered_at(r) for r in records]
    rose = [v for v in values if v != NEVER_ABOVE]
    never = len(values) - len(rose)
    if not rose:
        return f"never above ({never}/{len(values)})"
    stat = aggregate.Stat.of([v for v in rose if not isinstance(v, str)])
    head = "never" if stat.count == 0 else stat.spread_text()
    text = f"{head} ({stat.count}/{len(rose)} that rose above)"
    return text + (f"; never above {never}/{len(values)}" if never else "")


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _learned(records: Sequence[Record], name: str, agent: str, mode: str) -> aggregate.Stat:
    rs = aggregate.select(records, scenario=name, agent=agent, mode=mode)
    return aggregate.Stat.of([r["learned_all_at"] for r in rs])


FIG2_HEADER = (
    "preset",
    "levels",
    "normal",
    "graded",
    "graded / normal",
    "last stage at",
    "paper normal",
    "paper graded",
)


def fig2_rows(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    last_stage: Mapping[int, int],
    paper: Mapping[int, Mapping[str, str]],
) -> list[list[str]]:
    """``learned_all_at`` normal vs graded, both counted from step 0, per preset and level."""
    rows = []
    for agent in ML_AGENTS:
        for n, name in scenarios.items():
            normal = _learned(records, name, agent, "normal")
            graded = _learned(records, name, agent, "graded")
            if normal.runs == 0 and graded.runs == 0:
                continue
            ratio = (
                f"{graded.median / normal.median:.3g}" if normal.median and graded.median else "-"
            )
            p = paper.get(n, {})
            rows.append(
                [
                    label(agent).removeprefix("ML "),
                    str(n),
                    steps_text(normal),
                    steps_text(graded),
                    ratio,
                    f"{last_stage[n]:,}",
                    p.get("normal", "(figure only)"),
                    p.get("graded", "(figure only)"),
                ]
            )
    return rows


FIG3_HEADER = ("levels", "agent", "recovered_at", "tail pain", "mean pain")


def fig3_rows(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    floors: FloorResult,
) -> list[list[str]]:
    """Graded runs of every agent, then the floor (with its kind) and the hard bound."""
    rows = []
    for n, name in scenarios.items():
        for agent in dict.fromkeys((*ML_AGENTS, *rl_agents, *SCALE)):
            rs = aggregate.select(records, scenario=name, agent=agent, mode="graded")
            if not rs:
                continue
            s = aggregate.summarize(agent, rs)
            rows.append(
                [
                    str(n),
                    label(agent),
                    recovered_text(rs),
                    f"{s.tail_pain_mean:.4f} ± {s.tail_pain_sd:.4f}",
                    f"{s.mean_pain:.4f}",
                ]
            )
        value, kind = floor_of(floors, n)
        rows.append([str(n), f"floor: {kind}", "-", f"{value:.4f}", "-"])
        rows.append([str(n), "rate (hard bound: pain after any step)", "-",
                     f"{floors.rate[n]:.4f}", "-"])
    return rows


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


def tail_ratio(records: Sequence[Record], name: str, rl: str, ml: str) -> tuple[float, str]:
    """Geometric mean over paired seeds of RL's tail pain over ML's, and its text."""
    a = aggregate.select(records, scenario=name, agent=rl, mode="graded")
    b = aggregate.select(records, scenario=name, agent=ml, mode="graded")
    if not a or not b:
        return float("nan"), "-"
    tails = aggregate.tail_ratios(a, b)
    return aggregate.geometric_mean(tails), aggregate.ratio_text(tails)


FIG4_HEADER = (
    "levels",
    "RL agent",
    "RL / ML paper (tail)",
    "RL / ML extended (tail)",
    "RL / ML paper after ML learned all",
    "RL below ML before",
    "RL recovered",
    "largest ratio: cap / floor",
    "ceiling: cap / rate",
    "paper's ratio",
)


def fig4_rows(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    floors: FloorResult,
    paper_ratio: Callable[[int], str],
    cap: float = 1.0,
) -> list[list[str]]:
    """One row per (level, RL agent): its ratios to both ML presets, the bounds, the paper's."""
    rows = []
    for n, name in scenarios.items():
        ml = aggregate.select(records, scenario=name, agent=HEADLINE_ML, mode="graded")
        _, kind = floor_of(floors, n)
        for agent in rl_agents:
            rl = aggregate.select(records, scenario=name, agent=agent, mode="graded")
            if not rl or not ml:
                continue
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
            rec = [recovered_at(r) for r in rl]
            rose = [v for v in rec if v != NEVER_ABOVE]
            recovered = sum(v is not None for v in rose)
            rows.append(
                [
                    str(n),
                    label(agent),
                    tail_ratio(records, name, agent, ML_AGENTS[0])[1],
                    tail_ratio(records, name, agent, ML_AGENTS[1])[1],
                    after_text,
                    "-" if np.isnan(before) else f"{before:.0%}",
                    f"{recovered}/{len(rose)}" + (
                        f" (never above {len(rec) - len(rose)}/{len(rec)})"
                        if len(rose) < len(rec) else ""
                    ),
                    f"{largest_ratio_text(floors, n, cap)} ({kind.split(':')[0].split(' (')[0]})",
                    f"{cap / floors.rate[n]:.3g}",
                    paper_ratio(n),
                ]
            )
    return rows


def numbers(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    last_stage: Mapping[int, int],
    every: int,
    floors: FloorResult,
    surface: tuple[Sequence[Cell], SurfaceSpec],
    distracted: tuple[Sequence[Cell], SurfaceSpec] | None,
    paper_ratio: Callable[[int], str],
    tuning: Mapping[tuple[str, int], float] | None = None,
    experience: Sequence[Experience] = (),
) -> Numbers:
    """What the conclusions quote, taken from the same records as the tables; ``tuning``
    gives (agent, levels) -> the agent's defaults on the tuning seeds (:attr:`Numbers.tuning`,
    relabelled here); ``experience``: the experience curves, labelled
    (:func:`cogarch.paper.budget.experience_claims`)."""
    fig2: dict[tuple[str, int], tuple[float | None, float | None]] = {}
    tails: dict[tuple[str, int], float] = {}
    ratios: dict[tuple[str, str, int], float] = {}
    for n, name in scenarios.items():
        for agent in ML_AGENTS:
            preset = agent.split("@")[1]
            fig2[(preset, n)] = (
                _learned(records, name, agent, "normal").median,
                _learned(records, name, agent, "graded").median,
            )
            for rl in rl_agents:
                g, _ = tail_ratio(records, name, rl, agent)
                if np.isfinite(g):
                    ratios[(label(rl), label(agent), n)] = g
        for agent in dict.fromkeys((*ML_AGENTS, *rl_agents, *SCALE)):
            if rs := aggregate.select(records, scenario=name, agent=agent, mode="graded"):
                tails[(label(agent), n)] = float(np.mean([r["tail_pain"] for r in rs]))
    levels = tuple(scenarios)
    return Numbers(
        levels=levels,
        fig2=fig2,
        last_stage=last_stage,
        every=every,
        tails=tails,
        ratios=ratios,
        rl_agents=tuple(label(a) for a in rl_agents),
        paper_ratio={n: paper_ratio(n) for n in levels},
        floors=floors,
        surface=surface,
        distracted=distracted,
        tuning={(label(a), n): v for (a, n), v in (tuning or {}).items()},
        experience=tuple(experience),
    )


def sections(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    floors: FloorResult,
    surface: tuple[Sequence[Cell], SurfaceSpec],
    distracted: tuple[Sequence[Cell], SurfaceSpec] | None,
    last_stage: Mapping[int, int],
    every: int,
    paper_fig2: Mapping[int, Mapping[str, str]],
    paper_ratio: Callable[[int], str],
    surface_figure: str | None,
    more_conclusions: Sequence[str] = (),
    tuning: Mapping[tuple[str, int], float] | None = None,
    experience: Sequence[Experience] = (),
) -> list[str]:
    """The generated sections for the claims: conclusions first, then one table per claim
    (``tuning``, ``experience``: see :func:`numbers`)."""
    num = numbers(
        records, scenarios, rl_agents=rl_agents, last_stage=last_stage, every=every,
        floors=floors, surface=surface, distracted=distracted, paper_ratio=paper_ratio,
        tuning=tuning, experience=experience,
    )
    return [
        conclusions_section(num, more=more_conclusions),
        floor_section(records, floors=floors),
        fig2_section(records, scenarios, last_stage=last_stage, every=every, paper=paper_fig2),
        surface_section(surface, distracted=distracted, figure=surface_figure),
        fig3_section(records, scenarios, rl_agents=rl_agents, floors=floors),
        fig4_section(records, scenarios, rl_agents=rl_agents, floors=floors,
                     paper_ratio=paper_ratio),
    ]


def conclusions_section(num: Numbers, *, more: Sequence[str] = ()) -> str:
    """The conclusions the generator draws from the tables, then ``more`` (other sections')."""
    return (
        "### Conclusions (written by the generator from the tables below)\n\n"
        + "\n".join(f"- {s}" for s in (*conclusions(num), *more))
    )


def floor_section(records: Sequence[Record], *, floors: FloorResult) -> str:
    """The floor table: every agent's tail pain beside the floor, the rate and the ratios."""
    return (
        "### The floor: the best possible average pain, and the hard bound\n\n"
        "Tail pain (mean P_p over the last 25 % of steps), mean ± sd over seeds, graded worlds. "
        "*Floor*: on 2-4 levels the exact optimum of the true model (average-pain value "
        "iteration, bracketed between two bounded models to the gap shown); elsewhere the "
        "searched oracle, a policy that exists and so an upper bound on the optimum. *Searched "
        "oracle*: the oracle with `scarce` chosen from "
        f"{', '.join(f'{x:g}' for x in floors.setup.grid)} by its mean tail pain on seeds "
        f"{', '.join(map(str, floors.setup.search_seeds))} ({floors.setup.search_steps:,}-step "
        "normal runs), seeds the evaluation never uses. *rate*: pain after any step is at "
        "least the sum of the pains' rates, whatever the policy. *Largest ratio*: the pain cap "
        "over the floor; over the exact optimum it is the largest tail ratio a pair of agents "
        "can show in that world (up to the noise of a finite run's tail); over the searched "
        "oracle (an upper bound on the optimum) it is only a lower bound on that largest "
        "ratio, written ≥. *Ceiling*: cap / rate, the only upper bound on a tail ratio.\n\n"
        + table(FLOOR_HEADER, floor_rows(floors, records, ml_agents=ML_AGENTS))
    )


def fig2_section(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    last_stage: Mapping[int, int],
    every: int,
    paper: Mapping[int, Mapping[str, str]],
) -> str:
    """Fig. 2's table: when ML learned every dependency, normal and graded, beside the paper."""
    return (
        "### Fig. 2: iterations until ML learned every dependency, both from step 0\n\n"
        f"The built-in schedule: two levels at step 0, one more every {every} steps. Median "
        "[min-max] over the runs that learned, then (runs that learned / runs); graded / normal "
        "below 1 means graded learned everything sooner. *Last stage at*: no rule of the last "
        "level can be observed before it. `learned_all_at` is the first step (from 0) at which "
        "the agent's graph holds every rule's effect and consumption edge and an abstract pain "
        "for every consumed resource.\n\n"
        + table(FIG2_HEADER, fig2_rows(records, scenarios, last_stage=last_stage, paper=paper))
    )


def surface_section(
    surface: tuple[Sequence[Cell], SurfaceSpec],
    *,
    distracted: tuple[Sequence[Cell], SurfaceSpec] | None,
    figure: str | None,
) -> str:
    """Fig. 2 as a surface: one table per ML preset, with and without distractors."""
    cells, spec = surface
    blocks = [
        f"ML {preset}:\n\n" + table(surface_header(spec), surface_rows(cells, spec, preset))
        for preset in spec.presets
    ]
    if distracted is not None:
        dc, dspec = distracted
        for preset in dspec.presets:
            blocks.append(
                f"ML {preset}, with {dspec.distractor_ratio:g} distractor sensor and motor per "
                "level (pairs that do nothing, spread over the stages):\n\n"
                + table(surface_header(dspec), surface_rows(dc, dspec, preset))
            )
    picture = "" if figure is None else f"\n\n![fig2 surface](figures/{figure})"
    return (
        "### Fig. 2 as a surface: graded / normal over levels x stage interval\n\n"
        f"Seeds {seeds_text(spec.seeds)}, paired: seed i runs the normal and every graded "
        f"world; each run stops when ML has learned everything, or at {spec.cap:,} steps (then "
        "it counts at the cap, and the cell says how many learned). Each cell: the ratio of the "
        "graded median `learned_all_at` to the normal median, both from step 0 (below 1: "
        "graded is faster); in brackets the graded median, the seeds on which graded learned "
        "sooner than normal on the same seed out of the untied pairs, and the two-sided exact "
        f"sign test's p on those pairs. A cell with p >= {ALPHA:g} is *undecided*: the seeds do "
        "not tell graded from normal there, and the conclusions count only decided cells. "
        "Normal worlds do not depend on the interval.\n\n"
        + "\n\n".join(blocks)
        + picture
    )


def fig3_section(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    floors: FloorResult,
) -> str:
    """Fig. 3's table: how each agent's pain recovers and its tail, beside the floors."""
    return (
        "### Fig. 3: moving average of P_p, graded worlds\n\n"
        "`recovered_at`: the first sampled step (the curve is sampled every 100 steps) from "
        "which the moving average (window 200) stays below the threshold to the end, counted "
        "only once it has been at or above the threshold; median [min-max] (runs that "
        "recovered / runs that rose above the threshold), then the runs whose average never "
        "reached the threshold (nothing to recover from). It replaces `converged_at` here "
        "(reference section 6: the first step after which the average stays below the "
        "threshold, still in every record and sweep summary), which is 0 for any run whose "
        "pain starts below the threshold and stays there, and so cannot tell such a run from "
        "one that recovers. Tail pain: "
        "mean P_p over the last 25 % of steps, mean ± sd over seeds. The floor rows say which "
        "floor and what kind; the rate row is the hard bound.\n\n"
        + table(FIG3_HEADER, fig3_rows(records, scenarios, rl_agents=rl_agents, floors=floors))
    )


def fig4_section(
    records: Sequence[Record],
    scenarios: Mapping[int, str],
    *,
    rl_agents: Sequence[str],
    floors: FloorResult,
    paper_ratio: Callable[[int], str],
) -> str:
    """Fig. 4's table: each RL agent's pain over ML's, beside the paper's ratio."""
    return (
        "### Fig. 4: RL / ML ratio of P_p, graded worlds, one row per RL agent\n\n"
        "Tail ratios: the RL agent's tail pain over ML's on the same seed, geometric mean "
        "[min-max] over seeds, against each ML preset. After ML learned all: the ratio of the "
        "two moving averages at every sampled step from ML's (paper preset) `learned_all_at` on "
        "(the paper's convergence point, 'having learned all dependencies'), pooled over seeds, "
        "median [5th-95th percentile] (seeds where ML learned all / seeds). RL below ML before: "
        "share of the sampled steps before that point where the RL agent's moving average was "
        "the lower. RL recovered: runs with a `recovered_at` / runs that rose above the "
        "threshold (as in the Fig. 3 table). Largest ratio: the pain cap over the floor of the "
        "floor table (its kind in brackets); over the searched oracle a lower bound (≥) on the "
        "largest ratio a pair of agents can show. Ceiling: the pain cap over the rate, the "
        "only upper bound.\n\n"
        + table(
            FIG4_HEADER,
            fig4_rows(records, scenarios, rl_agents=rl_agents, floors=floors,
                      paper_ratio=paper_ratio),
        )
    )
