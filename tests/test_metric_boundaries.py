"""The metric definitions the docs quote, at their boundaries (threshold equality, window)."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.metrics import DEFAULT_WINDOW, converged_at, moving_average, tail_pain
from cogarch.run.loop import score
from cogarch.scenario.builtin import chain_scenario


def test_a_moving_average_equal_to_the_threshold_is_not_below_it():
    # "stays below the threshold": a value equal to it keeps the run unconverged.
    assert converged_at(np.array([0.3, 0.2]), 0.2) is None
    assert converged_at(np.array([0.2, 0.1]), 0.2) == 1
    assert converged_at(np.array([0.2, 0.2, 0.19999]), 0.2) == 2


def test_the_default_window_is_200_steps():
    assert DEFAULT_WINDOW == 200
    pain = np.r_[np.ones(180), np.zeros(220)]
    avg = moving_average(pain)
    assert avg[199] == pytest.approx(180 / 200)  # steps 1-200: 180 ones
    assert avg[379] == pytest.approx(0.0)  # steps 181-380
    assert avg[378] == pytest.approx(1 / 200)  # steps 180-379 hold one 1


def test_the_record_curve_and_converged_at_use_the_200_step_window():
    sc = chain_scenario(2, steps=400)
    pain = np.r_[np.full(180, 0.45), np.zeros(220)]
    rec = score(scenario=sc, agent="x", mode="graded", seed=1, pain=pain, learned_all_at=None,
                graph=None, elapsed=1.0)
    curve = dict((int(s), v) for s, v in rec["pain_moving_average"])
    assert curve[200] == pytest.approx(0.45 * 180 / 200)
    assert curve[300] == pytest.approx(0.45 * 80 / 200)
    # Steps 92-291 hold 89 steps at 0.45 (0.20025, not below 0.2); from step 292 on it is below.
    assert rec["converged_at"] == 291


def test_tail_is_the_last_quarter():
    pain = np.r_[np.ones(75), np.zeros(25)]
    assert tail_pain(pain) == 0.0
    assert tail_pain(np.r_[np.ones(76), np.zeros(24)]) == pytest.approx(1 / 25)
