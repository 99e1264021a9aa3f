"""The step-by-step trace: an event sink that prints the selected steps to a console."""

from __future__ import annotations

from rich.console import Console

from cogarch.events import StepEvent
from cogarch.trace.render import render_step
from cogarch.trace.select import Level, StepSelector, Window


class TracePrinter:
    """Call with each event in order; prints the steps the level and window select."""

    def __init__(
        self, console: Console, *, level: Level = "all", window: Window | None = None
    ) -> None:
        self.console = console
        self.select = StepSelector(level=level, window=window)
        self.shown = 0

    def __call__(self, event: StepEvent) -> None:
        if self.select(event):
            text = render_step(event)
            if self.select.level == "events":
                text.append("\n  shown    ", style="dim")
                text.append("; ".join(self.select.reasons), style="dim")
            # soft_wrap: a long line is never broken by rich (a pasted line stays one line).
            self.console.print(text, soft_wrap=True)
            self.shown += 1
