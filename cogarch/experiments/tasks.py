"""One run of a sweep as plain data (:class:`RunTask`), and the function that executes it.

A task carries the whole scenario as JSON-able data, so it can be shipped to another process or
a Dask worker and rebuilt there; :func:`execute` is a module-level function for the same reason.
The task id names everything the result depends on (scenario content, agent, mode, seed,
steps), so a result file found on disk belongs to exactly one task.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cogarch.scenario.model import Mode, Scenario

#: Seeds must fit the runner's range (0 to 2**63 - 1).
_SEED_BITS = 63


def scenario_hash(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON: equal hashes, equal worlds."""
    text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def derive_seeds(base_seed: int, count: int) -> list[int]:
    """``count`` run seeds spawned from ``SeedSequence(base_seed)``: independent, reproducible.

    Seed ``i`` depends only on ``base_seed`` and ``i``, so growing a sweep from 5 to 10 seeds
    keeps the first five runs (and their result files).
    """
    children = np.random.SeedSequence(base_seed).spawn(count)
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> (64 - _SEED_BITS)) for c in children]


@dataclass(frozen=True)
class RunTask:
    """Everything one run needs; ``run_id`` is unique per (scenario, agent, mode, seed, steps)."""

    scenario_name: str
    scenario_hash: str
    agent: str
    mode: Mode
    seed_index: int
    seed: int
    steps: int
    scenario: dict[str, Any] = field(repr=False, compare=False, hash=False)

    @property
    def run_id(self) -> str:
        key = f"{self.scenario_hash}|{self.agent}|{self.mode}|{self.seed}|{self.steps}"
        digest = hashlib.sha256(key.encode("utf-8")).hexdigest()[:10]
        return f"{self.scenario_name}.{self.mode}.{self.agent}.s{self.seed_index:03d}.{digest}"

    @classmethod
    def build(
        cls,
        scenario: Scenario,
        *,
        agent: str,
        mode: Mode | None,
        seed_index: int,
        seed: int,
        steps: int | None,
    ) -> RunTask:
        return cls(
            scenario_name=scenario.name,
            scenario_hash=scenario_hash(scenario),
            agent=agent,
            mode=mode if mode is not None else scenario.environment.mode,
            seed_index=seed_index,
            seed=seed,
            steps=scenario.steps if steps is None else steps,
            scenario=scenario.model_dump(mode="json"),
        )


def execute(task: RunTask) -> dict[str, Any]:
    """Run ``task`` and return its result record, tagged with the task's identity.

    Runs wherever it is called (a pool process, a Dask worker); writing files is the caller's job,
    so workers need no shared disk.
    """
    from cogarch.runner import run

    scenario = Scenario.model_validate(task.scenario)
    record = run(scenario, task.agent, mode=task.mode, steps=task.steps, seed=task.seed).record
    return {
        "run_id": task.run_id,
        "scenario_hash": task.scenario_hash,
        "seed_index": task.seed_index,
        **record,
    }
