"""``cogarch report``: a self-contained HTML page of a traced run or of a compare/sweep folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from cogarch.cli.common import console
from cogarch.files.paths import check_writable
from cogarch.cli.app import command_app

#: This module's command, mounted lazily on the root (see cogarch.cli.app).
app = command_app()


#: ``report``'s options, as parameter types.
Source = Annotated[Path, typer.Argument(
    help="A trace file (cogarch run --trace-file) or a compare/sweep folder (--out DIR).")]
Out = Annotated[Path, typer.Option("--out", help="The page to write (.html), atomically.")]
ScenarioName = Annotated[str | None, typer.Option(
    "--scenario", help="Run page: the scenario file the run used, when its name is not a "
    "built-in one (for the stage changes, parameters and learned_all_at).")]
RecordFile = Annotated[Path | None, typer.Option(
    "--record", help="Run page: the run's result file (cogarch run --out) for its exact "
    "summary and the parameters it set.")]
Steps = Annotated[str | None, typer.Option(
    "--steps", metavar="A:B", help="Run page: only steps A to B-1 (A:B, A: or :B; 0-based); "
    "the graph still holds what was learned before A.")]
MaxNodes = Annotated[int, typer.Option(
    "--max-nodes", help="Run page: draw at most this many graph nodes (whole levels from the "
    "top; the page says how many more there are).")]


@app.command("report")
def report(
    source: Source,
    out: Out,
    scenario: ScenarioName = None,
    record: RecordFile = None,
    steps: Steps = None,
    max_nodes: MaxNodes = 400,
) -> None:
    """Write a self-contained HTML page of a traced run or of a compare or sweep folder.

    Every script, style and datum is inline and nothing is fetched. For a trace: the pains over
    time, a step scrubber with the concept graph, the why line and what was learned, the events
    and the summary; for a compare or sweep folder: every agent's pain band, the summary table
    and the ratio to the reference agent."""
    from cogarch.errors import UsageError
    from cogarch.report.html import require_report_extra

    require_report_extra()
    if out.suffix.lower() not in (".html", ".htm"):
        raise UsageError(f"--out {out}: the page is HTML; name it .html")
    check_writable(out, "out")
    if not 1 <= max_nodes <= 100_000:
        raise UsageError(f"--max-nodes {max_nodes}: must be 1 to 100,000")
    if source.is_dir():
        if scenario is not None or record is not None or steps is not None:
            raise UsageError("--scenario, --record and --steps are for a trace file, not a folder")
        from cogarch.report.compare_page import write_compare_page

        size = write_compare_page(source, out)
        what = "compare/sweep page"
    else:
        from cogarch.report.run_page import write_run_page

        sc = None
        if scenario is not None:
            from cogarch.cli.common import agent_models
            from cogarch.scenario.builtin import resolve_scenario

            sc = resolve_scenario(scenario, agent_models=agent_models)
        rec = None if record is None else _record(record)
        from cogarch.trace import parse_window

        window = None if steps is None else parse_window(steps, field="steps")
        size = write_run_page(source, out, scenario=sc, record=rec, max_nodes=max_nodes,
                              window=window)
        what = "run page"
        if sc is None:
            _note_unknown_scenario(source)
    console.print(f"wrote {out} ({what}, {size / 2**20:.1f} MB): open it in a browser",
                  highlight=False, markup=False)


def _note_unknown_scenario(trace: Path) -> None:
    """Say on stderr what the page says: a trace of a scenario that is not built in needs
    ``--scenario FILE`` for its stage changes, parameters and ``learned_all_at``."""
    from cogarch.cli.common import print_note
    from cogarch.report.run_page import crafter_of
    from cogarch.scenario.builtin import builtin_levels
    from cogarch.text import shown
    from cogarch.trace.jsonl import open_trace

    header, _ = open_trace(trace)  # the header is all this needs: no event is read
    name = header.get("scenario")
    if not isinstance(name, str) or (builtin_levels(name) is None and crafter_of(name) is None):
        print_note(
            f"scenario {shown(name)} is not built in, so the page has no stage changes, agent "
            "parameters or learned_all_at: give --scenario FILE (the file the run used)"
        )


def _record(path: Path) -> dict:
    """A run's result file, checked enough to show (a JSON object of a run)."""
    from cogarch.errors import UsageError
    from cogarch.files.strictjson import loads_json
    from cogarch.files.regular import read_utf8

    data = loads_json(read_utf8(path, UsageError, max_bytes=64 * 2**20), source=str(path),
                      error=UsageError)
    if not isinstance(data, dict) or "tail_pain" not in data or "agent" not in data:
        raise UsageError(f"--record {path}: not a run's result file (cogarch run --out)")
    for key in ("learned_all_at", "converged_at"):
        if data.get(key) is not None and not isinstance(data[key], int):
            raise UsageError(f"--record {path}: {key}: expected a step count, got "
                             f"{json.dumps(data[key])[:40]}")
    return data
