"""The result record of one run (reference section 7): its keys and the one function that
builds it.

Every run is scored here, whether it ran its whole length or a callback stopped it early
(:mod:`cogarch.run.callbacks`), so a record means the same thing wherever it was made.
"""

from __future__ import annotations

from typing import Any

import networkx as nx
import numpy as np

from cogarch import __version__
from cogarch.metrics import converged_at, moving_average, sample_curve, tail_pain
from cogarch.scenario.model import Mode, Scenario

#: A result record: plain JSON-able data.
Record = dict[str, Any]
#: Keys of a result that depend on timing; everything else is deterministic.
TIMING_KEYS = ("steps_per_second", "elapsed_seconds")
#: A result's scalar outcome, in the order the run summary and a sweep's summary.csv list it.
OUTCOME_KEYS = (
    "seed",
    "steps",
    "learned_all_at",
    "converged_at",
    "tail_pain",
    "mean_pain",
    "threshold",
)


def score(
    *,
    scenario: Scenario,
    agent: str,
    mode: Mode,
    seed: int,
    pain: np.ndarray,
    learned_all_at: int | None,
    graph: nx.DiGraph | None,
    elapsed: float,
    planned_steps: int | None = None,
    stopped_by: str | None = None,
) -> Record:
    """The record of a run whose pain per step was ``pain``.

    A run a callback stopped early passes its ``planned_steps`` and the callback's name: the
    record keeps the planned length as ``steps`` (what was asked for), adds ``steps_run`` and
    ``stopped_by``, and scores the steps that ran.
    """
    threshold = sum(p.threshold for p in scenario.pains.values())
    avg = moving_average(pain)
    ran = len(pain)
    record: Record = {
        "scenario": scenario.name,
        "agent": agent,
        "mode": mode,
        "seed": seed,
        "steps": ran if planned_steps is None else planned_steps,
        "learned_all_at": learned_all_at,
        "converged_at": converged_at(avg, threshold),
        "tail_pain": round(tail_pain(pain), 6),
        "mean_pain": round(float(pain.mean()), 6),
        "threshold": threshold,
        "steps_per_second": round(ran / elapsed, 1) if elapsed > 0 else None,
        "elapsed_seconds": round(elapsed, 3),
        "pain_moving_average": sample_curve(avg),
        "graph": None
        if graph is None
        else {"nodes": graph.number_of_nodes(), "edges": graph.number_of_edges()},
        "version": __version__,
    }
    if stopped_by is not None:
        record["steps_run"] = ran
        record["stopped_by"] = stopped_by
    return record


__all__ = ["OUTCOME_KEYS", "TIMING_KEYS", "Record", "score"]
