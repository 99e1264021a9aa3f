"""The sections of tools/bench/bench.py: the main table, scaling by levels and by run length, our
TD-FALCON against artlib's, and the falcon stress run. Each returns its part of the JSON and
notes errors instead of raising, so one broken agent does not lose the other measurements.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path
from typing import Any

from cogarch.agents import agent_params, make_agent
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World

sys.path.insert(0, str(Path(__file__).resolve().parent))
import artlib_peer  # noqa: E402  (a sibling tool module, not part of the cogarch package)
from bench_measure import (  # noqa: E402
    HEADLINE,
    PROGRESS_EVERY,
    STRESS_CATEGORIES,
    STRESS_PARAMS,
    Errors,
    Plan,
    _round,
    fresh_run,
    log,
    summarize,
    timed_run,
)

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
