"""Per-run result files of a sweep: the check resume trusts (their schema and seal are the
record's own, :mod:`cogarch.run.record`).

A run file is trusted (its run is not redone) only when all of these hold:

- it is one JSON object that validates against :class:`~cogarch.run.record.RunRecord` (strict
  types, finite numbers, counts within the run's length) with a ``checksum``;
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

from typing import Any

from pydantic import ValidationError

from cogarch import __version__
from cogarch.run.record import RunRecord, digest
from cogarch.run.spec import RunSpec
from cogarch.text import shown

#: Largest run file read back (a 100,000,000-step run's curve is about 25 MB).
MAX_RUN_FILE_BYTES = 64 * 2**20
#: The keys of :class:`~cogarch.run.record.RunRecord` every sweep record holds.
SWEEP_KEYS = ("run_id", "scenario_hash", "seed_index", "checksum")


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
    # a sweep's record has the keys a single run's leaves out: its identity and its seal
    missing = [k for k in SWEEP_KEYS if data.get(k) is None]
    if missing:
        return f"{missing[0]}: Field required"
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
    if rec.checksum != digest(data):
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


__all__ = ["MAX_RUN_FILE_BYTES", "check_record"]
