"""``cogarch report DIR``: one self-contained page of a compare or sweep folder.

The folder is read as the sweep wrote it (``manifest.json``, ``runs/RUN_ID.json``): the
manifest must be a cogarch sweep's, each run file must validate against
:class:`~cogarch.experiments.records.RunRecord` and carry its own checksum (an edited or damaged
file is refused, naming it); runs the manifest lists but that are not on disk yet (an unfinished
sweep) are counted in a note. For each scenario and mode: every agent's pain curve (the mean
over seeds, the band from min to max), the summary table, the ratio to the reference agent (the
first one; paired by seed, geometric mean) and links to the per-run records. The numbers are
:mod:`cogarch.experiments.aggregate`'s, the ones ``cogarch compare`` prints.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import quote

from pydantic import ValidationError

from cogarch.errors import UsageError
from cogarch.experiments import aggregate
from cogarch.experiments.compare import Comparison
from cogarch.experiments.records import MAX_RUN_FILE_BYTES, SWEEP_KEYS
from cogarch.experiments.sweep import MANIFEST, RUNS
from cogarch.files.strictjson import loads_json
from cogarch.files.regular import read_utf8
from cogarch.files.atomic import write_text_atomic
from cogarch.report.charts import color, dash, plotly_text, ratio_axis
from cogarch.report.html import data_script, esc, page, plotly_js, script, table
from cogarch.run.record import RunRecord, seal


class FolderError(UsageError):
    """A folder that is not a finished part of a compare or sweep, or a damaged file in it."""


@dataclass(frozen=True)
class Folder:
    """The records of a compare or sweep folder, in the manifest's plan order."""

    path: Path
    kind: str  # "compare" or "sweep"
    manifest: dict[str, Any]
    records: list[dict[str, Any]]
    missing: list[str]


def _json_file(path: Path) -> Any:
    """A manifest or run file of the folder: read as every cogarch reader reads (a regular file
    only, capped by the bytes read), then strict JSON; any problem is a FolderError."""
    text = read_utf8(path, FolderError, max_bytes=MAX_RUN_FILE_BYTES)
    return loads_json(text, source=str(path), error=FolderError)


def read_folder(path: Path) -> Folder:
    """The manifest and the run records of a compare or sweep folder, checked."""
    if not path.is_dir():
        raise FolderError(f"{path}: not a folder")
    manifest_path = path / MANIFEST
    if not manifest_path.exists():
        raise FolderError(
            f"{path}: not a compare or sweep folder (no {MANIFEST}; make one with cogarch "
            "compare --out DIR or cogarch sweep --out DIR)"
        )
    manifest = _json_file(manifest_path)
    if not isinstance(manifest, dict) or manifest.get("kind") != "cogarch-sweep":
        raise FolderError(
            f"{manifest_path}: not a cogarch sweep manifest (no kind 'cogarch-sweep')"
        )
    runs = manifest.get("runs")
    if not isinstance(runs, list) or not all(isinstance(r, str) for r in runs):
        raise FolderError(f"{manifest_path}: runs: expected a list of run ids")
    specs = manifest.get("specs")
    first = specs[0] if isinstance(specs, list) and specs and isinstance(specs[0], dict) else {}
    kind = "compare" if first.get("kind") == "compare" else "sweep"
    records, missing = [], []
    for run_id in runs:
        if "/" in run_id or "\\" in run_id or run_id.startswith("."):
            raise FolderError(f"{manifest_path}: runs: {run_id!r} is not a run id")
        file = path / RUNS / f"{run_id}.json"
        if not file.exists():
            missing.append(run_id)
            continue
        data = _json_file(file)
        if isinstance(data, dict) and (gone := [k for k in SWEEP_KEYS if data.get(k) is None]):
            raise FolderError(f"{file}: not a run record: {gone[0]}: Field required")
        try:
            RunRecord.model_validate(data)
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err["loc"]) or "the record"
            raise FolderError(f"{file}: not a run record: {where}: {err['msg']}") from None
        if data["run_id"] != run_id:
            raise FolderError(
                f"{file}: its run_id is {data['run_id']!r}, the file name's {run_id!r}"
            )
        if seal(data)["checksum"] != data["checksum"]:
            raise FolderError(f"{file}: checksum does not match its content (edited or damaged)")
        records.append(data)
    if not records:
        raise FolderError(
            f"{path}: none of the {len(runs)} runs its manifest lists has finished (no run files)"
        )
    return Folder(path, kind, manifest, records, missing)


def groups(records: Sequence[dict[str, Any]]) -> list[Comparison]:
    """One comparison per scenario and mode, agents in plan order (the first: the reference)."""
    keyed: dict[tuple[str, str], dict[str, list[dict[str, Any]]]] = {}
    for r in records:
        keyed.setdefault((r["scenario"], r["mode"]), {}).setdefault(r["agent"], []).append(r)
    out = []
    for (scenario, mode), by_agent in keyed.items():
        recs = {a: sorted(rs, key=lambda r: r["seed_index"]) for a, rs in by_agent.items()}
        out.append(Comparison(scenario, mode, tuple(by_agent), recs))  # type: ignore[arg-type]
    return out


def _band_traces(cmp: Comparison) -> list[dict[str, Any]]:
    traces: list[dict[str, Any]] = []
    for i, (agent, band) in enumerate(cmp.bands().items()):
        c = color(i)
        x = [float(s) for s in band.steps]
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": band.hi.tolist(),
                       "line": {"width": 0, "color": c}, "showlegend": False,
                       "hoverinfo": "skip", "legendgroup": agent})
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": band.lo.tolist(),
                       "line": {"width": 0, "color": c}, "fill": "tonexty",
                       "fillcolor": _rgba(c, 0.18), "showlegend": False,
                       "hoverinfo": "skip", "legendgroup": agent})
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": band.center.tolist(),
                       "line": {"color": c, "width": 2, "dash": dash(i)}, "legendgroup": agent,
                       "name": plotly_text(f"{agent} (mean of {band.n}, band min-max)")})
    return traces


def _ratio_traces(cmp: Comparison) -> list[dict[str, Any]]:
    traces: list[dict[str, Any]] = []
    for i, (agent, band) in enumerate(cmp.ratio_bands().items(), start=1):
        c = color(i)
        x = [float(s) for s in band.steps]
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": _finite(band.hi),
                       "line": {"width": 0, "color": c}, "showlegend": False,
                       "hoverinfo": "skip"})
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": _finite(band.lo),
                       "line": {"width": 0, "color": c}, "fill": "tonexty",
                       "fillcolor": _rgba(c, 0.18), "showlegend": False, "hoverinfo": "skip"})
        traces.append({"type": "scatter", "mode": "lines", "x": x, "y": _finite(band.center),
                       "line": {"color": c, "width": 2, "dash": dash(i)},
                       "name": plotly_text(f"{agent} / {cmp.reference}")})
    return traces


def _finite(values: Any) -> list[float | None]:
    """JSON has no NaN or infinity: a ratio over a zero pain becomes a gap in the line."""
    return [float(v) if v == v and abs(v) != float("inf") else None for v in values.tolist()]


def _rgba(hex_color: str, alpha: float) -> str:
    r, g, b = (int(hex_color[i:i + 2], 16) for i in (1, 3, 5))
    return f"rgba({r},{g},{b},{alpha})"


def _summary_table(cmp: Comparison) -> str:
    ratios = cmp.tail_ratios()
    rows = []
    for s in cmp.summaries():
        has_graph = any(r.get("graph") for r in cmp.records[s.agent])
        ratio = "-" if s.agent == cmp.reference else (
            aggregate.ratio_text(ratios[s.agent]) if ratios.get(s.agent) else "n/a")
        rows.append([
            esc(s.agent), str(s.runs),
            esc(s.learned_all_at.count_text() if has_graph else aggregate.NO_GRAPH),
            esc(s.converged_text),
            f"{s.tail_pain_mean:.4f} &plusmn; {s.tail_pain_sd:.4f}",
            f"{s.mean_pain:.4f}", esc(ratio),
        ])
    return table(
        ["agent", "runs", "learned_all_at", "converged_at", "tail pain", "mean pain",
         f"tail / {esc(cmp.reference)}"],
        rows, numeric={1, 4, 5},
    )


def _links(cmp: Comparison, folder: Path, out: Path) -> str:
    base = os.path.relpath(folder.resolve() / RUNS, out.resolve().parent)
    items = []
    for agent in cmp.agents:
        for r in cmp.records[agent]:
            href = quote(Path(base, f"{r['run_id']}.json").as_posix())
            items.append(
                f'<li><a href="{esc(href)}">{esc(r["run_id"])}</a> '
                f'<span class="note">seed {esc(r["seed"])}, tail pain {r["tail_pain"]:.4f}'
                "</span></li>"
            )
    return f'<ul class="runs">{"".join(items)}</ul>'


def build_page(folder_path: Path, out: Path) -> str:
    """The HTML text of the page of a compare or sweep folder."""
    folder = read_folder(folder_path)
    charts: list[dict[str, Any]] = []
    sections = []
    for k, cmp in enumerate(groups(folder.records)):
        try:
            pain = _band_traces(cmp)
            ratio = _ratio_traces(cmp)
        except ValueError as exc:
            raise FolderError(f"{folder_path}: {cmp.scenario} ({cmp.mode}): {exc}") from None
        charts.append({"id": f"pain{k}", "traces": pain, "y": "pain (moving average, window 200)",
                       "axis": {}})
        ratio_html = ""
        if ratio:
            values = [v for t in ratio for v in t["y"]]
            charts.append({"id": f"ratio{k}", "traces": ratio,
                           "y": plotly_text(f"pain / {cmp.reference}'s (paired by seed)"),
                           "axis": ratio_axis(values), "one": True})
            ratio_html = f'<div id="ratio{k}" class="chart"></div>'
        seeds = max(len(v) for v in cmp.records.values())
        sections.append(
            f'<section class="group"><h2>{esc(cmp.scenario)} ({esc(cmp.mode)}): '
            f"{len(cmp.agents)} agent{'s' if len(cmp.agents) > 1 else ''}, "
            f"{seeds} seed{'s' if seeds > 1 else ''}</h2>"
            + _summary_table(cmp)
            + '<p class="note">step counts: median [min-max] over the runs that reached it, then '
            "runs/seeds; tail = mean pain over the last 25 %; ratio = geometric mean [min-max] "
            f"over paired seeds; {esc(aggregate.CONVERGED_NOTE)}</p>"
            + f'<div id="pain{k}" class="chart"></div>{ratio_html}'
            + "<details><summary>run records</summary>"
            + _links(cmp, folder.path, out) + "</details></section>"
        )
    missing = ""
    if folder.missing:
        missing = (
            f'<p class="note">{len(folder.missing)} of {len(folder.manifest["runs"])} planned '
            "runs have no record yet (an unfinished sweep): the numbers are of the finished "
            "ones</p>"
        )
    title = f"cogarch {folder.kind}: {folder_path}"
    versions = folder.manifest.get("versions") or {}
    vtext = ", ".join(f"{k} {v}" for k, v in versions.items()) if isinstance(versions, dict) else ""
    body = (
        f"<h1>{esc(title)}</h1>"
        f'<p class="note">{len(folder.records)} runs; {esc(vtext)}</p>{missing}'
        + "".join(sections)
        + data_script("compare-data", charts)
    )
    style = ".chart{height:320px}.group{border-top:1px solid #ddd;margin-top:1em}"
    return page(title, body, scripts=[script(plotly_js()), script(COMPARE_JS)], style=style)


def write_compare_page(folder: Path, out: Path) -> int:
    text = build_page(folder, out)
    write_text_atomic(out, text)
    return len(text.encode("utf-8"))


COMPARE_JS = r"""
(function(){
"use strict";
var charts = JSON.parse(document.getElementById("compare-data").textContent);
charts.forEach(function(c){
  var yaxis = Object.assign({title:{text:c.y}}, c.axis);
  // a ratio chart: a line at 1 (as good as the reference)
  var shapes = c.one ? [{type:"line", xref:"paper", x0:0, x1:1, yref:"y", y0:1, y1:1,
    line:{color:"#444", width:1, dash:"dash"}}] : [];
  Plotly.newPlot(document.getElementById(c.id), c.traces, {margin:{l:60,r:10,t:10,b:40},
    xaxis:{title:{text:"step"}}, yaxis:yaxis, shapes:shapes,
    legend:{orientation:"h", x:0, y:1.02, xanchor:"left", yanchor:"bottom",
      traceorder:"normal"}},
    {displayModeBar:false, responsive:true});
});
document.body.dataset.ready = String(Math.round(performance.now()));
})();
"""
