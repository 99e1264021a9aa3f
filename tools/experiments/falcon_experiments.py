"""TD-FALCON beside the other agents on the paper's graded chains: the numbers in docs/td-falcon.md.

Runs every (levels, agent, seed) with the built-in scenarios, prints per-seed tail pain, the
mean over seeds, each RL agent's ratios to ML and random (mean tail pain, same seeds), and the
moving average of P_p sampled every ``--every`` steps. An agent is ``NAME`` or ``NAME@PRESET``
(the agent with parameter ``preset=PRESET``). ``--set key=value`` overrides one TD-FALCON
parameter (repeatable) and ``--encoding`` its state encoding, for the settings compared in the
doc; every falcon run also reports what its network looks like at the end (``--diagnose``).
Each run is a :class:`~cogarch.run.spec.RunSpec` executed on the library's backend (``--jobs 1``:
in this process; more: a spawned process pool, as ``cogarch sweep`` runs).

    python tools/experiments/falcon_experiments.py --levels 6 10 --seeds 5 --jobs 2
    python tools/experiments/falcon_experiments.py --levels 6 --set discount=0.5 --agents falcon
    python tools/experiments/falcon_experiments.py --levels 6 10 \
        --agents falcon falcon@cogarch-0.1 q dyna
    python tools/experiments/falcon_experiments.py --eat --seeds 10  # the tests' one-level world
"""

from __future__ import annotations

import argparse
import json
from functools import partial
from typing import Any

import numpy as np

from cogarch.agents import AGENTS
from cogarch.agents.dyna import DynaAgent
from cogarch.agents.falcon import FalconParams, TDFalconAgent
from cogarch.agents.falcon.fusion_art import complement
from cogarch.rl import readings
from cogarch.experiments.backends import make_backend
from cogarch.metrics import moving_average
from cogarch.run.record import Record
from cogarch.run.loop import run, run_spec
from cogarch.run.overrides import parse_overrides
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario
from cogarch.world import Knowledge, Observation

#: State encodings tried in the diagnosis (``--encoding``).
ENCODINGS = ("readings", "pain-weighted", "pain-only")


class EncodedFalcon(TDFalconAgent):
    """TD-FALCON with another state encoding (the diagnosis of docs/td-falcon.md).

    ``pain-weighted``: the pains repeated once per resource, so pains weigh as much as all
    availabilities together in the state match; ``pain-only``: the pains alone.
    """

    def __init__(self, params: FalconParams, encoding: str) -> None:
        super().__init__(params)
        self.encoding = encoding

    def _raw(self, obs: Observation) -> np.ndarray:
        x = readings(obs, self._k.pain_max)
        n_res = len(obs.availability)
        pains = x[n_res:]
        if self.encoding == "pain-only":
            return pains
        return np.concatenate([x[:n_res], np.tile(pains, max(1, n_res))])

    def state_size(self, knowledge: Knowledge) -> int:
        n_res, n_pain = len(knowledge.resources), len(knowledge.pains)
        if self.encoding == "pain-only":
            return 2 * n_pain
        return 2 * (n_res + n_pain * max(1, n_res))

    def encode(self, obs: Observation) -> np.ndarray:
        return complement(self._raw(obs))


def task(
    levels: int, agent: str, seed: int, overrides: dict[str, Any], steps: int | None
) -> RunSpec:
    """One run of ``agent`` (``NAME`` or ``NAME@PRESET``) on the graded chain; ``--set``
    applies to falcon only."""
    sc = chain_scenario(levels, mode="graded", steps=steps)
    name = agent.partition("@")[0]
    return RunSpec.build(
        sc, agent=agent, seed=seed, overrides=overrides if name == "falcon" else None
    )


def network_stats(agent: TDFalconAgent, n_res: int) -> dict[str, Any]:
    """What TD-FALCON's categories look like at the end of a run.

    ``per_pair``: committed nodes per action that has any; ``span_avail``/``span_pain``: mean
    width (upper minus lower end) of the nodes' state boxes on the availability and the pain
    readings; ``q_spread``: mean over actions of (max - min) of the nodes' Q (w_R[0]).
    """
    net = agent.net
    n = net.n
    if n == 0:
        return {"categories": 0}
    ws = net.ws_t[:, :n].astype(float)  # (dim, nodes)
    d = ws.shape[0] // 2
    span = (1.0 - ws[d:]) - ws[:d]  # (readings, nodes)
    if getattr(agent, "encoding", "readings") == "pain-only":
        n_res = 0
    acts = net.acts[:n]
    q = net.wr_t[0, :n].astype(float)
    groups = {int(a): q[acts == a] for a in np.unique(acts)}
    out: dict[str, Any] = {
        "categories": int(n),
        "per_pair": round(n / len(groups), 2),
        "q_spread": round(float(np.mean([g.max() - g.min() for g in groups.values()])), 3),
    }
    out["span_avail"] = round(float(span[:n_res].mean()), 3) if n_res else None
    out["span_pain"] = round(float(span[n_res:].mean()), 3)
    return out


def coverage_stats(agent: DynaAgent) -> dict[str, Any]:
    """How much of its binned state space dyna saw: states, pairs, pairs seen only once."""
    visits = agent.model.visits
    return {
        "states": len(agent.model.q),
        "pairs": len(visits),
        "pairs_once": round(sum(1 for v in visits.values() if v == 1) / max(1, len(visits)), 3),
        "steps_per_state": round(agent.steps / max(1, len(agent.model.q)), 1),
    }


def one(spec: RunSpec, *, every: int, encoding: str) -> Record:
    """Run ``spec`` (falcon with the ``--encoding`` state encoding) and its table row."""
    agent = None
    if spec.agent == "falcon" and encoding != "readings":
        params = spec.params()
        assert isinstance(params, FalconParams)
        agent = EncodedFalcon(params, encoding)
    res = run_spec(spec, agent=agent, keep_pain=True)
    assert res.pain is not None
    avg = moving_average(res.pain)
    n_res = len(res.world.rules.resources)
    extra = network_stats(res.agent, n_res) if isinstance(res.agent, TDFalconAgent) else {}
    if isinstance(res.agent, DynaAgent):
        extra = coverage_stats(res.agent)
    return {
        "agent": spec.label,
        "seed": spec.seed,
        "tail_pain": res.record["tail_pain"],
        "steps_per_second": res.record["steps_per_second"],
        "curve": [round(float(avg[t - 1]), 4) for t in range(every, len(avg) + 1, every)],
        **extra,
    }


def eat_when_hungry() -> Scenario:
    """One level (as in tests/test_falcon_agent.py): Eat@Food relieves hunger; 3 idle pairs."""
    return Scenario.model_validate(
        {
            "format": 1,
            "name": "eat-when-hungry",
            "steps": 3000,
            "sensors": ["Food", "Stone"],
            "motors": ["Eat", "Throw"],
            "pains": {"hunger": {"rate": 0.05, "threshold": 0.2}},
            "rules": [{"sensor": "Food", "motor": "Eat", "relieves": "hunger"}],
        }
    )


def eat_report(seeds: int, overrides: dict[str, Any]) -> None:
    sc = eat_when_hungry()
    for label, agent in (
        ("falcon", "falcon"),
        ("q", "q"),
        ("dyna", "dyna"),
        ("random", "random"),
        ("oracle", "oracle"),
    ):
        mine = overrides if agent == "falcon" else None
        tails = [
            run(sc, agent, seed=seed, overrides=mine).record["tail_pain"]
            for seed in range(1, seeds + 1)
        ]
        print(
            f"  {label:7s} " + " ".join(f"{t:.4f}" for t in tails) + f"  mean {np.mean(tails):.4f}"
        )


def parse_set(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` overrides of TD-FALCON's parameters (the commands' ``--set`` parser)."""
    out = parse_overrides(items, ["falcon"])["falcon"]
    FalconParams(**out)  # fail early on a bad key or value
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[6, 10])
    ap.add_argument("--agents", nargs="+", default=["falcon", "ml", "q", "random", "oracle"])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    ap.add_argument("--steps", type=int, default=None, help="default: the scenario's")
    ap.add_argument("--every", type=int, default=2000, help="curve sampling step")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", help="also write all rows to this file")
    ap.add_argument("--eat", action="store_true", help="only the one-level eat-when-hungry world")
    ap.add_argument("--encoding", choices=ENCODINGS, default="readings",
                    help="falcon's state encoding (diagnosis)")
    args = ap.parse_args()
    overrides = parse_set(args.set)
    if args.eat:
        print(f"eat-when-hungry, 3000 steps, tail pain, seeds 1-{args.seeds} {overrides or ''}")
        eat_report(args.seeds, overrides)
        return
    agents = [a for a in args.agents if a.partition("@")[0] in AGENTS]
    skipped = sorted(set(args.agents) - set(agents))
    if skipped:
        print(f"not registered, skipped: {', '.join(skipped)}")
    tasks = [
        (lv, task(lv, a, s, overrides, args.steps))
        for lv in args.levels
        for a in agents
        for s in range(1, args.seeds + 1)
    ]
    done: dict[str, Record] = {}
    with make_backend("local", workers=max(1, args.jobs)) as backend:
        fn = partial(one, every=args.every, encoding=args.encoding)
        for spec, row in backend.map_unordered((t for _, t in tasks), fn):
            done[spec.run_id] = row
    rows = [{"levels": lv, **done[t.run_id]} for lv, t in tasks]
    if overrides or args.encoding != "readings":
        print(f"falcon overrides: {overrides}, encoding {args.encoding}")
    for lv in args.levels:
        mine = [r for r in rows if r["levels"] == lv]
        tails_of = {a: [r["tail_pain"] for r in mine if r["agent"] == a] for a in agents}
        mean = {a: float(np.mean(t)) for a, t in tails_of.items()}
        print(f"\npaper-{lv} graded, seeds 1-{args.seeds}: tail pain per seed, mean, steps/s")
        for a in agents:
            rs = [r for r in mine if r["agent"] == a]
            tails = " ".join(f"{r['tail_pain']:.4f}" for r in rs)
            sps = np.mean([r["steps_per_second"] for r in rs])
            print(f"  {a:18s} {tails}  mean {mean[a]:.4f}  {sps:,.0f}/s")
            keys: tuple[str, ...] = ()
            if "categories" in rs[0]:
                keys = ("categories", "per_pair", "span_avail", "span_pain", "q_spread")
            elif "pairs" in rs[0]:
                keys = ("states", "pairs", "pairs_once", "steps_per_state")
            if keys:
                for key in keys:
                    vals = " ".join(str(r.get(key)) for r in rs)
                    print(f"  {'':18s} {key}: {vals}")
        for a in agents:
            ratios = [f"{a}/{o} = {mean[a] / mean[o]:.2f}" for o in ("ml", "random", "oracle")
                      if o in mean and o != a and mean[o] > 0]
            if a.partition("@")[0] in ("falcon", "q", "dyna") and ratios:
                print("  " + ", ".join(ratios))
        print(f"  moving average of P_p (W=200), mean over seeds, every {args.every} steps:")
        for a in agents:
            curve = np.mean([r["curve"] for r in mine if r["agent"] == a], axis=0)
            print(f"  {a:18s} " + " ".join(f"{v:.3f}" for v in curve))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f)


if __name__ == "__main__":
    main()
