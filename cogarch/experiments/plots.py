"""Figures with matplotlib's object-oriented API on the Agg backend (optional extra ``plot``).

``comparison`` draws one scenario's curves and ratios; the axes helpers, labels and colours
here are shared with the paper's figures (:mod:`cogarch.paper.figures`). Nothing touches
``pyplot`` (no global state, no display needed), and every PNG is written to a temporary file
and renamed into place.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from cogarch.files.atomic import atomic_path
from cogarch.errors import UsageError
from cogarch.experiments.aggregate import Band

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


def pain_axes(ax: Axes, bands: Mapping[str, Band], *, threshold: float | None, title: str) -> None:
    for i, (agent, band) in enumerate(bands.items()):
        draw_band(ax, band, name=label(agent), c=color(agent, i))
    if threshold is not None:
        ax.axhline(threshold, color="black", linestyle=":", linewidth=0.8, label="threshold")
    ax.set_title(title)
    ax.set_xlabel("iteration")
    ax.set_ylabel("moving average of $P_p$ (window 200)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small")


def ratio_axes(
    ax: Axes,
    bands: Mapping[str, Band],
    *,
    reference: str,
    title: str,
    paper: tuple[float, float] | None = None,
    names: Mapping[str, str] | None = None,
    colors: Mapping[str, str] | None = None,
) -> None:
    """Ratio bands on a log scale; ``names`` and ``colors`` replace a band's default legend
    name (``agent / reference``) and colour."""
    if paper is not None:
        ax.axhspan(
            *paper, color="gold", alpha=0.25, label=f"paper's range {paper[0]:g}-{paper[1]:g}"
        )
    for i, (agent, band) in enumerate(bands.items()):
        name = (names or {}).get(agent, f"{label(agent)} / {label(reference)}")
        draw_band(ax, band, name=name, c=(colors or {}).get(agent, color(agent, i + 1)))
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
    pain_axes(
        axes[0],
        cmp.bands(),
        threshold=threshold,
        title=f"{cmp.scenario} ({cmp.mode}): mean over seeds, band = min..max",
    )
    if ratios:
        ratio_axes(
            axes[1],
            ratios,
            reference=cmp.reference,
            title="paired by seed: geometric mean, band = min..max",
        )
    save(fig, path)
