"""Speed and memory of every agent, and artlib's TD_FALCON on the same world, in one run.

    python tools/bench/bench.py --quick --json bench.json   # < 10 minutes on 2 cores
    python tools/bench/bench.py --json docs/measurements/bench-DATE.json  # the default plan
    python tools/bench/bench.py --quick --steps 2000 --levels 6 --repeats 1 --artlib-steps 3
    python tools/bench/bench.py --deep --json bench-deep.json  # the Gymnasium env and dqn/ppo
    python tools/bench/bench.py --scale --json scale.json      # every agent by world size

The default plan takes under 30 minutes on 2 cores; ``--scale`` takes the flags of
``tools/bench/bench_scale.py --help``.

The code is in four sibling modules: bench_measure.py (plan, timed run, agent size),
bench_sections.py (the measured sections), bench_tables.py (machine, targets, tables) and this
command line; bench_gym.py (``--deep``) and bench_scale.py (``--scale``) are their own parts.

What is measured (docs/performance.md explains each choice):

- steps/s of the agent loop of ``cogarch.run.loop.run`` (act, world step, learn, pain record, and
  for graph agents the learned-all check), timed with the runner's progress callback every 1,000
  steps; the first ``warmup`` steps of each run are excluded, and the figure is the median over
  ``repeats`` runs of the same seed (the same work each time), taken round-robin over all agents
  so that load from other processes falls on every agent alike. Before its timed runs each agent
  does a short untimed run and the memory run: peak of the ``tracemalloc``-traced allocations
  (Python objects and numpy buffers, not the interpreter baseline) during one whole run.
- ``world`` is the ``random`` agent: the cost of the simulator and the loop alone.
- artlib: ``tools/bench/artlib_peer.py`` drives artlib 0.1.12's ``TD_FALCON`` through the same
  runner on the same scenario and seed, over a few hundred steps from a fresh network; our
  ``falcon`` runs the same number of steps from a fresh network (one repeat before the peer, the
  rest after), and the ratio is steps/s over steps/s. Absent artlib, its keys are null and
  ``artlib_error`` says why.
- scaling: every agent at 6, 10, 14 and 18 levels, and one long paper-18 run per agent with the
  rate at 10^3, 10^4 and 10^5 steps.
- stress: our falcon with parameters that grow F2 by about a node per step (``STRESS_PARAMS``),
  steps/s per 1,000 steps until 5,000 categories.

Agents not registered in ``cogarch.agents.AGENTS`` get null values and a note. Exit status: 0,
1 when a measurement raised (the JSON still says which), 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from cogarch.agents import AGENTS
from cogarch.errors import FieldError
from cogarch.files.paths import check_writable
from cogarch.files.atomic import write_json_atomic

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_gym  # noqa: E402  (the env and deep-agent rows, ``--deep``)
import bench_scale  # noqa: E402  (every agent by world size, ``--scale``)
from bench_measure import (  # noqa: E402,F401  (re-exported: the plans and agent keys)
    AGENT_KEYS,
    FULL,
    QUICK,
    TARGETS,
    Errors,
    Plan,
    available,
    log,
)
from bench_tables import _loadavg, machine, markdown, targets  # noqa: E402
from bench_sections import (  # noqa: E402
    artlib_section,
    falcon_stress,
    main_table,
    scaling_length,
    scaling_levels,
)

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
                    "rows (tools/bench/bench_gym.py); --levels, --steps and --repeats apply")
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
    given = sys.argv[1:] if argv is None else argv
    if given[:1] == ["--scale"]:  # the scale benchmark takes its own flags
        return bench_scale.main(given[1:])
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
                 "command": "python tools/bench/bench.py " + " ".join(sys.argv[1:] if argv is None
                                                                 else argv),
                 **{k: v for k, v in plan.__dict__.items() if k != "artlib"},
                 "artlib": [c.__dict__ for c in plan.artlib]},
        "method": {
            "steps_per_second": "cogarch.run.loop.run loop, timed every 1,000 steps by its "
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
              "plan": {"name": "deep", "command": "python tools/bench/bench.py "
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
