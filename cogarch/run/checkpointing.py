"""The checkpoint callback: saves a run's whole state every N steps, so a killed run continues
exactly (the file format is :mod:`cogarch.run.checkpoint`).

Objects the run rebuilds from its spec (scenario, rule table, ...) are pickled by name only
(``shared``), so a checkpoint holds what the run changed, not what it was given.
"""

from __future__ import annotations

import io
import pickle
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from cogarch.run.callbacks import Callback, RunState
from cogarch.run.checkpoint import (
    Checkpoint,
    CheckpointError,
    read_checkpoint,
    run_binding,
    write_checkpoint,
)
from cogarch.run.pain import PainSummary
from cogarch.run.spec import RunSpec
from cogarch.world import sealed_rules


class TraceMark(Protocol):
    """A trace sink that can say how far it got (for a checkpoint to continue it from there)."""

    def mark(self) -> dict[str, int]: ...


@dataclass
class Checkpoints(Callback):
    """Saves the run's whole state to ``path`` at step 0 and every ``every`` steps; with
    ``resume``, the run continues from that checkpoint instead of starting.

    ``binding`` (:func:`cogarch.run.checkpoint.run_binding`) ties each file to this run; ``trace``,
    when the run writes a trace file, records its length in each checkpoint; ``resume`` is the
    checkpoint to continue from (read and verified by
    :func:`cogarch.run.checkpoint.read_checkpoint`).
    """

    path: Path
    every: int
    binding: dict[str, Any]
    resume: Checkpoint | None = None
    trace: TraceMark | None = None
    _last: int = field(default=0, init=False, repr=False)  # the step of the last on_step
    name = "checkpoint"
    stops = False

    @classmethod
    def at(
        cls,
        path: Path,
        spec: RunSpec,
        *,
        every: int,
        resume: Path | None = None,
        extra: Mapping[str, Any] | None = None,
    ) -> Checkpoints:
        """Checkpoints of ``spec``'s run to ``path``; continuing from ``resume`` if given
        (verified against the run: another run's or a damaged file is a CheckpointError)."""
        binding = run_binding(spec, dict(extra or {}))
        found = None if resume is None else read_checkpoint(resume, binding=binding)
        return cls(path=Path(path), every=every, binding=binding, resume=found)

    def restore(self, shared: Mapping[str, object]) -> tuple[Any, ...]:
        """The state saved in ``resume``: (world, agent, tracker, observation, pain summary,
        step)."""
        assert self.resume is not None
        try:
            state = _Unpickler(io.BytesIO(self.resume.state), shared).load()
        except Exception as exc:  # signed by us, yet unreadable: say so, never a traceback
            raise CheckpointError(f"{self.path}: cannot restore the run's state: {exc}") from None
        if not isinstance(state, tuple) or len(state) != 6:
            raise CheckpointError(
                f"{self.path}: cannot restore the run's state: unexpected contents"
            )
        if not isinstance(state[4], PainSummary):  # a pain series: an older cogarch's file
            raise CheckpointError(
                f"{self.path}: cannot restore the run's state: written by an older cogarch "
                "(it keeps the pain series, not its summary); start the run again"
            )
        return state

    def on_start(self, run: RunState) -> None:
        self._last = run.t
        if self.resume is None:
            self._save(run, elapsed=0.0)

    def on_step(self, run: RunState) -> None:
        # Once per ``every`` steps: at the first step on or past each multiple (a world whose
        # actions take several steps may pass over the multiple itself).
        if run.t // self.every > self._last // self.every and run.t < run.steps:
            self._save(run, elapsed=run.elapsed())
        self._last = run.t

    def _save(self, run: RunState, *, elapsed: float) -> None:
        t = run.t
        state = (run.world, run.agent, run.tracker, run.obs, run.pain.state_at(t), t)
        try:
            data = _dump_state(state, run.shared)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            raise CheckpointError(
                f"agent {run.spec.label!r} cannot be checkpointed: its state cannot be saved "
                f"({exc})"
            ) from None
        header = {
            "step": t,
            "run": self.binding,
            "elapsed": elapsed,
            "trace": None if self.trace is None else self.trace.mark(),
        }
        write_checkpoint(self.path, header=header, state=data)


class _Pickler(pickle.Pickler):
    """Pickles the run's state; objects rebuilt from the spec are saved by name only."""

    def __init__(self, fh: io.BytesIO, shared: Mapping[str, object]) -> None:
        super().__init__(fh, protocol=pickle.HIGHEST_PROTOCOL)
        self._ids = {id(o): name for name, o in shared.items() if o is not None}

    def persistent_id(self, obj: object) -> str | None:
        return self._ids.get(id(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, fh: io.BytesIO, shared: Mapping[str, object]) -> None:
        super().__init__(fh)
        self._shared = shared

    def persistent_load(self, pid: object) -> object:
        if not isinstance(pid, str) or self._shared.get(pid) is None:
            raise pickle.UnpicklingError(f"unknown shared object {pid!r}")
        return self._shared[pid]


def _dump_state(state: tuple[Any, ...], shared: Mapping[str, object]) -> bytes:
    """The run's state as bytes; the seal is lifted (the runner pickles, not the agent)."""
    fh = io.BytesIO()
    with sealed_rules(False):
        _Pickler(fh, shared).dump(state)
    return fh.getvalue()
