"""The measuring half of tools/bench/bench.py: the plan, the timed run and what an agent holds.

``timed_run`` drives ``cogarch.run.loop.run`` with a progress callback (:class:`Clock`) that
notes wall time every 1,000 steps and stops a run at its budget; ``summarize`` turns repeats
into one table cell. The sections (tools/bench/bench_sections.py) and the report
(tools/bench/bench_tables.py) build on these.
"""

from __future__ import annotations

import datetime as dt
import statistics
import sys
import time
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.agents import AGENTS, Agent, make_agent
from cogarch.run.callbacks import ProgressCallback
from cogarch.run.loop import run
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Scenario, check_mode
from cogarch.world import World

sys.path.insert(0, str(Path(__file__).resolve().parent))
import artlib_peer  # noqa: E402  (a sibling tool module, not part of the cogarch package)

#: Steps between the progress marks the clock times.
PROGRESS_EVERY = 1_000
#: JSON key -> registry name, in table order. ``world`` is the random agent.
AGENT_KEYS: dict[str, str] = {
    "world": "random",
    "oracle": "oracle",
    "ml": "ml",
    "falcon": "falcon",
    "q": "q",
    "dyna": "dyna",
}
TARGETS = {"ml_paper18": 20_000.0, "falcon_paper18": 1_000.0, "falcon_vs_artlib": 100.0,
           "dyna_paper18": 5_000.0}
MiB = 1024 * 1024


@dataclass(frozen=True)
class ArtlibCase:
    levels: int
    mode: str
    steps: int


@dataclass(frozen=True)
class Plan:
    """How much to measure. ``budget_s`` caps one run; a capped run reports what it finished."""

    steps: int
    warmup: int
    repeats: int
    budget_s: float
    levels: tuple[int, ...] = (6, 18)
    scaling_levels: tuple[int, ...] = (6, 10, 14, 18)
    scaling_steps: int = 10_000
    lengths: tuple[int, ...] = (1_000, 10_000, 100_000)
    length_budget_s: float = 180.0
    artlib: tuple[ArtlibCase, ...] = ()
    artlib_budget_s: float = 240.0
    stress_steps: int = 15_000
    stress_budget_s: float = 90.0
    seed: int = 1


QUICK = Plan(
    steps=20_000,
    warmup=5_000,
    repeats=3,
    budget_s=45.0,
    scaling_steps=10_000,
    lengths=(1_000, 10_000, 30_000),
    length_budget_s=60.0,
    artlib=(ArtlibCase(6, "normal", 300), ArtlibCase(6, "graded", 300)),
    artlib_budget_s=90.0,
)
FULL = Plan(
    steps=30_000,
    warmup=10_000,
    repeats=5,
    budget_s=90.0,
    scaling_steps=20_000,
    lengths=(1_000, 10_000, 100_000),
    length_budget_s=200.0,
    artlib=(
        ArtlibCase(6, "normal", 600),
        ArtlibCase(6, "graded", 1_000),
        ArtlibCase(18, "normal", 300),
        ArtlibCase(18, "graded", 1_000),
    ),
    artlib_budget_s=240.0,
)
#: The case whose ratio is the headline ``falcon_vs_artlib``: paper-6 in normal mode, every one
#: of the 36 pairs valid from step 0, the task artlib was measured on in the project's TD-FALCON
#: reference sheet (graded stage 0 shows only 4 pairs, so a few hundred steps there test little).
HEADLINE = (6, "normal")


#: Falcon parameters that let F2 grow to thousands of nodes on paper-18 (normal mode, 324
#: pairs): near-exact state vigilance, and a node is overwritten only when state *and* action
#: match. With the reference defaults F2 stays at a few hundred nodes in 10^5 steps here, so
#: this is how the benchmark reaches the 5,000 categories of the falcon speed target.
STRESS_PARAMS: dict[str, Any] = {"vigilance": [0.99, 0.2, 0.5], "overwrite": "state_action"}
STRESS_CATEGORIES = 5_000


class OverBudget(Exception):
    """Raised from the progress callback to stop a run at its time budget."""


@dataclass
class Clock:
    """The runner's progress callback: wall time at every 1,000 steps, and a budget."""

    agent: Agent
    budget_s: float | None
    checkpoints: frozenset[int] = frozenset()
    stop_at_categories: int | None = None
    start: float = 0.0
    marks: dict[int, float] = field(default_factory=dict)
    sizes: dict[int, dict[str, Any]] = field(default_factory=dict)

    def begin(self, _agent: Agent) -> None:  # runner's ``prepare``: right before the loop
        self.start = time.perf_counter()
        self.marks = {0: self.start}

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        self.marks.setdefault(done, now)
        if done in self.checkpoints:
            self.sizes[done] = agent_size(self.agent)
            cats = self.sizes[done].get("categories", 0)
            if self.stop_at_categories is not None and cats >= self.stop_at_categories:
                raise OverBudget(done)
        if self.budget_s is not None and now - self.start > self.budget_s and done < total:
            raise OverBudget(done)

    @property
    def done(self) -> int:
        return max(self.marks)

    def rate(self, a: int, b: int) -> float | None:
        """Steps per second between recorded steps ``a`` and ``b``."""
        if a not in self.marks or b not in self.marks or b <= a:
            return None
        return (b - a) / (self.marks[b] - self.marks[a])


def agent_size(agent: Agent) -> dict[str, Any]:
    """What grows inside an agent: TD-FALCON's categories, a concept graph's size, a Q table."""
    out: dict[str, Any] = {}
    net = getattr(agent, "net", None)  # our falcon: committed nodes are net.n
    for value in (getattr(agent, "n_categories", None), getattr(net, "n", None)):
        if isinstance(value, (int, np.integer)):
            out["categories"] = int(value)
            break
    graph = getattr(agent, "concept_graph", None)
    if graph is not None:
        out["graph_nodes"] = graph.number_of_nodes()
        out["graph_edges"] = graph.number_of_edges()
    table = getattr(agent, "table", None)  # tabular Q: one row per state seen
    if isinstance(table, dict):
        out["q_states"] = len(table)
    model: Any = getattr(agent, "model", None)  # dyna: states and (state, action) pairs modelled
    if hasattr(model, "pairs") and hasattr(model, "q"):
        out["model_states"], out["model_pairs"] = len(model.q), int(model.pairs)
    value = getattr(agent, "actions_per_node", None)  # the artlib peer
    if isinstance(value, (int, np.integer)):
        out["actions_per_node"] = int(value)
    return out


def build(name: str, scenario: Scenario) -> Agent:
    """A fresh agent ``name`` with the scenario's parameters for it."""
    params = RunSpec.build(scenario, agent=name).params(scenario)
    return make_agent(name, params=params, rules=World(scenario).rules)


def timed_run(
    agent: Agent,
    scenario: Scenario,
    *,
    steps: int,
    seed: int,
    mode: str | None = None,
    warmup: int = 0,
    budget_s: float | None = None,
    trace_memory: bool = False,
    checkpoints: tuple[int, ...] = (),
    stop_at_categories: int | None = None,
) -> dict[str, Any]:
    """One run through ``cogarch.run.loop.run``; steps/s after ``warmup``, what the agent holds."""
    clock = Clock(agent, budget_s, frozenset(checkpoints), stop_at_categories)
    if trace_memory:
        tracemalloc.start()
    completed, record = True, None
    try:
        result = run(scenario, agent, mode=None if mode is None else check_mode(mode),
                     steps=steps, seed=seed, prepare=clock.begin,
                     callbacks=[ProgressCallback(clock, every=PROGRESS_EVERY)])
        record = result.record
    except (OverBudget, artlib_peer.PeerOverBudget):
        completed = False
    finally:
        end = time.perf_counter()
        peak = tracemalloc.get_traced_memory()[1] if trace_memory else None
        if trace_memory:
            tracemalloc.stop()
    done = steps if completed else max(clock.done, getattr(agent, "steps", 0))
    if done not in clock.marks:
        clock.marks[done] = end
    start_at = warmup if warmup in clock.marks and warmup < done else 0
    out: dict[str, Any] = {
        "steps": done,
        "completed": completed,
        "warmup": start_at,
        "steps_per_second": clock.rate(start_at, done),
        "elapsed_s": round(clock.marks[done] - clock.start, 3),
        **agent_size(agent),
    }
    if peak is not None:
        out["peak_traced_mib"] = round(peak / MiB, 3)
    if record is not None:
        out["mean_pain"] = record["mean_pain"]
        out["learned_all_at"] = record["learned_all_at"]
    if checkpoints:
        out["rates_at"] = {n: clock.rate(max(0, n - PROGRESS_EVERY), n) for n in checkpoints
                           if n <= done}
        out["cumulative_at"] = {n: clock.rate(0, n) for n in checkpoints if n <= done}
        out["sizes_at"] = clock.sizes
    out["steps_per_second"] = _round(out["steps_per_second"])
    return out


def fresh_run(name: str, scenario: Scenario, **kwargs: Any) -> dict[str, Any]:
    """:func:`timed_run` of a newly built agent ``name``."""
    return timed_run(build(name, scenario), scenario, **kwargs)


def summarize(scenario: Scenario, memory: dict[str, Any], runs: list[dict[str, Any]]
              ) -> dict[str, Any]:
    """One table cell: the median steps/s over ``runs``, the memory run's peak, the last size."""
    rates = [r["steps_per_second"] for r in runs if r["steps_per_second"] is not None]
    last = runs[-1] if runs else memory
    return {
        "scenario": scenario.name,
        "mode": World(scenario).mode,
        "steps_per_second": round(statistics.median(rates), 1) if rates else None,
        "repeats": [r["steps_per_second"] for r in runs],
        "steps": last["steps"],
        "completed": all(r["completed"] for r in runs),
        "warmup": last["warmup"],
        "peak_traced_mib": memory["peak_traced_mib"],
        "memory_run_steps": memory["steps"],
        **{k: last[k] for k in ("categories", "graph_nodes", "graph_edges", "q_states",
                                "model_states", "model_pairs", "mean_pain", "learned_all_at")
           if k in last},
    }



def log(msg: str) -> None:
    print(f"[bench {dt.datetime.now(dt.UTC):%H:%M:%S}] {msg}", file=sys.stderr, flush=True)


def available(selected: tuple[str, ...] = tuple(AGENT_KEYS)) -> dict[str, str | None]:
    """JSON key -> registry name of each selected agent registered now, else None."""
    return {key: (name if name in AGENTS and key in selected else None)
            for key, name in AGENT_KEYS.items()}


class Errors(list[str]):
    def guard(self, what: str, fn: Any, *args: Any, **kwargs: Any) -> Any:
        """``fn(*args, **kwargs)``, or None with the error noted (the bench goes on)."""
        try:
            return fn(*args, **kwargs)
        except Exception as exc:  # a broken agent must not lose the other measurements
            self.append(f"{what}: {type(exc).__name__}: {exc}")
            log(f"ERROR {self[-1]}")
            return None



def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 1)

