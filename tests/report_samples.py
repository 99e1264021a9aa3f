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


#: Names plotly would read as its own markup (a link, bold text) if they were not escaped.
LINK = '<a href="https://evil.example/x">CLICK</a>'
BOLD = "<b>x</b>"


def markup_trace(path: Path, steps: int = 8) -> Path:
    """A short trace whose agent and pains (a primitive and an abstract one) hold plotly
    markup, for the charts' legends and hover labels."""
    header = {"scenario": "paper-6", "agent": BOLD, "mode": "graded", "seed": 1, "steps": steps}
    with TraceWriter(path, header) as write:
        for t in range(steps):
            pains = (PainReading(f"pain:{LINK}", 0.05 * t, True, 0.2),
                     PainReading(f"abstract:{BOLD}", 0.02 * t, False, 0.4))
            write(StepEvent(step=t, agent=BOLD, action="Eat@Food", reason="curious",
                            pains=pains, outcome="nothing"))
    return path


def markup_folder(folder: Path) -> Path:
    """A compare folder (paper-6, ml and random, 2 seeds, 300 steps) whose agents are renamed
    to names holding plotly markup, each record sealed again (so the folder reads as valid)."""
    import json

    from cogarch.experiments.compare import compare
    from cogarch.run.record import seal
    from cogarch.scenario.builtin import builtin_scenario

    compare(builtin_scenario("paper-6"), agents=["ml", "random"], seeds=2, steps=300,
            out_dir=folder)
    names = {"ml": LINK, "random": BOLD}
    for run in sorted((folder / "runs").glob("*.json")):
        data = json.loads(run.read_text(encoding="utf-8"))
        data["agent"] = names[data["agent"]]
        run.write_text(json.dumps(seal(data)), encoding="utf-8")
    return folder
