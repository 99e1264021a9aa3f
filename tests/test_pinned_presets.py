"""The presets that keep today's defaults (issue 28): ``q@untuned``, ``dyna@untuned`` and
``falcon@reference`` pin every field, so making the contest's best setting the default (one
entry of the learner's presets) leaves runs at the old defaults repeatable bit for bit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cogarch.agents import dyna, qlearning
from cogarch.agents.base import AgentParams
from cogarch.agents.dyna import DynaParams
from cogarch.agents.falcon import params as falcon_params
from cogarch.agents.falcon.params import FalconParams
from cogarch.agents.qlearning import QParams
from cogarch.run.loop import run
from cogarch.run.record import TIMING_KEYS
from cogarch.scenario.builtin import chain_scenario

PINNED: list[tuple[type[AgentParams], str, str]] = [
    (QParams, "q", "untuned"),
    (DynaParams, "dyna", "untuned"),
    (FalconParams, "falcon", "reference"),
]


def field_defaults(cls: type[AgentParams]) -> dict[str, Any]:
    """Each field's own default (not the default preset's overlay), ``preset`` left out."""
    return {k: f.default for k, f in cls.model_fields.items() if k != "preset"}


@pytest.mark.parametrize(("cls", "agent", "preset"), PINNED)
def test_the_old_defaults_preset_names_every_field_at_its_value_today(cls, agent, preset):
    # Every field is pinned (a field added later must be pinned too), at the fields' own
    # defaults: the defaults move through the default preset's entry, never through a field's
    # default, or this preset would silently move with them.
    assert cls.PRESETS[preset] == field_defaults(cls)
    assert cls(preset=preset).model_dump(exclude={"preset"}) == cls().model_dump(
        exclude={"preset"})


def stable(record: dict[str, Any]) -> dict[str, Any]:
    """A record without timing, without what names the run (agent, overrides, preset)."""
    out = {k: v for k, v in record.items()
           if k not in TIMING_KEYS and k not in ("agent", "overrides", "params")}
    out["params"] = {k: v for k, v in record["params"].items() if k != "preset"}
    return out


@pytest.mark.parametrize(("cls", "agent", "preset"), PINNED)
def test_a_run_with_the_old_defaults_preset_is_todays_default_run(cls, agent, preset):
    sc = chain_scenario(6)
    steps = 600 if agent == "falcon" else 2_000
    plain = run(sc, agent, mode="graded", steps=steps, seed=1, keep_pain=True)
    pinned = run(sc, f"{agent}@{preset}", mode="graded", steps=steps, seed=1, keep_pain=True)
    assert pinned.record["agent"] == f"{agent}@{preset}"
    assert pinned.record["params"]["preset"] == preset
    np.testing.assert_array_equal(pinned.pain, plain.pain)
    assert stable(pinned.record) == stable(plain.record)


def test_a_new_default_moves_the_default_and_no_pinned_preset(monkeypatch):
    # The switch to the contest's best setting is one entry; the old defaults stay named.
    monkeypatch.setitem(dyna.DYNA_PRESETS, "default", {"bins": 2, "planning_steps": 5})
    assert DynaParams().bins == 2 and DynaParams().planning_steps == 5
    assert DynaParams(preset="untuned").bins == 5
    assert DynaParams(preset="untuned").planning_steps == 10
    assert DynaParams(bins=3).bins == 3  # an explicit field still wins
    monkeypatch.setitem(qlearning.Q_PRESETS, "default", {"alpha": 0.1, "bins": 2})
    assert QParams().alpha == 0.1
    assert QParams(preset="untuned").alpha == 0.5 == QParams(preset="cogarch-0.1").alpha
    assert QParams(preset="cogarch-0.1").bins == 5
    # TD-FALCON's presets are pinned whole too: a new default preset leaves both as they are.
    ref = FalconParams(preset="reference")
    assert falcon_params.FALCON_PRESETS["cogarch-0.1"]["vigilance"] == ref.vigilance


@pytest.mark.parametrize(("cls", "agent", "preset"), PINNED)
def test_a_default_preset_sets_only_searched_fields_so_tuned_files_keep_their_meaning(
    cls, agent, preset
):
    # A tuned file (best.yaml, knowledge/tuned/*.yaml) holds the searched fields only, applied
    # over the defaults: a default that moved an unsearched field would change what it runs.
    from cogarch.agents.search import search_space

    searched = {d.field for d in search_space(cls)}
    default = cls.model_fields["preset"].default
    own = {k for k, v in cls.PRESETS[default].items() if v != cls.model_fields[k].default}
    assert own <= searched, own - searched
