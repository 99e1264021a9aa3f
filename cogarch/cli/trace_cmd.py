"""``cogarch trace show``: render a saved trace file exactly as ``cogarch run --trace`` does."""

from __future__ import annotations

from pathlib import Path

import typer

from cogarch.cli.common import console
from cogarch.cli.main import app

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

    The file is read as a stream, in bounded memory whatever its size. Without ``--steps``
    every line is checked first (a damaged file prints nothing but the error), then the steps
    are printed in a second pass; with ``--steps A:B`` it is read only up to step B: the
    steps shown and the count in the first line are the same as from reading it whole.
    """
    from cogarch.trace import TracePrinter, parse_window
    from cogarch.trace.jsonl import count_events, open_trace

    window = parse_window(steps, field="steps") if steps is not None else None
    stop = None if window is None else window.stop
    if stop is None:
        count = sum(1 for _ in open_trace(path)[1])  # check it all, keep nothing
        h, stream = open_trace(path)
    else:
        h, stream = open_trace(path)
        count = count_events(path)
    console.print(
        f"trace of {h.get('agent', '?')} on {h.get('scenario', '?')} "
        f"({h.get('mode', '?')}, seed {h.get('seed', '?')}): {count:,} steps",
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
