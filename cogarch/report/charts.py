"""What the report pages' plotly charts share: the palette, names made plain text for plotly,
the ticks of a ratio's log axis, a moving average.

plotly reads trace names, legend entries, hover labels and axis titles as its own markup
(``<a href>``, ``<b>``, ``<br>``, ``<span style>``, entities): a user string given to it as is
would become a link or styled text. :func:`plotly_text` escapes ``&``, ``<`` and ``>`` as
entities, which plotly shows as the characters themselves, so every name is literal text.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

#: Series colours, no two alike for the first 15 (tab10, then the darker tab20b/c tones).
PALETTE = (
    "#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173",
)
#: Ticks a ratio axis may label: 1, 2 and 5 times each power of ten.
_STEPS = (1.0, 2.0, 5.0)


def plotly_text(text: object) -> str:
    """``text`` as plotly shows it literally (its markup characters as entities)."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def color(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


def dash(i: int) -> str:
    """Solid for the first round of the palette, then dashed, so series stay apart."""
    return ("solid", "dash", "dot")[(i // len(PALETTE)) % 3]


def ratio_axis(values: Sequence[float | None]) -> dict[str, object]:
    """A plotly log axis for ratios: the range holds the values and 1, and the ticks are
    1, 2, 5 times powers of ten written as numbers (``0.2``, ``0.5``, ``1``, ``2``), below 1
    as well as above (plotly's own minor labels read ``2 3 4 ... 9``)."""
    finite = [v for v in values if v is not None and v > 0 and math.isfinite(v)]
    lo = min([*finite, 1.0 / 1.5])
    hi = max([*finite, 1.5])
    lo_exp, hi_exp = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    ticks = [m * 10.0 ** e for e in range(lo_exp, hi_exp + 1) for m in _STEPS]
    ticks = [t for t in ticks if lo / 1.5 <= t <= hi * 1.5]
    if len(ticks) > 12:  # a wide range: the powers of ten only
        ticks = [10.0 ** e for e in range(lo_exp, hi_exp + 1)]
    return {
        "type": "log",
        "range": [math.log10(lo) - 0.05, math.log10(hi) + 0.05],
        "tickvals": ticks,
        "ticktext": [f"{t:g}" for t in ticks],
    }


def moving_average(values: Sequence[float], window: int) -> list[float]:
    """The trailing mean of ``window`` points at each point (fewer at the start)."""
    out: list[float] = []
    total = 0.0
    for i, v in enumerate(values):
        total += v
        if i >= window:
            total -= values[i - window]
        out.append(round(total / min(i + 1, window), 4))
    return out
