"""Trace files: the events of a run as JSON lines, written atomically, read back checked.

Line 1 is a header ``{"format": "cogarch-trace", "version": 1, "scenario", "agent", "mode",
"seed", "steps"}``; every further line is one :class:`~cogarch.events.StepEvent` as
``StepEvent.to_dict()``. The file appears only when the run finished: events go to a temporary
file in the same folder, renamed into place by :meth:`TraceWriter.commit`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError
from pydantic_core import from_json

from cogarch.errors import CogarchError
from cogarch.events import ENVELOPE, StepEvent
from cogarch.scenario.model import MAX_STEPS, SEED_BOUND
from cogarch.files import (
    MAX_JSON_INT,
    PendingFile,
    dumps_strict,
    loads_json,
    output_error,
    read_utf8,
)
from cogarch.text import escape_controls, shown

TRACE_FORMAT = "cogarch-trace"
TRACE_VERSION = 1


class TraceFileError(CogarchError):
    """A trace file that cannot be read (not JSON lines, wrong header, bad event)."""


@dataclass(frozen=True)
class Trace:
    header: dict[str, Any]
    events: tuple[StepEvent, ...]


class TraceWriter:
    """An event sink that writes JSON lines; use as a context manager around the run.

    Leaving the block normally renames the file into place; an exception removes it.
    """

    def __init__(self, path: Path, header: dict[str, Any]) -> None:
        self.path = Path(path)
        self.header = {"format": TRACE_FORMAT, "version": TRACE_VERSION, **header}
        self._fh: IO[str] | None = None
        self._pending: PendingFile | None = None
        self.count = 0

    def __enter__(self) -> TraceWriter:
        self._pending = PendingFile(self.path)
        try:
            self._fh = self._pending.tmp.open("w", encoding="utf-8")
        except OSError as exc:
            self.discard()
            raise output_error(self.path, exc) from None
        self._write(dumps_strict(self.header, where=self.path))
        return self

    def __call__(self, event: StepEvent) -> None:
        assert self._fh is not None, "TraceWriter used outside its with-block"
        self._write(dumps_strict(event.to_dict(), where=self.path, separators=(",", ":")))
        self.count += 1

    def _write(self, line: str) -> None:
        assert self._fh is not None
        try:
            self._fh.write(line + "\n")
        except OSError as exc:
            self.discard()
            raise output_error(self.path, exc) from None

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()

    def commit(self) -> None:
        """Move the finished file into place."""
        self._close(keep=True)

    def discard(self) -> None:
        """Remove the unfinished file."""
        self._close(keep=False)

    def _close(self, *, keep: bool) -> None:
        fh, self._fh = self._fh, None
        pending, self._pending = self._pending, None
        try:
            if fh is not None:
                fh.close()  # flushes: a full disk may only show here
        except OSError as exc:
            if pending is not None:
                pending.discard()
            if keep:
                raise output_error(self.path, exc) from None
            return
        except BaseException:  # a signal while flushing: never leave the temporary behind
            if pending is not None:
                pending.discard()
            raise
        if pending is not None:
            pending.commit() if keep else pending.discard()


#: Largest trace file read (about 1.5 million paper-6 ML steps); see docs/trace-and-graphs.md.
MAX_TRACE_BYTES = 1024 * 2**20
_EVENTS = TypeAdapter(StepEvent)


class _Header(BaseModel):
    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="allow")

    format: Literal["cogarch-trace"]
    version: int
    scenario: str = Field(default="?", max_length=200)
    agent: str = Field(default="?", max_length=200)
    mode: str = Field(default="?", max_length=20)
    seed: int | str = Field(default="?", ge=0, lt=SEED_BOUND)
    steps: int | None = Field(default=None, ge=0, le=MAX_STEPS)


def read_trace(path: Path | str) -> Trace:
    """Read and check a trace file; TraceFileError names the file and line of any problem.

    Every line is checked strictly (types, finite numbers, no unknown fields, no control
    characters in text), so a damaged or hand-made file gives one message, never a traceback.
    """
    path = Path(path)
    text = read_utf8(path, TraceFileError, max_bytes=MAX_TRACE_BYTES)
    lines = text.splitlines()
    if not lines:
        raise TraceFileError(f"{path}: empty file (expected a cogarch trace header)")
    header = _json_line(path, 1, lines[0])
    if not isinstance(header, dict) or header.get("format") != TRACE_FORMAT:
        raise TraceFileError(f"{path}:1: not a cogarch trace (no {TRACE_FORMAT!r} header)")
    if header.get("version") != TRACE_VERSION or isinstance(header.get("version"), bool):
        raise TraceFileError(
            f"{path}:1: trace version {shown(header.get('version'))} is not supported "
            f"(this cogarch reads version {TRACE_VERSION})"
        )
    try:
        _Header.model_validate(header)
    except ValidationError as exc:
        raise TraceFileError(f"{path}:1: bad trace header: {_first(exc)}") from None
    bad = _control_text(header)
    if bad is not None:
        raise TraceFileError(f"{path}:1: bad trace header: {bad}")
    events = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        try:
            event = _EVENTS.validate_json(line)
        except ValidationError as exc:
            if exc.errors()[0]["type"] == "dataclass_type":
                raise TraceFileError(
                    f"{path}:{n}: expected a JSON object (one step event)"
                ) from None
            raise TraceFileError(f"{path}:{n}: not a step event: {_first(exc)}") from None
        why = _event_problem(event) or _missing_envelope(line)
        if why is not None:
            raise TraceFileError(f"{path}:{n}: not a step event: {why}")
        events.append(event)
    return Trace(header, tuple(events))


def _missing_envelope(line: str) -> str | None:
    """A stored event must carry its whole envelope; the defaults are for agents, not files."""
    data = from_json(line)
    missing = [k for k in ENVELOPE if k not in data]
    return f"missing field(s) {', '.join(missing)}" if missing else None


def _first(exc: ValidationError) -> str:
    """The first error of ``exc`` as ``field: reason`` (JSON syntax errors keep their column)."""
    err = exc.errors(include_url=False)[0]
    where = ".".join(str(p) for p in err["loc"])
    msg = str(err["msg"]).replace("recursion limit exceeded", "nested too deeply")
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {msg}{more}" if where else f"{msg}{more}"


def _event_problem(event: StepEvent) -> str | None:
    """What the types cannot say: counts within range, text free of control characters."""
    if not 0 <= event.step <= MAX_STEPS:
        return f"step: must be 0 to {MAX_STEPS:,}"
    if event.categories is not None and not 0 <= event.categories <= MAX_STEPS:
        return f"categories: must be 0 to {MAX_STEPS:,}"
    return _control_text(event.to_dict())


def _control_text(data: Any) -> str | None:
    """A message when any string in ``data`` holds a control character (terminal safety)."""
    stack = [data]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            stack.extend(v.keys())
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)
        elif isinstance(v, str) and escape_controls(v) != v:
            return f"text {shown(v)} holds control characters"
        elif isinstance(v, int) and not isinstance(v, bool) and abs(v) > MAX_JSON_INT:
            return f"an integer is too large (at most {MAX_JSON_INT} in magnitude)"
    return None


def _json_line(path: Path, n: int, line: str) -> Any:
    return loads_json(line, source=f"{path}:{n}" if n > 1 else str(path), error=TraceFileError)
