"""Comparisons: pairing by seed, bands, ratios, the summary stats, and the compare command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cogarch.experiments import aggregate
from cogarch.experiments.compare import compare
from cogarch.scenario.builtin import chain_scenario
from tests.cli_helpers import cli


def record(agent: str, seed_index: int, values: list[float], **extra) -> dict:
    curve = [[100 * (i + 1), v] for i, v in enumerate(values)]
    base = {
        "agent": agent,
        "seed_index": seed_index,
        "pain_moving_average": curve,
        "tail_pain": values[-1],
        "mean_pain": float(np.mean(values)),
        "learned_all_at": None,
        "converged_at": None,
    }
    return {**base, **extra}


def test_pain_band_is_mean_with_min_max():
    band = aggregate.pain_band([record("a", 0, [0.1, 0.3]), record("a", 1, [0.3, 0.5])])
    assert band.steps.tolist() == [100, 200] and band.n == 2
    assert np.allclose(band.center, [0.2, 0.4])
    assert np.allclose(band.lo, [0.1, 0.3]) and np.allclose(band.hi, [0.3, 0.5])


def test_ratio_band_pairs_by_seed_and_takes_the_geometric_mean():
    rl = [record("rl", 1, [1.0, 4.0]), record("rl", 0, [0.1, 0.4])]  # out of order on purpose
    ml = [record("ml", 0, [0.1, 0.1]), record("ml", 1, [0.1, 0.4]), record("ml", 2, [1.0, 1.0])]
    band = aggregate.ratio_band(rl, ml)
    # seed 0: [1, 4]; seed 1: [10, 10]; seed 2 has no partner.
    assert band.n == 2
    assert np.allclose(band.center, [math.sqrt(10), math.sqrt(40)])
    assert np.allclose(band.lo, [1, 4]) and np.allclose(band.hi, [10, 10])
    assert np.allclose(aggregate.tail_ratios(rl, ml), [4.0, 10.0])
    assert aggregate.geometric_mean([4.0, 9.0, float("nan")]) == pytest.approx(6.0)


def test_ratio_after_starts_at_the_denominators_step():
    rl = [record("rl", 0, [1.0, 2.0, 3.0]), record("rl", 1, [1.0, 1.0, 1.0])]
    ml = [
        record("ml", 0, [1.0, 1.0, 1.0], converged_at=200),
        record("ml", 1, [1.0, 1.0, 1.0], converged_at=None),
    ]
    after = aggregate.ratio_after(rl, ml, start="converged_at")
    assert after[0].tolist() == [2.0, 3.0] and after[1].size == 0
    ml[1]["learned_all_at"] = 300
    assert aggregate.ratio_after(rl, ml, start="learned_all_at")[1].tolist() == [1.0]


def test_curves_of_different_lengths_are_refused():
    with pytest.raises(ValueError, match="different lengths"):
        aggregate.pain_band([record("a", 0, [0.1]), record("a", 1, [0.1, 0.2])])


def test_stat_counts_the_runs_that_reached_a_step():
    s = aggregate.Stat.of([300, None, 100, 200])
    assert (s.count, s.runs, s.median, s.lo, s.hi) == (3, 4, 200.0, 100, 300)
    assert aggregate.Stat.of([None, None]).median is None


def test_compare_pairs_agents_on_the_same_seeds():
    cmp = compare(chain_scenario(3), agents=["oracle", "random"], seeds=3, steps=1500)
    assert cmp.reference == "oracle" and cmp.mode == "graded"
    seeds = {a: [r["seed"] for r in rs] for a, rs in cmp.records.items()}
    assert seeds["oracle"] == seeds["random"] and len(set(seeds["oracle"])) == 3
    oracle, rnd = cmp.summaries()
    assert rnd.tail_pain_mean > oracle.tail_pain_mean
    ratios = cmp.tail_ratios()["random"]
    expected = [
        r["tail_pain"] / o["tail_pain"]
        for r, o in zip(cmp.records["random"], cmp.records["oracle"], strict=True)
    ]
    assert ratios == pytest.approx(expected) and min(ratios) > 1
    assert set(cmp.ratio_bands()) == {"random"}


def test_cli_compare_prints_tables_and_writes_plot_and_folder(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png, out = tmp_path / "c.png", tmp_path / "runs"
    code, stdout, err = cli(
        [
            "compare",
            "paper-6",
            "--agents",
            "oracle,random",
            "--seeds",
            "2",
            "--steps",
            "1000",
            "--mode",
            "normal",
            "--workers",
            "1",
            "--plot",
            str(png),
            "--out",
            str(out),
        ],
        capsys,
    )
    assert code == 0, err
    assert "paper-6 (normal): 2 seeds" in stdout and "random/oracle" in stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["specs"][0]["kind"] == "compare" and len(manifest["runs"]) == 4


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--agents", "oracle,ghost"], "unknown agent 'ghost'"),
        (["--agents", "oracle,oracle"], "listed twice"),
        (["--agents", ""], "--agents: empty list"),
        (["--seeds", "0"], "--seeds 0"),
        (["--seed-list", ","], "--seed-list: empty list"),
        (["--mode", "wild"], "--mode 'wild'"),
        (["--plot", "no/such/folder/c.png"], "--plot no/such/folder/c.png: folder"),
    ],
)
def test_cli_compare_bad_input_exits_2(capsys, argv, message):
    code, _, err = cli(["compare", "paper-6", "--steps", "200", "--workers", "1", *argv], capsys)
    assert code == 2 and message in err and "Traceback" not in err


def test_cli_compare_unknown_scenario_exits_2(capsys):
    code, _, err = cli(["compare", "paper-7.yaml", "--agents", "oracle"], capsys)
    assert code == 2 and "paper-7.yaml" in err


def test_a_preset_set_with_set_is_found_and_named(capsys):
    """--set ml.preset=extended runs ml@extended: the table finds those runs under that name
    (it used to look them up as 'ml' and crash with an IndexError)."""
    code, out, err = cli(["compare", "paper-6", "--agents", "ml,oracle", "--seed-list", "1",
                          "--steps", "300", "--set", "ml.preset=extended"], capsys)
    assert code == 0, err
    assert "ml@extended" in out and "Traceback" not in err


def test_two_agents_that_run_the_same_are_refused(capsys):
    code, _, err = cli(["compare", "paper-6", "--agents", "ml@extended,ml", "--seed-list", "1",
                        "--steps", "100", "--set", "ml.preset=extended"], capsys)
    assert code == 2 and "plans the same run twice" in err


def test_the_summary_footnote_has_no_stray_escape(capsys):
    """Issue 32: ``median \\[min-max]`` in a terminal and through a pipe (markup is off)."""
    code, out, err = cli(["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1",
                          "--steps", "100", "--workers", "1"], capsys)
    assert code == 0, err
    assert "median [min-max]" in out and "\\[" not in out


def test_converged_at_of_runs_that_never_rose_above_the_threshold_is_never_above():
    """Issue 32: converged_at 0 (the average never reached the threshold, as ML's and the
    oracle's in graded worlds) is shown as such, not as "converged at step 0"."""
    assert aggregate.converged_text([0, 0]) == "never above 2/2"
    assert aggregate.converged_text([1200, 1400]) == "1,300 [1,200-1,400] 2/2"
    assert aggregate.converged_text([1200, None, 0]) == "1,200 1/2; never above 1/3"
    assert aggregate.converged_text([None, None]) == "never 0/2"


def test_the_compare_table_says_never_above_for_graded_ml_and_oracle(capsys):
    code, out, err = cli(["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1",
                          "--steps", "400", "--mode", "graded", "--workers", "1"], capsys)
    assert code == 0, err
    row = next(line for line in out.splitlines() if line.startswith("│ oracle "))
    assert "never above 1/1" in row and "│ 0 1/1" not in row
    assert "never above: it never reached it" in " ".join(out.split())
