"""The reproduction's conclusions, written from its numbers: every sentence quotes them.

:func:`conclusions` takes the numbers the generated tables show (medians, tails, ratios, the
floors and the Fig. 2 surface) and returns the sentences, so a rerun that changes a number
changes the sentence that quotes it, and a sentence can only say what its numbers say.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from cogarch.paper.budget import Experience, steps_to_reach
from cogarch.paper.floors import SEARCHED, FloorResult, floor_of
from cogarch.paper.surface import Cell, SurfaceSpec, where_graded_wins

#: (preset, levels) -> (normal median learned_all_at, graded median), None where none learned.
Fig2 = Mapping[tuple[str, int], tuple[float | None, float | None]]


@dataclass(frozen=True)
class Numbers:
    """What the conclusions quote, as the generated tables show it."""

    levels: tuple[int, ...]
    fig2: Fig2
    last_stage: Mapping[int, int]
    every: int
    tails: Mapping[tuple[str, int], float]  # (table label, levels) -> mean tail pain, graded
    ratios: Mapping[tuple[str, str, int], float]  # (RL label, ML label, levels) -> tail ratio
    rl_agents: Sequence[str]  # table labels, e.g. "TD-FALCON (RL)"
    paper_ratio: Mapping[int, str]
    floors: FloorResult
    surface: tuple[Sequence[Cell], SurfaceSpec]
    distracted: tuple[Sequence[Cell], SurfaceSpec] | None = None
    cap: float = 1.0
    #: (RL label, levels) -> the agent's mean tail pain at its defaults on the tuning seeds
    #: (a contest study's defaults trial): what the best RL agent is chosen by.
    tuning: Mapping[tuple[str, int], float] = field(default_factory=dict)
    #: The experience curves, one per size (:func:`cogarch.paper.budget.experience_claims`):
    #: what the claim both ways quotes (none: no such sentence).
    experience: Sequence[Experience] = ()


def _n(x: float | None) -> str:
    return "never" if x is None else f"{x:,.0f}"


def conclusions(num: Numbers) -> list[str]:
    """The sentences, in the order the tables appear: Fig. 2, the surface, the floors, the
    RL / ML ratios, each RL agent against random, the best RL agent, the claim both ways (with
    experience curves), the bound."""
    out = [*fig2_sentences(num), *surface_sentences(num), *floor_sentences(num),
           *ratio_sentences(num), *against_random_sentences(num)]
    best = best_rl_sentence(num)
    if best:
        out.append(best)
    out += both_ways_sentences(num)
    out.append(bound_sentence(num))
    return out


def fig2_sentences(num: Numbers) -> list[str]:
    """Fig. 2 at the built-in schedule: graded against normal ML, and the presets' pace."""
    lo, hi = num.levels[0], num.levels[-1]
    n_lo, g_lo = num.fig2[("paper", lo)]
    n_hi, g_hi = num.fig2[("paper", hi)]
    later = [n for n in num.levels if _later(num.fig2[("paper", n)])]
    others = [n for n in num.levels if n not in later]
    direction = (
        "later than" if not others
        else "no later than" if not later
        else f"later (at {', '.join(map(str, later))} levels) or no later (at "
        f"{', '.join(map(str, others))}) than"
    )
    at_hi = "" if hi == lo else f", {_n(g_hi)} against {_n(n_hi)} at {hi}"
    last = (
        f"step {num.last_stage[lo]:,}" if hi == lo
        else f"step {num.last_stage[lo]:,} and {num.last_stage[hi]:,}"
    )
    ne_hi = num.fig2[("extended", hi)][0]
    pace = (
        "The presets learn at the same pace: " if _close(n_hi, ne_hi)
        else "The presets learn at different paces: "
    )
    return [
        f"Fig. 2 at the built-in schedule (a new level every {num.every} steps): graded ML "
        f"(paper preset) learns everything {direction} normal ML, counted from step 0: "
        f"{_n(g_lo)} against {_n(n_lo)} steps at {lo} levels{at_hi}; the last level appears "
        f"only at {last}.",
        f"{pace}normal ML needs {_n(n_hi)} steps (paper) and {_n(ne_hi)} (extended) at {hi} "
        "levels.",
    ]


def surface_sentences(num: Numbers) -> list[str]:
    """Where graded ML wins over the surface, and with distractors if they were run."""
    cells, spec = num.surface
    out = [
        f"Over the surface (levels x stage interval, {len(spec.seeds)} paired seeds, paper "
        "preset), "
        + where_graded_wins(cells, spec, "paper")
        + "; with the extended preset, "
        + where_graded_wins(cells, spec, "extended", explain=False)
        + "."
    ]
    if num.distracted is not None:
        dc, dspec = num.distracted
        out.append(
            f"With {dspec.distractor_ratio:g} distractor sensor and motor per real level "
            "(pairs that do nothing), paper preset: "
            + where_graded_wins(dc, dspec, "paper", explain=False)
            + "."
        )
    return out


def floor_sentences(num: Numbers) -> list[str]:
    """The exact optimum where it was computed, and ML's tails against the searched floor."""
    fr, out = num.floors, []
    if fr.exact:
        n = max(fr.exact)
        f = fr.exact[n]
        parts = [
            f"{label} {t[0]:.4f}"
            for label, agent in (
                ("the searched oracle", SEARCHED),
                ("the default oracle", "oracle"),
                ("ML extended", "ML extended"),
                ("ML paper", "ML paper"),
            )
            if (t := fr.tail(n, agent)) is not None
        ]
        out.append(
            f"On the {n}-level chain the optimal policy's average pain is {f.gain:.4f} (value "
            f"iteration on the true model, exact within {max(f.gap, 1e-12):.0e}); "
            + ", ".join(parts)
            + "."
        )
    for n in dict.fromkeys((num.levels[0], num.levels[-1])):
        floor, _ = floor_of(fr, n)
        p, e = num.tails.get(("ML paper", n)), num.tails.get(("ML extended", n))
        if p is None or e is None:
            continue
        out.append(
            f"At {n} levels ML's tail pain is {p:.4f} (paper preset) and {e:.4f} (extended), "
            f"against {floor:.4f} for the searched oracle (scarce {fr.chosen[n]:g}), the best "
            "policy found; the floor is no lower than "
            f"{fr.rate[n]:.4f}, the pain's growth per step."
        )
    return out


def ratio_sentences(num: Numbers) -> list[str]:
    """Each RL agent's tail ratio to both ML presets at the smallest and largest size."""
    out = []
    sizes = tuple(dict.fromkeys((num.levels[0], num.levels[-1])))
    for rl in num.rl_agents:
        r = [num.ratios.get((rl, "ML paper", n)) for n in sizes]
        x = [num.ratios.get((rl, "ML extended", n)) for n in sizes]
        if None in r or None in x:
            continue
        ours = " and ".join(
            f"{v:.3g} at {n} levels" if i == 0 else f"{v:.3g} at {n}"
            for i, (v, n) in enumerate(zip(r, sizes, strict=True))
        )
        theirs = " and ".join(num.paper_ratio.get(n, "-") for n in sizes)
        out.append(
            f"{rl} / ML tail ratio (paper preset): {ours} (the paper: {theirs}); against ML "
            "extended " + " and ".join(f"{v:.3g}" for v in x) + "."
        )
    return out


def both_ways_sentences(num: Numbers) -> list[str]:
    """The paper's claim both ways, per ML preset, from the experience curves: at equal
    experience (the chain's steps), and as the experience the best tuned RL agent needs to
    reach the preset's tail pain (if it does within the multiples run); provisional at a size
    where the RL agent's or the preset's budget curve has not flattened."""
    out = []
    for ml in ("ML paper", "ML extended"):
        rows = [e for e in sorted(num.experience, key=lambda e: e.levels)
                if math.isfinite(e.ml.get(ml, math.nan))
                and math.isfinite(e.tails.get(1, math.nan))]
        if not rows:
            continue
        below = [str(e.levels) for e in rows if e.ml[ml] < e.tails[1]]
        rest = [str(e.levels) for e in rows if e.ml[ml] >= e.tails[1]]
        equal = (f"{ml}'s tail pain is below the best tuned RL agent's at "
                 + (f"{', '.join(below)} levels" if below else "no size")
                 + (f" and at or above it at {', '.join(rest)}" if below and rest else "")
                 + " (" + "; ".join(f"{e.rl} {e.tails[1]:.4f} against {e.ml[ml]:.4f} at "
                                    f"{e.levels} levels" for e in rows) + ")")
        out.append(
            f"The paper's claim against {ml} both ways (the best tuned RL agent of each size, "
            f"evaluation seeds, graded): at equal experience (the chain's steps) {equal}; as "
            f"the experience it needs to reach {ml}'s tail pain, "
            + "; ".join(_needed(e, ml) for e in rows) + _provisional(rows, ml) + "."
        )
    return out


def _needed(e: Experience, ml: str) -> str:
    """How much experience ``e``'s RL agent needs to reach ``ml``'s tail pain at 1x."""
    steps = steps_to_reach(e.tails, e.ml[ml], base=e.base)
    if steps is None:
        top = max(m for m, t in e.tails.items() if math.isfinite(t))
        return (f"{e.rl} does not reach it within {top}x ({top * e.base:,} steps) at "
                f"{e.levels} levels")
    if steps == e.base:
        return f"{e.rl} needs no more than the chain's steps at {e.levels} levels"
    return f"{e.rl} reaches it after {steps // e.base}x ({steps:,} steps) at {e.levels} levels"


def _provisional(rows: Sequence[Experience], ml: str) -> str:
    """Where the verdict is provisional: a budget curve (the RL agent's or ``ml``'s) not
    flattened, or no budget curves to judge by."""
    if any(e.improving is None for e in rows):
        return "; provisional: no budget curve says whether more search would change it"
    still = [f"{' and '.join(who)} at {e.levels} levels" for e in rows
             if (who := [x for x in (e.rl, ml) if x in (e.improving or ())])]
    if not still:
        return "; the budget curves of both have flattened at every size"
    return f"; provisional where a budget curve still improves: {', '.join(still)}"


def _vs(tail: float, random: float) -> str:
    """``tail`` against ``random``'s as a share: ``12 % below``, ``3 % above``, ``the same``."""
    share = (tail - random) / random
    if abs(share) < 0.005:
        return "the same (within 0.5 %)"
    return f"{abs(share):.0%} {'below' if share < 0 else 'above'}".replace("%", " %")


def against_random_sentences(num: Numbers) -> list[str]:
    """One sentence per RL agent: its mean tail pain against the random agent's at every size
    run (the README's summary of the RL side links here, so it is never written by hand)."""
    out = []
    for rl in num.rl_agents:
        if rl == "random":  # set against random as an RL agent: nothing to compare
            continue
        parts = [
            f"{_vs(num.tails[(rl, n)], num.tails[('random', n)])} at {n} levels"
            for n in num.levels
            if (rl, n) in num.tails and num.tails.get(("random", n))
        ]
        if parts:
            out.append(
                f"{rl} against the random agent (mean tail pain, graded): " + ", ".join(parts)
                + "."
            )
    return out


def bound_sentence(num: Numbers) -> str:
    """What bounds a tail ratio: cap / rate is the only ceiling; cap over the searched oracle,
    itself an upper bound on the optimum, is a lower bound on the largest ratio a pair can show
    (cap over the exact optimum is that largest ratio)."""
    fr = num.floors
    lo, hi = num.levels[0], num.levels[-1]
    text = (
        f"Pain after a step is at least the sum of the rates ({fr.rate[lo]:.2g}), so no tail "
        f"ratio can exceed {num.cap / fr.rate[lo]:.3g} (cap / rate, the only ceiling)"
    )
    searched = [n for n in dict.fromkeys((lo, hi)) if n not in fr.exact]
    exact = [n for n in dict.fromkeys((lo, hi)) if n in fr.exact]
    if searched:
        text += (
            "; the searched oracle is an upper bound on the optimum, so the largest ratio a "
            "pair of agents can show is at least "
            + " and ".join(
                f"{num.cap / floor_of(fr, n)[0]:.3g} at {n} levels" for n in searched
            )
            + " (cap over the searched oracle), a lower bound, not a ceiling"
        )
    if exact:
        text += (
            "; with the exact optimum as the floor it is "
            + " and ".join(f"{num.cap / fr.exact[n].gain:.3g} at {n} levels" for n in exact)
        )
    return text + "."


def best_rl_sentence(num: Numbers, ml: str = "ML paper") -> str:
    """The paper's claim against the best RL agent we ran at each size: does ML's tail pain
    stay below it, does the gap grow with the number of levels, and how close is that agent to
    random and to the largest ratio the pain cap allows?

    The best agent is the one of lowest mean tail pain on the **tuning seeds**
    (:attr:`Numbers.tuning`); its evaluation-seed tail and ratio only report. A size where no
    agent was run on the tuning seeds has no best agent (no sentence without any)."""
    best: dict[int, tuple[str, float, float]] = {}
    for n in num.levels:
        got = [(num.tuning[(rl, n)], rl) for rl in num.rl_agents
               if (rl, n) in num.tuning and (rl, n) in num.tails and (rl, ml, n) in num.ratios]
        if got:
            _, rl = min(got)
            best[n] = (rl, num.tails[(rl, n)], num.ratios[(rl, ml, n)])
    if not best:
        return ""

    def at(n: int) -> str:
        rl, t, r = best[n]
        rand = num.tails.get(("random", n))
        vs = "" if rand is None else f", random {rand:.4f}"
        return f"{rl} at {n} levels (tail pain {t:.4f}{vs}; {r:.3g} x {ml})"

    behind = [n for n, (_, _, r) in best.items() if r <= 1.0]
    if behind:
        verdict = (
            "the paper's claim does not survive against it: at "
            f"{', '.join(map(str, behind))} levels the best RL agent's tail pain is at or below "
            f"{ml}'s"
        )
    else:
        verdict = (
            f"so {ml}'s tail pain stays below the best RL agent's at every size run, and the "
            "first half of the paper's claim survives"
        )
    sizes = sorted(best)
    lo, hi = sizes[0], sizes[-1]
    if len(sizes) > 1:
        first, last = best[lo][2], best[hi][2]
        trend = "grows" if last > first else "does not grow"
        verdict += (
            f"; the best RL / ML ratio {trend} with the size ({first:.3g} at {lo} levels, "
            f"{last:.3g} at {hi}), where the paper's grows from "
            f"{num.paper_ratio.get(lo, '-')} to {num.paper_ratio.get(hi, '-')}"
        )
        ceiling = [(n, num.cap / num.tails[(ml, n)]) for n in (lo, hi) if (ml, n) in num.tails]
        if ceiling:
            verdict += (
                f"; no agent can show more than the pain cap over {ml}'s tail pain ("
                + ", ".join(f"{c:.3g} at {n} levels" for n, c in ceiling)
                + "), so a ratio near it means an RL agent near the cap"
            )
    return (
        f"The best RL agent at its defaults of the {len(num.rl_agents)} we ran, by mean tail "
        "pain on the tuning seeds at each size (evaluation seeds below): "
        + "; ".join(at(n) for n in sizes)
        + f"; {verdict}."
    )


def _close(a: float | None, b: float | None, within: float = 0.1) -> bool:
    """Both measured and within ``within`` (relative) of each other."""
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= within * max(abs(a), abs(b), 1.0)


def _later(pair: tuple[float | None, float | None]) -> bool:
    normal, graded = pair
    if graded is None:
        return normal is not None
    return normal is not None and graded > normal
