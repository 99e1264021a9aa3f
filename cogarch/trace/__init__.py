"""The reasoning trace: agents' step events rendered in the terminal, live, or as JSON lines.

- :mod:`~cogarch.trace.render` one step as rich text (pains, plan, action, outcome, learned)
- :mod:`~cogarch.trace.select` which steps: level ``all``/``events``, window ``A:B``
- :mod:`~cogarch.trace.printer` the step-by-step sink; :mod:`~cogarch.trace.live` the dashboard
- :mod:`~cogarch.trace.jsonl` trace files (write atomically, read back checked)
"""

from cogarch.trace.jsonl import Trace, TraceFileError, TraceWriter, read_trace
from cogarch.trace.printer import TracePrinter
from cogarch.trace.render import plan_chain, render_step
from cogarch.trace.select import LEVELS, Level, StepSelector, Window, parse_level, parse_window

__all__ = [
    "LEVELS",
    "Level",
    "StepSelector",
    "Trace",
    "TraceFileError",
    "TracePrinter",
    "TraceWriter",
    "Window",
    "parse_level",
    "parse_window",
    "plan_chain",
    "read_trace",
    "render_step",
]
