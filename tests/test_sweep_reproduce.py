"""The reproduction command on a tiny setup: tables, figures, the hand-written text kept."""

from __future__ import annotations


from pathlib import Path

import pytest

from cogarch.paper import reproduce as rp
from tests.cli_helpers import cli

pytest.importorskip("matplotlib")
TINY = [
    "--levels",
    "2,3",
    "--steps",
    "700",
    "--seeds",
    "2",
    "--rl-agents",
    "falcon,q",
    "--baseline",
    "random",
    "--exact-levels",
    "2",
    "--surface-levels",
    "3",
    "--surface-intervals",
    "10,50",
    "--surface-seeds",
    "1",
    "--distractor-levels",
    "3",
    "--workers",
    "1",
    "--quiet",
]
#: 2 levels x 2 seeds x (ML paper and extended, normal and graded; random, falcon, q, oracle)
MAIN = 2 * 2 * 8
#: search: levels 2 and 3 x 7 values of scarce x 3 seeds; evaluation: the searched oracle on
#: both chains, the oracle and both ML presets on the 2-level one, x 2 seeds
FLOORS = 2 * 7 * 3 + (2 + 3) * 2
#: two surfaces (without and with distractors) x 2 presets x (normal + 2 intervals) x 1 seed
SURFACE = 2 * 2 * 3


@pytest.mark.slow
def test_reproduce_writes_tables_and_figures_and_keeps_prose(tmp_path, capsys):
    docs, work = tmp_path / "docs", tmp_path / "work"
    args = ["reproduce", *TINY, "--work", str(work), "--docs", str(docs)]
    code, _, err = cli(args, capsys)
    assert code == 0, err
    text = (docs / "results.md").read_text()
    assert rp.BEGIN in text and rp.END in text
    assert "--levels 2,3 --steps 700 --rl-agents random,falcon,q --exact-levels 2" in text
    assert "| 2 | ML paper |" in text and "| 3 | random |" in text
    for title in ("### Conclusions", "### The floor", "exact optimum (value iteration",
                  "### Fig. 2 as a surface", "distractor", "| 2 | random |", "cap / rate"):
        assert title in text, title
    for name in (*rp.FIGURES.values(), rp.SURFACE_FIGURE):
        assert (docs / "figures" / name).read_bytes()[:4] == b"\x89PNG"
    assert len(list((work / "runs").glob("*.json"))) == MAIN
    total = MAIN + FLOORS + SURFACE

    (docs / "results.md").write_text(
        "# Mine\n\nHand-written.\n\n" + text.split("\n\n", 2)[2] + "\n## Discussion\n\nStays.\n"
    )
    code, _, err = cli(args, capsys)
    assert code == 0, err
    again = (docs / "results.md").read_text()
    assert again.startswith("# Mine\n\nHand-written.") and again.endswith(
        "## Discussion\n\nStays.\n"
    )
    assert again.count(rp.BEGIN) == 1 and f"0 run by this command, {total} resumed" in again

    code, _, err = cli([*args, "--fresh"], capsys)
    assert code == 0 and f"{total} run by this command" in (docs / "results.md").read_text()


@pytest.mark.slow
def test_reproduce_with_more_seeds_reuses_its_work_folder(tmp_path, capsys):
    docs, work = tmp_path / "docs", tmp_path / "work"
    one = [a if a != "2" or TINY[i - 1] != "--seeds" else "1" for i, a in enumerate(TINY)]
    code, _, err = cli(["reproduce", *one, "--work", str(work), "--docs", str(docs)], capsys)
    assert code == 0, err
    before = len(list((work / "runs").glob("*.json")))
    code, _, err = cli(["reproduce", *TINY, "--work", str(work), "--docs", str(docs)], capsys)
    assert code == 0, err
    assert before == MAIN // 2 and len(list((work / "runs").glob("*.json"))) == MAIN
    text = (docs / "results.md").read_text()
    assert "resumed from disk" in text and "different sweep" not in err


@pytest.mark.rl
def test_setup_plans_the_union_of_both_figures():
    # The default RL agents include dqn and ppo, whose runs are only planned with the rl extra.
    pytest.importorskip("stable_baselines3", reason="the default RL agents need the rl extra")
    setup = rp.Setup(seeds=3, levels=(2, 3), steps=100)
    tasks = rp.plan_reproduction(setup.specs())
    kinds = {(t.label, t.mode) for t in tasks}
    assert kinds == {
        ("ml@paper", "normal"),
        ("ml@paper", "graded"),
        ("ml@extended", "normal"),
        ("ml@extended", "graded"),
        ("falcon", "graded"),
        ("falcon@cogarch-0.1", "graded"),
        ("q", "graded"),
        ("dyna", "graded"),
        ("dqn", "graded"),
        ("ppo", "graded"),
        ("oracle", "graded"),
        ("random", "graded"),
    }
    assert len(tasks) == len({t.run_id for t in tasks}) == 2 * 3 * 12
    from cogarch.cli.reproduce_request import ReproduceRequest

    def line(**options):
        request = ReproduceRequest(**options)
        return request.written(request.setup()).command_line()

    assert line() == "cogarch reproduce --seeds 5 --workers 2"
    assert line(work=Path("runs/reproduce"), docs=Path("docs")) == (
        "cogarch reproduce --seeds 5 --workers 2")
    assert line(work=Path("my runs"), docs=Path("out")) == (
        "cogarch reproduce --seeds 5 --workers 2 --work 'my runs' --docs out")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--baseline", "ghost"], "unknown agent 'ghost'"),
        (["--baseline", "ml"], "--baseline ml"),
        (["--rl-agents", "q,ml@extended"], "--rl-agents ml@extended"),
        (["--surface-levels", "6,6"], "--surface-levels 6,6"),
        (["--surface-intervals", "none"], "--surface-intervals none"),
        (["--exact-levels", "9"], "--exact-levels 9"),
        (["--seeds", "0"], "--seeds 0"),
        (["--levels", "3,3"], "--levels 3,3"),
        (["--steps", "0"], "--steps 0"),
    ],
)
def test_reproduce_bad_input_exits_2(tmp_path, capsys, argv, message):
    code, _, err = cli(
        ["reproduce", "--work", str(tmp_path / "w"), "--docs", str(tmp_path / "d"), *argv], capsys
    )
    assert code == 2 and message in err
    assert not (tmp_path / "w").exists() and not (tmp_path / "d").exists()


def test_fresh_refuses_a_folder_that_is_not_a_sweep(tmp_path, capsys):
    work = tmp_path / "w"
    (work / "runs").mkdir(parents=True)
    (work / "runs" / "precious.json").write_text("{}")
    (work / "manifest.json").write_text('{"kind": "something else"}')
    code, _, err = cli(
        ["reproduce", *TINY, "--work", str(work), "--docs", str(tmp_path / "d"), "--fresh"], capsys
    )
    assert code == 2 and "holds no cogarch sweep" in err
    assert (work / "runs" / "precious.json").exists()


def test_a_missing_extra_stops_reproduce_before_any_run(tmp_path, capsys, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "torch" else real(name, *a))
    code, _, err = cli(["reproduce", "--rl-agents", "q,dqn", "--work", str(tmp_path / "w"),
                        "--docs", str(tmp_path / "d")], capsys)
    assert code == 2 and "--rl-agents dqn: cannot run here" in err and "cogarch[rl]" in err
    assert "--rl-agents q" in err
    assert not (tmp_path / "w").exists() and not (tmp_path / "d").exists()


def test_a_missing_extra_is_named_after_the_flags_and_left_out_of_the_suggestion(
    tmp_path, capsys, monkeypatch
):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "torch" else real(name, *a))
    base = ["reproduce", "--work", str(tmp_path / "w"), "--docs", str(tmp_path / "d")]
    # A bad flag is reported as itself, though the default agents need the missing extra.
    code, _, err = cli([*base, "--exact-levels", "9"], capsys)
    assert code == 2 and "--exact-levels 9" in err and "cannot run here" not in err
    # The suggestion leaves out every agent that cannot run here, not only the first.
    code, _, err = cli([*base, "--rl-agents", "q,dqn,ppo"], capsys)
    assert code == 2 and "--rl-agents dqn: cannot run here" in err
    assert err.rstrip().endswith("e.g. --rl-agents q"), err


def test_the_command_line_defaults_are_the_reproductions():
    from cogarch.cli.app import load_command
    from cogarch.cli.reproduce_request import ReproduceRequest

    params = {p.name: p for p in load_command("reproduce").params}
    assert params["seeds"].default == rp.DEFAULT_SEEDS
    assert ",".join(rp.RL_AGENTS) in (params["rl_agents"].help or "")
    assert ReproduceRequest().setup() == rp.Setup()


def test_a_new_page_names_the_command_that_ran_and_claims_no_hand_written_part(tmp_path):
    from cogarch.paper import report

    page = tmp_path / "results.md"
    report.update_results(page, rp.BEGIN + "\nnumbers\n" + rp.END)
    text = page.read_text()
    assert "`cogarch reproduce` wrote this page" in text
    assert "written by hand" not in text and "tools/" not in text
    assert text.count(rp.BEGIN) == 1 and "numbers" in text


def test_reproduce_names_its_work_folder_work_not_out(tmp_path, capsys, monkeypatch):
    """Issue 32: a sweep folder problem under --work was reported as ``--out``."""
    from cogarch.errors import FieldError

    work = tmp_path / "w"
    work.write_text("a file")
    code, _, err = cli(["reproduce", *TINY, "--work", str(work), "--docs", str(tmp_path / "d")],
                       capsys)
    assert code == 2 and err.startswith(f"error: --work {work}: is not a folder"), err

    def refuse(*args, **kwargs):
        raise FieldError("out", "holds a different sweep", value=str(tmp_path / "w2" / "x"))

    monkeypatch.setattr(rp, "run_reproduction", refuse)
    code, _, err = cli(["reproduce", *TINY, "--work", str(tmp_path / "w2"), "--docs",
                        str(tmp_path / "d")], capsys)
    assert code == 2 and err.startswith("error: --work ") and "--out" not in err, err
