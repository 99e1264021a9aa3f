"""Figures with matplotlib's object-oriented API on the Agg backend (optional extra ``plot``).

``comparison`` draws one scenario's curves and ratios; ``fig2``/``fig3``/``fig4`` draw the
paper's three figures from sweep records. Nothing touches ``pyplot`` (no global state, no
display needed), and every PNG is written to a temporary file and renamed into place.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.runner import Record
from cogarch.files import atomic_path
from cogarch.errors import UsageError
from cogarch.experiments import aggregate
from cogarch.experiments.aggregate import Band
from cogarch.experiments.paper import RATIO_RANGE

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from cogarch.experiments.compare import Comparison

LABELS = {
    "ml": "ML",
    "ml@paper": "ML (paper)",
    "ml@extended": "ML (extended)",
    "falcon": "TD-FALCON (RL)",
    "falcon@cogarch-0.1": "TD-FALCON (cogarch 0.1)",
    "q": "Q-learning",
    "dyna": "Dyna-Q",
    "dqn": "DQN",
    "ppo": "maskable PPO",
    "oracle": "oracle",
    "random": "random",
}
COLORS = {
    "ml": "tab:blue",
    "ml@paper": "tab:blue",
    "ml@extended": "tab:purple",
    "falcon": "tab:red",
    "falcon@cogarch-0.1": "tab:pink",
    "q": "tab:orange",
    "dyna": "tab:brown",
    "dqn": "tab:olive",
    "ppo": "tab:cyan",
    "oracle": "tab:green",
    "random": "tab:gray",
}
DPI = 120


def label(agent: str) -> str:
    return LABELS.get(agent, agent)


def color(agent: str, i: int = 0) -> str:
    return COLORS.get(agent, f"C{i % 10}")


def new_figure(*, width: float, height: float) -> Figure:
    """A Figure on an Agg canvas; a clear error when matplotlib is not installed."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise UsageError("plots need matplotlib: pip install 'cogarch[plot]'") from None
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: Path) -> None:
    """Write ``fig`` as PNG, whole or not at all."""
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png", dpi=DPI, metadata={"Software": None})


def draw_band(ax: Axes, band: Band, *, name: str, c: str, width: float = 1.4) -> None:
    ax.fill_between(band.steps, band.lo, band.hi, color=c, alpha=0.2, linewidth=0)
    ax.plot(band.steps, band.center, color=c, linewidth=width, label=f"{name} (n={band.n})")


def _pain_axes(ax: Axes, bands: Mapping[str, Band], *, threshold: float | None, title: str) -> None:
    for i, (agent, band) in enumerate(bands.items()):
        draw_band(ax, band, name=label(agent), c=color(agent, i))
    if threshold is not None:
        ax.axhline(threshold, color="black", linestyle=":", linewidth=0.8, label="threshold")
    ax.set_title(title)
    ax.set_xlabel("iteration")
    ax.set_ylabel("moving average of $P_p$ (window 200)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small")


def _ratio_axes(
    ax: Axes,
    bands: Mapping[str, Band],
    *,
    reference: str,
    title: str,
    paper: tuple[float, float] | None = None,
) -> None:
    if paper is not None:
        ax.axhspan(
            *paper, color="gold", alpha=0.25, label=f"paper's range {paper[0]:g}-{paper[1]:g}"
        )
    for i, (agent, band) in enumerate(bands.items()):
        draw_band(ax, band, name=f"{label(agent)} / {label(reference)}", c=color(agent, i + 1))
    ax.axhline(1.0, color="black", linestyle=":", linewidth=0.8)
    ax.set_yscale("log")
    ax.set_title(title)
    ax.set_xlabel("iteration")
    ax.set_ylabel("ratio of $P_p$ moving averages")
    ax.legend(fontsize="small")


def comparison(cmp: Comparison, path: Path, *, threshold: float | None = None) -> None:
    """Curves with their spread over seeds and, with two or more agents, the ratio curves."""
    ratios = cmp.ratio_bands()
    fig = new_figure(width=8, height=7 if ratios else 4)
    axes = fig.subplots(2 if ratios else 1, 1, squeeze=False)[:, 0]
    _pain_axes(
        axes[0],
        cmp.bands(),
        threshold=threshold,
        title=f"{cmp.scenario} ({cmp.mode}): mean over seeds, band = min..max",
    )
    if ratios:
        _ratio_axes(
            axes[1],
            ratios,
            reference=cmp.reference,
            title="paired by seed: geometric mean, band = min..max",
        )
    save(fig, path)


def fig2(
    records: Sequence[Record], path: Path, *, scenarios: Mapping[int, str], agent: str = "ml"
) -> None:
    """Iterations until the agent learned every dependency, normal vs graded, by level.

    A line joins the medians of the runs that learned; every run is a dot; a run that never
    learned is a hollow triangle at its run length (a lower bound, not a value).
    """
    fig = new_figure(width=7, height=4.5)
    ax = fig.subplots()
    levels = sorted(scenarios)
    styles: dict[str, dict[str, Any]] = {
        "normal": dict(linewidth=3.0, color="black"),
        "graded": dict(linewidth=1.0, color="tab:blue"),
    }
    for k, (mode, style) in enumerate(styles.items()):
        medians: list[float] = []
        xs: list[int] = []
        shift = (k - 0.5) * 0.25
        for n in levels:
            runs = aggregate.select(records, scenario=scenarios[n], agent=agent, mode=mode)
            if not runs:
                continue
            learned = [r["learned_all_at"] for r in runs if r["learned_all_at"] is not None]
            never = [r["steps"] for r in runs if r["learned_all_at"] is None]
            ax.scatter([n + shift] * len(learned), learned, s=12, color=style["color"], alpha=0.6)
            if never:
                ax.scatter(
                    [n + shift] * len(never),
                    never,
                    s=40,
                    marker="^",
                    facecolors="none",
                    edgecolors=style["color"],
                )
            if learned:
                xs.append(n)
                medians.append(float(np.median(learned)))
        ax.plot(xs, medians, marker="o", label=f"{mode} (median of runs that learned)", **style)
    ax.scatter(
        [],
        [],
        s=40,
        marker="^",
        facecolors="none",
        edgecolors="gray",
        label="never learned (drawn at run length)",
    )
    ax.set_xticks(levels)
    # At least one level of margin: with a single level, autoscaling would put the normal and
    # graded markers (shifted by -/+0.125) on the two edges of the plot.
    margin = max(1.0, 0.08 * (levels[-1] - levels[0])) if levels else 1.0
    if levels:
        ax.set_xlim(levels[0] - margin, levels[-1] + margin)
    ax.set_xlabel("levels of hierarchy")
    ax.set_ylabel("iterations to learn all dependencies")
    ax.set_title(f"Fig. 2: {label(agent)} in normal vs graded worlds")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small")
    save(fig, path)


def _panels(levels: Sequence[int]) -> tuple[Figure, list[tuple[Axes, str, int]]]:
    """A figure with one panel per level, lettered a), b), ...; unused grid cells hidden."""
    rows, cols = (1, len(levels)) if len(levels) <= 2 else (2, (len(levels) + 1) // 2)
    fig = new_figure(width=5.5 * cols, height=4 * rows)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax in axes[len(levels) :]:
        ax.set_visible(False)
    return fig, list(zip(axes, "abcdefgh", levels, strict=False))


def _mark_learned(ax: Axes, ml_runs: Sequence[Record]) -> None:
    """A dashed line at the median step where ML had learned every dependency (if it did)."""
    steps = [r["learned_all_at"] for r in ml_runs if r.get("learned_all_at") is not None]
    if steps:
        ax.axvline(
            float(np.median(steps)),
            color=color("ml"),
            linestyle="--",
            linewidth=0.8,
            label=f"ML learned all (median, {len(steps)}/{len(ml_runs)} runs)",
        )


def fig3(
    records: Sequence[Record],
    path: Path,
    *,
    scenarios: Mapping[int, str],
    agents: Sequence[str] = ("ml", "falcon"),
    mode: str = "graded",
    thresholds: Mapping[int, float] | None = None,
    title: str = "Fig. 3: moving average of $P_p$ (mean over seeds, band = min..max)",
    shared_legend: bool = False,
) -> None:
    """Moving average of P_p for each agent, one panel per level, with the seeds' spread; the
    first ML agent named marks when it had learned every dependency. ``shared_legend``: one
    legend under the panels instead of one per panel (for many agents)."""
    ml = next((a for a in agents if a.split("@")[0] == "ml"), "ml")
    fig, panels = _panels(sorted(scenarios))
    for ax, letter, n in panels:
        bands = {
            a: aggregate.pain_band(rs)
            for a in agents
            if (rs := aggregate.select(records, scenario=scenarios[n], agent=a, mode=mode))
        }
        _mark_learned(ax, aggregate.select(records, scenario=scenarios[n], agent=ml, mode=mode))
        _pain_axes(
            ax, bands, threshold=(thresholds or {}).get(n), title=f"{letter}) {n} levels, {mode}"
        )
        if shared_legend and (legend := ax.get_legend()) is not None:
            legend.remove()
    if shared_legend and panels:
        handles, names = panels[0][0].get_legend_handles_labels()
        fig.legend(handles, names, loc="outside lower center", ncol=5, fontsize="small")
    fig.suptitle(title)
    save(fig, path)


def fig4(
    records: Sequence[Record],
    path: Path,
    *,
    scenarios: Mapping[int, str],
    numerator: str = "falcon",
    denominator: str = "ml",
    mode: str = "graded",
) -> None:
    """The paired RL/ML ratio of P_p moving averages, one panel per level, log scale."""
    fig, panels = _panels(sorted(scenarios))
    for ax, letter, n in panels:
        num = aggregate.select(records, scenario=scenarios[n], agent=numerator, mode=mode)
        den = aggregate.select(records, scenario=scenarios[n], agent=denominator, mode=mode)
        bands: dict[str, Any] = {numerator: aggregate.ratio_band(num, den)} if num and den else {}
        _mark_learned(ax, den)
        _ratio_axes(
            ax,
            bands,
            reference=denominator,
            title=f"{letter}) {n} levels, {mode}",
            paper=RATIO_RANGE.get(n),
        )
    fig.suptitle(
        f"Fig. 4: {label(numerator)} / {label(denominator)} ratio of $P_p$ "
        "(geometric mean over seeds, band = min..max)"
    )
    save(fig, path)


def surface_heatmap(
    panels: Sequence[tuple[str, Sequence[int], Sequence[int], np.ndarray]], path: Path
) -> None:
    """Fig. 2 as a surface: one heatmap of graded/normal per panel, levels x stage interval.

    Each panel is ``(title, levels, intervals, ratio)`` with ``ratio[i, j]`` for levels[i] and
    intervals[j] (NaN: no run learned). The colour scale is log2 and centred on 1: blue cells
    are where graded ML learned everything sooner than normal ML, counted from step 0.
    """
    from matplotlib.colors import TwoSlopeNorm

    fig = new_figure(width=4.6 * len(panels), height=4.2)
    axes = np.atleast_1d(fig.subplots(1, len(panels), squeeze=False).ravel())
    finite = [np.log2(r[np.isfinite(r)]) for _, _, _, r in panels]
    span = max([float(np.max(np.abs(f))) for f in finite if f.size] + [1.0])
    norm = TwoSlopeNorm(vmin=-span, vcenter=0.0, vmax=span)
    image = None
    for ax, (title, levels, intervals, ratio) in zip(axes, panels, strict=True):
        image = ax.imshow(np.log2(ratio), cmap="RdBu_r", norm=norm, aspect="auto", origin="lower")
        for i in range(len(levels)):
            for j in range(len(intervals)):
                v = ratio[i, j]
                dark = np.isfinite(v) and abs(np.log2(v)) > 0.6 * span
                ax.text(j, i, "-" if not np.isfinite(v) else f"{v:.2g}", ha="center",
                        va="center", fontsize="small", color="white" if dark else "black")
        ax.set_xticks(range(len(intervals)), [str(x) for x in intervals])
        ax.set_yticks(range(len(levels)), [str(n) for n in levels])
        ax.set_xlabel("steps between stages (graded)")
        ax.set_ylabel("levels")
        ax.set_title(title, fontsize="medium")
    if image is not None:
        bar = fig.colorbar(image, ax=list(axes), shrink=0.8)
        bar.set_label("log2(graded / normal learned_all_at)")
    save(fig, path)
