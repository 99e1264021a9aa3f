"""Speed and memory of every agent, and artlib's TD_FALCON on the same world, in one run.

    python tools/bench.py --quick --json bench.json     # < 10 minutes on 2 cores
    python tools/bench.py --json docs/bench.json        # the default plan, < 30 minutes
    python tools/bench.py --quick --steps 2000 --levels 6 --repeats 1 --artlib-steps 3
    python tools/bench.py --deep --json bench-deep.json  # only the Gymnasium env and dqn/ppo

What is measured (docs/performance.md explains each choice):

- steps/s of the agent loop of ``cogarch.runner.run`` (act, world step, learn, pain record, and
  for graph agents the learned-all check), timed with the runner's progress callback every 1,000
  steps; the first ``warmup`` steps of each run are excluded, and the figure is the median over
  ``repeats`` runs of the same seed (the same work each time), taken round-robin over all agents
  so that load from other processes falls on every agent alike. Before its timed runs each agent
  does a short untimed run and the memory run: peak of the ``tracemalloc``-traced allocations
  (Python objects and numpy buffers, not the interpreter baseline) during one whole run.
- ``world`` is the ``random`` agent: the cost of the simulator and the loop alone.
- artlib: ``tools/artlib_peer.py`` drives artlib 0.1.12's ``TD_FALCON`` through the same runner on
  the same scenario and seed, over a few hundred steps from a fresh network; our ``falcon`` runs
  the same number of steps from a fresh network (one repeat before the peer, the rest after),
  and the ratio is steps/s over steps/s. Absent artlib, its keys are null and ``artlib_error``
  says why.
- scaling: every agent at 6, 10, 14 and 18 levels, and one long paper-18 run per agent with the
  rate at 10^3, 10^4 and 10^5 steps.
- stress: our falcon with parameters that grow F2 by about a node per step (``STRESS_PARAMS``),
  steps/s per 1,000 steps until 5,000 categories.

Agents not registered in ``cogarch.agents.AGENTS`` get null values and a note. Exit status: 0,
1 when a measurement raised (the JSON still says which), 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import sys
import time
import tracemalloc
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cogarch import __version__
from cogarch.agents import AGENTS, Agent, agent_params, make_agent
from cogarch.experiments.provenance import code_revision
from cogarch.runspec import RunSpec
from cogarch.files import check_writable
from cogarch.files import write_json_atomic
from cogarch.errors import FieldError
from cogarch.callbacks import ProgressCallback
from cogarch.runner import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario, check_mode
from cogarch.world import World

sys.path.insert(0, str(Path(__file__).resolve().parent))
import artlib_peer  # noqa: E402  (a sibling tool module, not part of the cogarch package)
import bench_gym  # noqa: E402  (the env and deep-agent rows, ``--deep``)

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

#: Steps between the progress marks the clock times.
PROGRESS_EVERY = 1_000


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
    """One run through ``cogarch.runner.run``; steps/s after ``warmup`` and what the agent holds."""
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


# -- sections ---------------------------------------------------------------------------------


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


def main_table(plan: Plan, agents: dict[str, str | None], errors: Errors) -> dict[str, Any]:
    """Every agent x level: memory run first, then the timed repeats round-robin over the cells,
    so a change of machine load during the bench hits every agent alike."""
    warmup = min(plan.warmup, (plan.steps // 2) // PROGRESS_EVERY * PROGRESS_EVERY)
    common = dict(steps=plan.steps, seed=plan.seed, warmup=warmup, budget_s=plan.budget_s)
    cells = [(key, name, n) for key, name in agents.items() if name is not None
             for n in plan.levels]
    memory: dict[tuple[str, int], dict[str, Any]] = {}
    for key, name, n in cells:
        log(f"{key} on paper-{n}: warm-up and memory run ({plan.steps} steps)")
        scenario = chain_scenario(n)
        # Untimed: first-use costs (lazy imports, caches) stay out of memory and speed.
        if errors.guard(f"{key} paper-{n}", fresh_run, name, scenario,
                        steps=min(plan.steps, 1_000), seed=plan.seed) is not None:
            mem = errors.guard(f"{key} paper-{n}", fresh_run, name, scenario,
                               trace_memory=True, **common)
            if mem is not None:
                memory[key, n] = mem
    runs: dict[tuple[str, int], list[dict[str, Any]]] = {cell: [] for cell in memory}
    for r in range(plan.repeats):
        log(f"timed repeat {r + 1}/{plan.repeats}: {len(runs)} agent x level cells, "
            f"{plan.steps} steps each")
        for key, name, n in cells:
            if (key, n) in runs:
                out = errors.guard(f"{key} paper-{n}", fresh_run, name, chain_scenario(n),
                                   **common)
                if out is not None:
                    runs[key, n].append(out)
    details: dict[str, Any] = {}
    for key in agents:
        details[key] = {
            f"paper-{n}": None if (key, n) not in memory
            else summarize(chain_scenario(n), memory[key, n], runs[key, n])
            for n in plan.levels
        }
    return details


def scaling_levels(plan: Plan, agents: dict[str, str | None], errors: Errors) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, name in agents.items():
        if name is None:
            continue
        out[key] = {}
        for levels in plan.scaling_levels:
            log(f"scaling: {key} at {levels} levels, {plan.scaling_steps} steps")
            scenario = chain_scenario(levels)
            warmup = min(plan.warmup, plan.scaling_steps // 2 // 1000 * 1000)
            r = errors.guard(f"{key} {levels} levels", fresh_run, name, scenario,
                             steps=plan.scaling_steps, seed=plan.seed, warmup=warmup,
                             budget_s=plan.budget_s)
            out[key][str(levels)] = None if r is None else {
                k: r[k] for k in ("steps_per_second", "steps", "completed", "warmup")
            } | {k: r[k] for k in ("categories", "graph_nodes") if k in r}
    return out


def scaling_length(plan: Plan, agents: dict[str, str | None], errors: Errors) -> dict[str, Any]:
    levels = max(plan.levels)
    total = max(plan.lengths)
    out: dict[str, Any] = {"scenario": f"paper-{levels}", "steps": total}
    for key, name in agents.items():
        if name is None:
            continue
        log(f"run length: {key} on paper-{levels}, {total} steps")
        scenario = chain_scenario(levels)
        r = errors.guard(f"{key} run length", fresh_run, name, scenario, steps=total,
                         seed=plan.seed, budget_s=plan.length_budget_s,
                         checkpoints=plan.lengths)
        if r is None:
            out[key] = None
            continue
        out[key] = {
            str(n): {
                "rate": _round(r["rates_at"].get(n)),
                "cumulative": _round(r["cumulative_at"].get(n)),
                **r["sizes_at"].get(n, {}),
            }
            for n in plan.lengths
        } | {"completed": r["completed"], "steps_done": r["steps"]}
    return out


def artlib_section(plan: Plan, agents: dict[str, str | None], errors: Errors) -> dict[str, Any]:
    """artlib's TD_FALCON and our falcon over the same steps, fresh networks, same seed."""
    falcon = agents["falcon"]
    settings = artlib_peer.PeerSettings()
    if falcon is not None:
        settings = artlib_peer.PeerSettings.like(agent_params(falcon))
    out: dict[str, Any] = {"artlib_td_falcon": {}, "falcon_same_steps": {}, "cases": [],
                           "falcon_vs_artlib": None, "artlib_error": None,
                           "artlib": artlib_peer.describe(settings)}
    try:
        artlib_peer.load_artlib()
    except artlib_peer.ArtlibMissing as exc:
        out["artlib_error"] = str(exc)
        out["artlib_td_falcon"] = {f"paper-{c.levels}": None for c in plan.artlib}
        log(f"artlib: {exc}")
        return out
    warm = chain_scenario(6)
    log("artlib: warm-up (numba compiles its kernels on first use)")
    timed_run(artlib_peer.ArtlibTDFalcon(settings), warm, steps=20, seed=plan.seed,
              mode="normal")
    for case in plan.artlib:
        scenario = chain_scenario(case.levels)
        before = None
        if falcon is not None:  # one of our repeats before artlib, the rest after it
            before = errors.guard(f"falcon same steps paper-{case.levels} {case.mode}",
                                  fresh_run, falcon, scenario, steps=case.steps, seed=plan.seed,
                                  mode=case.mode)
        log(f"artlib TD_FALCON: paper-{case.levels} {case.mode}, {case.steps} steps "
            f"(budget {plan.artlib_budget_s:.0f} s)")
        peer = errors.guard(f"artlib paper-{case.levels} {case.mode}", timed_run,
                            artlib_peer.ArtlibTDFalcon(settings, budget_s=plan.artlib_budget_s),
                            scenario, steps=case.steps, seed=plan.seed, mode=case.mode)
        row: dict[str, Any] = {"scenario": scenario.name, "mode": case.mode,
                               "artlib": peer, "falcon": None, "ratio": None}
        if peer is not None and falcon is not None:
            n = peer["steps"]
            log(f"falcon over the same {n} steps, fresh network, x {plan.repeats}")
            ours = [before] if before is not None and before["steps"] == n else []
            ours += [errors.guard(f"falcon same steps paper-{case.levels} {case.mode}",
                                  fresh_run, falcon, scenario, steps=n, seed=plan.seed,
                                  mode=case.mode) for _ in range(plan.repeats - len(ours))]
            rates = [o["steps_per_second"] for o in ours if o and o["steps_per_second"]]
            if rates:
                mine = statistics.median(rates)
                row["falcon"] = {"steps_per_second": round(mine, 1), "steps": n,
                                 "repeats": [round(x, 1) for x in rates],
                                 **{k: ours[-1][k] for k in ("categories", "mean_pain")
                                    if ours[-1] and k in ours[-1]}}
                if peer["steps_per_second"]:
                    row["ratio"] = round(mine / peer["steps_per_second"], 1)
        out["cases"].append(row)
        headline = (case.levels, case.mode) == HEADLINE
        sps = None if peer is None else _round(peer["steps_per_second"])
        key = f"paper-{case.levels}"
        if headline or key not in out["artlib_td_falcon"]:
            out["artlib_td_falcon"][key] = sps
            out["falcon_same_steps"][key] = None if row["falcon"] is None else \
                row["falcon"]["steps_per_second"]
        if headline:
            out["falcon_vs_artlib"] = row["ratio"]
            out["headline_case"] = {"scenario": scenario.name, "mode": case.mode,
                                    "steps": None if peer is None else peer["steps"]}
    if falcon is None:
        out["artlib_error"] = None
        out["falcon_note"] = "agent falcon is not registered; no ratio"
    return out


def falcon_stress(plan: Plan, agents: dict[str, str | None], errors: Errors) -> dict[str, Any]:
    """Our falcon's steps/s as F2 grows to 5,000 nodes (paper-18, normal, STRESS_PARAMS)."""
    falcon = agents["falcon"]
    out: dict[str, Any] = {"scenario": "paper-18", "mode": "normal", "params": STRESS_PARAMS,
                           "by_step": [], "steps_per_second_at_5000": None}
    if falcon is None:
        return out
    scenario = chain_scenario(18)
    log(f"falcon stress: paper-18 normal, {STRESS_PARAMS}, until {STRESS_CATEGORIES} categories")
    r = errors.guard("falcon stress", lambda: timed_run(
        make_agent(falcon, params=agent_params(falcon, STRESS_PARAMS), rules=World(scenario).rules),
        scenario, steps=plan.stress_steps, seed=plan.seed, mode="normal",
        budget_s=plan.stress_budget_s,
        checkpoints=(*range(PROGRESS_EVERY, plan.stress_steps, PROGRESS_EVERY), plan.stress_steps),
        stop_at_categories=STRESS_CATEGORIES))
    if r is None:
        return out
    out["by_step"] = [[n, r["sizes_at"][n].get("categories"), _round(r["rates_at"].get(n))]
                      for n in sorted(r["sizes_at"])]
    out["steps"] = r["steps"]
    for _, cats, rate in out["by_step"]:
        if cats is not None and cats >= STRESS_CATEGORIES:
            out["steps_per_second_at_5000"] = rate
            break
    return out


# -- machine and report -----------------------------------------------------------------------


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


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 1)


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


# -- command line -----------------------------------------------------------------------------


def parse_args(argv: list[str] | None) -> tuple[Plan, argparse.Namespace]:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the < 10 minute plan")
    ap.add_argument("--json", type=Path, help="write the result here")
    ap.add_argument("--steps", type=_positive, help="steps of every agent run (main, scaling, "
                    "and the longest run-length run)")
    ap.add_argument("--levels", type=_levels, help="levels of the main table and the scaling "
                    "table, e.g. 6,18")
    ap.add_argument("--repeats", type=_positive, help="timed runs per measurement")
    ap.add_argument("--artlib-steps", type=_positive, help="steps of every artlib case")
    ap.add_argument("--agents", type=_agents, default=tuple(AGENT_KEYS),
                    help="which agents, e.g. world,falcon (default: " + ",".join(AGENT_KEYS) + ")")
    ap.add_argument("--deep", action="store_true", help="only the Gymnasium env and the dqn/ppo "
                    "rows (tools/bench_gym.py); --levels, --steps and --repeats apply")
    args = ap.parse_args(argv)
    plan = QUICK if args.quick else FULL
    if args.steps is not None:
        lengths = tuple(n for n in plan.lengths if n < args.steps) + (args.steps,)
        plan = replace(plan, steps=args.steps, scaling_steps=args.steps, lengths=lengths,
                       stress_steps=min(plan.stress_steps, args.steps))
    if args.levels is not None:
        plan = replace(plan, levels=args.levels, scaling_levels=args.levels,
                       artlib=tuple(replace(c, levels=min(args.levels)) for c in plan.artlib
                                    if c.levels == min(plan.levels)))
    if args.repeats is not None:
        plan = replace(plan, repeats=args.repeats)
    if args.artlib_steps is not None:
        plan = replace(plan, artlib=tuple(replace(c, steps=args.artlib_steps)
                                          for c in plan.artlib))
    return plan, args


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be at least 1")
    return value


def _agents(text: str) -> tuple[str, ...]:
    names = tuple(t.strip() for t in text.split(",") if t.strip())
    unknown = [n for n in names if n not in AGENT_KEYS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown agent(s) {', '.join(unknown) or '(none given)'}; known: "
            + ", ".join(AGENT_KEYS))
    return names


def _levels(text: str) -> tuple[int, ...]:
    values = tuple(sorted({_positive(t) for t in text.split(",") if t.strip()}))
    if not values:
        raise argparse.ArgumentTypeError("give at least one level count, e.g. 6,18")
    return values


def main(argv: list[str] | None = None) -> int:
    plan, args = parse_args(argv)
    if args.json is not None:
        try:
            check_writable(args.json, "json")
        except FieldError as exc:
            print(f"error: {exc.named('--json')}", file=sys.stderr)
            return 2
    started = time.perf_counter()
    info = machine()
    if args.deep:
        return deep_main(args, info, started, argv)
    agents = available(args.agents)
    errors = Errors()
    log(f"plan: {'quick' if args.quick else 'default'}; agents: "
        + ", ".join(f"{k}={'yes' if v else 'missing'}" for k, v in agents.items()))
    details = main_table(plan, agents, errors)
    art = artlib_section(plan, agents, errors)
    scaling = {"levels": scaling_levels(plan, agents, errors),
               "run_length": scaling_length(plan, agents, errors)}
    stress = falcon_stress(plan, agents, errors)
    info["load_average_end"] = _loadavg()
    result: dict[str, Any] = {
        key: {scen: (None if d is None else d["steps_per_second"]) for scen, d in per.items()}
        for key, per in details.items()
    }
    result |= {
        "artlib_td_falcon": art["artlib_td_falcon"],
        "falcon_same_steps": art["falcon_same_steps"],
        "falcon_vs_artlib": art["falcon_vs_artlib"],
        "artlib_error": art["artlib_error"],
        "artlib_headline_case": art.get("headline_case"),
        "artlib_cases": art["cases"],
        "artlib_settings": art["artlib"],
        "machine": info,
        "plan": {"name": "quick" if args.quick else "default",
                 "command": "python tools/bench.py " + " ".join(sys.argv[1:] if argv is None
                                                                 else argv),
                 **{k: v for k, v in plan.__dict__.items() if k != "artlib"},
                 "artlib": [c.__dict__ for c in plan.artlib]},
        "method": {
            "steps_per_second": "cogarch.runner.run loop, timed every 1,000 steps by its "
                                "progress callback; steps after `warmup`; median of repeats",
            "memory": "tracemalloc peak of traced allocations during one untimed run "
                      "(Python objects and numpy buffers; excludes the interpreter baseline)",
            "world": "the random agent: simulator plus loop",
        },
        "missing_agents": [k for k in AGENT_KEYS if AGENT_KEYS[k] not in AGENTS],
        "skipped_agents": [k for k in AGENT_KEYS if k not in args.agents],
        "details": details,
        "scaling": scaling,
        "falcon_stress": stress,
        "errors": list(errors),
        "wall_seconds": round(time.perf_counter() - started, 1),
    }
    result["targets"] = targets(result)
    if args.json is not None:
        write_json_atomic(args.json, result)
        log(f"wrote {args.json}")
    print(markdown(result))
    log(f"done in {result['wall_seconds']:.0f} s")
    return 1 if errors else 0


def deep_main(args: argparse.Namespace, info: dict[str, Any], started: float,
              argv: list[str] | None) -> int:
    """``--deep``: the env rows (random policy, 20,000 steps, median of 3) and dqn/ppo runs."""
    levels = args.levels or (6, 18)
    deep = bench_gym.measure(levels=levels, env_steps=args.steps or 20_000,
                             deep_steps=args.steps or 10_000, repeats=args.repeats or 3)
    info["load_average_end"] = _loadavg()
    result = {"deep": deep, "machine": info,
              "plan": {"name": "deep", "command": "python tools/bench.py "
                       + " ".join(sys.argv[1:] if argv is None else argv)},
              "wall_seconds": round(time.perf_counter() - started, 1)}
    if args.json is not None:
        write_json_atomic(args.json, result)
        log(f"wrote {args.json}")
    print(bench_gym.table(deep))
    log(f"done in {result['wall_seconds']:.0f} s")
    errors = [r[n].get("error") for r in deep["levels"].values() for n in ("dqn", "ppo")]
    return 1 if any(errors) else 0


if __name__ == "__main__":
    sys.exit(main())
