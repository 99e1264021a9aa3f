"""The reproduction's figures: Figs. 2-4 of the paper and the Fig. 2 surface, from records.

They draw with the engine's helpers (:mod:`cogarch.experiments.plots`) and set the paper's own
numbers (:mod:`.published`) beside the measurement; like every figure, nothing touches
``pyplot`` and each PNG is written whole or not at all.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.experiments import aggregate
from cogarch.experiments.plots import color, label, new_figure, pain_axes, ratio_axes, save
from cogarch.paper.published import RATIO_RANGE
from cogarch.runner import Record

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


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
        pain_axes(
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
        ratio_axes(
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
