"""The run page's achievements over time, for a world that counts them (Crafter).

A Crafter run's record (``record["world"]``, :func:`cogarch.world.crafter.crafter_metrics`)
says when each episode first unlocked each achievement (``unlocks``) and when each episode
ended (``episode_ends``), in primitive steps counted over the run. The page draws, for every
achievement unlocked at least once, the number of episodes that had unlocked it by each step,
beside the number of episodes finished by then (the ratio of the two is the success rate so
far), and a table of each achievement's first unlock, its episodes and its success rate.

A record's step ``t`` is a count of steps done, so the unlock happened in primitive step
``t - 1``, the page's own step numbering (the pains chart's x axis). With a window of steps
the chart shows the window, the counts still running from the run's start. A record written
before records kept ``unlocks`` (or none at all) gives a note instead of the chart.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cogarch.report.charts import color, dash, plotly_text
from cogarch.report.html import data_script, esc, script, table

#: Points per line at most (a 1M-step run unlocks a common achievement thousands of times).
MAX_POINTS = 2_000


@dataclass(frozen=True)
class AchievementRow:
    """One achievement's line in the table."""

    name: str
    first: int | None  # the page's step of the run's first unlock; None: never
    episodes: int  # episodes that unlocked it (the running one too)
    rate: float | None  # success rate over finished episodes, %


@dataclass(frozen=True)
class AchievementSeries:
    """What the page's achievement section shows."""

    rows: tuple[AchievementRow, ...]
    traces: tuple[dict[str, Any], ...]
    finished: int  # episodes finished in the run


def _thinned(xs: list[int]) -> tuple[list[int], list[int]]:
    """A cumulative count at the steps ``xs`` (sorted): (x, count) with at most MAX_POINTS
    points; every kept point is exact (the count at that step), the last is always kept."""
    counts = list(range(1, len(xs) + 1))
    if len(xs) <= MAX_POINTS:
        return xs, counts
    every = -(-len(xs) // MAX_POINTS)
    keep = list(range(every - 1, len(xs), every))
    if keep[-1] != len(xs) - 1:
        keep.append(len(xs) - 1)
    return [xs[i] for i in keep], [counts[i] for i in keep]


def _line(name: str, steps: list[int], *, first: int, last: int, i: int,
          width: float, style: str | None = None) -> dict[str, Any]:
    """A step line of the count of ``steps`` (page steps) so far, over ``first..last``."""
    before = sum(1 for s in steps if s < first)
    inside = [s for s in steps if first <= s <= last]
    xs, ys = _thinned(inside)
    xs, ys = [first, *xs, last], [before, *(y + before for y in ys), before + len(inside)]
    return {
        "type": "scatter", "mode": "lines", "x": xs, "y": ys, "name": plotly_text(name),
        "line": {"shape": "hv", "width": width, "color": color(i) if style is None else style,
                 "dash": dash(i) if style is None else "dot"},
        "hovertemplate": "%{fullData.name}: %{y} by step %{x}<extra></extra>",
    }


def achievement_series(
    record: dict[str, Any] | None, *, first: int, last: int
) -> AchievementSeries | None:
    """The section's data from a crafter run's record, for page steps ``first..last``; None
    when the record is not a crafter run's or predates ``unlocks``."""
    world = (record or {}).get("world")
    if not isinstance(world, dict) or world.get("kind") != "crafter" or "unlocks" not in world:
        return None
    unlocks = {name: [int(t) - 1 for t in steps] for name, steps in world["unlocks"].items()}
    ends = [int(t) - 1 for t in world.get("episode_ends", [])]
    rates = world.get("success_rates", {})
    names = sorted(rates, key=lambda n: (n not in unlocks, unlocks.get(n, [0])[0], n))
    rows = tuple(
        AchievementRow(name=n, first=unlocks[n][0] if n in unlocks else None,
                       episodes=len(unlocks.get(n, ())), rate=rates.get(n))
        for n in names
    )
    traces = [_line("episodes finished", ends, first=first, last=last, i=0, width=1.5,
                    style="#888")]
    traces += [_line(n, unlocks[n], first=first, last=last, i=i, width=2)
               for i, n in enumerate(n for n in names if n in unlocks)]
    return AchievementSeries(rows=rows, traces=tuple(traces), finished=len(ends))


def achievements_html(series: AchievementSeries | None, *, crafter: bool) -> tuple[str, list[str]]:
    """The section's markup and its script (empty for a run of a world without achievements;
    a note for a crafter run whose record does not say when they were unlocked)."""
    if series is None:
        if not crafter:
            return "", []
        return (
            '<h2>Achievements over time</h2><p class="note" id="noachievements">the run\'s '
            "record does not say when achievements were unlocked (a trace read through a "
            "window, or a run made before records kept it): give --record RESULT.json of a run "
            "made by this cogarch</p>", [])
    cells = [
        [esc(r.name), "never" if r.first is None else f"{r.first:,}", f"{r.episodes:,}",
         "n/a" if r.rate is None else f"{r.rate:.1f}"]
        for r in series.rows
    ]
    unlocked = sum(1 for r in series.rows if r.first is not None)
    html = (
        "<h2>Achievements over time</h2>"
        f'<p class="note">{unlocked} of {len(series.rows)} achievements unlocked; each line '
        "counts the episodes that had unlocked one by each step, the dotted grey line the "
        f"episodes finished by then ({series.finished:,} in the run): a line's rise against "
        "the grey one is its success rate</p>"
        '<div id="achievements" style="height:420px"></div>'
        + table(["achievement", "first unlocked at step", "episodes unlocking it",
                 "success rate %"], cells, numeric={1, 2, 3}).replace(
                     "<table>", '<table id="achievement-table">', 1)
        + data_script("achievement-data", {"traces": list(series.traces)})
    )
    return html, [script(ACHIEVEMENTS_JS)]


ACHIEVEMENTS_JS = r"""
(function(){
"use strict";
var D = JSON.parse(document.getElementById("achievement-data").textContent);
Plotly.newPlot(document.getElementById("achievements"), D.traces,
  {margin:{l:50,r:10,t:10,b:40}, xaxis:{title:{text:"step"}},
   yaxis:{title:{text:"episodes"}, rangemode:"tozero"},
   legend:{orientation:"v", x:1.01, y:1, xanchor:"left"}},
  {displayModeBar:false, responsive:true});
})();
"""
