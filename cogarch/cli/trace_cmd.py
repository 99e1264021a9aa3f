"""``cogarch trace show``: render a saved trace file exactly as ``cogarch run --trace`` does."""

from __future__ import annotations

import re
from pathlib import Path

import typer

from cogarch.cli.common import console
from cogarch.errors import CogarchError, UsageError
from cogarch.text import escape_controls
from cogarch.cli.app import command_app

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

trace_app = typer.Typer(
    help="Read saved reasoning traces (cogarch run --trace-file).", no_args_is_help=True
)
app.add_typer(trace_app, name="trace")


@trace_app.command("show")
def show(
    path: Path = typer.Argument(..., help="A trace file written by --trace-file (JSON lines)."),
    events: bool = typer.Option(
        False,
        "--events",
        help="Only steps that learned something new, a pain's first win, the first choice "
        "of each kind.",
    ),
    steps: str | None = typer.Option(
        None, "--steps", metavar="A:B", help="Only steps A to B-1 (A:B, A: or :B; 0-based)."
    ),
) -> None:
    """Print the steps of a saved trace.

    The file is read as a stream, in bounded memory whatever its size. Without --steps every
    line is checked first (a damaged file prints nothing but the error), then the steps are
    printed in a second pass; with --steps A:B it is read only up to step B: the
    steps shown and the count in the first line are the same as from reading it whole.
    """
    from cogarch.trace import TracePrinter, parse_window
    from cogarch.trace.jsonl import count_events, open_trace

    window = parse_window(steps, field="steps") if steps is not None else None
    stop = None if window is None else window.stop
    try:
        if stop is None:
            count = sum(1 for _ in open_trace(path)[1])  # check it all, keep nothing
            h, stream = open_trace(path)
        else:
            h, stream = open_trace(path)
            count = count_events(path)
    except CogarchError as exc:
        other = looks_like(path)
        if other is None:
            raise
        raise UsageError(
            f"{escape_controls(str(path))}: this is not a trace (it looks like {other}); a "
            "trace is the JSON-lines file cogarch run --trace-file writes"
        ) from exc
    console.print(
        f"trace of {h.get('agent', '?')} on {h.get('scenario', '?')} "
        f"({h.get('mode', '?')}, seed {h.get('seed', '?')}): {_length(count, h.get('steps'))}",
        style="dim",
        highlight=False,
    )
    printer = TracePrinter(console, level="events" if events else "all", window=window)
    for event in stream:
        # a trace's steps run in order: none after step B-1 is in the window
        if stop is not None and event.step >= stop:
            break
        printer(event)
        if stop is not None and event.step >= stop - 1:
            break


def _length(events: int, steps: object) -> str:
    """The trace's length: its steps, or, where an event is not one step (a Crafter macro
    runs several primitive steps; a stopped run ends early), its events and the run's steps."""
    if not isinstance(steps, int) or isinstance(steps, bool) or steps == events:
        return f"{events:,} steps"
    return f"{events:,} events (one per decision; the run was given {steps:,} steps)"


#: How much of a file :func:`looks_like` reads.
SNIFF_BYTES = 64 * 1024


def looks_like(path: Path) -> str | None:
    """What another cogarch file given as a trace is (``a concept graph``, ...), or None."""
    from cogarch.run.checkpoint import MAGIC

    from cogarch.files.regular import open_regular

    try:  # only a regular file: a FIFO or a device must not block or flood the sniff
        with open_regular(path) as fh:
            head = fh.read(SNIFF_BYTES)
    except OSError:
        return None
    if head.startswith(MAGIC):
        return "a checkpoint"
    text = head.decode("utf-8", "replace")
    if '"cogarch-trace"' in text.split("\n", 1)[0]:
        return None  # a trace (a damaged one: its own error says what is wrong)
    if "cogarch-concepts" in text or "<graphml" in text or "<gexf" in text:
        return "a concept graph"
    if '"learned_all_at"' in text and '"mean_pain"' in text:
        return "a run's result file"
    if re.search(r"(?m)^format:\s*1\b", text) and re.search(r"(?m)^rules:", text):
        return "a scenario file"
    return None
