"""Every generated column of the reproduction's claim tables, on hand-made records."""

from __future__ import annotations

import pytest

from cogarch.paper.claims import (
    FIG4_HEADER,
    fig2_rows,
    fig3_rows,
    fig4_rows,
    numbers,
)
from cogarch.paper.floors import SEARCHED, FloorResult, FloorSetup, Label
from cogarch.paper.surface import SurfaceSpec

NAME = "paper-6"


def rec(agent, mode, seed, *, tail, learned=None, conv=0, curve=None):
    return {
        "scenario": NAME, "agent": agent, "mode": mode, "seed_index": seed, "seed": seed,
        "tail_pain": tail, "mean_pain": tail, "learned_all_at": learned, "converged_at": conv,
        "steps": 400, "threshold": 0.2,
        "pain_moving_average": curve or [[100, tail], [200, tail], [300, tail], [400, tail]],
    }


def records():
    rs = []
    for s in (0, 1):
        rs.append(rec("ml@paper", "normal", s, tail=0.1, learned=100 + 100 * s))
        rs.append(rec("ml@paper", "graded", s, tail=0.1, learned=250,
                      curve=[[100, 0.5], [200, 0.2], [300, 0.1], [400, 0.1]]))
        rs.append(rec("ml@extended", "normal", s, tail=0.05, learned=150))
        rs.append(rec("ml@extended", "graded", s, tail=0.05, learned=260))
        rs.append(rec("falcon", "graded", s, tail=0.8 if s == 0 else 0.2, conv=None,
                      curve=[[100, 0.4], [200, 0.4], [300, 0.8], [400, 0.8]]))
        rs.append(rec("oracle", "graded", s, tail=0.05))
    return rs


def floors(searched=0.04):
    setup = FloorSetup(exact_levels=(), levels=(6,), seeds=2)
    runs = {Label(6, SEARCHED): [{"tail_pain": searched}, {"tail_pain": searched}]}
    return FloorResult(setup, {}, {6: 0.7}, {}, runs, {6: 0.02})


def test_fig2_columns_count_both_modes_from_step_0():
    rows = fig2_rows(records(), {6: NAME}, last_stage={6: 2_000},
                     paper={6: {"normal": "over 11,000", "graded": "about 3,850"}})
    paper, extended = rows
    assert paper == ["paper", "6", "150 [100-200] (2/2)", "250 [250-250] (2/2)", "1.67", "2,000",
                     "over 11,000", "about 3,850"]
    assert extended[:5] == ["extended", "6", "150 [150-150] (2/2)", "260 [260-260] (2/2)", "1.73"]


def test_fig3_shows_the_floor_with_its_kind_and_the_rate():
    rows = fig3_rows(records(), {6: NAME}, rl_agents=("falcon",), floors=floors())
    by_agent = {r[1]: r for r in rows}
    assert by_agent["ML paper"][3] == "0.1000 ± 0.0000"
    # recovered_at: TD-FALCON rose above the threshold and stayed; ML paper's average was at or
    # above it up to step 200 and below from 300 on; ML extended never reached it.
    assert by_agent["TD-FALCON"][2] == "never (0/2 that rose above)"
    assert by_agent["ML paper"][2] == "300 [300-300] (2/2 that rose above)"
    assert by_agent["ML extended"][2] == "never above (2/2)"
    floor = next(r for r in rows if r[1].startswith("floor: searched oracle (scarce 0.7)"))
    assert floor[3] == "0.0400"
    assert next(r for r in rows if r[1].startswith("rate"))[3] == "0.0200"


def test_fig4_columns():
    (row,) = fig4_rows(records(), {6: NAME}, rl_agents=("falcon",), floors=floors(),
                       paper_ratio=lambda n: "10-250")
    col = dict(zip(FIG4_HEADER, row, strict=True))
    assert col["RL / ML paper (tail)"] == "4 [2-8]"  # sqrt(8 * 2): geometric mean of 8 and 2
    assert col["RL / ML extended (tail)"] == "8 [4-16]"
    # From ML's learned_all_at (250) on: the points at 300 and 400 of both seeds, 0.8 / 0.1.
    assert col["RL / ML paper after ML learned all"] == "8 [8-8] (2/2)"
    # Before 250: points 100 and 200; RL (0.4) is below ML (0.5) at 100 only.
    assert col["RL below ML before"] == "50%"
    assert col["RL recovered"] == "0/2"
    # The bound uses the floor's tail (0.04), not ML's (0.1): 1 / 0.04 = 25; the floor is the
    # searched oracle, an upper bound on the optimum, so 25 is a lower bound on the largest ratio.
    assert col["largest ratio: cap / floor"] == "≥ 25 (searched oracle)"
    assert col["ceiling: cap / rate"] == "50"
    assert col["paper's ratio"] == "10-250"


def test_the_bound_follows_the_floor_not_ml():
    (row,) = fig4_rows(records(), {6: NAME}, rl_agents=("falcon",), floors=floors(0.05),
                       paper_ratio=lambda n: "-")
    assert dict(zip(FIG4_HEADER, row, strict=True))["largest ratio: cap / floor"].startswith(
        "≥ 20 ")


def test_the_floor_table_writes_a_searched_floor_as_a_lower_bound_and_an_exact_one_as_is():
    from cogarch.paper.floors import FLOOR_HEADER, floor_rows
    from cogarch.paper.optimum import exact_floor
    from cogarch.scenario.builtin import chain_scenario

    fr = floors()
    exact = exact_floor(chain_scenario(2), max_used=6)
    both = FloorResult(
        FloorSetup(exact_levels=(2,), levels=(6,), seeds=2), {2: exact}, {2: 0.7, 6: 0.7}, {},
        {**fr.runs, Label(2, SEARCHED): [{"tail_pain": 0.03}]}, {2: 0.02, 6: 0.02},
    )
    rows = {r[0]: dict(zip(FLOOR_HEADER, r, strict=True)) for r in floor_rows(
        both, records(), ml_agents=("ml@paper", "ml@extended"))}
    assert rows["6"]["largest ratio: cap / floor"] == "≥ 25"
    assert rows["2"]["largest ratio: cap / floor"] == f"{1 / exact.gain:.3g}"
    assert rows["6"]["ceiling: cap / rate"] == "50"


def test_numbers_for_the_conclusions_come_from_the_same_records():
    spec = SurfaceSpec(levels=(6,), intervals=(25,), seeds=(1,))
    num = numbers(records(), {6: NAME}, rl_agents=("falcon",), last_stage={6: 2_000},
                  every=500, floors=floors(), surface=([], spec), distracted=None,
                  paper_ratio=lambda n: "10-250")
    assert num.fig2[("paper", 6)] == (150.0, 250.0)
    assert num.tails[("ML extended", 6)] == pytest.approx(0.05)
    assert num.ratios[("TD-FALCON", "ML paper", 6)] == pytest.approx(4.0)
    # What the best-RL sentence quotes: the RL agents' tails and the scale agents' (no random here).
    assert num.tails[("TD-FALCON", 6)] == pytest.approx(0.5)
    assert ("oracle (scarce 0.5)", 6) in num.tails and ("random", 6) not in num.tails


def test_recovered_at_counts_only_after_the_average_reached_the_threshold():
    from cogarch.paper.claims import NEVER_ABOVE, recovered_at, recovered_text

    low = rec("ml@paper", "graded", 0, tail=0.1, curve=[[100, 0.0], [200, 0.1], [300, 0.19]])
    assert low["converged_at"] == 0 and recovered_at(low) == NEVER_ABOVE  # 0 says nothing
    dip = rec("q", "graded", 0, tail=0.1,
              curve=[[100, 0.1], [200, 0.3], [300, 0.1], [400, 0.25], [500, 0.1], [600, 0.1]])
    assert recovered_at(dip) == 500
    stuck = rec("random", "graded", 0, tail=0.5, curve=[[100, 0.1], [200, 0.5]])
    assert recovered_at(stuck) is None
    assert recovered_text([low, dip, stuck]) == "500 (1/2 that rose above); never above 1/3"
