"""knowledge/tuned/: every shipped parameter file is one ``--params`` takes, and each
``AGENT-paper-N.yaml`` is the file of a study of that learner on that graded chain."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.run.params import ParamsFileError, checked_blocks
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.loader import read_yaml_file

TUNED = Path(__file__).resolve().parent.parent / "knowledge" / "tuned"
FILES = sorted(TUNED.rglob("*.yaml"))


def test_there_is_a_file_per_contest_learner_at_each_size_it_was_tuned() -> None:
    names = {f.name for f in TUNED.glob("*-paper-*.yaml")}
    for n in (6, 10, 14, 18):
        for agent in ("ml_paper", "ml_extended", "oracle", "q"):
            assert f"{agent}-paper-{n}.yaml" in names
    assert {"dyna-paper-6.yaml", "dyna-paper-10.yaml", "falcon-paper-6.yaml"} <= names


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.relative_to(TUNED).as_posix())
def test_a_shipped_file_is_a_params_file_of_its_study(path: Path) -> None:
    doc = read_yaml_file(path, error=ParamsFileError)
    blocks = checked_blocks(doc)  # every value valid for its agent
    tuned = doc.data["tuned"]
    plain = tuned["agent"].partition("@")[0]
    assert list(blocks) == [plain]
    assert tuned["mode"] == "graded" and tuned["seeds"][0] == 1001  # tuning seeds only
    stem = path.stem
    if "-across-sizes" in stem:
        assert stem == f"{tuned['agent'].replace('@', '_')}-across-sizes"
        return
    agent, _, size = stem.partition("-paper-")
    assert agent == tuned["agent"].replace("@", "_") and tuned["scenario"] == f"paper-{size}"
    assert tuned["steps"] == chain_scenario(int(size)).steps
