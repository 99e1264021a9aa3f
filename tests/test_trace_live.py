"""The --live dashboard: counters updated per event, rendered on a recorded console."""

from __future__ import annotations

import io

from graph_samples import learned_sample
from rich.console import Console
from trace_samples import ml_events

from cogarch.trace.live import LiveDashboard


class _GraphHolder:
    concept_graph = learned_sample()


def test_dashboard_shows_step_pain_plan_graph_and_learning():
    console = Console(record=True, width=100, file=io.StringIO())
    board = LiveDashboard(console, title="ml on paper-6 (graded)", steps=20, window=3)
    board.attach(_GraphHolder())
    with board:
        for e in ml_events():
            board(e)
    console.print(board.render())
    text = console.export_text()
    assert "ml on paper-6 (graded)" in text
    assert "6 / 20" in text
    # Moving average over the last 3 primitive readings: (0.3 + 0.32 + 0.04) / 3.
    assert f"{(0.3 + 0.32 + 0.04) / 3:.3f}" in text
    g = learned_sample()
    assert f"{g.number_of_nodes()} nodes, {g.number_of_edges()} edges" in text
    assert "hunger <- Eat@Food" in text
    assert "planned 3, curious 2, bored 1" in text
    assert "+ edge goal:Eat@Food -relieves-> pain:hunger" in text
    assert board.learned_total == 2


def test_no_pain_readings_means_no_average():
    board = LiveDashboard(Console(file=io.StringIO()), title="t", steps=1)
    assert board.moving_average is None
