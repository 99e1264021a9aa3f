"""Time and size of ``cogarch graph draw`` and ``cogarch report``: the bounds that
docs/trace-and-graphs.md states (a benchmark, not a timed test; run it on a quiet machine).

    python tools/bench/bench_report.py                 # the table
    python tools/bench/bench_report.py --json out.json # and the numbers as JSON

Measures ``graph draw`` (.svg, .png, .html) of the learned paper-18 graph
(knowledge/paper-18.json) and of the true graph of a 1,000-level chain (the rules of
``chain_scenario(1000)``, the scenario ``python tools/regen/make_scenarios.py --levels 1000``
writes,
through :func:`cogarch.concepts.evaluation.truth_graph`); then the run page of a 20,000-step
paper-6 ML trace: the trace's size, the time to build the page, its size and, when Chromium and
chromedriver are installed, the time the page takes to open (until its script has run).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


def _graphs() -> list[tuple[str, Any]]:
    from cogarch.concepts.evaluation import truth_graph
    from cogarch.graphio import read_graph
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world.rules import compile_rules

    chain = truth_graph(compile_rules(chain_scenario(1000)))
    chain.graph["scenario"] = "chain-1000"
    learned = read_graph(ROOT / "knowledge" / "paper-18.json")
    return [("paper-18 (learned)", learned), ("chain-1000 (true graph)", chain)]


def bench_draw(folder: Path) -> list[dict[str, Any]]:
    from cogarch.report.draw import draw_graph

    rows = []
    for name, graph in _graphs():
        for suffix in (".svg", ".png", ".html"):
            out = folder / f"g{suffix}"
            start = time.perf_counter()
            lay = draw_graph(graph, out, source=name)
            seconds = time.perf_counter() - start
            rows.append({
                "graph": name, "format": suffix, "nodes": graph.number_of_nodes(),
                "drawn": sum(1 for n in lay.pos if n in graph), "seconds": round(seconds, 2),
                "bytes": out.stat().st_size,
            })
    return rows


def _trace(folder: Path, steps: int) -> Path:
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import builtin_scenario
    from cogarch.trace import TraceWriter

    path = folder / "run.jsonl"
    header = {"scenario": "paper-6", "agent": "ml", "mode": "graded", "seed": 1, "steps": steps}
    with TraceWriter(path, header) as write:
        run(builtin_scenario("paper-6"), "ml", steps=steps, seed=1, emit=write)
    return path


def _open_times(page: Path, repeats: int) -> list[int] | None:
    """Milliseconds from navigation to the page's script having run, in headless Chromium."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        return None
    if chromium is None or driver_path is None:
        return None
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    times = []
    try:
        for _ in range(repeats):
            driver.get("about:blank")
            driver.get(page.resolve().as_uri())
            deadline = time.monotonic() + 60
            while True:
                ready = driver.execute_script("return document.body && document.body.dataset.ready")
                if ready or time.monotonic() > deadline:
                    break
                time.sleep(0.02)
            times.append(int(ready) if ready else -1)
    finally:
        driver.quit()
    return times


def bench_run_page(folder: Path, steps: int, repeats: int) -> dict[str, Any]:
    from cogarch.report.run_page import write_run_page

    start = time.perf_counter()
    trace = _trace(folder, steps)
    run_seconds = time.perf_counter() - start
    page = folder / "run.html"
    start = time.perf_counter()
    size = write_run_page(trace, page)
    build = time.perf_counter() - start
    times = _open_times(page, repeats)
    return {
        "steps": steps, "trace_bytes": trace.stat().st_size, "run_seconds": round(run_seconds, 1),
        "build_seconds": round(build, 2), "page_bytes": size,
        "open_ms": times, "open_ms_median": None if not times else statistics.median(times),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="length of the traced run")
    parser.add_argument("--repeats", type=int, default=3, help="page loads timed")
    parser.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        draws = bench_draw(folder)
        page = bench_run_page(folder, args.steps, args.repeats)
    print(f"{'graph':26} {'fmt':5} {'nodes':>6} {'drawn':>6} {'seconds':>8} {'KB':>8}")
    for r in draws:
        print(f"{r['graph']:26} {r['format']:5} {r['nodes']:>6,} {r['drawn']:>6,} "
              f"{r['seconds']:>8.2f} {r['bytes'] / 1024:>8.0f}")
    print(
        f"run page of a {page['steps']:,}-step paper-6 ML trace "
        f"({page['trace_bytes'] / 2**20:.1f} MB): built in {page['build_seconds']:.1f} s, "
        f"{page['page_bytes'] / 2**20:.2f} MB; opens in "
        + ("(no chromium)" if page["open_ms"] is None else
           f"{page['open_ms_median']} ms (median of {page['open_ms']})")
    )
    if args.json is not None:
        args.json.write_text(json.dumps({"draw": draws, "run_page": page}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
