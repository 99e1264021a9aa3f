"""The online pain summary (cogarch/run/pain.py): the record's bits without the series."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.metrics import converged_at, moving_average, sample_curve, tail_pain
from cogarch.run import pain as painmod
from cogarch.run.callbacks import Callback, RunState, StopWhenLearned
from cogarch.run.loop import run, run_spec
from cogarch.run.pain import MAX_CURVE_POINTS, PainSummary, curve_every
from cogarch.run.record import summarise
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario


def _series(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.round(np.abs(np.cumsum(rng.normal(0, 0.02, n))) % 1.3, 2)


@pytest.mark.parametrize("n", [1, 7, 199, 200, 201, 5_000])
def test_one_buffer_gives_the_bits_of_the_whole_series_metrics(n):
    pain = _series(n)
    out = summarise(pain, threshold=0.2).outcome()
    avg = moving_average(pain)
    assert out["pain_moving_average"] == sample_curve(avg)
    assert out["converged_at"] == converged_at(avg, 0.2)
    assert out["tail_pain"] == round(tail_pain(pain), 6)
    assert out["mean_pain"] == round(float(pain.mean()), 6)


def test_many_buffers_keep_the_moving_average_bits(monkeypatch):
    monkeypatch.setattr(painmod, "CHUNK", 64)  # 5,000 steps: 79 buffers
    pain = _series(5_000, seed=3)
    summary = summarise(pain, threshold=0.2)
    out = summary.outcome()
    avg = moving_average(pain)
    assert out["pain_moving_average"] == sample_curve(avg)  # a cumulative sum is sequential
    assert out["converged_at"] == converged_at(avg, 0.2)
    assert out["tail_pain"] == pytest.approx(tail_pain(pain), abs=1e-6)
    assert summary.total() == pytest.approx(float(pain.sum()), rel=1e-15)
    assert len(summary.buf) == 64 and summary._held == []  # nothing per step is kept


def test_the_curve_is_bounded_and_depends_on_the_steps_run(monkeypatch):
    monkeypatch.setattr(painmod, "MAX_CURVE_POINTS", 10)
    monkeypatch.setattr(painmod, "CHUNK", 256)
    pain = _series(4_321)
    curve = summarise(pain, threshold=0.2).outcome()["pain_moving_average"]
    every = painmod.curve_every(4_321)
    assert every == 400  # 100 doubled until 4,321 // every <= 10
    avg = moving_average(pain)
    assert curve == sample_curve(avg, every=every)
    assert len(curve) <= 11


def test_curve_every_is_100_up_to_200k_steps():
    assert MAX_CURVE_POINTS == 2_000
    assert curve_every(200_099) == 100 and curve_every(200_100) == 200


class _StopAt(Callback):
    name = "stop-at"

    def __init__(self, at: int) -> None:
        self.at = at

    def on_step(self, run: RunState) -> bool:
        return run.t < self.at


@pytest.mark.parametrize("at", [333, 1_100, 2_999])
def test_a_stopped_run_keeps_only_the_buffers_its_tail_may_need(monkeypatch, at):
    monkeypatch.setattr(painmod, "CHUNK", 100)
    sc = chain_scenario(4, steps=3_000)
    full = run(sc, "random", seed=2, keep_pain=True)
    assert full.pain is not None
    held: list[int] = []

    class Watch(Callback):
        def on_step(self, run: RunState) -> None:
            held.append(sum(len(v) for _, v in run.pain._held))

    stopped = run(sc, "random", seed=2, callbacks=[Watch(), _StopAt(at)])
    assert stopped.pain is None
    part = full.pain[:at]
    assert stopped.record["tail_pain"] == pytest.approx(round(tail_pain(part), 6), abs=1e-6)
    assert stopped.record["mean_pain"] == pytest.approx(round(float(part.mean()), 6), abs=1e-6)
    assert stopped.record["pain_moving_average"] == sample_curve(moving_average(part))
    assert max(held) <= at // 4 + 2 * 100  # the last quarter, to a buffer either side


def test_a_callback_that_says_it_never_stops_must_not_stop():
    class Liar(_StopAt):
        stops = False

    with pytest.raises(ValueError, match="stops is False"):
        run(chain_scenario(3, steps=100), "random", callbacks=[Liar(10)])


def test_stop_when_learned_matches_the_full_run():
    sc = chain_scenario(4, steps=20_000)
    full = run(sc, "ml", seed=1)
    spec = RunSpec.build(sc, agent="ml", seed=1)
    stopped = run_spec(spec, callbacks=[StopWhenLearned()]).record
    assert stopped["learned_all_at"] == full.record["learned_all_at"] is not None
    assert stopped["steps_run"] == stopped["learned_all_at"] + 1
    assert stopped["stopped_by"] == "learned-all" and stopped["steps"] == 20_000


def test_a_run_keeps_no_series_unless_asked():
    sc = chain_scenario(3, steps=500)
    assert run(sc, "random").pain is None
    kept = run(sc, "random", keep_pain=True)
    assert kept.pain is not None and len(kept.pain) == 500
    assert kept.pain_total == float(kept.pain.sum())
    with pytest.raises(ValueError, match="keep"):
        PainSummary(planned=3, threshold=0.2).series()


@pytest.mark.parametrize("open_ended", [False, True])
def test_a_checkpointed_run_resumes_its_summary_bit_for_bit(tmp_path, monkeypatch, open_ended):
    from cogarch.run.callbacks import CheckAction
    from cogarch.run.checkpointing import Checkpoints
    from cogarch.run.record import TIMING_KEYS

    monkeypatch.setattr(painmod, "CHUNK", 64)  # checkpoints every 50 steps: mid-buffer
    sc = chain_scenario(6, mode="normal")
    spec = RunSpec.build(sc, agent="ml", steps=1_500, seed=4)
    extra = [_StopAt(10**9)] if open_ended else []

    def untimed(result) -> dict:
        return {k: v for k, v in result.record.items() if k not in TIMING_KEYS}

    whole = untimed(run_spec(spec, scenario=sc, callbacks=extra))
    ck = tmp_path / "ck"

    class Kill(Exception):
        pass

    def kill_at(stop: int):
        def check(t, obs, action):
            if t == stop:
                raise Kill
        return CheckAction(check)

    resume = None
    for stop in (333, 1_001):
        cps = Checkpoints.at(ck, spec, every=50, resume=resume)
        with pytest.raises(Kill):
            run_spec(spec, scenario=sc, callbacks=[kill_at(stop), cps, *extra])
        resume = ck
    cps = Checkpoints.at(ck, spec, every=50, resume=ck)
    assert untimed(run_spec(spec, scenario=sc, callbacks=[cps, *extra])) == whole


def test_the_cli_stops_when_learned_and_streams_the_curve(tmp_path, capsys):
    import json

    from tests.cli_helpers import cli

    out, curve = tmp_path / "r.json", tmp_path / "pain.csv"
    code, text, _ = cli(["run", "paper-6", "--steps", "50000", "--stop-when-learned",
                         "--curve", str(curve), "--out", str(out)], capsys)
    assert code == 0 and "stopped_by" in text and "learned-all" in text
    record = json.loads(out.read_text())
    assert record["stopped_by"] == "learned-all" and record["steps"] == 50_000
    assert record["steps_run"] == record["learned_all_at"] + 1
    lines = curve.read_text().splitlines()
    assert lines[0] == "step,pain,moving_average" and len(lines) == record["steps_run"] + 1
    step, pain, average = lines[-1].split(",")
    assert int(step) == record["steps_run"]
    assert round(float(average), 6) == record["pain_moving_average"][-1][1]
    rows = [float(line.split(",")[1]) for line in lines[1:]]
    assert round(sum(rows) / len(rows), 6) == pytest.approx(record["mean_pain"], abs=1e-6)


@pytest.mark.parametrize("argv, says", [
    (["-a", "q", "--stop-when-learned"], "has no concept graph"),
    (["--curve", "CURVE", "--checkpoint", "CK"], "--curve writes the run's pain in one go"),
    (["--curve", "no/such/dir/c.csv"], "does not exist"),
])
def test_bad_stop_and_curve_flags_are_exit_2(tmp_path, capsys, argv, says):
    from tests.cli_helpers import cli

    argv = [a.replace("CURVE", str(tmp_path / "c.csv")).replace("CK", str(tmp_path / "ck"))
            for a in argv]
    code, _, err = cli(["run", "paper-6", "--steps", "100", *argv], capsys)
    assert code == 2 and says in err and "Traceback" not in err
    assert not (tmp_path / "c.csv").exists()
