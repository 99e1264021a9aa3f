"""A Crafter run on the report page and in the graph commands: when each achievement was
unlocked (the record's ``unlocks``, the page's achievements over time), the page's steps of a
trace whose actions take several primitive steps, and the learned graph drawn. Skipped without
the crafter extra (and the report extra for the pages)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import importlib.util

import pytest

from cogarch.run.loop import run
from cogarch.scenario.builtin import resolve_scenario
from cogarch.scenario.crafter import crafter_scenario, options_of_name

# Skipped test by test, not at import: the module's tests are collected without the extra too,
# so `pytest --co -m slow` counts its slow test in every environment (the README states it).
pytestmark = pytest.mark.skipif(importlib.util.find_spec("crafter") is None,
                                reason="needs the crafter extra")

SCENARIO = "crafter:area=16,length=100"


@pytest.fixture(scope="module")
def traced(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One short ml run on a small Crafter world: its record, trace and saved graph."""
    folder = tmp_path_factory.mktemp("crafter")
    files = {"record": folder / "r.json", "trace": folder / "t.jsonl", "graph": folder / "g.json"}
    done = subprocess.run(
        [sys.executable, "-m", "cogarch", "run", SCENARIO, "--agent", "ml", "--steps", "1500",
         "--seed", "2", "-q", "--out", str(files["record"]), "--trace-file", str(files["trace"]),
         "--save-graph", str(files["graph"])],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    return files


def test_the_record_says_when_each_episode_unlocked_each_achievement():
    world = run(resolve_scenario(SCENARIO), "random", steps=800, seed=1).record["world"]
    ends, n = world["episode_ends"], world["episodes"]
    assert len(ends) == n >= 3 and ends == sorted(ends) and ends[-1] <= 800
    assert world["unlocks"], "a random player unlocks something in 800 steps"
    for name, steps in world["unlocks"].items():
        assert steps == sorted(steps) and steps[0] == world["unlocked_at"][name]
        finished = [t for t in steps if t <= ends[-1]]  # in an episode that ended
        assert 100.0 * len(finished) / n == pytest.approx(world["success_rates"][name])
        # at most once per episode: no two unlocks of one achievement between two episode ends
        bounds = [0, *ends, 10**9]
        per_episode = [sum(1 for t in steps if a < t <= b) for a, b in zip(bounds, bounds[1:])]
        assert max(per_episode) == 1
    assert set(world["unlocks"]) == {k for k, v in world["success_rates"].items() if v} | {
        k for k in world["unlocks"] if k not in world["unlocked_at"]}


def test_a_crafter_scenario_is_found_again_from_its_own_name():
    for options in ({}, {"area": 32, "length": 300}, {"actions": "primitive", "area": 16}):
        sc = crafter_scenario(options=options)
        assert options_of_name(sc.name) == options
    for other in ("paper-6", "crafter-foo", "crafter-area8", "crafter-area32-area16"):
        assert options_of_name(other) is None


def _page(trace: Path, **kwargs) -> str:
    pytest.importorskip("plotly")
    from cogarch.report.run_page import build_page

    return build_page(trace, **kwargs)


def _island(page: str, element: str) -> dict:
    m = re.search(rf'<script type="application/json" id="{element}">(.*?)</script>', page)
    assert m is not None, element
    return json.loads(m.group(1))


def test_the_run_page_shows_which_achievements_were_unlocked_when(traced):
    page = _page(traced["trace"])
    world = json.loads(traced["record"].read_text())["world"]
    traces = {t["name"]: t for t in _island(page, "achievement-data")["traces"]}
    assert set(traces) == {"episodes finished", *world["unlocks"]}
    for name, steps in world["unlocks"].items():
        line = traces[name]
        assert line["x"][0] == 0 and line["x"][-1] == 1499  # the run's steps, first to last
        assert line["y"][-1] == len(steps)
        # the count rises by one at each unlock's step (a record's step t is step t - 1 here)
        assert [x for x, a, b in zip(line["x"][1:], line["y"], line["y"][1:]) if b > a] == [
            t - 1 for t in steps]
    assert traces["episodes finished"]["y"][-1] == world["episodes"]
    table = re.search(r'<table id="achievement-table">(.*?)</table>', page, re.S).group(1)
    assert table.count("<tr>") == 1 + 22  # the header and the 22 achievements
    # the page knows its world from the trace's scenario name: the agent's parameters shown
    assert "agent parameters" in page and "is not built in" not in page


def test_the_pains_and_the_scrubber_span_the_primitive_steps_of_the_macros(traced):
    page = _page(traced["trace"])
    data = _island(page, "run-data")
    assert len(data["at"]) == data["n"] < 1500  # macros: fewer actions than steps
    assert data["at"] == sorted(data["at"]) and data["at"][0] == 0
    assert 'max="1499"' in page  # the scrubber runs to the last primitive step
    xs = [x for t in data["traces"] if t.get("yaxis") == "y" for x in t["x"]]
    assert max(xs) <= 1499 and max(xs) > data["n"]  # not squeezed into the first n steps
    assert "actions over steps 0 to 1,499" in page


def test_a_window_without_the_record_says_why_there_is_no_chart(traced):
    from cogarch.trace.select import Window

    page = _page(traced["trace"], window=Window(start=100, stop=900))
    assert 'id="noachievements"' in page and 'id="achievements"' not in page
    record = json.loads(traced["record"].read_text())
    page = _page(traced["trace"], window=Window(start=100, stop=900), record=record)
    line = next(t for t in _island(page, "achievement-data")["traces"]
                if t["name"] == "episodes finished")
    assert line["x"][0] >= 100 and line["x"][-1] <= 899


def test_a_page_of_a_world_without_achievements_has_no_such_section(tmp_path):
    trace = tmp_path / "t.jsonl"
    done = subprocess.run([sys.executable, "-m", "cogarch", "run", "paper-6", "--steps", "200",
                           "-q", "--trace-file", str(trace)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    page = _page(trace)
    assert "Achievements over time" not in page and "achievement-data" not in page
    assert "at" not in _island(page, "run-data")  # one step per event: the page as before


def test_the_learned_graph_of_a_crafter_run_draws_and_exports(traced, tmp_path, capsys):
    """Every picture and export format of the graph of a crafter run: written, and the
    picture holds every node the graph has, pains on top."""
    from tests.cli_helpers import cli

    nodes = json.loads(traced["graph"].read_text())["nodes"]
    for suffix in ("svg", "png", "html"):
        out = tmp_path / f"g.{suffix}"
        code, stdout, err = cli(["graph", "draw", str(traced["graph"]), str(out)], capsys)
        assert code == 0, err
        assert f"{len(nodes)} of {len(nodes)} nodes" in stdout
        assert out.stat().st_size > 1000
    svg = (tmp_path / "g.svg").read_text()
    for pain in ("hunger", "thirst", "fatigue", "injury"):
        assert f">{pain}<" in svg
    for suffix in ("graphml", "gexf", "dot", "mmd"):
        code, _, err = cli(["graph", "export", str(traced["graph"]),
                            str(tmp_path / f"g.{suffix}")], capsys)
        assert code == 0, err
    code, stdout, err = cli(["graph", "check", str(traced["graph"]), "crafter"], capsys)
    assert code == 1 and "Do@tree" in stdout and "rules learned" in stdout  # 1: not all held


@pytest.mark.slow
@pytest.mark.browser
def test_the_crafter_page_in_a_browser_scrubs_macro_by_macro(traced, tmp_path):
    """The page in headless Chromium: both charts drawn, no console error, no request; the
    scrubber at any primitive step shows the macro holding it, the arrow keys go macro by
    macro."""
    pytest.importorskip("plotly")
    browser_tests = pytest.importorskip("tests.test_report_browser")
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    from cogarch.report.run_page import write_run_page

    page = tmp_path / "crafter.html"
    write_run_page(traced["trace"], page)
    events = [json.loads(line) for line in traced["trace"].read_text().splitlines()[1:]
              if '"step"' in line[:12]]
    long = next(e for e in events if e.get("extra_steps", 0) >= 2)  # a macro of 3+ steps
    driver_of = browser_tests.browser.__wrapped__  # the browser tests' own fixture's body
    for driver in driver_of():
        browser_tests.open_page(driver, page)
        count = "return document.querySelectorAll('#%s .scatterlayer .trace').length"
        assert driver.execute_script(count % "achievements") >= 2
        assert driver.execute_script(count % "pains") >= 4
        driver.execute_script(
            "var s = document.getElementById('scrubber'); s.value = arguments[0];"
            "s.dispatchEvent(new Event('input'));", long["step"] + 2)
        assert driver.find_element(By.ID, "action").text == long["action"]
        assert driver.execute_script("return document.body.dataset.step") == str(
            long["step"] + 2)
        nxt = events[events.index(long) + 1]
        driver.find_element(By.TAG_NAME, "body").send_keys(Keys.ARROW_RIGHT)
        assert driver.execute_script("return document.body.dataset.step") == str(nxt["step"])
        assert browser_tests.errors(driver) == []
        assert browser_tests.requests(driver) == [page.resolve().as_uri()]
