"""The run loop's callbacks: every hook is called when it should be, and a callback can stop
the run, which is then scored over the steps it ran."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.run.callbacks import Callback, ProgressCallback, ReportEvery, RunState, StopWhenLearned
from cogarch.run.loop import run, run_spec
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario


class Recorder(Callback):
    """Writes down every hook call."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, int]] = []
        self.stages: list[tuple[int, int]] = []

    def on_start(self, run: RunState) -> None:
        self.calls.append(("start", run.t))

    def on_act(self, run: RunState, action: object) -> None:
        self.calls.append(("act", run.t))

    def on_stage(self, run: RunState) -> None:
        self.stages.append((run.t, run.obs.visible.stage))

    def on_step(self, run: RunState) -> None:
        self.calls.append(("step", run.t))

    def on_end(self, run: RunState) -> None:
        self.calls.append(("end", run.t))


class StopAt(Callback):
    name = "stop-at"

    def __init__(self, at: int) -> None:
        self.at = at

    def on_step(self, run: RunState) -> bool:
        return run.t < self.at


def test_hooks_are_called_in_order_and_stages_are_announced():
    sc = chain_scenario(4, mode="graded", every=10, steps=40)
    rec = Recorder()
    run(sc, "random", seed=2, callbacks=[rec])
    assert rec.calls[0] == ("start", 0) and rec.calls[-1] == ("end", 40)
    middle = rec.calls[1:-1]
    assert middle == [(kind, t) for t in range(40) for kind, t in (("act", t), ("step", t + 1))]
    # Two levels at step 0, one more every 10 steps: stages 1 and 2 appear after steps 10, 20.
    assert rec.stages == [(10, 1), (20, 2)]


def test_a_stopped_run_is_scored_over_the_steps_it_ran():
    sc = chain_scenario(3, steps=500)
    full = run(sc, "random", seed=5, keep_pain=True)
    stopped = run(sc, "random", seed=5, callbacks=[StopAt(123)], keep_pain=True)
    assert len(stopped.pain) == 123
    np.testing.assert_array_equal(stopped.pain, full.pain[:123])
    r = stopped.record
    assert (r["steps"], r["steps_run"], r["stopped_by"]) == (500, 123, "stop-at")
    assert r["mean_pain"] == round(float(full.pain[:123].mean()), 6)
    assert r["pain_moving_average"][-1][0] == 123
    # A full run's record has neither key.
    assert "steps_run" not in full.record and "stopped_by" not in full.record


def test_stop_when_learned_stops_after_the_learning_step():
    sc = chain_scenario(3, mode="normal", steps=20_000)
    full = run(sc, "ml", seed=1).record
    stopped = run(sc, "ml", seed=1, callbacks=[StopWhenLearned()]).record
    assert full["learned_all_at"] is not None
    assert stopped["learned_all_at"] == full["learned_all_at"]
    assert stopped["steps_run"] == full["learned_all_at"] + 1
    assert stopped["stopped_by"] == "learned-all"


def test_report_every_hands_the_mean_pain_so_far_and_can_stop():
    sc = chain_scenario(3, steps=1000)
    full = run(sc, "random", seed=3, keep_pain=True)
    seen: list[tuple[int, float]] = []

    def report(t: int, mean: float) -> bool:
        seen.append((t, mean))
        return t < 300

    stopped = run(sc, "random", seed=3, callbacks=[ReportEvery(report, every=100)])
    assert [t for t, _ in seen] == [100, 200, 300]
    assert seen[1][1] == pytest.approx(float(full.pain[:200].mean()), abs=0)
    assert stopped.record["steps_run"] == 300 and stopped.record["stopped_by"] == "pruned"


def test_progress_reports_every_n_steps_and_the_end():
    sc = chain_scenario(3, steps=250)
    got: list[tuple[int, int]] = []
    run(sc, "random", callbacks=[ProgressCallback(lambda d, n: got.append((d, n)), every=100)])
    assert got == [(100, 250), (200, 250), (250, 250)]


def test_a_callback_that_raises_aborts_the_run():
    class Boom(Callback):
        def on_act(self, run: RunState, action: object) -> None:
            if run.t == 7:
                raise RuntimeError("no")

    spec = RunSpec.build(chain_scenario(3, steps=50), agent="random")
    with pytest.raises(RuntimeError, match="no"):
        run_spec(spec, callbacks=[Boom()])
