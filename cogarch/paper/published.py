"""The numbers Starzyk, Raif & Tan (2010) report, in one place.

Every table, figure and tool that sets a measurement beside the paper's reads it here, so a
number quoted from the paper is written down once.
"""

from __future__ import annotations

#: Fig. 2 (section IV): steps until the ML agent had learned every dependency of the 6-level
#: world, in the paper's words, by mode.
FIG2_LEARNED_ALL = {6: {"graded": "about 3,850", "normal": "over 11,000"}}

#: Fig. 4 (section IV.C): the range of the RL/ML ratio of average pain the text gives, by levels.
RATIO_RANGE: dict[int, tuple[float, float]] = {
    6: (10.0, 250.0),
    10: (100.0, 1000.0),
    14: (100.0, 1000.0),
    18: (100.0, 1000.0),
}


def ratio_text(levels: int) -> str:
    """The paper's RL/ML range for ``levels`` as text (``10-250``), or ``-`` if it gives none."""
    r = RATIO_RANGE.get(levels)
    return "-" if r is None else f"{r[0]:g}-{r[1]:g}"
