"""The trace outputs of one ``cogarch run``: printed steps, live dashboard, trace file.

:class:`TraceOptions` holds what :class:`cogarch.cli.runplan.RunPlan` checked before the run (bad
values and unwritable paths fail first); :meth:`TraceOptions.open` gives the event sink for the
runner (None when nothing is traced, so agents skip building events) and, on leaving, closes
the dashboard and moves the trace file into place, only if the run finished.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console

from cogarch.events import EventSink, StepEvent
from cogarch.agents.custom import is_path
from cogarch.trace.jsonl import TraceWriter, checked_sink
from cogarch.trace.live import LiveDashboard
from cogarch.trace.printer import TracePrinter
from cogarch.trace.select import Level, Window


@dataclass(frozen=True)
class TraceOptions:
    """What to trace; ``level`` None means no printed trace."""

    level: Level | None = None
    window: Window | None = None
    live: bool = False
    file: Path | None = None

    @property
    def any(self) -> bool:
        return self.level is not None or self.live or self.file is not None

    @property
    def partial(self) -> Path | None:
        """Where a checkpointed run keeps its trace file until the run finishes."""
        return None if self.file is None else self.file.with_name(self.file.name + ".partial")

    @contextmanager
    def open(
        self,
        console: Console,
        *,
        header: dict[str, Any],
        steps: int,
        checkpointed: bool = False,
        resume: Mapping[str, int] | None = None,
    ) -> Iterator[tuple[EventSink | None, LiveDashboard | None, TraceWriter | None]]:
        """(event sink or None, dashboard or None, trace writer or None) for the run inside.

        ``checkpointed``: the trace file grows in :attr:`partial` until the run finishes;
        ``resume`` (a checkpoint's trace mark) continues it from that checkpoint.
        """
        sinks: list[EventSink] = []
        dashboard = None
        writer = None
        # an agent of one's own: its events are checked as a trace reader checks them before
        # they are written or shown (a built-in agent's are cogarch's own, and pay nothing)
        own_agent = is_path(str(header.get("agent", "")))
        with ExitStack() as stack:
            if self.file is not None:
                writer = stack.enter_context(TraceWriter(
                    self.file, header, partial=self.partial if checkpointed else None,
                    resume=resume, checked=own_agent,
                ))
                sinks.append(writer)
            if self.level is not None:
                sinks.append(TracePrinter(console, level=self.level, window=self.window))
            if self.live:
                title = f"{header.get('agent')} on {header.get('scenario')} ({header.get('mode')})"
                dashboard = stack.enter_context(LiveDashboard(console, title=title, steps=steps))
                sinks.append(dashboard)
            shown_sinks = sinks[1:] if writer is not None else sinks
            if shown_sinks and own_agent:  # printed only as a trace file could hold them
                sinks = [*sinks[: len(sinks) - len(shown_sinks)],
                         *(checked_sink(s) for s in shown_sinks)]
            yield _fan_out(sinks), dashboard, writer


def _fan_out(sinks: list[EventSink]) -> EventSink | None:
    if not sinks:
        return None
    if len(sinks) == 1:
        return sinks[0]

    def emit(event: StepEvent) -> None:
        for sink in sinks:
            sink(event)

    return emit
