"""tools/experiments/crafter_ml_diagnosis.py plays the run's own game and counts it whole; the
fact its doc section rests on (no need in Crafter's rules is relieved by using an item).
Skipped without the crafter extra."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

pytest.importorskip("crafter")

from cogarch.run.loop import run  # noqa: E402
from cogarch.scenario.builtin import resolve_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _module(path: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(Path(path).stem, ROOT / path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("overrides", [{}, {"curiosity_share": 0.5}])
def test_the_diagnosis_counts_the_game_the_run_plays(overrides):
    tool = _module("tools/experiments/crafter_ml_diagnosis.py")
    out = tool.diagnose(agent="ml", steps=1500, seed=4, overrides=overrides)
    plain = run(resolve_scenario("crafter"), "ml", steps=1500, seed=4,
                overrides=overrides or None).record
    assert out["mean_pain"] == plain["mean_pain"]
    assert out["score"] == plain["world"]["score"]
    assert sum(out["by_reason"].values()) == out["decisions"] == sum(out["winners"].values())
    assert sum(out["steps_by_reason"].values()) == 1500  # every primitive step, once
    curious = out["by_reason"].get("curious", 0) / out["decisions"]
    if overrides:  # half the decisions a pain wins, besides those none does
        assert curious > 0.4
    else:
        assert curious < 0.4
    for tries in out["chain_tries"].values():
        assert tries["worked"] <= tries["inputs held"] <= tries["tries"]
        assert sum(tries["at"].values()) == tries["tries"]
    assert set(out["chain_rules"]) == set(tool.CHAIN_RULES)


def test_no_need_in_crafters_rules_is_relieved_by_using_an_item():
    doc = _module("tools/regen/crafter_doc.py")
    (text,) = doc._needs_inputs()
    assert text.count("uses nothing") == 4  # water, cow, plant, sleep
    assert "No goal that relieves a need uses an item" in text
