"""``cogarch report RUN.jsonl``: one self-contained page of a traced run.

What it shows: the pains over time (each primitive and abstract pain, its threshold, the stage
changes of a graded world), a step scrubber (slider, arrow keys) that shows at the chosen step
the concept graph as learned by then, the action, the why line (through
:func:`cogarch.trace.explain.why`, the sentence ``trace show`` prints), the plan chain, the outcome
and what was learned; the list of events (the steps ``--trace-level events`` selects, each a
link to its step); the run's summary.

Bounded size: curves are averaged into at most :data:`MAX_POINTS` points per pain, the per-step
texts are stored once each (a table of distinct strings, each step an index into it), an edge's
weight is kept only when it changes by :data:`WEIGHT_STEP` or more; every step stays reachable
with the scrubber and every event is kept. A 20,000-step paper-6 ML trace (14 MB) makes a page
of 5.6 MB, 4.8 MB of which is plotly.js; a page holds at most :data:`MAX_PAGE_STEPS` steps, a
longer run is shown a window at a time (docs/trace-and-graphs.md).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx

from cogarch.concepts.graph import add_edge, add_node, new_graph
from cogarch.errors import UsageError
from cogarch.events import StepEvent
from cogarch.files.atomic import write_text_atomic
from cogarch.report.achievements import achievement_series, achievements_html
from cogarch.report.charts import color, dash, moving_average, plotly_text
from cogarch.report.hierarchy import MAX_NODES, Layout, layout
from cogarch.report.html import data_script, esc, page, plotly_js, script
from cogarch.report.svg import graph_svg
from cogarch.trace.explain import motive, why
from cogarch.trace.jsonl import TraceFileError, open_trace
from cogarch.trace.explain import short
from cogarch.trace.render import learned_text, plan_chain, q_text
from cogarch.trace.select import StepSelector, Window

#: Points per pain curve at most (bucket means over equal runs of steps).
MAX_POINTS = 2_000
#: An edge's weight is stored again only when it moved by at least this much (the label shows
#: two decimals).
WEIGHT_STEP = 0.01
#: Steps on one page at most (about 10 MB of page); a longer run is shown a window at a time.
MAX_PAGE_STEPS = 100_000
#: Steps in the pain chart's moving average (a short run: fewer, see :func:`smoothing`).
AVERAGE_STEPS = 200
#: Stage-change lines drawn at most (a 1,000-level graded world has 1,000 stages).
MAX_STAGE_LINES = 200
_EDGE = re.compile(r"^(.+?) -(relieves|restores|consumes|requires|about)-> (.+)$")


class _Strings:
    """A table of distinct strings: each step refers to its texts by index (bounds the page)."""

    def __init__(self) -> None:
        self.index: dict[str, int] = {"": 0}
        self.items: list[str] = [""]

    def __call__(self, text: str) -> int:
        i = self.index.get(text)
        if i is None:
            i = self.index[text] = len(self.items)
            self.items.append(text)
        return i


@dataclass
class _Curve:
    """One pain's bucketed values (``None`` where it was not yet felt) and its threshold."""

    primitive: bool
    sums: dict[int, float] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    threshold: float | None = None


@dataclass
class RunData:
    """Everything the page shows, gathered in one pass over the trace."""

    header: dict[str, Any]
    steps: int = 0
    first_step: int = 0
    strings: _Strings = field(default_factory=_Strings)
    rows: list[list[Any]] = field(default_factory=list)
    curves: dict[str, _Curve] = field(default_factory=dict)
    events: list[dict[str, Any]] = field(default_factory=list)
    graph: nx.DiGraph = field(default_factory=new_graph)
    weights: dict[tuple[str, str], list[list[float]]] = field(default_factory=dict)
    pain_sum: list[float] = field(default_factory=list)
    categories: int | None = None
    bucket: int = 1
    learned_graph: bool = False  # the trace learned a concept node or edge
    #: The run's record from the trace's last line (None: an older trace, or a window that
    #: stopped reading before the end).
    record: dict[str, Any] | None = None
    #: The last primitive step shown (a macro's last step: a Crafter trace's events each
    #: take ``extra_steps`` more), and each shown event's step (steps ``first_step`` up, one
    #: per event, unless ``macro``: the trace holds macros of several primitive steps).
    last_step: int = 0
    at: list[int] = field(default_factory=list)
    macro: bool = False


def _bucket_size(steps: int | None) -> int:
    return max(1, math.ceil((steps or 1) / MAX_POINTS))


def collect(path: Path, window: Window | None = None) -> RunData:
    """Read ``path`` with the project's trace reader (its checks and caps) and gather the page.

    With ``window`` only its steps are on the page; the graph still holds what was learned
    before it, and events are selected as over the whole run (a window never changes which
    steps are events, as in ``trace show``). The file is read no further than the window.
    """
    window = window or Window()
    header, events = open_trace(path)
    data = RunData(header=dict(header))
    total = header.get("steps")
    stop = window.stop if window.stop is not None else total
    data.bucket = _bucket_size(None if stop is None else max(1, stop - window.start))
    if stop is not None and stop - window.start > MAX_PAGE_STEPS:
        raise UsageError(_too_many(path, stop - window.start))
    selector = StepSelector(level="events", window=window)
    s = data.strings
    # The trace reader refuses a step out of order, repeated or missing, naming its line: the
    # page can rely on steps 0, 1, 2, ... in order.
    for event in events:
        if window.stop is not None and event.step >= window.stop:
            break
        shown = selector(event)
        _learn(data, event)
        if event.step not in window:
            continue
        if not data.steps:
            data.first_step = event.step
        data.steps += 1
        data.last_step = event.step + event.extra_steps
        data.at.append(event.step)
        data.macro = data.macro or event.extra_steps > 0
        if data.steps > MAX_PAGE_STEPS:
            raise UsageError(_too_many(path, data.steps))
        if shown:
            data.events.append({
                "step": event.step,
                "why": s("; ".join(selector.reasons)),
                "action": s(event.action),
            })
        _pains(data, event)
        data.rows.append(_row(data, event))
        if event.categories is not None:
            data.categories = event.categories
    else:
        data.record = events.record  # read to the end: the run's own results, if it has them
    if not data.steps:
        if window == Window():
            raise TraceFileError(f"{path}: the trace holds no steps")
        raise UsageError(f"{path}: no step of the trace is in --steps {window}")
    _merge_buckets(data)
    return data


def _row(data: RunData, event: StepEvent) -> list[Any]:
    """The step panel's row of ``event``: its texts as indices into the page's strings."""
    s = data.strings
    return [
        s(event.action),
        s(motive(event)),
        s(why(event)),
        s(plan_chain(event.plan)),
        s(event.outcome or "nothing"),
        [s(learned_text(x).plain) for x in event.learned],
        s(q_text(event.q_values, event.action).plain if event.q_values else ""),
        s(short(event.winner) if event.winner else ""),
    ]


def _merge_buckets(data: RunData) -> None:
    """At most MAX_POINTS points per curve: buckets were sized from the header's step count,
    so a trace of another length (a hand-made header) is merged here."""
    merge = math.ceil(math.ceil(data.steps / data.bucket) / MAX_POINTS)
    if merge <= 1:
        return
    data.bucket *= merge
    for c in data.curves.values():
        sums: dict[int, float] = {}
        counts: dict[int, int] = {}
        for k, v in c.sums.items():
            sums[k // merge] = sums.get(k // merge, 0.0) + v
            counts[k // merge] = counts.get(k // merge, 0) + c.counts[k]
        c.sums, c.counts = sums, counts


def _too_many(path: Path, steps: int) -> str:
    return (
        f"{path}: {steps:,} steps; a page holds at most {MAX_PAGE_STEPS:,} (about 10 MB): "
        "pick a window with --steps A:B"
    )


def _pains(data: RunData, event: StepEvent) -> None:
    b = (event.step - data.first_step) // data.bucket
    total = 0.0
    for p in event.pains:
        c = data.curves.get(p.name)
        if c is None:
            c = data.curves[p.name] = _Curve(primitive=p.primitive)
        c.sums[b] = c.sums.get(b, 0.0) + p.value
        c.counts[b] = c.counts.get(b, 0) + 1
        if p.threshold is not None:
            c.threshold = p.threshold
        if p.primitive:
            total += p.value
        if p.primitive and p.name not in data.graph and p.name.startswith("pain:"):
            # a name outside the concept schema (a plug-in's own pains): charted, not drawn
            add_node(data.graph, p.name, created_at=event.step)
    data.pain_sum.append(total)


def _learn(data: RunData, event: StepEvent) -> None:
    """Grow the graph as the trace says it was learned (nodes, edges, weights, biases)."""
    g = data.graph
    for item in event.learned:
        try:
            if item.kind in ("node", "abstract_pain"):
                add_node(g, item.subject, created_at=event.step)
                data.learned_graph = True
                if item.kind == "abstract_pain":
                    res = "resource:" + item.subject.partition(":")[2]
                    add_edge(g, item.subject, res, "about", weight=1.0, created_at=event.step)
                continue
            m = _EDGE.match(item.subject)
            if m is None:
                continue  # a category, a bias: not an edge
            u, kind, v = m.groups()
            weight = float(item.value) if item.value is not None else 0.0
            if item.kind == "edge":
                add_edge(g, u, v, kind, weight=weight, created_at=event.step)  # type: ignore[arg-type]
                data.learned_graph = True
                data.weights[(u, v)] = [[event.step, round(weight, 3)]]
            elif item.kind == "weight" and g.has_edge(u, v):
                g.edges[u, v]["weight"] = weight
                hist = data.weights.setdefault((u, v), [])
                if not hist or abs(hist[-1][1] - weight) >= WEIGHT_STEP:
                    hist.append([event.step, round(weight, 3)])
        except ValueError:
            continue  # an id outside the concept schema (a custom agent's): not drawn


def tail_from_trace(pain_sum: list[float], fraction: float = 0.25) -> float | None:
    """Mean primitive pain over the last quarter, from the pains each step started with (the
    runner's pain after step t is the pain step t + 1 starts with, so this is the record's
    ``tail_pain`` shifted by one step)."""
    after = pain_sum[1:]
    if not after:
        return None
    n = max(1, round(len(after) * fraction))
    return sum(after[-n:]) / n


def _resolve(name: str | None) -> Any:
    """The built-in scenario of this name (``paper-N``), or None: a file is only read when the
    user names it (``--scenario``), never guessed from a name in the trace."""
    from cogarch.scenario.builtin import builtin_levels, builtin_scenario

    if name and name.startswith("crafter"):
        return crafter_of(name)
    if not name or builtin_levels(name) is None:
        return None
    return builtin_scenario(name)


def crafter_of(name: str) -> Any:
    """The built-in crafter world a run's scenario name says (``crafter-area32``), or None
    (another name, or the crafter extra not installed)."""
    from cogarch.errors import FieldError
    from cogarch.scenario.crafter import crafter_scenario, options_of_name

    options = options_of_name(name)
    try:
        return None if options is None else crafter_scenario(options=options)
    except FieldError:
        return None


def replay_learned_all(data: RunData, scenario: Any, mode: str | None) -> int | None:
    """``learned_all_at`` of the run, from the graph the trace builds (the runner's tracker)."""
    from cogarch.concepts.evaluation import LearnedAllTracker
    from cogarch.world.rules import compile_rules

    rules = compile_rules(scenario, mode=mode)  # type: ignore[arg-type]
    tracker = LearnedAllTracker(rules)
    g = new_graph()
    created = sorted(
        [(d.get("created_at", 0), 0, n, None, None) for n, d in data.graph.nodes(data=True)]
        + [(d.get("created_at", 0), 1, u, v, d) for u, v, d in data.graph.edges(data=True)],
        key=lambda t: (t[0], t[1]),
    )
    # weights can fall back to 0 and rise again; a rule counts as held with any weight > 0,
    # which every edge has when learned and keeps unless it is weakened to nothing
    revision = 0
    i = 0
    for step in sorted({t[0] for t in created}):
        while i < len(created) and created[i][0] == step:
            _, is_edge, u, v, d = created[i]
            if is_edge:
                g.add_edge(u, v, **{**d, "weight": 1.0})
            else:
                g.add_node(u, **data.graph.nodes[u])
            i += 1
        revision += 1
        tracker.update(g, revision, step)
        if tracker.learned_all_at is not None:
            return tracker.learned_all_at
    return None


def stage_steps(scenario: Any, mode: str | None) -> list[int]:
    from cogarch.world.rules import compile_rules

    rules = compile_rules(scenario, mode=mode)  # type: ignore[arg-type]
    return [st.at for st in rules.stages if st.at > 0]


#: The page's note for a trace that does not end with its run's record.
NO_RECORD = (
    "this trace does not end with its run's record (written by an older cogarch, or read "
    "through a window), so tail pain and learned_all_at are recomputed from its steps: give "
    "--record RESULT.json (cogarch run --out) for the run's exact summary and the parameters "
    "it set"
)


def _summary_rows(data: RunData, record: dict[str, Any] | None, scenario: Any,
                  source: str) -> tuple[list[tuple[str, str]], list[int], str]:
    """The summary's rows: from ``record`` (the ``--record`` file's) when given, else from the
    trace's own record, else (a trace written before traces ended with their record)
    recomputed from the steps; a row says which."""
    given = record is not None
    record = record if given else data.record
    h = data.header
    rows: list[tuple[str, str]] = [
        ("trace", source),
        ("scenario", str(h.get("scenario"))),
        ("agent", str(h.get("agent"))),
        ("mode", str(h.get("mode"))),
        ("seed", str(h.get("seed"))),
        ("steps", _steps_text(data)),
    ]
    stages: list[int] = []
    note = ""
    if record is not None:
        rows.append(("results from", "--record file" if given else "the trace's record"))
        for key in ("learned_all_at", "converged_at", "tail_pain", "mean_pain", "threshold"):
            if key in record:
                rows.append((key, "never" if record[key] is None else str(record[key])))
        if record.get("overrides"):
            rows.append(("parameters set", ", ".join(
                f"{k}={v}" for k, v in sorted(record["overrides"].items()))))
    else:
        tail = tail_from_trace(data.pain_sum)
        whole = data.first_step == 0 and data.steps == h.get("steps")
        rows.append((
            "tail pain (from the trace)" if whole else "tail pain (of the steps shown)",
            "n/a" if tail is None else f"{tail:.6f}",
        ))
    if scenario is not None:
        try:
            stages = stage_steps(scenario, h.get("mode"))
            if record is None and data.graph.number_of_edges():
                at = replay_learned_all(data, scenario, h.get("mode"))
                rows.append(
                    ("learned_all_at (from the trace)", "never" if at is None else f"{at:,}")
                )
            params = _params(scenario, h, record)
            if params:
                rows.append(("agent parameters", params))
        except Exception as exc:  # a scenario of another shape than the trace's run: say so
            note = f"the scenario {h.get('scenario')!r} does not fit this trace ({exc})"
    else:
        note = (
            f"scenario {h.get('scenario')!r} is not built in: give --scenario FILE for its stage "
            "changes, parameters and learned_all_at"
        )
    if data.categories is not None:
        rows.append(("categories at the end", f"{data.categories:,}"))
    if record is None:
        note = (note + "; " if note else "") + NO_RECORD
    return rows, stages, note


def _steps_text(data: RunData) -> str:
    """The summary's steps row: which steps the page shows, of how many the run had."""
    h = data.header
    return (
        f"{data.steps:,} actions over steps {data.first_step:,} to {data.last_step:,}"
        if data.macro else
        f"{data.steps:,} traced" if data.first_step == 0 else
        f"{data.first_step:,} to {data.first_step + data.steps - 1:,} ({data.steps:,} steps)"
    ) + (f" of {h['steps']:,}" if isinstance(h.get("steps"), int) else "")


def _params(scenario: Any, header: dict[str, Any], record: dict[str, Any] | None) -> str:
    from cogarch.run.spec import RunSpec

    spec = RunSpec.build(
        scenario, agent=str(header.get("agent")), mode=header.get("mode"),
        overrides=(record or {}).get("overrides"),
    )
    params = spec.params(scenario).model_dump(mode="json")
    return ", ".join(f"{k}={v}" for k, v in params.items())


def smoothing(data: RunData) -> int:
    """Steps in the pain chart's moving average: 200 (as the compare page's), fewer for a short
    run (a twentieth of it), never less than one point."""
    return max(data.bucket, min(AVERAGE_STEPS, data.steps // 20 // data.bucket * data.bucket))


def _curve_traces(data: RunData) -> list[dict[str, Any]]:
    """Per pain: its bucket means, faint, with their moving average over it (the legend's
    entry), and a dashed line at its threshold. Names are plotly text (no markup)."""
    traces: list[dict[str, Any]] = []
    b = data.bucket
    window = max(1, smoothing(data) // b)
    last = data.last_step
    n_abstract = sum(1 for c in data.curves.values() if not c.primitive)
    for i, (name, c) in enumerate(data.curves.items()):
        keys = sorted(c.sums)
        xs = [min(data.first_step + k * b + (b - 1) / 2, last) for k in keys]
        ys = [round(c.sums[k] / c.counts[k], 4) for k in keys]
        colour = color(i)
        label = plotly_text(short(name) + ("" if c.primitive else " (abstract)"))
        axis = "y" if c.primitive else "y2"
        traces.append({
            "type": "scatter", "mode": "lines", "x": xs, "y": ys, "name": label,
            "line": {"color": colour, "width": 1, "dash": dash(i)},
            "opacity": 0.3 if c.primitive else 0.2 if n_abstract <= 5 else 0.1,
            "legendgroup": name, "showlegend": False, "yaxis": axis, "hoverinfo": "skip",
        })
        traces.append({
            "type": "scatter", "mode": "lines", "x": xs, "y": moving_average(ys, window),
            "name": label, "line": {"color": colour, "width": 2, "dash": dash(i)},
            "legendgroup": name, "yaxis": axis,
        })
        if c.threshold is not None and xs:
            traces.append({
                "type": "scatter", "mode": "lines", "x": [xs[0], xs[-1]],
                "y": [c.threshold, c.threshold], "name": f"{label} threshold",
                "line": {"color": colour, "width": 1, "dash": "dash"}, "legendgroup": name,
                "showlegend": False, "hoverinfo": "name+y", "yaxis": axis,
            })
    return traces


def build_page(
    path: Path, *, scenario: Any = None, record: dict[str, Any] | None = None,
    max_nodes: int = MAX_NODES, window: Window | None = None,
) -> str:
    """The HTML text of the run page of the trace at ``path`` (its ``window`` of steps)."""
    data = collect(path, window)
    if scenario is None:
        scenario = _resolve(data.header.get("scenario"))
    summary, stages, note = _summary_rows(data, record, scenario, str(path))
    title = f"{data.header.get('agent')} on {data.header.get('scenario')}"
    lay = layout(data.graph, max_nodes=max_nodes)
    svg, nodes, edges = graph_svg(data.graph, lay)
    if not data.learned_graph:  # no graph panel: the script has no node or edge to show
        nodes, edges = [], []
    last = data.last_step
    achievements, achievement_js = achievements_html(
        achievement_series(record or data.record, first=data.first_step, last=last),
        crafter=str(data.header.get("scenario", "")).startswith("crafter"))
    stages = [s for s in stages if data.first_step <= s <= last]
    payload = {
        "first": data.first_step,
        "n": data.steps,
        "strings": data.strings.items,
        "rows": data.rows,
        "events": data.events,
        "traces": _curve_traces(data),
        "stages": stages[:MAX_STAGE_LINES],
        "abstract": _abstract_count(data) > 0,
        "graph": _graph_payload(data, nodes, edges),
    }
    if data.macro:  # the scrubber's steps are primitive: each maps to the macro holding it
        payload["at"] = data.at
    body = (
        _head_html(title, summary, note)
        + _pains_html(data, stages, achievements)
        + _step_html(data, _graph_html(data, lay, svg))
        + data_script("run-data", payload)
    )
    return page(f"cogarch report: {title}", body,
                scripts=[script(plotly_js()), script(RUN_JS), *achievement_js],
                style=RUN_STYLE)


#: The run page's own style, beside the shared one of :func:`~cogarch.report.html.page`.
RUN_STYLE = """
.cols{display:flex;gap:1.5em;align-items:flex-start}.left{flex:1 1 40%;min-width:320px}
.right{flex:1 1 60%;overflow:auto}.graphbox{overflow:auto;max-height:80vh;border:1px solid #ddd}
#scrubber{width:70%}#events{max-height:24em;overflow:auto;padding-left:3.5em}
#events a.cur{font-weight:bold;background:#ffef9f}#learned{margin:0;padding-left:1.2em}
g.n.plan circle{stroke:#000;stroke-width:3}g.hidden{display:none}
"""


def _abstract_count(data: RunData) -> int:
    """How many abstract pains the run's curves hold."""
    return sum(1 for c in data.curves.values() if not c.primitive)


def _graph_payload(data: RunData, nodes: list[str], edges: list[tuple[str, str]]) -> dict[str, Any]:
    """What the page's script needs to show the graph at a step: when each node and edge was
    made, and each edge's weight over time."""
    g = data.graph
    return {
        "ids": nodes,
        "at": [g.nodes[n].get("created_at", 0) for n in nodes],
        "edgeAt": [g.edges[u, v].get("created_at", 0) for u, v in edges],
        "weights": [data.weights.get((u, v), [[g.edges[u, v].get("created_at", 0),
                                               g.edges[u, v].get("weight", 1.0)]])
                    for u, v in edges],
    }


def _graph_html(data: RunData, lay: Layout, svg: str) -> str:
    """The graph panel: the picture and its note, or why an agent without a graph has none."""
    if not data.learned_graph:
        return (
            '<p class="note" id="nograph">this agent keeps no concept graph'
            + (f" (it made {data.categories:,} TD-FALCON categories)" if data.categories else "")
            + "</p>"
        )
    return (
        (f'<p class="note">{esc(lay.note)}</p>' if lay.note else "")
        + f'<div class="graphbox">{svg}</div>'
    )


def _head_html(title: str, summary: list[tuple[str, str]], note: str) -> str:
    """The page's title, the run's summary table and its note."""
    rows = "".join(f'<tr><td>{esc(k)}</td><td>{esc(v)}</td></tr>' for k, v in summary)
    return f"""
<h1>{esc(title)}</h1>
<table class="kv" id="summary">{rows}</table>
{f'<p class="note">{esc(note)}</p>' if note else ''}
"""


def _pains_html(data: RunData, stages: list[int], achievements: str = "") -> str:
    """The pains chart's heading, caption and box (taller with many abstract pains, so their
    panel stays readable and the legend has its lines), then ``achievements`` (a Crafter
    run's achievements over time, or nothing)."""
    n_abstract = _abstract_count(data)
    chart_px = 420 if not n_abstract else min(800, 560 + 12 * max(0, n_abstract - 5))
    stage_note = ""
    if len(stages) > MAX_STAGE_LINES:
        stage_note = f" (the first {MAX_STAGE_LINES} of {len(stages):,} stage changes drawn)"
    return f"""<h2>Pains over time</h2>
<p class="note">primitive pains on top, the agent's abstract pains (if any) below, each as the
agent felt it at the start of each step (faint: the mean over {data.bucket:,}
step{'s' if data.bucket > 1 else ''} per point; bold: its moving average over
{smoothing(data):,} steps), its threshold dashed, the grey
lines the stage changes{esc(stage_note)}, the black line the scrubber's step; click the chart to
move there</p>
<div id="pains" style="height:{chart_px}px"></div>{achievements}
"""


def _step_html(data: RunData, graph_html: str) -> str:
    """The step panel: the scrubber, the step's action and why, the events, the graph."""
    return f"""<h2>Step <span id="stepno"></span></h2>
<div class="scrub"><input type="range" id="scrubber" min="{data.first_step}"
max="{data.last_step}" value="{data.first_step}" step="1"
aria-label="step"> <span class="note">drag, or use the arrow keys (shift: 100 steps)</span></div>
<div class="cols"><div class="left">
<table class="kv" id="step"><tr><td>action</td><td id="action"></td></tr>
<tr><td>kind</td><td id="kind"></td></tr>
<tr><td>why</td><td id="why"></td></tr>
<tr><td>plan</td><td id="plan"></td></tr>
<tr><td>Q</td><td id="q"></td></tr>
<tr><td>outcome</td><td id="outcome"></td></tr>
<tr><td>learned</td><td><ul id="learned"></ul></td></tr></table>
<h2>Events ({len(data.events):,})</h2>
<p class="note">the steps <code>--trace-level events</code> shows: something new learned, a
pain winning for the first time, a first kind of choice</p>
<ol id="events"></ol>
</div><div class="right"><h2>Concept graph at this step</h2>{graph_html}</div></div>
"""


def write_run_page(path: Path, out: Path, **kwargs: Any) -> int:
    """Write the page of ``path`` to ``out`` atomically; its size in bytes."""
    text = build_page(path, **kwargs)
    write_text_atomic(out, text)
    return len(text.encode("utf-8"))


RUN_JS = r"""
(function(){
"use strict";
var D = JSON.parse(document.getElementById("run-data").textContent);
var S = D.strings, first = D.first, AT = D.at || null;
var last = AT ? +document.getElementById("scrubber").max : D.first + D.n - 1;
function rowOf(s){  // the event holding step s: its index (a macro trace: the last at or before)
  if (!AT) return s - first;
  var lo = 0, hi = AT.length - 1;
  while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (AT[mid] <= s) lo = mid; else hi = mid - 1; }
  return lo;
}
var slider = document.getElementById("scrubber");
var G = D.graph, nodeEls = [], edgeEls = [], idIndex = {};
for (var i = 0; i < G.ids.length; i++) {
  nodeEls.push(document.getElementById("n" + i)); idIndex[G.ids[i]] = i;
}
for (var j = 0; j < G.edgeAt.length; j++) edgeEls.push(document.getElementById("e" + j));
var shapes = D.stages.map(function(s){ return {type:"line", xref:"x", yref:"paper", x0:s, x1:s,
  y0:0, y1:1, line:{color:"#bbb", width:1}}; });
shapes.push({type:"line", xref:"x", yref:"paper", x0:first, x1:first, y0:0, y1:1,
  line:{color:"#000", width:1.5}});
var cursor = shapes.length - 1;
var chart = document.getElementById("pains");
Plotly.newPlot(chart, D.traces, {margin:{l:50,r:10,t:10,b:40}, shapes:shapes,
  xaxis:{title:{text:"step"}, anchor:"y2"},
  yaxis:{title:{text:"primitive"}, rangemode:"tozero", domain:D.abstract ? [0.56, 1] : [0, 1]},
  yaxis2:{title:{text:"abstract"}, rangemode:"tozero", domain:[0, 0.44], visible:D.abstract},
  legend:{orientation:"h", x:0, y:1.02, xanchor:"left", yanchor:"bottom"}},
  {displayModeBar:false, responsive:true});
chart.on("plotly_click", function(ev){
  if (ev.points && ev.points.length) setStep(Math.round(ev.points[0].x));
});
var list = document.getElementById("events"), links = [];
D.events.forEach(function(e){
  var li = document.createElement("li"), a = document.createElement("a");
  a.href = "#"; a.dataset.step = e.step;
  a.textContent = "step " + e.step + ": " + S[e.action] + " (" + S[e.why] + ")";
  a.addEventListener("click", function(ev){ ev.preventDefault(); setStep(e.step); });
  li.appendChild(a); list.appendChild(li); links.push(a);
});
function weightAt(hist, s){
  var lo = 0, hi = hist.length - 1, w = hist[0][1];
  while (lo <= hi) { var mid = (lo + hi) >> 1;
    if (hist[mid][0] <= s) { w = hist[mid][1]; lo = mid + 1; } else hi = mid - 1; }
  return w;
}
function text(id, value){ document.getElementById(id).textContent = value; }
function setStep(s){
  s = Math.max(first, Math.min(last, s | 0));
  slider.value = s;
  var r = D.rows[rowOf(s)];
  text("stepno", s); text("action", S[r[0]]); text("kind", S[r[1]]);
  text("why", S[r[2]] || "-"); text("plan", S[r[3]] || "-"); text("q", S[r[6]] || "-");
  text("outcome", S[r[4]]);
  var ul = document.getElementById("learned"); ul.textContent = "";
  r[5].forEach(function(k){ var li = document.createElement("li"); li.textContent = S[k];
    ul.appendChild(li); });
  if (!r[5].length) { var li = document.createElement("li"); li.textContent = "nothing";
    ul.appendChild(li); }
  var plan = {};
  var chain = S[r[3]] ? S[r[3]].split(" <- ") : [];
  for (var i = 0; i < nodeEls.length; i++) {
    var on = G.at[i] <= s;
    nodeEls[i].classList.toggle("hidden", !on);
    var label = nodeEls[i].getAttribute("data-label");
    nodeEls[i].classList.toggle("plan", on && chain.indexOf(label) >= 0);
  }
  for (var j = 0; j < edgeEls.length; j++) {
    var shown = G.edgeAt[j] <= s;
    edgeEls[j].classList.toggle("hidden", !shown);
    if (shown) {
      var w = weightAt(G.weights[j], s);
      var line = edgeEls[j].querySelector("polyline");
      line.setAttribute("stroke-width", (0.6 + 3 * Math.max(0, Math.min(1, w))).toFixed(2));
      var t = edgeEls[j].querySelector("text.w"); if (t) t.textContent = w.toFixed(2);
    }
  }
  links.forEach(function(a){ a.classList.toggle("cur", +a.dataset.step === s); });
  var upd = {}; upd["shapes[" + cursor + "].x0"] = s; upd["shapes[" + cursor + "].x1"] = s;
  Plotly.relayout(chart, upd);
  document.body.dataset.step = s;
}
slider.addEventListener("input", function(){ setStep(+slider.value); });
document.addEventListener("keydown", function(ev){
  var by = ev.shiftKey ? 100 : 1;
  if (AT && (ev.key.indexOf("Arrow") === 0)) {  // a macro trace: event by event
    var i = rowOf(+slider.value) + (ev.key === "ArrowRight" || ev.key === "ArrowUp" ? by : -by);
    setStep(AT[Math.max(0, Math.min(AT.length - 1, i))]);
  }
  else if (ev.key === "ArrowRight" || ev.key === "ArrowUp") { setStep(+slider.value + by); }
  else if (ev.key === "ArrowLeft" || ev.key === "ArrowDown") { setStep(+slider.value - by); }
  else return;
  ev.preventDefault();
});
setStep(first);
document.body.dataset.ready = String(Math.round(performance.now()));
})();
"""
