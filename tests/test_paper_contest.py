"""The reproduction's searches as tuning studies: the floors' oracle search on ``cogarch tune``
gives what running every grid point by hand gives, and the contest tunes every learner with one
budget, evaluates the best parameters on the evaluation seeds and resumes without rerunning."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from cli_helpers import cli

pytest.importorskip("optuna", reason="the reproduction's searches are Optuna studies")

from cogarch.experiments.backends import SerialBackend  # noqa: E402
from cogarch.paper import reproduce as rp  # noqa: E402
from cogarch.paper.floors import FloorSetup, run_floors  # noqa: E402
from cogarch.run.loop import run_spec  # noqa: E402
from cogarch.run.spec import RunSpec  # noqa: E402
from cogarch.scenario.builtin import chain_scenario  # noqa: E402


@pytest.mark.slow
def test_the_floors_search_is_every_grid_point_on_the_search_seeds(tmp_path: Path) -> None:
    setup = FloorSetup(exact_levels=(2,), levels=(), seeds=1, search_steps=150)
    result = run_floors(setup, work_dir=tmp_path, backend=SerialBackend())
    by_hand = {}
    for x in setup.grid:
        tails = [
            run_spec(RunSpec.build(chain_scenario(2), agent="oracle", mode="normal",
                                   seed_index=i, seed=seed, steps=150,
                                   overrides={"scarce": x})).record["tail_pain"]
            for i, seed in enumerate(setup.search_seeds)
        ]
        by_hand[x] = float(np.mean(tails))
    assert result.search[2] == by_hand
    assert result.chosen[2] == min(by_hand, key=lambda x: (by_hand[x], x))
    assert (tmp_path / "search" / "levels-2" / "study.db").exists()
    again = run_floors(setup, work_dir=tmp_path, backend=SerialBackend())
    assert again.ran == 0 and again.search == result.search


TINY = ["--levels", "3", "--steps", "400", "--seeds", "2", "--rl-agents", "q",
        "--exact-levels", "none", "--surface-levels", "3", "--surface-intervals", "50",
        "--surface-seeds", "1", "--distractor-levels", "none", "--tune-levels", "3",
        "--tune-trials", "2", "--tune-seeds", "1", "--calibration-levels", "3",
        "--budgets", "1,2", "--experience", "1,2", "--workers", "1", "--quiet"]


@pytest.mark.slow
def test_the_contest_tunes_every_learner_and_evaluates_the_best(tmp_path: Path, capsys) -> None:
    work, docs, shipped = tmp_path / "w", tmp_path / "d", tmp_path / "k"
    ship = ["--tuned-params", str(shipped)]
    code, _, err = cli(["reproduce", *TINY, *ship, "--work", str(work), "--docs", str(docs)],
                       capsys)
    assert code == 0, err
    text = (docs / "results.md").read_text()
    # Every tuned learner's parameters, in the --params format, as the study chose them.
    for agent in ("ml_paper", "ml_extended", "q", "oracle"):
        assert (shipped / f"{agent}-paper-3.yaml").read_text() == (
            work / "tune" / f"{agent}-paper-3" / "best.yaml").read_text()
    # Budget curves (completed trials 1 and 2 of each study) and experience curves (1x, 2x).
    assert "### Budget curves: what more search buys" in text
    assert "| 3 | Q-learning | 1 |" in text
    assert (docs / "figures" / "fig6_budget_paper-3.png").read_bytes()[:4] == b"\x89PNG"
    assert "### Experience curves: RL given more steps" in text
    assert "| 3 | Q-learning |" in text and "1x: tail pain | 2x: tail pain" in text
    assert (docs / "figures" / "fig7_experience.png").read_bytes()[:4] == b"\x89PNG"
    # The conclusions state the claim both ways, once per ML preset, from those curves.
    conclusions = text.split("### Conclusions", 1)[1].split("\n### ", 1)[0]
    for ml in ("ML paper", "ML extended"):
        assert conclusions.count(f"The paper's claim against {ml} both ways") == 1, ml
    assert "At 3 levels the best tuned RL agent" not in conclusions
    steps = sorted({json.loads(f.read_text())["steps"]
                    for f in (work / "experience" / "runs").glob("*.json")})
    assert steps == [400, 800]
    assert "### The contest: every learner tuned with one budget" in text
    assert "--tune-levels 3 --tune-trials 2 --tune-seeds 1" in text
    for learner in ("ML paper", "ML extended", "Q-learning", "oracle"):
        assert f"| 3 | {learner} |" in text, learner
    assert "With every learner tuned by the same budget (2 trials x 1 tuning seed" in text
    for agent in ("ml_paper", "ml_extended", "q", "oracle"):
        best = yaml.safe_load((work / "tune" / f"{agent}-paper-3" / "best.yaml").read_text())
        assert best["tuned"]["trials"] == 2 and best["tuned"]["scenario"] == "paper-3"
    # The tuned runs ran with the study's best parameters, on the evaluation seeds.
    q_best = yaml.safe_load((work / "tune" / "q-paper-3" / "best.yaml").read_text())["agents"]["q"]

    records = [json.loads(f.read_text()) for f in (work / "tuned" / "runs").glob("*.json")]
    tuned = [r for r in records if r["agent"] == "q"]
    assert len(tuned) == 2 and all(
        {k: r["params"][k] for k in q_best} == q_best for r in tuned
    )
    # The calibration grid ran with the size's tuned parameters, and has its section.
    assert "### The claim across world calibrations" in text
    assert (docs / "figures" / "fig5_calibrations.png").read_bytes()[:4] == b"\x89PNG"
    grid = [json.loads(f.read_text()) for f in (work / "calibrations" / "runs").glob("*.json")]
    q_grid = [r for r in grid if r["agent"] == "q"]
    best_runs = [r for r in q_grid if {k: r["params"][k] for k in q_best} == q_best]
    assert len(best_runs) == 8 * 2
    # Dyna-Q and TD-FALCON were not tuned here, so the size's ranking was known only after
    # the grid ran: Q, the one tuned, also ran its study's other set on every cell, so its
    # cells would have their range had it won (issue 28).
    assert len(q_grid) == 8 * 2 * 2
    assert "Across the 8 cells of the calibration grid (3 levels" in text
    code, _, err = cli(["reproduce", *TINY, *ship, "--work", str(work), "--docs", str(docs)],
                       capsys)
    assert code == 0, err
    assert "0 run by this command" in (docs / "results.md").read_text()


def test_tune_levels_must_be_reproduced_sizes(tmp_path: Path, capsys) -> None:
    code, _, err = cli(["reproduce", "--levels", "6", "--tune-levels", "10",
                        "--work", str(tmp_path / "w"), "--docs", str(tmp_path / "d")], capsys)
    assert code == 2 and "--tune-levels 10: 10 not among the sizes reproduced" in err
    assert not (tmp_path / "w").exists()


def test_the_default_setup_tunes_both_ml_presets_the_rl_agents_and_the_oracle() -> None:
    setup = rp.Setup(rl_agents=("falcon", "falcon@cogarch-0.1", "q", "dyna", "dqn", "ppo"))
    assert setup.tuned == ("ml@paper", "ml@extended", "falcon", "q", "dyna", "dqn", "ppo",
                           "oracle")
    assert rp.Setup(levels=(2, 3)).tuned == ()


def test_the_deep_learners_get_their_own_stated_budget() -> None:
    from cogarch.paper.tuned import TuneBudget, deep_budget

    budget = TuneBudget()
    agents = ("ml@paper", "q", "dqn", "ppo")
    jobs = budget.jobs(agents, (6, 10, 14, 18))
    assert [(a, n) for a, n in jobs if a in ("dqn", "ppo")] == [
        ("dqn", 6), ("ppo", 6), ("dqn", 10), ("ppo", 10)]
    assert [n for a, n in jobs if a == "q"] == [6, 10, 14, 18]
    assert budget.of("dqn") == ((6, 10), 4, 1) and budget.of("q") == ((6, 10, 14, 18), 12, 3)
    assert deep_budget(budget) == (
        "4 trials x 1 tuning seed at 6, 10 levels and their defaults elsewhere")
    assert budget.jobs(("dqn",), (14, 18)) == []
    from cogarch.cli.reproduce_request import ReproduceRequest

    request = ReproduceRequest(deep_tune_levels="6", deep_tune_trials=2)
    setup = request.setup()
    assert setup.tune == TuneBudget(deep_levels=(6,), deep_trials=2)
    assert request.written(setup).command_line().endswith(
        "--deep-tune-levels 6 --deep-tune-trials 2")


@pytest.mark.parametrize("flag", ["--deep-tune-levels", "--calibration-levels",
                                  "--experience-long-levels"])
def test_stage_levels_must_be_reproduced_sizes(tmp_path: Path, capsys, flag: str) -> None:
    code, _, err = cli(["reproduce", "--levels", "6", "--tune-levels", "6", flag, "10",
                        "--work", str(tmp_path / "w"), "--docs", str(tmp_path / "d")], capsys)
    assert code == 2 and f"{flag} 10: 10 not among the sizes reproduced" in err
    assert not (tmp_path / "w").exists()


def test_the_contest_sentences_say_when_the_seeds_do_not_settle_it() -> None:
    from cogarch.paper.tuned import TuneBudget, Verdict, contest_sentences

    split = Verdict(6, "Dyna-Q", (3.9, 7.8), "Dyna-Q (tuned)", 0.12, (1.08, 2.87),
                    (0.58, 0.84, 1.26, 1.99, 1.21))
    ahead = Verdict(10, "PPO", (6.3, 12.3), "Dyna-Q (tuned)", 0.6, (5.5, 14.1),
                    (5.5, 5.48, 5.58, 5.4, 5.57))
    said = " ".join(contest_sentences([split, ahead], TuneBudget()))
    assert ("not on every seed: at 6 levels the best tuned RL agent is at or below it on 2 of 5"
            in said)
    assert "0.58-1.99" in said and "at 10 levels the best tuned RL agent is at or below" not in said
    said = " ".join(contest_sentences([ahead], TuneBudget()))
    assert "on every seed, so the first half of the paper's claim survives" in said
    behind = Verdict(6, "Q", (3.0, 6.0), "Q (tuned)", 0.1, (0.9, 2.0), (0.8, 1.0, 0.9))
    assert "does not survive tuning at 6 levels" in " ".join(
        contest_sentences([behind], TuneBudget()))


def _records(agent: str, levels: int, tails: list[float]) -> list[dict]:
    return [{"agent": agent, "scenario": f"paper-{levels}", "mode": "graded", "seed_index": i,
             "tail_pain": t} for i, t in enumerate(tails)]


def test_the_verdict_picks_the_best_rl_agent_by_its_tuning_seeds_not_the_evaluation_seeds(
) -> None:
    """Q is best on the tuning seeds (0.10 tuned, 0.20 at defaults) but worst-but-one on the
    evaluation seeds; Dyna-Q is best on the evaluation seeds; TD-FALCON is the worst on both.
    The verdict must name Q, both tuned and at defaults."""
    from cogarch.paper.tuned import Contest, Study, TuneBudget, verdicts

    def study(agent: str, value: float, default: float) -> Study:
        return Study(agent, 6, Path("."), 5, {}, value, 10, 0, 1.0, default)

    values = {"q": (0.10, 0.20), "dyna": (0.30, 0.40), "falcon": (0.90, 0.95)}
    evaluation = {"q": 0.5, "dyna": 0.2, "falcon": 0.9, "ml@paper": 0.25, "ml@extended": 0.1}
    studies = {(a, 6): study(a, *v) for a, v in values.items()}
    studies |= {(a, 6): study(a, 0.1, 0.1) for a in ("ml@paper", "ml@extended")}
    runs = {(a, 6): _records(a, 6, [t, t]) for a, t in evaluation.items()}
    defaults = [r for a, t in evaluation.items() for r in _records(a, 6, [t + 0.05, t + 0.05])]
    contest = Contest(TuneBudget(), {6: 100}, studies, runs)
    (v,) = verdicts(contest, defaults, ml_agents=("ml@paper", "ml@extended"),
                    rl_agents=("falcon", "q", "dyna"), label=str)
    assert v.tuned_rl == "q (tuned)" and v.default_rl == "q"
    assert v.tuned_tail == pytest.approx(0.5)  # the evaluation seeds report its tail
    assert v.tuned_ratios[0] == pytest.approx(0.5 / 0.25)
    assert v.default_ratios[0] == pytest.approx(0.55 / 0.30)
    # The seeds that report cannot choose: a better evaluation tail changes nothing ...
    runs[("falcon", 6)] = _records("falcon", 6, [0.01, 0.01])
    (v,) = verdicts(Contest(TuneBudget(), {6: 100}, studies, runs), defaults,
                    ml_agents=("ml@paper", "ml@extended"), rl_agents=("falcon", "q", "dyna"),
                    label=str)
    assert v.tuned_rl == "q (tuned)"
    # ... a better tuning-seed value does.
    studies[("dyna", 6)] = study("dyna", 0.05, 0.15)
    (v,) = verdicts(Contest(TuneBudget(), {6: 100}, studies, runs), defaults,
                    ml_agents=("ml@paper", "ml@extended"), rl_agents=("falcon", "q", "dyna"),
                    label=str)
    assert v.tuned_rl == "dyna (tuned)" and v.default_rl == "dyna"


def test_each_stage_of_the_contest_uses_its_own_seeds_and_the_sets_are_disjoint(
        tmp_path: Path) -> None:
    """The studies run on the tuning seeds only, the tuned parameters on the evaluation seeds
    only (the reproduction's derived seeds), the calibration grid's ranking runs on tuning
    seeds and its cells on evaluation seeds; no seed is in two of those sets."""
    import optuna

    from cogarch.experiments.tasks import derive_seeds
    from cogarch.paper import calibrations as cal
    from cogarch.paper.tuned import TuneBudget, run_contest
    from cogarch.tuning.study import STUDY_NAME, tuning_seeds

    budget = TuneBudget(levels=(2,), trials=1, seeds=2, deep_trials=0)
    contest = run_contest(budget, ("q",), levels=(2,), seeds=3, base_seed=7, steps=60,
                          work_dir=tmp_path, backend=SerialBackend())
    study = optuna.load_study(study_name=STUDY_NAME,
                              storage=f"sqlite:///{tmp_path / 'tune' / 'q-paper-2' / 'study.db'}")
    assert study.user_attrs["seeds"] == [1001, 1002] == tuning_seeds(2)
    # A sampler seed of its own per learner and size.
    from cogarch.paper.tuned import sampler_seed

    assert study.user_attrs["sampler_seed"] == sampler_seed("q", 2)
    assert len({sampler_seed(a, n) for a in ("q", "dyna", "ml@paper") for n in (6, 10)}) == 6
    (trial,) = study.trials
    assert len(trial.user_attrs["tail_pains"]) == 2  # one per tuning seed, and no other run
    evaluated = [r["seed"] for r in contest.records("q", 2)]
    assert evaluated == derive_seeds(7, 3)
    assert not set(evaluated) & set(tuning_seeds(100))
    setup = rp.Setup(levels=(2,), seeds=3, base_seed=7, tune=budget, calibration_levels=(2,))
    assert setup.calibration_seeds() == derive_seeds(7, 3)
    assert [t.seed for t in cal.ranking_plan([("dyna", 2)])] == tuning_seeds(3)
    # The floors' search (the oracle's grid) runs on tuning seeds too, never evaluation ones.
    assert set(FloorSetup().search_seeds) <= set(tuning_seeds(100))
    assert not set(FloorSetup().search_seeds) & set(derive_seeds(0, 100))
