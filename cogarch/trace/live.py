"""``--live``: a dashboard for long runs, redrawn a few times a second by rich's Live.

It is an event sink: each event only updates a few counters (the redraw reads them), so the
cost per step stays small. The moving-average pain is over the primitive pains the agent
reports in its events; agents that report none (oracle, random) show no curve.
"""

from __future__ import annotations

import threading
from collections import Counter, deque
from types import TracebackType

from rich.console import Console, Group
from rich.live import Live
from rich.panel import Panel
from rich.progress_bar import ProgressBar
from rich.table import Table
from rich.text import Text

from cogarch.agents.base import capabilities
from cogarch.events import Learned, StepEvent
from cogarch.metrics import DEFAULT_WINDOW
from cogarch.trace.explain import motive
from cogarch.trace.render import learned_text, pains_lines, plan_chain

#: Learned items kept on screen.
RECENT = 5


class LiveDashboard:
    """Use as a context manager around the run; pass it as the event sink and ``attach`` as
    the runner's ``prepare`` (to read the agent's graph size)."""

    def __init__(
        self, console: Console, *, title: str, steps: int, window: int = DEFAULT_WINDOW
    ) -> None:
        self.console = console
        self.title = title
        self.steps = steps
        self.last: StepEvent | None = None
        self.reasons: Counter[str] = Counter()
        self.recent: deque[tuple[int, Learned]] = deque(maxlen=RECENT)
        self.learned_total = 0
        self._pains: deque[float] = deque(maxlen=window)
        self._sum = 0.0
        self._agent: object | None = None
        # Live redraws from its own thread; the lock keeps it from reading half an update.
        self._lock = threading.Lock()
        self._live = Live(
            console=console, get_renderable=self.render, refresh_per_second=4, transient=False
        )

    def attach(self, agent: object) -> None:
        """Keep the agent to show the size of its concept graph (if it has one)."""
        self._agent = agent

    def __call__(self, event: StepEvent) -> None:
        with self._lock:
            self._update(event)

    def _update(self, event: StepEvent) -> None:
        self.last = event
        self.reasons[motive(event)] += 1
        if event.learned:
            self.learned_total += len(event.learned)
            self.recent.extend((event.step, x) for x in event.learned)
        pain = [p.value for p in event.pains if p.primitive]
        if pain:
            value = sum(pain)
            if len(self._pains) == self._pains.maxlen:
                self._sum -= self._pains[0]
            self._pains.append(value)
            self._sum += value

    @property
    def moving_average(self) -> float | None:
        return self._sum / len(self._pains) if self._pains else None

    def render(self) -> Panel:
        with self._lock:
            return self._render()

    def _render(self) -> Panel:
        ev = self.last
        done = 0 if ev is None else ev.step + 1
        head = Table.grid(padding=(0, 2))
        head.add_column(style="dim")
        head.add_column()
        head.add_row("step", Text(f"{done:,} / {self.steps:,}"))
        head.add_row("", ProgressBar(total=self.steps, completed=done, width=40))
        avg = self.moving_average
        head.add_row(f"pain (avg of {self._pains.maxlen})", "-" if avg is None else f"{avg:.3f}")
        graph = capabilities(self._agent).graph_of(self._agent)
        if graph is not None:
            head.add_row(
                "graph", f"{graph.number_of_nodes()} nodes, {graph.number_of_edges()} edges"
            )
        head.add_row("why", ", ".join(f"{k} {v:,}" for k, v in self.reasons.most_common()))
        parts: list[object] = [head]
        if ev is not None:
            now = Text("now      ", style="dim")
            now.append(ev.action, style="bold")
            now.append(f" ({motive(ev)})")
            if ev.pains:
                pains_lines(now, ev.pains, ev.winner)
            if ev.plan:
                now.append("\n  plan     ", style="dim")
                now.append(plan_chain(ev.plan), style="green")
            parts.append(now)
        if self.recent:
            rec = Text(f"learned  {self.learned_total:,} items; latest:", style="dim")
            for step, item in self.recent:
                rec.append(f"\n  {step:>8}  ", style="dim")
                rec.append_text(learned_text(item))
            parts.append(rec)
        return Panel(
            Group(*parts),  # type: ignore[arg-type]
            title=self.title,
            border_style="blue",
            # A terminal's width is the panel's; off a terminal the width is unlimited.
            expand=self.console.is_terminal,
        )

    def __enter__(self) -> LiveDashboard:
        # Off a terminal nothing can be redrawn: print the last frame once, at the end.
        if self.console.is_terminal:
            self._live.start(refresh=True)
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self.console.is_terminal:
            self._live.stop()
        elif kind is None:
            # Its own line, ended by a newline (rich's Live leaves the cursor on the border).
            self.console.print(self.render())
