"""The report pages in a real headless browser: Chromium from the system's packages, driven by
Selenium with the system's chromedriver (nothing is downloaded at run time).

Checked: the charts and the graph render, the scrubber (slider and arrow keys) changes the graph
and the why line, clicking an event moves the scrubber, the console shows no error, and the page
makes no request but for its own file. Skipped, saying why, without chromium, chromedriver,
selenium or the report extra. CI: ``apt-get install -y chromium chromium-driver`` and
``pip install selenium plotly`` (the dev extra).
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from cli_helpers import cli
from picture_checks import problems
from report_samples import BOLD, HOSTILE, LINK, hostile_trace, markup_folder, markup_trace

pytest.importorskip("plotly", reason="the report extra (plotly) is not installed")
webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")

CHROMIUM = next(
    (p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None
)
CHROMEDRIVER = shutil.which("chromedriver")

pytestmark = [pytest.mark.slow, pytest.mark.browser]
ROOT = Path(__file__).resolve().parent.parent
STEPS = 1200


@pytest.fixture(scope="module", autouse=True)
def _needs_chromium() -> None:
    """Skip test by test, not at import: the README's count of slow tests is what a machine
    without the browser collects too (the dev-only CI phase ran on one)."""
    if CHROMIUM is None or CHROMEDRIVER is None:
        pytest.skip("no chromium/chromedriver on PATH (apt-get install -y chromium "
                    "chromium-driver)")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from selenium.webdriver.chrome.service import Service

    os.environ.setdefault("SE_OFFLINE", "true")  # selenium-manager must not fetch anything
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000", "--no-first-run", "--disable-extensions"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def open_page(driver: Any, path: Path, *, ready: bool = True) -> None:
    """Load ``path`` and wait until the page's script has run; clears the logs before."""
    driver.get_log("browser")
    driver.get_log("performance")
    driver.get(path.resolve().as_uri())
    if not ready:
        return
    deadline = time.monotonic() + 30
    while not driver.execute_script("return document.body && document.body.dataset.ready"):
        assert time.monotonic() < deadline, "the page's script never finished"
        time.sleep(0.05)


def errors(driver: Any) -> list[dict[str, Any]]:
    return [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def requests(driver: Any) -> list[str]:
    """Every URL the page asked for (Chrome's network log)."""
    out = []
    for entry in driver.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg["method"] == "Network.requestWillBeSent":
            out.append(msg["params"]["request"]["url"])
    return out


@pytest.fixture(scope="module")
def run_page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import sys

    folder = tmp_path_factory.mktemp("run")
    trace = folder / "run.jsonl"
    argv = sys.argv
    from cogarch.cli.main import main

    for args in (["run", "paper-6", "--steps", str(STEPS), "--trace-file", str(trace), "--quiet"],
                 ["report", str(trace), "--out", str(folder / "run.html")]):
        sys.argv = ["cogarch", *args]
        try:
            main()
        except SystemExit as exc:
            assert not exc.code
        finally:
            sys.argv = argv
    return folder / "run.html"


def traced(run_page: Path) -> dict[int, dict[str, Any]]:
    """The run's trace lines by step (the page's source), so the tests follow the run."""
    import json

    lines = (run_page.parent / "run.jsonl").read_text().splitlines()
    rows = [json.loads(x) for x in lines if x.strip()]
    return {r["step"]: r for r in rows if "step" in r and "action" in r}


def state(driver: Any) -> dict[str, Any]:
    """What the page shows now: the step, the why line, the visible graph nodes and edges."""
    return driver.execute_script(
        """return {step: +document.getElementById('scrubber').value,
        shown: document.getElementById('stepno').textContent,
        why: document.getElementById('why').textContent,
        action: document.getElementById('action').textContent,
        nodes: document.querySelectorAll('#graph g.n:not(.hidden)').length,
        edges: document.querySelectorAll('#graph g.e:not(.hidden)').length,
        width: document.querySelector('#graph g.e:not(.hidden) line') ?
               document.querySelector('#graph g.e:not(.hidden) line').getAttribute('stroke-width')
               : null};"""
    )


def test_run_page_renders_without_errors_or_requests(browser, run_page):
    open_page(browser, run_page)
    traces = browser.execute_script(
        "return document.querySelectorAll('#pains .scatterlayer .trace').length")
    assert traces >= 2  # hunger and its threshold at least, drawn as SVG by plotly
    assert browser.execute_script("return document.querySelectorAll('#graph g.n').length") > 5
    assert errors(browser) == []
    assert requests(browser) == [run_page.resolve().as_uri()]


def test_scrubber_changes_the_graph_and_the_why_line(browser, run_page):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    open_page(browser, run_page)
    start = state(browser)
    assert start["step"] == 0 and start["shown"] == "0" and start["nodes"] == 1  # hunger only
    assert start["why"].startswith("curious")
    # the first step after 300 at which ML serves hunger through a plan (507 when written)
    steps = traced(run_page)
    step = min(n for n, r in steps.items()
               if n >= 300 and r["reason"] == "planned" and r["winner"] == "pain:hunger")
    # drag: the slider's value changes and it fires input, as a mouse drag does
    browser.execute_script(
        f"var s = document.getElementById('scrubber'); s.value = {step};"
        "s.dispatchEvent(new Event('input'));")
    at = state(browser)
    assert at["step"] == step and at["shown"] == str(step)
    assert at["nodes"] > start["nodes"] and at["edges"] > 0
    assert at["why"].startswith("planned: hunger") and at["why"] != start["why"]
    # the keys: right arrow one step, shift+right a hundred
    slider = browser.find_element(By.ID, "scrubber")
    slider.send_keys(Keys.ARROW_RIGHT)
    assert state(browser)["step"] == step + 1
    browser.find_element(By.TAG_NAME, "body").send_keys(Keys.SHIFT, Keys.ARROW_RIGHT)
    assert state(browser)["step"] in (step + 101, step + 102)  # the slider may take the key too
    browser.execute_script(
        "var s = document.getElementById('scrubber'); s.value = s.max;"
        "s.dispatchEvent(new Event('input'));")
    end = state(browser)
    assert end["step"] == STEPS - 1 and end["nodes"] > at["nodes"]
    assert errors(browser) == []


def test_clicking_an_event_moves_the_scrubber(browser, run_page):
    from selenium.webdriver.common.by import By

    open_page(browser, run_page)
    links = browser.find_elements(By.CSS_SELECTOR, "#events a[data-step]")
    link = next(x for x in links if int(x.get_attribute("data-step")) >= 500)
    step = int(link.get_attribute("data-step"))
    browser.execute_script("arguments[0].scrollIntoView()", link)
    link.click()
    now = state(browser)
    assert now["step"] == step and now["action"] == traced(run_page)[step]["action"]
    assert "cur" in link.get_attribute("class")
    assert browser.execute_script("return location.hash") == ""  # the link did not navigate
    assert errors(browser) == []


def test_hostile_names_show_as_text(browser, tmp_path, capsys):
    from selenium.common.exceptions import NoAlertPresentException

    out = tmp_path / "evil.html"
    assert cli(["report", str(hostile_trace(tmp_path / "t.jsonl")), "--out", str(out)],
               capsys)[0] == 0
    open_page(browser, out)
    with pytest.raises(NoAlertPresentException):
        browser.switch_to.alert.text  # noqa: B018 (no script of the names ran)
    assert HOSTILE in browser.execute_script("return document.querySelector('h1').textContent")
    assert errors(browser) == []


def test_compare_page_renders(browser, tmp_path, capsys):
    from cogarch.experiments.compare import compare
    from cogarch.scenario.builtin import builtin_scenario

    folder = tmp_path / "cmp"
    compare(builtin_scenario("paper-6"), agents=["ml", "random"], seeds=2, steps=400,
            out_dir=folder)
    out = tmp_path / "cmp.html"
    assert cli(["report", str(folder), "--out", str(out)], capsys)[0] == 0
    open_page(browser, out)
    counts = browser.execute_script(
        "return Array.from(document.querySelectorAll('.chart')).map("
        "function(c){ return c.querySelectorAll('.scatterlayer .trace').length; });")
    assert counts and all(c >= 3 for c in counts)  # band hi, band lo, mean per agent
    assert errors(browser) == []
    assert requests(browser) == [out.resolve().as_uri()]


def test_graph_draw_html_renders(browser, tmp_path, capsys):
    out = tmp_path / "g.html"
    assert cli(["graph", "draw", str(ROOT / "knowledge" / "paper-18.json"), str(out)],
               capsys)[0] == 0
    open_page(browser, out, ready=False)
    assert browser.execute_script("return document.querySelectorAll('svg g.n').length") == 53
    assert errors(browser) == []
    assert requests(browser) == [out.resolve().as_uri()]


DRAWN = """
var svg = document.querySelector(arguments[0] || 'svg');
function pts(list){ var out = []; for (var i = 0; i < list.numberOfItems; i++) {
  var p = list.getItem(i); out.push([p.x, p.y]); } return out; }
function box(b){ return [b.x, b.y, b.width, b.height]; }
var boxes = {}, labels = {};
svg.querySelectorAll('g.n').forEach(function(g){
  boxes[g.id] = box(g.querySelector('rect').getBBox());
  labels[g.id] = box(g.querySelector('text').getBBox()); });
var edges = [];
svg.querySelectorAll('g.e').forEach(function(g){
  var arrow = g.querySelector('polygon.a');
  edges.push({u: g.dataset.u, v: g.dataset.v, line: pts(g.querySelector('polyline').points),
    arrow: pts(arrow.points), arrowSize: box(arrow.getBBox()),
    arrowShown: getComputedStyle(arrow).display !== 'none' && arrow.getAttribute('fill') !== 'none',
    weight: g.querySelector('text.w') ? g.querySelector('text.w').textContent : null}); });
var legend = svg.querySelector('g.legend'), r = legend.getBoundingClientRect();
return {boxes: boxes, labels: labels, edges: edges,
  legend: Array.from(legend.querySelectorAll('text')).map(function(t){ return t.textContent; }),
  legendSize: [r.width, r.height]};
"""


@pytest.mark.parametrize("suffix", [".svg", ".html"])
def test_household_graph_draw_reads_right_in_the_browser(browser, tmp_path, capsys, suffix):
    """The household world drawn: no edge passes through a node box (from the coordinates the
    browser renders), each edge has its arrowhead, every label fits its box, a legend shows."""
    from cogarch.concepts.evaluation import truth_graph
    from cogarch.graphio import write_graph
    from cogarch.scenario.loader import load_scenario
    from cogarch.world.rules import compile_rules

    src = tmp_path / "household.json"
    graph = truth_graph(compile_rules(load_scenario(ROOT / "scenarios" / "household.yaml")))
    write_graph(graph, src)
    out = tmp_path / f"g{suffix}"
    assert cli(["graph", "draw", str(src), str(out)], capsys)[0] == 0
    open_page(browser, out, ready=False)
    drawn = browser.execute_script(DRAWN, "svg")
    boxes = {k: tuple(v) for k, v in drawn["boxes"].items()}
    assert len(boxes) == graph.number_of_nodes()
    assert len(drawn["edges"]) == graph.number_of_edges()
    edges = [(e["u"], e["v"], [tuple(p) for p in e["line"]], [tuple(p) for p in e["arrow"]])
             for e in drawn["edges"]]
    assert problems(boxes, edges) == []
    for e in drawn["edges"]:
        assert e["arrowShown"] and e["arrowSize"][2] > 4 and e["arrowSize"][3] > 4
    assert sum(1 for e in drawn["edges"] if e["weight"]) == sum(
        1 for _, _, d in graph.edges(data=True) if d["kind"] != "about")
    for n, (x, y, w, h) in drawn["labels"].items():
        bx, by, bw, bh = boxes[n]
        assert bx <= x and x + w <= bx + bw and by <= y and y + h <= by + bh + 1, n
    legend = " ".join(drawn["legend"])
    assert "primitive pain" in legend and "abstract pain" in legend and "weight" in legend
    assert drawn["legendSize"][0] > 200 and drawn["legendSize"][1] > 20
    assert errors(browser) == []


def test_run_page_graph_panel_has_no_edge_through_a_box(browser, run_page):
    open_page(browser, run_page)
    browser.execute_script(
        "var s = document.getElementById('scrubber'); s.value = s.max;"
        "s.dispatchEvent(new Event('input'));")
    drawn = browser.execute_script(DRAWN, "#graph")
    boxes = {k: tuple(v) for k, v in drawn["boxes"].items()}
    edges = [(e["u"], e["v"], [tuple(p) for p in e["line"]], [tuple(p) for p in e["arrow"]])
             for e in drawn["edges"]]
    assert len(boxes) > 5 and edges
    assert problems(boxes, edges) == []
    assert all(e["arrowShown"] for e in drawn["edges"])
    assert "abstract pain" in " ".join(drawn["legend"])


CHART_TEXT = """
var charts = Array.from(document.querySelectorAll('.js-plotly-plot'));
return charts.map(function(c){ return {
  links: c.querySelectorAll('a').length,
  bold: Array.from(c.querySelectorAll('tspan')).filter(function(t){
    return (t.getAttribute('style') || '').indexOf('bold') >= 0; }).length,
  legend: Array.from(c.querySelectorAll('.legendtext')).map(function(t){
    return t.textContent; }),
  titles: Array.from(c.querySelectorAll('.ytitle')).map(function(t){
    return t.textContent; })}; });
"""


def test_names_with_plotly_markup_show_as_text_in_every_chart(browser, tmp_path, capsys):
    """A pain or agent name holding a link or bold markup is literal text in the legends and
    axis titles of the run page and the compare page: no <a> element, no bold span."""
    run = tmp_path / "run.html"
    assert cli(["report", str(markup_trace(tmp_path / "t.jsonl")), "--out", str(run)],
               capsys)[0] == 0
    cmp = tmp_path / "cmp.html"
    assert cli(["report", str(markup_folder(tmp_path / "cmp")), "--out", str(cmp)],
               capsys)[0] == 0
    for page, expected in ((run, (LINK, BOLD)), (cmp, (LINK, BOLD))):
        open_page(browser, page)
        charts = browser.execute_script(CHART_TEXT)
        assert charts
        shown = " ".join(" ".join(c["legend"] + c["titles"]) for c in charts)
        for c in charts:
            assert c["links"] == 0 and c["bold"] == 0, (page.name, c)
        for name in expected:
            assert name in shown, (page.name, shown)
        assert browser.execute_script("return document.querySelectorAll('a[href*=evil]').length"
                                      ) == 0
        assert errors(browser) == []
