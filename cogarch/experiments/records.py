"""Per-run result files of a sweep: their schema, their seal, and the check resume trusts.

A run file is trusted (its run is not redone) only when all of these hold:

- it is one JSON object that validates against :class:`RunRecord` (strict types, finite
  numbers, counts within the run's length);
- it names the task that made it: ``run_id``, ``scenario_hash``, scenario, agent, mode, seed,
  seed index and steps all equal the planned task's, and ``version`` is this cogarch's;
- its pains are possible: ``tail_pain``, ``mean_pain`` and every curve point are at most the
  scenario's pain cap (the sum of its primitive pains' ``max``);
- its curve is whole: ``pain_moving_average`` has points at increasing steps, the last at
  the run's last step (a run stopped early, with ``steps_run``, keeps none);
- its ``checksum`` is the SHA-256 of the rest of the record but the timing fields.

What the checksum guards against, exactly: damage (a truncated or partly overwritten file, a
flipped byte, a copy cut short) and an edit that leaves the checksum as it was (a value changed
by hand in an editor). It is not a signature: it uses no key, so whoever can write the sweep
folder can change a value and recompute it, and that record is trusted. Trust a sweep folder as
far as you trust everyone who can write to it (rerun with ``--out`` elsewhere, or delete its
``runs/``, to recompute everything). Unkeyed on purpose: the same run gives the same record on
any machine and for any user, so a sweep folder can be moved, shared and resumed elsewhere.

Anything else is redone, with a note saying why (:func:`check_record` returns the reason).
"""

from __future__ import annotations

import hashlib
import json
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cogarch import __version__
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Mode
from cogarch.run.record import TIMING_KEYS
from cogarch.text import shown

#: Largest run file read back (a 100,000,000-step run's curve is about 25 MB).
MAX_RUN_FILE_BYTES = 64 * 2**20

_Count = Annotated[int, Field(ge=0)]
_Amount = Annotated[float, Field(ge=0.0)]


class GraphSize(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    nodes: _Count
    edges: _Count


class RunRecord(BaseModel):
    """The result record of one run as the sweep writes it (other keys are kept, and sealed)."""

    model_config = ConfigDict(extra="allow", strict=True, allow_inf_nan=False)

    run_id: str
    scenario_hash: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
    seed_index: _Count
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
    pain_moving_average: list[Annotated[list[_Amount], Field(min_length=2, max_length=2)]]
    graph: GraphSize | None
    version: str
    checksum: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]


def _digest(record: dict[str, Any]) -> str:
    body = {k: v for k, v in record.items() if k != "checksum" and k not in TIMING_KEYS}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def seal(record: dict[str, Any]) -> dict[str, Any]:
    """``record`` with its ``checksum`` (SHA-256 of all but the timing) as the last key."""
    body = {k: v for k, v in record.items() if k != "checksum"}
    return {**body, "checksum": _digest(body)}


#: Slack above the pain cap for the records' rounding (6 decimals) and float sums.
_ROUNDING = 1e-6


def _pain_cap(task: RunSpec) -> float | None:
    """The most primitive pain P_p can be in ``task``'s world (the sum of its pains' caps)."""
    pains = task.scenario.get("pains") if isinstance(task.scenario, dict) else None
    if not isinstance(pains, dict) or not pains:
        return None
    try:
        return float(sum(float(p["max"]) for p in pains.values()))
    except (KeyError, TypeError, ValueError):
        return None


def check_record(data: Any, task: RunSpec) -> str | None:
    """None when ``data`` is a trustworthy result of ``task``; else why it is not."""
    if not isinstance(data, dict):
        return f"not a JSON object (a {type(data).__name__})"
    try:
        rec = RunRecord.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "the record"
        more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        return f"{where}: {err['msg']}{more}"
    expected = {
        "run_id": task.run_id,
        "scenario_hash": task.scenario_hash,
        "scenario": task.scenario_name,
        "agent": task.label,  # NAME or NAME@PRESET, as the runner records it
        "mode": task.mode,
        "seed": task.seed,
        "seed_index": task.seed_index,
        "steps": task.steps,
        "version": __version__,
    }
    for key, want in expected.items():
        got = getattr(rec, key)
        if got != want:
            return f"{key} is {shown(got)}, the planned run's is {shown(want)}"
    for key in ("learned_all_at", "converged_at"):
        value = getattr(rec, key)
        if value is not None and value > rec.steps:
            return f"{key} {value} is beyond the run's {rec.steps} steps"
    curve = rec.pain_moving_average
    stopped_early = "steps_run" in data  # the surface's runs stop once learned, keep no curve
    if not stopped_early and (not curve or curve[-1][0] != rec.steps):
        return f"pain_moving_average does not end at the run's last step ({rec.steps})"
    if any(b[0] <= a[0] for a, b in zip(curve, curve[1:], strict=False)):
        return "pain_moving_average's steps are not increasing"
    if rec.checksum != _digest(data):
        return "checksum does not match its content (edited or damaged)"
    cap = _pain_cap(task)
    if cap is not None:
        over = next(
            (f"{key} {v}" for key, v in (("tail_pain", rec.tail_pain), ("mean_pain", rec.mean_pain))
             if v > cap + _ROUNDING),
            None,
        ) or next((f"pain_moving_average at step {s:g} is {v}"
                   for s, v in rec.pain_moving_average if v > cap + _ROUNDING), None)
        if over is not None:
            return (f"{over} is above the pain cap of the run's scenario ({cap:g}, the sum of "
                    "its primitive pains' max): no run can have it")
    return None


__all__ = ["MAX_RUN_FILE_BYTES", "RunRecord", "check_record", "seal"]
