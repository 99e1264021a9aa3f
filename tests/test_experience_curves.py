"""tools/experiments/experience_curves.py and the experience text it shares with the report: a
study's parameter file read as its learner and chain, bad files refused, and the steps the RL
learner needs to reach each ML preset."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.errors import CogarchError
from cogarch.paper.report import experience_text
from cogarch.run.params import write_params
from tools.experiments.experience_curves import learner_of


def test_a_study_file_is_its_learner_chain_and_parameters(tmp_path: Path) -> None:
    path = tmp_path / "dyna-paper-10.yaml"
    write_params(path, "dyna", {"bins": 2, "planning_steps": 26},
                 tuned={"agent": "dyna", "scenario": "paper-10", "mode": "graded"})
    assert learner_of(path) == ("dyna", 10, 30_000, {"bins": 2, "planning_steps": 26})
    preset = tmp_path / "ml_paper-paper-6.yaml"
    write_params(preset, "ml", {"eta": 0.5},
                 tuned={"agent": "ml@paper", "scenario": "paper-6", "mode": "graded",
                        "steps": 500})
    assert learner_of(preset) == ("ml@paper", 6, 500, {"eta": 0.5})


@pytest.mark.parametrize("tuned, why", [
    (None, "tuned.agent"),
    ({"agent": "dyna", "scenario": "household"}, "not a paper-N chain"),
    ({"agent": "dyna", "scenario": "paper-6", "mode": "normal"}, "graded"),
    ({"agent": "q", "scenario": "paper-6"}, "expected one block, for 'q'"),
    ({"agent": "dyna", "scenario": "paper-6", "steps": 0}, "tuned.steps 0"),
])
def test_a_file_no_study_wrote_for_a_graded_chain_is_refused(
    tmp_path: Path, tuned: dict | None, why: str,
) -> None:
    path = tmp_path / "p.yaml"
    write_params(path, "dyna", {"bins": 2}, tuned=tuned)
    with pytest.raises(CogarchError, match=why):
        learner_of(path)


def test_the_steps_to_reach_each_ml_preset_are_the_first_multiple_at_or_below_it() -> None:
    tails = {
        ("ml@paper", 6): {1: 0.11},
        ("ml@extended", 6): {1: 0.04},
        ("dyna", 6): {1: 0.30, 4: 0.11, 16: 0.05},
    }
    body, said = experience_text(tails, base={6: 20_000})
    assert said == [
        "At 6 levels the best tuned RL agent (Dyna-Q) at equal experience (20,000 steps) has "
        "tail pain 0.3000 against tuned ML paper's 0.1100 and ML extended's 0.0400; after 16x "
        "the steps, 0.0500; it reaches ML paper at 80,000 steps and never reaches ML "
        "extended's within 16x."]
    assert "| 6 | Dyna-Q | 0.3000 | 0.1100 | 0.0500 | 80,000 | not within the runs |" in body
    assert "| 6 | ML paper | 0.1100 | - | - | - | - |" in body


def test_the_tool_runs_each_learner_at_each_multiple_and_resumes(tmp_path: Path, capsys) -> None:
    """End to end on a 2-level chain tuned at 200 steps: 1x and 3x, two seeds, three learners;
    a second call finds every run done."""
    import sys

    from tools.experiments import experience_curves

    files = []
    for agent, plain, values in (("ml@paper", "ml", {}), ("ml@extended", "ml", {}),
                                 ("q", "q", {"bins": 2})):
        files.append(tmp_path / f"{agent.replace('@', '_')}-paper-2.yaml")
        write_params(files[-1], plain, values, tuned={"agent": agent, "scenario": "paper-2",
                                                      "mode": "graded", "steps": 200})
    argv = ["experience_curves.py", *map(str, files), "--multiples", "1,3", "--seeds", "2",
            "--workers", "1", "--work", str(tmp_path / "work")]
    outs = []
    for _ in range(2):
        sys.argv = argv
        experience_curves.main()
        outs.append(capsys.readouterr().out)
    assert ": 12 runs (12 now)" in outs[0] and ": 12 runs (0 now)" in outs[1]
    assert outs[0].split("-->")[1] == outs[1].split("-->")[1]  # same table from the records
    rows = [line for line in outs[0].splitlines() if line.startswith("| 2 |")]
    assert [r.split(" | ")[1] for r in rows] == ["ML extended", "ML paper", "Q-learning"]
    assert all(len(r.split(" | ")) == 6 for r in rows)  # levels, learner, 1x, 3x, two reaches
    assert "At 2 levels the best tuned RL agent (Q-learning) at equal experience (200 steps)" \
        in outs[0]
