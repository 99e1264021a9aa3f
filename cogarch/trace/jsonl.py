"""Trace files: the events of a run as JSON lines, written atomically, read back checked.

Line 1 is a header ``{"format": "cogarch-trace", "version": 1, "scenario", "agent", "mode",
"seed", "steps"}``; every further line is one :class:`~cogarch.events.StepEvent` as
``StepEvent.to_dict()``. The file appears only when the run finished: events go to a temporary
file in the same folder, renamed into place by :meth:`TraceWriter.commit`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from cogarch.errors import CogarchError
from cogarch.events import StepEvent
from cogarch.files import PendingFile, dumps_strict, output_error, read_utf8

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
        if fh is not None:
            try:
                fh.close()  # flushes: a full disk may only show here
            except OSError as exc:
                if keep and self._pending is not None:
                    self._pending.discard()
                    self._pending = None
                    raise output_error(self.path, exc) from None
        if self._pending is not None:
            self._pending.commit() if keep else self._pending.discard()
        self._fh = self._pending = None


def read_trace(path: Path | str) -> Trace:
    """Read and check a trace file; TraceFileError names the file and line of any problem."""
    path = Path(path)
    text = read_utf8(path, TraceFileError)
    lines = text.splitlines()
    if not lines:
        raise TraceFileError(f"{path}: empty file (expected a cogarch trace header)")
    header = _json_line(path, 1, lines[0])
    if not isinstance(header, dict) or header.get("format") != TRACE_FORMAT:
        raise TraceFileError(f"{path}:1: not a cogarch trace (no {TRACE_FORMAT!r} header)")
    if header.get("version") != TRACE_VERSION:
        raise TraceFileError(
            f"{path}:1: trace version {header.get('version')!r} is not supported "
            f"(this cogarch reads version {TRACE_VERSION})"
        )
    events = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        data = _json_line(path, n, line)
        if not isinstance(data, dict):
            raise TraceFileError(f"{path}:{n}: expected a JSON object (one step event)")
        try:
            events.append(StepEvent.from_dict(data))
        except (TypeError, ValueError, KeyError, AttributeError) as exc:
            raise TraceFileError(f"{path}:{n}: not a step event: {exc}") from None
    return Trace(header, tuple(events))


def _json_line(path: Path, n: int, line: str) -> Any:
    try:
        return json.loads(line)
    except json.JSONDecodeError as exc:
        raise TraceFileError(f"{path}:{n}:{exc.colno}: not valid JSON: {exc.msg}") from None
