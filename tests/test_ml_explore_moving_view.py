"""Where the view moves (Crafter), pairs leave the visible set: the explorer's passes skip them,
for a target and for curiosity, in both exploring modes; where the view only grows (the paper's
worlds) nothing changes."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.agents.ml.explore import Explorer


def _explorer(keep_pass: bool) -> Explorer:
    return Explorer(rng=np.random.default_rng(3), boredom_passes=2, keep_pass=keep_pass)


@pytest.mark.parametrize("keep_pass", [False, True])
def test_pairs_that_left_the_view_are_never_tried(keep_pass):
    ex = _explorer(keep_pass)
    ex.on_stage(list(range(10)))
    for _ in range(3):  # part of a pass for two targets and for curiosity
        ex.explore(0)
        ex.explore(1)
        ex.curious(facts=0)
    ex.on_stage([5, 6, 7, 8, 9, 10, 11])  # 0-4 left the view, 10 and 11 came in
    visible = set(range(5, 12))
    for i in range(60):
        assert ex.explore(0) in visible and ex.explore(2, serves={5}) in visible - {5}
        got = ex.curious(facts=i)  # learning every pass: never bored
        assert got in visible
    ex.on_stage([0, 1, 5])  # 0 and 1 are back: new again, so tried first by a running pass
    assert {ex.explore(0) for _ in range(3)} <= {0, 1, 5}
    assert {ex.curious(facts=100 + i) for i in range(6)} <= {0, 1, 5}


def test_a_view_that_only_grows_makes_no_set_of_visible_pairs():
    """The paper's worlds (up to 10^6 pairs) pay nothing: the passes pop as they always did (the
    golden runs of the chains are byte-identical with and without the moving-view check)."""
    ex = _explorer(False)
    for stage in (range(4), range(7), range(12)):
        ex.on_stage(list(stage))
        assert all(ex.explore(0) in stage for _ in range(5))
        assert all(ex.curious(facts=0) in stage for _ in range(5))
    assert ex._visible_set is None
    ex.on_stage(list(range(1, 12)))  # pair 0 left: from now on the pops check the view
    assert ex._visible_set == set(range(1, 12))
