"""The generated conclusions quote the numbers they are given, and follow their direction."""

from __future__ import annotations

import numpy as np

from cogarch.paper.optimum import exact_floor
from cogarch.paper.conclusions import Numbers, conclusions
from cogarch.paper.floors import SEARCHED, FloorResult, FloorSetup, Label
from cogarch.paper.surface import Cell, SurfaceSpec
from cogarch.scenario.builtin import chain_scenario


def _floors() -> FloorResult:
    setup = FloorSetup(exact_levels=(2,), levels=(6, 18), seeds=2)
    runs = {
        Label(6, SEARCHED): [{"tail_pain": 0.04}, {"tail_pain": 0.042}],
        Label(18, SEARCHED): [{"tail_pain": 0.05}, {"tail_pain": 0.05}],
        Label(2, SEARCHED): [{"tail_pain": 0.0284}],
        Label(2, "ML paper"): [{"tail_pain": 0.059}],
    }
    return FloorResult(setup, {2: exact_floor(chain_scenario(2), max_used=6)},
                       {2: 0.7, 6: 0.7, 18: 0.6}, {}, runs, {2: 0.02, 6: 0.02, 18: 0.02})


def _numbers(graded_18: float) -> Numbers:
    spec = SurfaceSpec(levels=(6, 18), intervals=(25, 500), presets=("paper", "extended"),
                       seeds=(1, 2))
    # Paired seeds: graded faster on all 20 where its median is lower, slower on all 20 where
    # it is higher, except the (6, 500) cell, an undecided 9 : 11.
    cells = [Cell(n, e, p, 100.0 * n, g, 2, 2, 2, 1_000,
                  *((9, 11) if (n, e) == (6, 500) else (20, 0) if g < 100 * n else (0, 20)))
             for n in (6, 18)
             for e, g in ((25, 90.0 * n if n == 18 else 700.0), (500, 5_000.0))
             for p in ("paper", "extended")]
    return Numbers(
        levels=(6, 18),
        fig2={("paper", 6): (107.0, 2_067.0), ("paper", 18): (4_105.0, graded_18),
              ("extended", 6): (107.0, 2_061.0), ("extended", 18): (4_100.0, 8_791.0)},
        last_stage={6: 2_000, 18: 8_000},
        every=500,
        tails={("ML paper", 6): 0.1201, ("ML extended", 6): 0.0555,
               ("ML paper", 18): 0.125, ("ML extended", 18): 0.0592},
        ratios={("RL", "ML paper", 6): 7.3, ("RL", "ML paper", 18): 8.0,
                ("RL", "ML extended", 6): 15.6, ("RL", "ML extended", 18): 16.9},
        rl_agents=("RL",),
        paper_ratio={6: "10-250", 18: "100-1000"},
        floors=_floors(),
        surface=(cells, spec),
    )


def test_every_sentence_quotes_its_numbers():
    text = conclusions(_numbers(8_695.0))
    assert "later than normal ML" in text[0]
    assert "8,695 against 4,105 at 18" in text[0] and "step 2,000 and 8,000" in text[0]
    assert "4,105 steps (paper) and 4,100 (extended)" in text[1]
    assert ("graded wins in 1 of the 3 decided cells: 18 levels with a stage every 25 steps; "
            "it is slower in 2; 1 of the 4 cells undecided") in text[2]
    assert "2 paired seeds" in text[2]
    assert text[2].count("paired sign test") == 1  # the test is named once, not per preset
    assert f"{_floors().exact[2].gain:.4f}" in text[3] and "ML paper 0.0590" in text[3]
    assert "0.1201 (paper preset) and 0.0555 (extended), against 0.0410" in text[4]
    assert "RL / ML tail ratio (paper preset): 7.3 at 6 levels and 8 at 18" in text[6]
    assert "against ML extended 15.6 and 16.9" in text[6]
    assert "can exceed 50 (cap / rate, the only ceiling)" in text[7]
    # Cap over the searched oracle is a lower bound on the largest ratio, not a ceiling.
    assert (f"the largest ratio a pair of agents can show is at least {1 / 0.041:.3g} at 6 levels"
            f" and {1 / 0.05:.3g} at 18 levels") in text[7]
    assert "a lower bound, not a ceiling" in text[7]


def test_the_direction_follows_the_numbers():
    assert "later (at 6 levels) or no later (at 18) than" in conclusions(_numbers(3_000.0))[0]
    assert np.isfinite(_floors().exact[2].gain)


def _with_rl(tails: dict, ratios: dict, tuning: dict | None = None) -> Numbers:
    from dataclasses import replace

    base = _numbers(8_695.0)
    return replace(base, rl_agents=("A", "B"), tails={**base.tails, **tails},
                   ratios={**base.ratios, **ratios},
                   tuning=tails if tuning is None else tuning)


def test_the_best_rl_agent_is_the_lowest_tail_at_each_size_and_the_verdict_follows():
    from cogarch.paper.conclusions import best_rl_sentence

    num = _with_rl(
        {("A", 6): 0.3, ("B", 6): 0.5, ("A", 18): 0.9, ("B", 18): 0.6},
        {("A", "ML paper", 6): 2.5, ("B", "ML paper", 6): 4.2,
         ("A", "ML paper", 18): 7.2, ("B", "ML paper", 18): 4.8},
    )
    text = best_rl_sentence(num)
    assert "A at 6 levels (tail pain 0.3000; 2.5 x ML paper)" in text
    assert "B at 18 levels (tail pain 0.6000; 4.8 x ML paper)" in text
    assert f"cap over ML paper's tail pain ({1 / 0.1201:.3g} at 6 levels, 8 at 18 levels)" in text
    assert "stays below the best RL agent's at every size" in text
    assert "ratio grows with the size (2.5 at 6 levels, 4.8 at 18)" in text
    assert text in conclusions(num)

    beaten = best_rl_sentence(_with_rl(
        {("A", 6): 0.1, ("A", 18): 0.9, ("random", 6): 0.55},
        {("A", "ML paper", 6): 0.83, ("A", "ML paper", 18): 0.7},
    ))
    assert "does not survive against it: at 6, 18 levels" in beaten
    assert "A at 6 levels (tail pain 0.1000, random 0.5500; 0.83 x ML paper)" in beaten
    assert "does not grow" in beaten
    assert best_rl_sentence(_numbers(8_695.0)) == ""  # no RL tails: no sentence


def test_the_best_rl_agent_is_chosen_on_the_tuning_seeds_not_the_evaluation_seeds():
    from cogarch.paper.conclusions import best_rl_sentence

    tails = {("A", 6): 0.3, ("B", 6): 0.5, ("A", 18): 0.9, ("B", 18): 0.6}
    ratios = {("A", "ML paper", 6): 2.5, ("B", "ML paper", 6): 4.2,
              ("A", "ML paper", 18): 7.2, ("B", "ML paper", 18): 4.8}
    # B is best on the tuning seeds at 6 levels though A's evaluation tail is lower; A at 18.
    text = best_rl_sentence(_with_rl(tails, ratios, {("A", 6): 0.4, ("B", 6): 0.2,
                                                     ("A", 18): 0.1, ("B", 18): 0.7}))
    assert "B at 6 levels (tail pain 0.5000; 4.2 x ML paper)" in text
    assert "A at 18 levels (tail pain 0.9000; 7.2 x ML paper)" in text
    assert "by mean tail pain on the tuning seeds" in text
    # Without any tuning-seed value nobody can be chosen.
    assert best_rl_sentence(_with_rl(tails, ratios, {})) == ""


def test_one_level_says_each_thing_once():
    from dataclasses import replace

    base = _numbers(8_695.0)
    cells, spec = base.surface
    one = replace(
        base, levels=(6,),
        surface=([c for c in cells if c.levels == 6], replace(spec, levels=(6,))),
        floors=replace(base.floors, setup=replace(base.floors.setup, levels=(6,))),
    )
    text = conclusions(one)
    assert len(text) == len(set(text))  # no bullet twice
    joined = " ".join(text)
    assert "at 6 levels, 2,067 against 107 at 6" not in joined
    assert "2,067 against 107 steps at 6 levels;" in text[0]
    assert "step 2,000 and 2,000" not in joined and "only at step 2,000." in text[0]
    assert "10-250 and 10-250" not in joined and "(the paper: 10-250)" in joined
    assert "7.3 at 6 levels (the paper: 10-250); against ML extended 15.6." in joined
    assert "at least 24.4 at 6 levels (cap over" in joined and "and 24.4" not in joined


def test_the_presets_pace_follows_the_numbers():
    from dataclasses import replace

    base = _numbers(8_695.0)
    fig2 = {**base.fig2, ("extended", 18): (9_000.0, 9_500.0)}
    assert conclusions(replace(base, fig2=fig2))[1].startswith(
        "The presets learn at different paces: normal ML needs 4,105 steps (paper) and 9,000")
    assert conclusions(base)[1].startswith("The presets learn at the same pace")


def test_each_rl_agent_is_set_against_random_at_every_size():
    from cogarch.paper.conclusions import against_random_sentences

    num = _with_rl(
        {("A", 6): 0.37, ("B", 6): 0.5, ("A", 18): 0.801, ("random", 6): 0.5,
         ("random", 18): 0.8},
        {("A", "ML paper", 6): 3.0, ("A", "ML paper", 18): 6.4},
    )
    text = against_random_sentences(num)
    assert text == [
        "A against the random agent (mean tail pain, graded): 26 % below at 6 levels, the same "
        "(within 0.5 %) at 18 levels.",
        "B against the random agent (mean tail pain, graded): the same (within 0.5 %) at 6 "
        "levels.",
    ]
    assert set(text) <= set(conclusions(num))
    assert against_random_sentences(_numbers(8_695.0)) == []  # no random run: nothing to say
    from dataclasses import replace

    assert against_random_sentences(replace(num, rl_agents=("random",))) == []


def _experience() -> list:
    from cogarch.paper.budget import Experience

    return [
        Experience(6, "Dyna-Q", 20_000, {1: 0.0538, 4: 0.05, 16: 0.049, 64: 0.048},
                   {"ML paper": 0.1085, "ML extended": 0.041}, ()),
        Experience(10, "Dyna-Q", 30_000, {1: 0.41, 4: 0.2, 16: 0.1, 64: 0.09},
                   {"ML paper": 0.11, "ML extended": 0.056}, ("Dyna-Q",)),
    ]


def test_the_claim_is_stated_both_ways_at_equal_experience_and_as_experience_needed():
    from dataclasses import replace

    from cogarch.paper.conclusions import both_ways_sentences

    base = _numbers(8_695.0)
    num = replace(base, experience=_experience())
    paper, extended = both_ways_sentences(num)
    assert paper == (
        "The paper's claim against ML paper both ways (the best tuned RL agent of each size, "
        "evaluation seeds, graded): at equal experience (the chain's steps) ML paper's tail "
        "pain is below the best tuned RL agent's at 10 levels and at or above it at 6 (Dyna-Q "
        "0.0538 against 0.1085 at 6 levels; Dyna-Q 0.4100 against 0.1100 at 10 levels); as "
        "the experience it needs to reach ML paper's tail pain, Dyna-Q needs no more than the "
        "chain's steps at 6 levels; Dyna-Q reaches it after 16x (480,000 steps) at 10 levels; "
        "provisional where a budget curve still improves: Dyna-Q at 10 levels.")
    assert "does not reach it within 64x (1,280,000 steps) at 6 levels" in extended
    assert "reaches it after 64x (1,920,000 steps) at 10 levels" not in extended
    assert "does not reach it within 64x (1,920,000 steps) at 10 levels" in extended
    text = conclusions(num)
    assert text[-3:-1] == [paper, extended] and text[-1] == conclusions(base)[-1]
    assert text[:-3] == conclusions(base)[:-1]  # the other sentences are as they were
    # Every curve flat, or none drawn: the verdict says which.
    flat = [replace(e, improving=()) for e in _experience()]
    assert both_ways_sentences(replace(base, experience=flat))[0].endswith(
        "; the budget curves of both have flattened at every size.")
    unknown = [replace(e, improving=None) for e in _experience()]
    assert "provisional: no budget curve says" in both_ways_sentences(
        replace(base, experience=unknown))[1]
    assert both_ways_sentences(base) == []


def test_experience_claims_read_the_experience_table_and_the_budget_curves():
    from cogarch.paper import budget as bc

    def point(k, v):
        return bc.Point(k, k, v, {})

    tails = {("dyna", 6): {1: 0.3, 4: 0.2}, ("ml@paper", 6): {1: 0.1, 4: 0.1},
             ("ml@extended", 6): {1: 0.05, 4: 0.05}}
    curves = {("dyna", 6): [point(8, 0.5), point(16, 0.4)],  # 20 % gain: still improving
              ("ml@paper", 6): [point(8, 0.1), point(16, 0.099)],  # flattened
              ("ml@extended", 6): [point(8, 0.06)]}  # one budget: nothing to judge
    names = {"dyna": "Dyna-Q", "ml@paper": "ML paper", "ml@extended": "ML extended"}
    (e,) = bc.experience_claims(tails, base={6: 20_000}, ml_agents=("ml@paper", "ml@extended"),
                                curves=curves, label=names.get)
    assert (e.levels, e.rl, e.base, dict(e.tails)) == (6, "Dyna-Q", 20_000, {1: 0.3, 4: 0.2})
    assert dict(e.ml) == {"ML paper": 0.1, "ML extended": 0.05}
    assert e.improving == ("Dyna-Q", "ML extended")
    (bare,) = bc.experience_claims(tails, base={6: 20_000},
                                   ml_agents=("ml@paper", "ml@extended"))
    assert bare.improving is None
