"""The result record of one run (reference section 7): its one model and the functions that
build it.

:class:`RunRecord` owns every key a record can hold, in the order a result file lists them:
the identity a sweep puts in front (``run_id``, ``scenario_hash``, ``seed_index``), what
:func:`score` measures, what a run stopped early adds (``steps_run``, ``stopped_by``), the
parameters it ran with (``overrides``, ``params``) and the ``checksum`` a sweep seals it with
(:func:`seal`). Keys a later stage adds to its own records (the Fig. 2 surface's cell) are
kept after these, and sealed with them.

Every run is scored here, whether it ran its whole length or a callback stopped it early
(:mod:`cogarch.run.callbacks`), so a record means the same thing wherever it was made. A
record travels as plain JSON data (:data:`Record`, the model's dump); :class:`RunRecord` is
how it is built and how a record read back is checked.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Annotated, Any

import networkx as nx
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cogarch import __version__
from cogarch.run.pain import PainSummary
from cogarch.scenario.model import Mode, Scenario

#: A result record as JSON data: :meth:`RunRecord.data`, key for key.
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

_Count = Annotated[int, Field(ge=0)]
_Amount = Annotated[float, Field(ge=0.0)]
_Digest = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
#: A curve point ``[step, value]``: the step stays an integer, the value a float.
_Point = Annotated[list[_Count | _Amount], Field(min_length=2, max_length=2)]


class GraphSize(BaseModel):
    """The size of the concept graph a run ended with."""

    model_config = ConfigDict(extra="forbid", strict=True)

    nodes: _Count
    edges: _Count


class RunRecord(BaseModel):
    """Every key of a run's result record, in file order; a key left ``None`` that is marked
    optional (:data:`OPTIONAL_KEYS`) is not written at all."""

    model_config = ConfigDict(extra="allow", strict=True, allow_inf_nan=False)

    # a sweep's identity of the run (experiments): in front
    run_id: str | None = None
    scenario_hash: _Digest | None = None
    seed_index: _Count | None = None
    # what was run and what it scored (score)
    scenario: str
    agent: str
    mode: Mode
    seed: _Count
    steps: Annotated[int, Field(gt=0)]
    learned_all_at: _Count | None
    converged_at: _Count | None
    tail_pain: _Amount
    mean_pain: _Amount
    threshold: _Amount
    steps_per_second: _Amount | None
    elapsed_seconds: _Amount
    pain_moving_average: list[_Point]
    graph: GraphSize | None
    version: str
    # a run a callback stopped early
    steps_run: _Count | None = None
    stopped_by: str | None = None
    # what a world other than the YAML one measures of the run (Crafter: achievements, score)
    world: dict[str, Any] | None = None
    # the parameters it ran with: the --set values, and every parameter as resolved (None for
    # an agent the caller built, whose parameters are its own)
    overrides: dict[str, Any] | None = None
    params: dict[str, Any] | None = None
    # a sweep's seal (the SHA-256 of all but the timing), last
    checksum: _Digest | None = None

    def data(self) -> Record:
        """The record as JSON data, in file order, without the optional keys left unset."""
        out = self.model_dump(mode="json")
        return {k: v for k, v in out.items() if not (k in OPTIONAL_KEYS and v is None)}


#: Keys written only when set (a record has ``params: null`` but never ``checksum: null``).
OPTIONAL_KEYS = frozenset(
    {"run_id", "scenario_hash", "seed_index", "steps_run", "stopped_by", "world", "overrides",
     "checksum"}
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
    overrides: Mapping[str, Any] | None = None,
    params: Mapping[str, Any] | None = None,
    world: Mapping[str, Any] | None = None,
) -> Record:
    """The record of a run whose pain per step was ``pain`` (the series, or the run's online
    summary: :mod:`cogarch.run.pain`).

    A run a callback stopped early passes its ``planned_steps`` and the callback's name: the
    record keeps the planned length as ``steps`` (what was asked for), adds ``steps_run`` and
    ``stopped_by``, and scores the steps that ran. ``overrides`` (the ``--set`` values, kept
    only when there are some) and ``params`` (every parameter as resolved) say what ran;
    ``world`` is what the world itself measured (:meth:`World.summary`), if anything.
    """
    threshold = sum(p.threshold for p in scenario.pains.values())
    summary = summarise(pain, threshold=threshold) if isinstance(pain, np.ndarray) else pain
    outcome = summary.outcome()
    ran = summary.start
    record = RunRecord.model_validate(
        {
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
            "steps_run": None if stopped_by is None else ran,
            "stopped_by": stopped_by,
            "world": None if world is None else dict(world),
            "overrides": dict(overrides) if overrides else None,
            "params": None if params is None else dict(params),
        },
        strict=False,
    )
    return record.data()


def tagged(record: Record, *, run_id: str, scenario_hash: str, seed_index: int) -> Record:
    """``record`` with the identity of the sweep run it belongs to in front."""
    return {"run_id": run_id, "scenario_hash": scenario_hash, "seed_index": seed_index,
            **record}


def digest(record: Mapping[str, Any]) -> str:
    """SHA-256 of ``record`` but its checksum and timing, keys sorted: the same run gives the
    same digest on any machine."""
    body = {k: v for k, v in record.items() if k != "checksum" and k not in TIMING_KEYS}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def seal(record: Mapping[str, Any]) -> Record:
    """``record`` with its ``checksum`` (:func:`digest`) as the last key."""
    body = {k: v for k, v in record.items() if k != "checksum"}
    return {**body, "checksum": digest(body)}


def untimed(record: Mapping[str, Any]) -> Record:
    """``record`` without its timing keys: what a trace file ends with, so that the same run
    writes the same trace bytes."""
    return {k: v for k, v in record.items() if k not in TIMING_KEYS}


def check_untimed(data: Any) -> RunRecord:
    """``data`` (an :func:`untimed` record read back) checked as a :class:`RunRecord`; a
    ``ValueError`` (pydantic's ``ValidationError`` is one) says what is wrong."""
    if not isinstance(data, dict):
        raise ValueError(f"expected a JSON object, not {type(data).__name__}")
    timed = [k for k in TIMING_KEYS if k in data]
    if timed:
        raise ValueError(f"{timed[0]}: a trace's record holds no timing")
    return RunRecord.model_validate({**data, "steps_per_second": None, "elapsed_seconds": 0.0})


__all__ = [
    "OPTIONAL_KEYS",
    "OUTCOME_KEYS",
    "TIMING_KEYS",
    "GraphSize",
    "Record",
    "RunRecord",
    "check_untimed",
    "digest",
    "score",
    "seal",
    "summarise",
    "tagged",
    "untimed",
]
