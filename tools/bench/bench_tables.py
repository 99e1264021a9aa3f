"""The tables of tools/bench/bench.py: the machine it ran on, the targets, the Markdown tables."""

from __future__ import annotations

import datetime as dt
import os
import platform
import sys
from pathlib import Path
from typing import Any

import numpy as np

from cogarch import __version__
from cogarch.experiments.provenance import code_revision

sys.path.insert(0, str(Path(__file__).resolve().parent))
import artlib_peer  # noqa: E402  (a sibling tool module, not part of the cogarch package)
from bench_measure import AGENT_KEYS, TARGETS  # noqa: E402

def machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions: dict[str, str | None] = {"numpy": np.__version__, "cogarch": __version__,
                                       "artlib": artlib_peer.artlib_version()}
    for mod in ("numba", "networkx", "pydantic"):
        try:
            from importlib.metadata import version

            versions[mod] = version(mod)
        except Exception:
            versions[mod] = None
    return {
        "nproc": os.cpu_count(),
        "usable_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "cpu": cpu,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": versions,
        "git_commit": code_revision(),
        "started_utc": f"{dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M}",
        "load_average_start": _loadavg(),
    }


def _loadavg() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None



def targets(result: dict[str, Any]) -> dict[str, Any]:
    """Each speed target: the measured value and whether it holds (None: not measured)."""
    def check(value: float | None, floor: float) -> dict[str, Any]:
        return {"value": value, "floor": floor,
                "holds": None if value is None else bool(value >= floor)}

    cats = (result["details"].get("falcon", {}) or {}).get("paper-18") or {}
    return {
        "ml_paper18_steps_per_second": check(result["ml"].get("paper-18"),
                                             TARGETS["ml_paper18"]),
        "falcon_paper18_steps_per_second": check(result["falcon"].get("paper-18"),
                                                 TARGETS["falcon_paper18"])
        | {"categories": cats.get("categories")},
        "falcon_at_5000_categories_steps_per_second": check(
            result["falcon_stress"]["steps_per_second_at_5000"], TARGETS["falcon_paper18"]),
        "falcon_vs_artlib": check(result["falcon_vs_artlib"], TARGETS["falcon_vs_artlib"]),
        "dyna_paper18_steps_per_second": check((result.get("dyna") or {}).get("paper-18"),
                                               TARGETS["dyna_paper18"]),
    }


def tables(result: dict[str, Any]) -> dict[str, str]:
    """The markdown tables of docs/performance.md, by section, from one result."""
    out: dict[str, str] = {}
    det = result["details"]
    levels = result["plan"]["levels"]
    lines = ["| agent | " + " | ".join(f"paper-{n} steps/s (range of repeats) | peak MiB"
                                       for n in levels)
             + f" | size at end (paper-{max(levels)}) |",
             "|---|" + "---:|---:|" * len(levels) + "---|"]
    for key in AGENT_KEYS:
        cells = []
        for n in levels:
            d = (det.get(key) or {}).get(f"paper-{n}")
            if d is None:
                cells += ["n/a", "n/a"]
                continue
            reps = [r for r in d["repeats"] if r is not None]
            spread = f" ({_fmt(min(reps))}-{_fmt(max(reps))})" if len(reps) > 1 else ""
            cells += [_fmt(d["steps_per_second"]) + spread, f"{d['peak_traced_mib']:.1f}"]
        d = (det.get(key) or {}).get(f"paper-{max(levels)}") or {}
        size = ", ".join(f"{k.replace('_', ' ')} {d[k]:,}" for k in
                         ("categories", "graph_nodes", "graph_edges", "q_states",
                          "model_states", "model_pairs") if k in d)
        lines.append(f"| {key} | " + " | ".join(cells) + f" | {size or '-'} |")
    out["main"] = "\n".join(lines)
    lines = ["| case | steps | artlib steps/s | artlib categories | falcon steps/s "
             "| falcon categories | falcon / artlib |", "|---|---:|---:|---:|---:|---:|---:|"]
    for c in result["artlib_cases"]:
        a, f = c["artlib"] or {}, c["falcon"] or {}
        lines.append(f"| {c['scenario']} {c['mode']} | {a.get('steps', 'n/a')} | "
                     f"{_fmt(a.get('steps_per_second'))} | {a.get('categories', 'n/a')} | "
                     f"{_fmt(f.get('steps_per_second'))} | {f.get('categories', 'n/a')} | "
                     f"{_fmt(c['ratio'])} |")
    if result.get("artlib_error"):
        lines.append(f"\nartlib: {result['artlib_error']}")
    out["artlib"] = "\n".join(lines)
    sl = result["scaling"]["levels"]
    if sl:
        lv = result["plan"]["scaling_levels"]
        lines = ["| agent | " + " | ".join(f"{n} levels" for n in lv) + " |",
                 "|---|" + "---:|" * len(lv)]
        for key, row in sl.items():
            cells = []
            for n in lv:
                r = row.get(str(n))
                cells.append("n/a" if r is None else _fmt(r["steps_per_second"])
                             + ("" if "categories" not in r else f" ({r['categories']} cat.)"))
            lines.append(f"| {key} | " + " | ".join(cells) + " |")
        out["levels"] = "\n".join(lines)
    ln = result["scaling"]["run_length"]
    lengths = result["plan"]["lengths"]
    lines = [f"| agent ({ln['scenario']}) | " + " | ".join(
        f"rate at {n:,} | mean to {n:,}" for n in lengths) + " |",
        "|---|" + "---:|---:|" * len(lengths)]
    for key in AGENT_KEYS:
        row = ln.get(key)
        if not row:
            continue
        cells = []
        for n in lengths:
            r = row[str(n)]
            extra = f" ({r['categories']} cat.)" if "categories" in r else ""
            cells += [_fmt(r["rate"]) + extra, _fmt(r["cumulative"])]
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    out["length"] = "\n".join(lines)
    st = result["falcon_stress"]
    if st["by_step"]:
        lines = [f"| step ({st['scenario']} {st['mode']}) | categories | "
                 "steps/s over the 1,000 steps before |", "|---:|---:|---:|"]
        lines += [f"| {n:,} | {c:,} | {_fmt(r)} |" for n, c, r in st["by_step"]]
        out["stress"] = "\n".join(lines)
    lines = ["| target | measured | floor | holds |", "|---|---:|---:|---|"]
    for name, t in result["targets"].items():
        lines.append(f"| {name} | {_fmt(t['value'])} | {_fmt(t['floor'])} | {t['holds']} |")
    out["targets"] = "\n".join(lines)
    return out


def markdown(result: dict[str, Any]) -> str:
    """Every table of :func:`tables`, one after the other."""
    return "\n\n".join(tables(result).values()) + "\n"


def _fmt(x: float | None) -> str:
    return "n/a" if x is None else (f"{x:,.0f}" if x >= 100 else f"{x:,.2f}")
