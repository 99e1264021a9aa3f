"""The reproduction's figures fit at any number of levels, show ML extended, and put the surface's
labels and colours on one scale."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cogarch.experiments.backends import SerialBackend
from cogarch.experiments.sweep import SweepOutcome, run_sweep
from cogarch.experiments.sweepfile import override, plan
from cogarch.paper import figures, report
from cogarch.paper import reproduce as rp

pytest.importorskip("matplotlib")

ONE = {2: "paper-2"}
FOUR = {2: "paper-2", 3: "paper-3", 4: "paper-4", 5: "paper-5"}
#: Long names on purpose: a legend of many long entries is what got cropped.
AGENTS = ("ml@paper", "ml@extended", "random", "oracle")


@pytest.fixture(scope="module")
def records():
    tasks = plan(override(None, levels=[2, 3, 4, 5], modes=["graded", "normal"],
                          agents=list(AGENTS), seeds=2, steps=400))
    return run_sweep(tasks, backend=SerialBackend()).records


@pytest.fixture
def drawn(monkeypatch):
    """The figures drawn, by file name, instead of written."""
    out: dict[str, object] = {}
    monkeypatch.setattr(figures, "save", lambda fig, path: out.__setitem__(Path(path).name, fig))
    return out


def _inside(outer, inner, tol: float = 1.0) -> bool:
    return (inner.x0 >= outer.x0 - tol and inner.y0 >= outer.y0 - tol
            and inner.x1 <= outer.x1 + tol and inner.y1 <= outer.y1 + tol)


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def check_fits(fig) -> None:
    """Every drawn axes, title and legend inside the figure; no legend over a panel."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    for ax in fig.axes:
        if ax.get_visible():
            assert _inside(box, ax.get_tightbbox(renderer)), ax.get_title()
            assert ax.get_legend() is None or ax.get_legend().get_window_extent(renderer) is None
    title = fig._suptitle
    if title is not None:
        assert _inside(box, title.get_window_extent(renderer)), title.get_text()
    for legend in fig.legends:
        extent = legend.get_window_extent(renderer)
        assert _inside(box, extent), "legend cropped"
        for ax in fig.axes:
            if ax.get_visible() and ax.get_label() != "<colorbar>":
                assert not _overlap(extent, ax.bbox), "legend over a panel"


@pytest.mark.slow
@pytest.mark.parametrize("scenarios", [ONE, FOUR], ids=["one level", "four levels"])
def test_every_figure_fits_at_any_number_of_levels(records, drawn, tmp_path, scenarios):
    figures.fig2(records, tmp_path / "f2.png", scenarios=scenarios, agents=AGENTS[:2])
    figures.fig3(records, tmp_path / "f3.png", scenarios=scenarios, agents=AGENTS,
                 thresholds=dict.fromkeys(scenarios, 0.2),
                 title="Fig. 3, every agent: moving average of $P_p$ (mean over seeds, "
                       "band = min..max)")
    figures.fig4(records, tmp_path / "f4.png", scenarios=scenarios, numerator="random",
                 denominators=AGENTS[:2])
    assert set(drawn) == {"f2.png", "f3.png", "f4.png"}
    for fig in drawn.values():
        check_fits(fig)


def _legend_names(fig) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


@pytest.mark.slow
def test_the_reproduction_draws_ml_extended_in_every_figure(records, drawn, tmp_path):
    setup = rp.Setup(seeds=2, levels=(2, 3), rl_agents=("random",), surface_levels=(),
                     distractor_levels=())
    outcome = SweepOutcome(tasks=[], records=list(records), ran=0, skipped=0, out_dir=None)
    rep = rp.Reproduction(outcome, setup, 0.0, "serial", 1, cpu_seconds=0.0, load=0.0)
    report.write_figures(rep, tmp_path)
    assert set(drawn) == {rp.FIGURES[k] for k in ("fig2", "fig3", "fig3-all", "fig4")}
    for name, fig in drawn.items():
        assert any("ML (extended)" in t for t in _legend_names(fig)), name
        check_fits(fig)


def test_the_surface_labels_and_colours_cells_on_one_scale(drawn, tmp_path):
    ratio = np.array([[0.5, 1.0, np.nan], [2.0, 4.0, 1.25]])
    decided = np.array([[True, False, False], [True, True, False]])
    figures.surface_heatmap([("ML paper", (6, 10), (25, 50, 100), ratio, decided)],
                            tmp_path / "s.png")
    fig = drawn["s.png"]
    ax = fig.axes[0]
    (image,) = ax.get_images()
    # The image holds the ratios themselves, on a log norm centred on 1 ...
    np.testing.assert_array_equal(np.asarray(image.get_array().filled(np.nan)), ratio)
    assert image.norm(1.0) == pytest.approx(0.5)
    assert image.norm(0.5) == pytest.approx(1 - image.norm(2.0))
    # ... each cell's label is the value its colour comes from, undecided cells say so ...
    labels = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text()
              for t in ax.texts}
    assert labels[(0, 0)] == "0.5" and labels[(1, 1)] == "4" and labels[(0, 2)] == "-"
    assert labels[(0, 1)] == "1\nundecided" and labels[(1, 2)] == "1.2\nundecided"
    assert sum(p.get_hatch() is not None for p in ax.patches) == 2
    # ... and the colour bar is marked in ratios, not in log2.
    bar = fig.axes[1]
    ticks = [t.get_text() for t in bar.get_yticklabels()]
    assert ticks == ["0.25", "0.5", "1", "2", "4"]
    assert "log2" not in bar.get_ylabel()
    check_fits(fig)
