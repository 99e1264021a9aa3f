"""The reproduction's figures: Figs. 2-4 of the paper and the Fig. 2 surface, from records.

They draw with the engine's helpers (:mod:`cogarch.experiments.plots`) and set the paper's own
numbers (:mod:`.published`) beside the measurement; like every figure, nothing touches
``pyplot`` and each PNG is written whole or not at all. Every figure fits at any number of
levels: titles wrap to the figure's width, and legends sit in one row block under the panels
(constrained layout makes room), never over the data.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.experiments import aggregate
from cogarch.experiments.plots import color, label, new_figure, pain_axes, ratio_axes, save
from cogarch.paper.published import RATIO_RANGE
from cogarch.run.record import Record

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Points per character of a title, as a share of its font size (a generous average, so a
#: wrapped line never runs past the figure's edge).
CHAR_WIDTH = 0.6
#: Width of one legend column in inches, for choosing how many columns fit.
LEGEND_COLUMN = 2.6


def wrap_title(text: str, *, width: float, fontsize: float = 14.4) -> str:
    """``text`` wrapped to lines that fit ``width`` inches at ``fontsize`` points."""
    chars = max(20, int(width * 72 / (CHAR_WIDTH * fontsize)))
    return textwrap.fill(text, width=chars, break_on_hyphens=False)


def shared_legend(fig: Figure, axes: Sequence[Axes]) -> None:
    """One legend under the panels with every distinct entry of ``axes`` (their own removed)."""
    handles: dict[str, Any] = {}
    for ax in axes:
        for h, name in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(name, h)
        if (legend := ax.get_legend()) is not None:
            legend.remove()
    if not handles:
        return
    # As many columns as fit the figure's width: try from the most down to one, measuring the
    # legend as drawn (names differ in length, so a column count from the width alone crops).
    width = fig.get_size_inches()[0] * fig.dpi
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for ncol in range(min(len(handles), max(1, int(width // (LEGEND_COLUMN * fig.dpi)) + 1)), 0,
                      -1):
        legend = fig.legend(list(handles.values()), list(handles), loc="outside lower center",
                            ncol=ncol, fontsize="small")
        if ncol == 1 or legend.get_window_extent(renderer).width <= 0.98 * width:
            return
        legend.remove()


def _title(fig: Figure, text: str) -> None:
    fig.suptitle(wrap_title(text, width=float(fig.get_size_inches()[0])))


#: Fig. 2's series: (mode, preset) -> line style; the paper preset solid, extended dashed.
FIG2_STYLES: dict[str, dict[str, Any]] = {
    "normal": dict(linewidth=3.0, color="black"),
    "graded": dict(linewidth=1.0, color="tab:blue"),
}
EXTENDED_STYLES: dict[str, dict[str, Any]] = {
    "normal": dict(linewidth=2.0, color="dimgray", linestyle="--"),
    "graded": dict(linewidth=1.0, color="tab:purple", linestyle="--"),
}


def fig2(
    records: Sequence[Record],
    path: Path,
    *,
    scenarios: Mapping[int, str],
    agent: str = "ml",
    agents: Sequence[str] | None = None,
) -> None:
    """Iterations until ML learned every dependency, normal vs graded, by level, for each of
    ``agents`` (default: ``agent`` alone; a second ML preset is drawn dashed).

    A line joins the medians of the runs that learned; every run is a dot; a run that never
    learned is a hollow triangle at its run length (a lower bound, not a value). Each series
    sits at its own small offset from the level, its median too.
    """
    chosen = list(agents or (agent,))
    fig = new_figure(width=7, height=5)
    ax = fig.subplots()
    levels = sorted(scenarios)
    series = [(a, mode) for a in chosen for mode in FIG2_STYLES]
    step = 0.5 / max(1, len(series))
    for k, (who, mode) in enumerate(series):
        style = (EXTENDED_STYLES if who.endswith("@extended") else FIG2_STYLES)[mode]
        shift = (k - (len(series) - 1) / 2) * step
        medians: list[float] = []
        xs: list[float] = []
        for n in levels:
            runs = aggregate.select(records, scenario=scenarios[n], agent=who, mode=mode)
            if not runs:
                continue
            learned = [r["learned_all_at"] for r in runs if r["learned_all_at"] is not None]
            never = [r["steps"] for r in runs if r["learned_all_at"] is None]
            ax.scatter([n + shift] * len(learned), learned, s=12, color=style["color"], alpha=0.6)
            if never:
                ax.scatter([n + shift] * len(never), never, s=40, marker="^",
                           facecolors="none", edgecolors=style["color"])
            if learned:
                xs.append(n + shift)
                medians.append(float(np.median(learned)))
        name = f"{label(who)}, {mode}" if len(chosen) > 1 else mode
        ax.plot(xs, medians, marker="o", label=f"{name} (median of runs that learned)", **style)
    ax.scatter([], [], s=40, marker="^", facecolors="none", edgecolors="gray",
               label="never learned (drawn at run length)")
    ax.set_xticks(levels)
    # At least one level of margin: with a single level, autoscaling would put the series'
    # markers (shifted by up to -/+0.25) on the two edges of the plot.
    margin = max(1.0, 0.08 * (levels[-1] - levels[0])) if levels else 1.0
    if levels:
        ax.set_xlim(levels[0] - margin, levels[-1] + margin)
    ax.set_xlabel("levels of hierarchy")
    ax.set_ylabel("iterations to learn all dependencies")
    names = " and ".join(label(a) for a in chosen)
    ax.set_title(wrap_title(f"Fig. 2: {names} in normal vs graded worlds", width=7, fontsize=12))
    ax.set_ylim(bottom=0)
    ax.legend()
    shared_legend(fig, [ax])
    save(fig, path)


def _panels(levels: Sequence[int]) -> tuple[Figure, list[tuple[Axes, str, int]]]:
    """A figure with one panel per level, lettered a), b), ...; unused grid cells hidden."""
    rows, cols = (1, len(levels)) if len(levels) <= 2 else (2, (len(levels) + 1) // 2)
    fig = new_figure(width=5.5 * cols, height=4 * rows + 1.2)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax in axes[len(levels) :]:
        ax.set_visible(False)
    return fig, list(zip(axes, "abcdefgh", levels, strict=False))


def _mark_learned(ax: Axes, ml_runs: Sequence[Record], ml: str) -> str:
    """A dashed line at the median step where ML had learned every dependency (if it did);
    returns the count for the panel's title."""
    steps = [r["learned_all_at"] for r in ml_runs if r.get("learned_all_at") is not None]
    if steps:
        ax.axvline(
            float(np.median(steps)),
            color=color("ml"),
            linestyle="--",
            linewidth=0.8,
            label=f"{label(ml)} learned all (median of the runs that did)",
        )
    return f"{label(ml)} learned all in {len(steps)}/{len(ml_runs)}" if ml_runs else ""


def fig3(
    records: Sequence[Record],
    path: Path,
    *,
    scenarios: Mapping[int, str],
    agents: Sequence[str] = ("ml", "falcon"),
    mode: str = "graded",
    thresholds: Mapping[int, float] | None = None,
    title: str = "Fig. 3: moving average of $P_p$ (mean over seeds, band = min..max)",
) -> None:
    """Moving average of P_p for each agent, one panel per level, with the seeds' spread; the
    first ML agent named marks when it had learned every dependency. One legend under the
    panels."""
    ml = next((a for a in agents if a.split("@")[0] == "ml"), "ml")
    fig, panels = _panels(sorted(scenarios))
    for ax, letter, n in panels:
        bands = {
            a: aggregate.pain_band(rs)
            for a in agents
            if (rs := aggregate.select(records, scenario=scenarios[n], agent=a, mode=mode))
        }
        learned = _mark_learned(
            ax, aggregate.select(records, scenario=scenarios[n], agent=ml, mode=mode), ml
        )
        head = f"{letter}) {n} levels, {mode}" + (f" ({learned})" if learned else "")
        pain_axes(ax, bands, threshold=(thresholds or {}).get(n), title=head)
    shared_legend(fig, [ax for ax, _, _ in panels])
    _title(fig, title)
    save(fig, path)


def fig4(
    records: Sequence[Record],
    path: Path,
    *,
    scenarios: Mapping[int, str],
    numerator: str = "falcon",
    denominator: str = "ml",
    denominators: Sequence[str] | None = None,
    mode: str = "graded",
) -> None:
    """The paired RL/ML ratio of P_p moving averages, one panel per level, log scale: one band
    per ML agent of ``denominators`` (default ``denominator`` alone)."""
    dens = list(denominators or (denominator,))
    fig, panels = _panels(sorted(scenarios))
    for ax, letter, n in panels:
        num = aggregate.select(records, scenario=scenarios[n], agent=numerator, mode=mode)
        bands: dict[str, Any] = {}
        for d in dens:
            den = aggregate.select(records, scenario=scenarios[n], agent=d, mode=mode)
            if num and den:
                bands[d] = aggregate.ratio_band(num, den)
        learned = _mark_learned(
            ax, aggregate.select(records, scenario=scenarios[n], agent=dens[0], mode=mode),
            dens[0],
        )
        head = f"{letter}) {n} levels, {mode}" + (f" ({learned})" if learned else "")
        ratio_axes(
            ax,
            bands,
            reference=numerator,
            title=head,
            paper=RATIO_RANGE.get(n),
            names={d: f"{label(numerator)} / {label(d)}" for d in dens},
            colors={d: color(d, i) for i, d in enumerate(dens)},
        )
    shared_legend(fig, [ax for ax, _, _ in panels])
    _title(
        fig,
        f"Fig. 4: {label(numerator)} / " + " and / ".join(label(d) for d in dens)
        + ", ratio of $P_p$ (geometric mean over seeds, band = min..max)",
    )
    save(fig, path)


def surface_heatmap(
    panels: Sequence[tuple[str, Sequence[int], Sequence[int], np.ndarray, np.ndarray]],
    path: Path,
    *,
    alpha: float = 0.05,
) -> None:
    """Fig. 2 as a surface: one heatmap of graded/normal per panel, levels x stage interval.

    Each panel is ``(title, levels, intervals, ratio, decided)`` with ``ratio[i, j]`` for
    levels[i] and intervals[j] (NaN: no run learned) and ``decided[i, j]`` whether the cell's
    paired sign test rejects at ``alpha``. Colours and labels are on one scale, the ratio
    itself, coloured on a log scale centred on 1 (the colour bar is marked in ratios): blue
    cells are where graded ML learned everything sooner than normal ML, counted from step 0.
    Undecided cells are hatched and say so.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import NullLocator

    fig = new_figure(width=4.6 * len(panels) + 1.0, height=4.6)
    axes = np.atleast_1d(fig.subplots(1, len(panels), squeeze=False).ravel())
    finite = [np.abs(np.log2(r[np.isfinite(r) & (r > 0)])) for _, _, _, r, _ in panels]
    span = max([float(np.max(f)) for f in finite if f.size] + [1.0])
    norm = LogNorm(vmin=2.0**-span, vmax=2.0**span)
    image = None
    for ax, (title, levels, intervals, ratio, decided) in zip(axes, panels, strict=True):
        image = ax.imshow(ratio, cmap="RdBu_r", norm=norm, aspect="auto", origin="lower")
        for i in range(len(levels)):
            for j in range(len(intervals)):
                v = ratio[i, j]
                known = bool(np.isfinite(v))
                dark = known and abs(np.log2(v)) > 0.6 * span
                text = "-" if not known else f"{v:.2g}"
                if known and not decided[i, j]:
                    text += "\nundecided"
                    ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="//",
                                           edgecolor="0.55", linewidth=0))
                ax.text(j, i, text, ha="center", va="center", fontsize="small",
                        color="white" if dark else "black")
        ax.set_xticks(range(len(intervals)), [str(x) for x in intervals])
        ax.set_yticks(range(len(levels)), [str(n) for n in levels])
        ax.set_xlabel("steps between stages (graded)")
        ax.set_ylabel("levels")
        ax.set_title(title, fontsize="medium")
    if image is not None:
        bar = fig.colorbar(image, ax=list(axes), shrink=0.8)
        bar.set_label("graded / normal learned_all_at (log scale)")
        ticks = [2.0**k for k in range(-int(span), int(span) + 1)]
        bar.set_ticks(ticks, labels=[f"{t:g}" for t in ticks])
        bar.ax.yaxis.set_minor_locator(NullLocator())
    _title(fig, f"Fig. 2 as a surface; hatched: undecided (paired sign test, p >= {alpha:g})")
    save(fig, path)
