"""Fig. 2 as a surface: the cell runs, the distractor worlds and the ratio, on small settings."""

from __future__ import annotations

import pytest

from cogarch.paper.surface import (
    Cell,
    SurfaceSpec,
    cells,
    distracted_chain,
    plan_surface,
    run_until_learned,
    wins_from_step_0,
)
from cogarch.run.loop import run
from cogarch.run.spec import RunSpec
from cogarch.world import World


def test_an_early_stopped_run_learns_at_the_same_step_as_a_full_run():
    sc = distracted_chain(5, every=50, distractors=2, steps=4_000)
    for mode in ("normal", "graded"):
        full = run(sc, "ml@paper", mode=mode, seed=3).record["learned_all_at"]
        task = RunSpec.build(sc, agent="ml@paper", mode=mode, seed_index=0, seed=3, steps=4_000)
        rec = run_until_learned(task)
        assert full is not None and rec["learned_all_at"] == full == rec["steps_run"] - 1
        assert rec["steps"] == 4_000
        assert (rec["levels"], rec["distractors"], rec["preset"]) == (5, 2, "paper")


def test_distractors_do_nothing_and_are_spread_over_the_stages():
    sc = distracted_chain(6, every=100, distractors=4)
    assert sc.sensors[6:] == ["Decoy1", "Decoy2", "Decoy3", "Decoy4"]
    assert len(sc.rules) == 6
    stages = World(sc, mode="graded").rules.stages
    assert [s.at for s in stages] == [0, 100, 200, 300, 400]
    seen = [len(s.sensors) for s in stages]
    assert seen[0] > 2 and seen[-1] == 10 and seen == sorted(seen)
    plain = World(distracted_chain(6, every=100), mode="graded").rules.stages
    assert [s.at for s in plain] == [0, 100, 200, 300, 400]


def test_normal_runs_are_shared_by_every_interval():
    spec = SurfaceSpec(levels=(3,), intervals=(10, 20), presets=("paper",), seeds=(1, 2))
    tasks = plan_surface(spec)
    assert sum(t.mode == "normal" for t in tasks) == 2
    assert sum(t.mode == "graded" for t in tasks) == 4
    assert len({t.run_id for t in tasks}) == 6


def _rec(mode, every, at, preset="paper", levels=6, seed=1):
    return {"mode": mode, "every": every, "learned_all_at": at, "preset": preset,
            "levels": levels, "seed": seed}


def test_cells_take_medians_from_step_0_and_count_misses_at_the_cap():
    spec = SurfaceSpec(levels=(6,), intervals=(25, 500), presets=("paper",), seeds=(1, 2, 3),
                       cap=10_000)
    records = [_rec("normal", 25, v, seed=i) for i, v in enumerate((100, 300, 200))]
    records += [_rec("graded", 25, v, seed=i) for i, v in enumerate((50, 150, 90))]
    records += [_rec("graded", 500, v, seed=i) for i, v in enumerate((2_100, None, 2_050))]
    fast, slow = cells(records, spec)
    assert (fast.normal, fast.graded, fast.ratio) == (200, 90, pytest.approx(0.45))
    assert (slow.graded, slow.graded_learned, slow.runs) == (2_100, 2, 3)
    assert slow.ratio == pytest.approx(2_100 / 200)
    # Three paired seeds, all one way: p = 2 / 2^3 = 0.25, so neither cell is decided.
    assert (fast.faster, fast.slower, fast.p_value) == (3, 0, pytest.approx(0.25))
    assert (slow.faster, slow.slower) == (0, 3)  # the miss counts at the cap: slower
    assert not fast.decided and wins_from_step_0([fast, slow]) == []


def test_the_sign_test_is_exact_and_two_sided():
    from cogarch.paper.surface import sign_test

    assert sign_test(0, 0) == 1.0
    assert sign_test(5, 0) == pytest.approx(2 / 32)  # five seeds can never reach 0.05
    assert sign_test(15, 5) == pytest.approx(0.04139, abs=1e-5)
    assert sign_test(5, 15) == sign_test(15, 5)
    assert sign_test(13, 12) == 1.0  # the 10 x 50 cell: a coin flip
    assert sign_test(14, 6) > 0.05


def _paired(faster, slower, ties=0, every=25):
    """One cell's records: ``faster`` seeds where graded wins, ``slower`` where it loses."""
    out = []
    for i in range(faster + slower + ties):
        out.append(_rec("normal", every, 1_000, seed=i))
        g = 500 if i < faster else 2_000 if i < faster + slower else 1_000
        out.append(_rec("graded", every, g, seed=i))
    return out


def test_cells_the_paired_test_cannot_decide_are_marked_and_not_counted():
    from cogarch.paper.surface import surface_rows, where_graded_wins

    spec = SurfaceSpec(levels=(6, 10), intervals=(25,), presets=("paper",), seeds=tuple(range(25)),
                       cap=10_000)
    records = _paired(13, 12) + [{**r, "levels": 10} for r in _paired(18, 2)]
    coin, robust = cells(records, spec)
    assert not coin.decided and coin.ratio == pytest.approx(0.5)  # the median says "wins"
    assert robust.decided and robust.graded_wins
    assert wins_from_step_0([coin, robust]) == [robust]
    rows = surface_rows([coin, robust], spec, "paper")
    assert "13/25 faster, p 1, undecided" in rows[0][2]
    assert "18/20 faster, p 0.0004" in rows[1][2] and "undecided" not in rows[1][2]
    text = where_graded_wins([coin, robust], spec, "paper")
    assert text.startswith("graded wins in 1 of the 1 decided cells: 10 levels")
    assert "1 of the 2 cells undecided (paired sign test, two-sided, p >= 0.05)" in text


def test_the_default_surface_has_at_least_twenty_paired_seeds():
    from cogarch.paper import reproduce as rp

    assert len(SurfaceSpec().seeds) >= 20 and len(rp.Setup().surface_seeds) >= 20


def test_a_ratio_is_none_only_when_neither_side_learned():
    miss = Cell(6, 25, "paper", None, None, 0, 0, 5, 1_000)
    assert miss.ratio is None
    half = Cell(6, 25, "paper", None, 400.0, 0, 5, 5, 1_000)
    assert half.ratio == pytest.approx(0.4)
