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
from cogarch.run.pain import PainSummary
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


def summarise(pain: np.ndarray, *, threshold: float) -> PainSummary:
    """The summary of a whole pain series, folded as a run folds it (the same bits)."""
    values = np.asarray(pain, dtype=float)
    summary = PainSummary(planned=len(values), threshold=threshold)
    size = len(summary.buf)
    for lo in range(0, len(values), size):
        part = values[lo:lo + size]
        summary.values(len(part))[:] = part
        summary.fold(len(part))
    return summary


def score(
    *,
    scenario: Scenario,
    agent: str,
    mode: Mode,
    seed: int,
    pain: np.ndarray | PainSummary,
    learned_all_at: int | None,
    graph: nx.DiGraph | None,
    elapsed: float,
    planned_steps: int | None = None,
    stopped_by: str | None = None,
) -> Record:
    """The record of a run whose pain per step was ``pain`` (the series, or the run's online
    summary: :mod:`cogarch.run.pain`).

    A run a callback stopped early passes its ``planned_steps`` and the callback's name: the
    record keeps the planned length as ``steps`` (what was asked for), adds ``steps_run`` and
    ``stopped_by``, and scores the steps that ran.
    """
    threshold = sum(p.threshold for p in scenario.pains.values())
    summary = summarise(pain, threshold=threshold) if isinstance(pain, np.ndarray) else pain
    outcome = summary.outcome()
    ran = summary.start
    record: Record = {
        "scenario": scenario.name,
        "agent": agent,
        "mode": mode,
        "seed": seed,
        "steps": ran if planned_steps is None else planned_steps,
        "learned_all_at": learned_all_at,
        "converged_at": outcome["converged_at"],
        "tail_pain": outcome["tail_pain"],
        "mean_pain": outcome["mean_pain"],
        "threshold": threshold,
        "steps_per_second": round(ran / elapsed, 1) if elapsed > 0 else None,
        "elapsed_seconds": round(elapsed, 3),
        "pain_moving_average": outcome["pain_moving_average"],
        "graph": None
        if graph is None
        else {"nodes": graph.number_of_nodes(), "edges": graph.number_of_edges()},
        "version": __version__,
    }
    if stopped_by is not None:
        record["steps_run"] = ran
        record["stopped_by"] = stopped_by
    return record


__all__ = ["OUTCOME_KEYS", "TIMING_KEYS", "Record", "score", "summarise"]
