"""Runs of an experiment as data (:class:`~cogarch.run.spec.RunSpec`), their seeds, and the
function that executes one.

A spec carries the whole scenario as JSON-able data, so it can be shipped to another process or
a Dask worker and rebuilt there; :func:`execute` is a module-level function for the same reason.
"""

from __future__ import annotations

import numpy as np

from cogarch.run.record import Record, tagged
from cogarch.run.spec import RunSpec, scenario_hash
from cogarch.scenario.model import SEED_BITS


def derive_seeds(base_seed: int, count: int) -> list[int]:
    """``count`` run seeds spawned from ``SeedSequence(base_seed)``: independent, reproducible.

    Seed ``i`` depends only on ``base_seed`` and ``i``, so growing a sweep from 5 to 10 seeds
    keeps the first five runs (and their result files).
    """
    children = np.random.SeedSequence(base_seed).spawn(count)
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> (64 - SEED_BITS)) for c in children]


def execute(task: RunSpec) -> Record:
    """Run ``task`` and return its result record, tagged with the run's identity.

    Runs wherever it is called (a pool process, a Dask worker); writing files is the caller's job,
    so workers need no shared disk.
    """
    from cogarch.run.loop import run_spec

    return identified(task, run_spec(task).record)


def identified(task: RunSpec, record: Record) -> Record:
    """``record`` with the identity of the sweep run ``task`` in front
    (:func:`cogarch.run.record.tagged`)."""
    return tagged(record, run_id=task.run_id, scenario_hash=task.scenario_hash,
                  seed_index=task.seed_index)


__all__ = ["RunSpec", "derive_seeds", "execute", "identified", "scenario_hash"]
