"""Traces and folders for the report tests: a hand-made trace with hostile names, real runs."""

from __future__ import annotations

from pathlib import Path

from cogarch.events import Learned, PainReading, StepEvent
from cogarch.trace import TraceWriter

#: Names that would run a script or end the page's script elements if not escaped.
HOSTILE = '<script>alert("x")</script>'
GOAL = "goal:</script><script>alert(1)</script>@Food"


def hostile_trace(path: Path, steps: int = 6) -> Path:
    """A short ML-like trace whose scenario, agent and node names hold ``<script>`` markup."""
    header = {"scenario": HOSTILE, "agent": "ml</script>", "mode": "graded", "seed": 1,
              "steps": steps}
    with TraceWriter(path, header) as write:
        for t in range(steps):
            pains = (PainReading("pain:hunger", 0.1 * t, True, 0.2),)
            learned: tuple[Learned, ...] = ()
            if t == 1:
                learned = (
                    Learned("node", GOAL, "goal"),
                    Learned("edge", f"{GOAL} -relieves-> pain:hunger", "relieves", 0.5),
                )
            if t == 3:
                learned = (Learned("weight", f"{GOAL} -relieves-> pain:hunger", "strengthened",
                                   0.9),)
            planned = t >= 2
            write(StepEvent(
                step=t, agent="ml</script>", action="</script>@Food",
                reason="planned" if planned else "curious", pains=pains,
                winner="pain:hunger" if planned else None,
                plan=("pain:hunger", GOAL) if planned else (),
                outcome="hunger -0.10" if planned else "nothing", learned=learned,
            ))
    return path
