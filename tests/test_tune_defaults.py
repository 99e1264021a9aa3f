"""A study's "at defaults" value follows the learner's defaults, also after they moved: the
study's defaults trial while it holds them, else a trial that tried them, else new runs."""

from __future__ import annotations

import pytest

pytest.importorskip("optuna", reason="studies are Optuna studies")

from cogarch.agents.qlearning import Q_PRESETS  # noqa: E402
from cogarch.scenario.builtin import chain_scenario  # noqa: E402
from cogarch.tuning.defaults import defaults_value, mean_tail  # noqa: E402
from cogarch.tuning.study import TuneSetup, run_study  # noqa: E402

SEEDS = (1001, 1002)


def _setup() -> TuneSetup:
    return TuneSetup("q", chain_scenario(2), mode="graded", steps=150, seeds=SEEDS, seed=5)


def test_the_defaults_trial_gives_the_value_while_the_defaults_hold(tmp_path):
    study = run_study(_setup(), tmp_path / "s", trials=3)
    (first,) = [t for t in study.trials if t.user_attrs.get("defaults")]
    assert first.number == 0
    assert defaults_value(study, _setup()) == first.value == mean_tail(_setup(), {})


def test_after_the_defaults_move_the_value_is_of_the_new_defaults(tmp_path, monkeypatch):
    study = run_study(_setup(), tmp_path / "s", trials=3)
    old = defaults_value(study, _setup())
    # the switch issue 28 makes: another setting becomes q's default (searched fields only)
    moved = {"alpha": 0.9, "discount": 0.3, "explore_fraction": 0.9, "bins": 2}
    monkeypatch.setitem(Q_PRESETS, "default", moved)
    new = defaults_value(study, _setup())
    assert new == mean_tail(_setup(), {}) == mean_tail(_setup(), moved)
    assert new != old  # the stale defaults trial is not taken for today's defaults
    # a trial that tried today's defaults is read, not rerun
    other = {**study.trials[1].user_attrs["overrides"]}
    monkeypatch.setitem(Q_PRESETS, "default", other)
    assert defaults_value(study, _setup()) == study.trials[1].value


def test_a_grid_study_has_no_defaults_value(tmp_path):
    setup = TuneSetup("oracle", chain_scenario(2), mode="graded", steps=100, seeds=SEEDS[:1])
    study = run_study(setup, tmp_path / "g", trials=2)
    assert defaults_value(study, setup) is None
