"""Trace files: the events of a run as JSON lines, written atomically, read back checked.

Line 1 is a header ``{"format": "cogarch-trace", "version": 1, "scenario", "agent", "mode",
"seed", "steps"}``; every further line is one :class:`~cogarch.events.StepEvent` as
``StepEvent.to_dict()``, one per step from step 0; a run's trace then ends with its result record
as ``{"record": {...}}`` (:func:`cogarch.run.record.untimed`: the record without its timing, so
the same run writes the same bytes), so a reader has the run's results without recomputing them.
A trace written before records were kept in traces ends with its last event, and is read as
before (:attr:`Trace.record` is then None). The file appears only when the run finished: events
go to a temporary file in the same folder, renamed into place by :meth:`TraceWriter.commit`.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from cogarch.errors import AgentError, CogarchError, OutputError
from cogarch.events import ENVELOPE, EventSink, StepEvent
from cogarch.run.record import Record, check_untimed, untimed
from cogarch.scenario.model import MAX_STEPS, SEED_BOUND, Mode
from cogarch.files.strictjson import MAX_JSON_INT, dumps_strict, loads_json, loads_unique, scalars
from cogarch.files.atomic import PendingFile, committed_mode, output_error
from cogarch.files.regular import open_regular, read_utf8
from cogarch.files.paths import output_problem
from cogarch.text import escape_controls, shown

TRACE_FORMAT = "cogarch-trace"
TRACE_VERSION = 1


class TraceFileError(CogarchError):
    """A trace file that cannot be read (not JSON lines, wrong header, bad event)."""


#: The one key of a trace's last line, the run's record (:func:`TraceWriter.write_record`).
RECORD_KEY = "record"


@dataclass(frozen=True)
class Trace:
    header: dict[str, Any]
    events: tuple[StepEvent, ...]
    #: The run's result record (without timing) from the trace's last line; None in a trace
    #: written before traces carried it.
    record: Record | None = None


class TraceWriter:
    """An event sink that writes JSON lines; use as a context manager around the run.

    Leaving the block normally renames the file into place; an exception removes it. With
    ``partial`` (a checkpointed run) the lines go to that named file instead, which an
    exception keeps, so that a run continued from a checkpoint (``resume``, the checkpoint's
    :meth:`mark`) cuts it back to the checkpoint's step and appends from there. Each event is
    checked as the trace readers check it before it is written (``checked``), so a run never
    writes a trace they refuse: a bad event is an :class:`~cogarch.errors.AgentError`.
    """

    def __init__(
        self,
        path: Path,
        header: dict[str, Any],
        *,
        partial: Path | None = None,
        resume: Mapping[str, int] | None = None,
        checked: bool = True,
    ) -> None:
        self.path = Path(path)
        #: Whether each line is checked as the readers check it (:func:`stored_line`) before
        #: it is written; the CLI turns it off only for the built-in agents, whose events
        #: are cogarch's own (the check costs about a third of the writing).
        self._checked = checked
        self.header = {"format": TRACE_FORMAT, "version": TRACE_VERSION, **header}
        self._fh: IO[str] | None = None
        self._pending: PendingFile | None = None
        self._partial = None if partial is None else Path(partial)
        self._resume = resume
        self._marked = resume is not None  # a checkpoint refers to the partial file
        self.count = 0
        #: Bytes in the file so far: the writer stops at the readers' cap (MAX_TRACE_BYTES).
        self._bytes = 0
        #: SHA-256 of the partial file's bytes so far (a checkpointed run only): each checkpoint
        #: records it, so a resumed run refuses a partial trace edited or damaged meanwhile.
        self._hash: Any = hashlib.sha256() if partial is not None else None

    def __enter__(self) -> TraceWriter:
        if self._partial is not None:
            self._open_partial(self._partial)
            return self
        self._pending = PendingFile(self.path)
        try:
            self._fh = self._pending.tmp.open("w", encoding="utf-8")
        except OSError as exc:
            self.discard()
            raise output_error(self.path, exc) from None
        self._write(dumps_strict(self.header, where=self.path))
        return self

    def _open_partial(self, partial: Path) -> None:
        """Start ``partial`` afresh, or cut it back to the resumed checkpoint's mark."""
        head = dumps_strict(self.header, where=self.path)
        if partial.is_symlink():  # written in place, appended to: never through a link
            raise OutputError(
                f"cannot write {partial}: is a symlink; a checkpointed run's partial trace is "
                "written in place, never through a link (remove it)"
            )
        special = output_problem(partial)
        if special is not None:  # opening a FIFO would block, a device would be written to
            raise OutputError(f"cannot write {partial}: {special}")
        if self._resume is None:
            try:
                self._fh = partial.open("w", encoding="utf-8")
            except OSError as exc:
                raise output_error(partial, exc) from None
            self._write(head)
            return
        size, count = int(self._resume["bytes"]), int(self._resume["events"])
        want = self._resume.get("digest")
        try:
            # killed after the finished trace was moved into place: continue that one
            src = self.path if not partial.exists() and self.path.is_file() else partial
            with src.open("rb") as fh:
                first = fh.readline()
                have = fh.seek(0, os.SEEK_END)
                fh.seek(max(0, size - 1))
                last = fh.read(1)
            if first != (head + "\n").encode("utf-8") or have < size or last != b"\n":
                raise TraceFileError(
                    f"{src}: not the trace this checkpoint continues (it holds {have:,} bytes, "
                    f"the checkpoint expects at least {size:,} of this run's trace); "
                    "rerun without --resume"
                )
            digest = _prefix_digest(src, size)
            if not isinstance(want, int) or _short(digest) != want:
                raise TraceFileError(
                    f"{src}: the trace written before the checkpoint was changed or damaged "
                    "since (its content differs from the checkpoint's digest of it); rerun "
                    "without --resume"
                )
            if src != partial:
                os.replace(src, partial)
            os.truncate(partial, size)
            self._hash = digest
            self._bytes = size
            self._fh = partial.open("a", encoding="utf-8")
        except FileNotFoundError:
            raise TraceFileError(
                f"{partial}: the trace written before the checkpoint is missing, so it cannot "
                "be continued; rerun without --resume"
            ) from None
        except OSError as exc:
            raise output_error(partial, exc) from None
        self.count = count

    def mark(self) -> dict[str, int]:
        """How far the file got (bytes, events), flushed: a checkpoint continues from here."""
        assert self._fh is not None, "TraceWriter used outside its with-block"
        try:
            self._fh.flush()
            size = os.fstat(self._fh.fileno()).st_size
        except OSError as exc:
            raise output_error(self._partial or self.path, exc) from None
        self._marked = True
        mark = {"bytes": size, "events": self.count}
        if self._hash is not None:
            mark["digest"] = _short(self._hash)
        return mark

    def __call__(self, event: StepEvent) -> None:
        assert self._fh is not None, "TraceWriter used outside its with-block"
        try:
            line = stored_line(event) if self._checked else dumps_strict(
                event.to_dict(), where=self.path, separators=(",", ":"))
        except AgentError as exc:
            where = self._partial or self.path
            self.discard()
            raise AgentError(f"{exc}; {where} is not written") from None
        self._write(line)
        self.count += 1

    def write_record(self, record: Record) -> None:
        """End the trace with the run's ``record`` (its timing left out), after the last
        event."""
        assert self._fh is not None, "TraceWriter used outside its with-block"
        line = {RECORD_KEY: untimed(record)}
        self._write(dumps_strict(line, where=self.path, separators=(",", ":")))

    def _write(self, line: str) -> None:
        assert self._fh is not None
        self._bytes += (len(line) if line.isascii() else len(line.encode("utf-8"))) + 1
        if self._bytes > MAX_TRACE_BYTES:
            where = self._partial or self.path
            self.discard()
            raise OutputError(
                f"cannot write {where}: the trace would be larger than "
                f"{MAX_TRACE_BYTES // 2**20} MB, the most a trace reader reads; trace a "
                "shorter run"
            )
        if self._hash is not None:
            self._hash.update((line + "\n").encode("utf-8"))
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
        if self._partial is not None:
            self._close_partial(self._partial, keep=keep)
            return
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


    def _close_partial(self, partial: Path, *, keep: bool) -> None:
        """Finished: the partial file becomes the trace; otherwise it stays for a resume (or
        goes, when no checkpoint refers to it yet)."""
        fh, self._fh = self._fh, None
        try:
            if fh is not None:
                fh.close()
            if not keep and not self._marked:
                partial.unlink(missing_ok=True)
            if keep:
                os.chmod(partial, committed_mode())
                os.replace(partial, self.path)
        except OSError as exc:
            if keep:
                raise output_error(self.path, exc) from None


def _short(digest: Any) -> int:
    """The first 63 bits of a SHA-256 as an int (a checkpoint's trace mark holds ints)."""
    return int.from_bytes(digest.digest()[:8], "big") >> 1


def _prefix_digest(path: Path, size: int) -> Any:
    """SHA-256 (a running hash object) of the first ``size`` bytes of ``path``."""
    h = hashlib.sha256()
    with open_regular(path) as fh:
        left = size
        while left > 0:
            chunk = fh.read(min(left, 2**20))
            if not chunk:
                break
            h.update(chunk)
            left -= len(chunk)
    return h


#: Largest trace file read (about 1.5 million paper-6 ML steps); see docs/trace-and-graphs.md.
MAX_TRACE_BYTES = 1024 * 2**20
_EVENTS = TypeAdapter(StepEvent)


class _Header(BaseModel):
    """The header line, checked as strictly as the events (issue 32, A11): the keys a run
    writes and no other, a mode a run can have; ``?`` (or no ``steps``) where a hand-made or
    older file does not say."""

    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="forbid")

    format: Literal["cogarch-trace"]
    version: int
    scenario: str = Field(default="?", max_length=200)
    agent: str = Field(default="?", max_length=200)
    mode: Literal[Mode, "?"] = "?"
    seed: Annotated[int, Field(ge=0, lt=SEED_BOUND)] | Literal["?"] = "?"
    steps: int | None = Field(default=None, ge=0, le=MAX_STEPS)


def read_trace(path: Path | str) -> Trace:
    """Read and check a trace file; TraceFileError names the file and line of any problem.

    Every line is checked strictly (types, finite numbers, no unknown fields, no control
    characters in text), so a damaged or hand-made file gives one message, never a traceback.
    """
    path = Path(path)
    text = read_utf8(path, TraceFileError, max_bytes=MAX_TRACE_BYTES)
    header, events = _checked(path, enumerate(text.splitlines(), start=1))
    return Trace(header, tuple(events), events.record)


def open_trace(path: Path | str) -> tuple[dict[str, Any], TraceEvents]:
    """The checked header of a trace file and an iterator over its events, read as needed.

    The same checks and messages as :func:`read_trace`, line by line: memory stays bounded,
    and a reader that stops early (``trace show --steps A:B``) reads no further than it
    needs; a problem in a line is raised when the iterator reaches it. Once the iterator is
    exhausted, its :attr:`TraceEvents.record` is the trace's record (None in an older trace).
    """
    path = Path(path)
    return _checked(path, _lines(path))


def _checked(
    path: Path, lines: Iterator[tuple[int, str]]
) -> tuple[dict[str, Any], TraceEvents]:
    """The checked header from the first of ``lines``; the events of the rest, lazily."""
    first = next(lines, None)
    if first is None:
        raise TraceFileError(f"{path}: empty file (expected a cogarch trace header)")
    header = _json_line(path, 1, first[1])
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
    return header, TraceEvents(path, lines, steps=header.get("steps"))


def count_events(path: Path | str) -> int:
    """How many events :func:`read_trace` returns from a sound file, counted without parsing
    them (one pass over the bytes, bounded memory; the record line is no event)."""
    prefix = '{"' + RECORD_KEY + '":'
    return sum(1 for n, line in _lines(Path(path))
               if n > 1 and line.strip() and not line.startswith(prefix))


class TraceEvents:
    """The checked events of a trace, read as they are needed; after the last one,
    :attr:`record` holds the run's record if the trace ends with one."""

    def __init__(
        self, path: Path, lines: Iterator[tuple[int, str]], *, steps: int | None = None
    ) -> None:
        self.record: Record | None = None
        self._it = self._events(path, lines, steps)

    def __iter__(self) -> TraceEvents:
        return self

    def __next__(self) -> StepEvent:
        return next(self._it)

    def _events(
        self, path: Path, lines: Iterator[tuple[int, str]], steps: int | None
    ) -> Iterator[StepEvent]:
        """The checked events, each one step after the one before (a run writes every step
        once, in order, from step 0; a resumed run continues at its checkpoint's step): a
        missing, reordered or repeated step is an error, so a view that stops at the first
        step past its window (``--steps A:B``) never misses one further on. A step at or past
        the header's ``steps`` is an error too (the run had no such step). A record line ends
        the trace: nothing may follow it."""
        last = -1
        for n, line in lines:
            if not line.strip():
                continue
            if self.record is not None:
                raise TraceFileError(f"{path}:{n}: a line after the run's record (the last line)")
            if line.startswith('{"' + RECORD_KEY + '"'):
                self.record = _record_line(path, n, line, events=last + 1)
                continue
            event = _event_line(path, n, line, last, steps)
            last = event.step + max(0, event.extra_steps)  # a macro's last primitive step
            yield event


def _record_line(path: Path, n: int, line: str, *, events: int) -> Record:
    """The record of a trace's last line, checked: a :class:`~cogarch.run.record.RunRecord`
    without its timing, of a run as long as the trace."""
    data = _json_line(path, n, line)
    if not isinstance(data, dict) or list(data) != [RECORD_KEY]:
        raise TraceFileError(f"{path}:{n}: not a record line (expected {{{RECORD_KEY!r}: ...}})")
    record = data[RECORD_KEY]
    try:
        checked = check_untimed(record)
    except ValidationError as exc:
        raise TraceFileError(f"{path}:{n}: bad run record: {_first(exc)}") from None
    except ValueError as exc:
        raise TraceFileError(f"{path}:{n}: bad run record: {exc}") from None
    bad = _control_text(record)
    if bad is not None:
        raise TraceFileError(f"{path}:{n}: bad run record: {bad}")
    ran = checked.steps if checked.steps_run is None else checked.steps_run
    if ran != events:
        raise TraceFileError(
            f"{path}:{n}: bad run record: a run of {ran:,} steps, but the trace holds {events:,}"
        )
    return record


def _event_line(path: Path, n: int, line: str, last: int, steps: int | None) -> StepEvent:
    """The checked event of line ``n`` (:func:`event_of_line`), the step after ``last`` and
    within the header's ``steps``."""
    try:
        event = event_of_line(line)
        why = _missing_envelope(line)
    except TraceLineError as exc:
        raise TraceFileError(f"{path}:{n}: {exc}") from None
    if why is not None:
        raise TraceFileError(f"{path}:{n}: not a step event: {why}")
    if event.step != last + 1:
        raise TraceFileError(
            f"{path}:{n}: step {event.step} where step {last + 1} belongs: a trace holds "
            "every step once, in order, from step 0"
        )
    if steps is not None and event.step >= steps:
        raise TraceFileError(
            f"{path}:{n}: step {event.step}, but the header says the run had {steps:,} "
            f"step{'' if steps == 1 else 's'} (0 to {steps - 1:,})"
            if steps else f"{path}:{n}: step {event.step}, but the header says the run "
            "had no steps"
        )
    return event


def stored_line(event: StepEvent) -> str:
    """The trace line of ``event``, checked by :func:`event_of_line` as every trace reader
    checks it; an :class:`~cogarch.errors.AgentError` naming the agent, the step and the field
    when a reader would refuse it (only an agent's own fields can be wrong)."""
    try:
        line = dumps_strict(event.to_dict(), where=f"the event of step {event.step}",
                            separators=(",", ":"))
        event_of_line(line)
    except (TraceLineError, OutputError, TypeError, ValueError) as exc:
        raise AgentError(
            f"agent {shown(event.agent)} emitted an event at step {shown(event.step)} that a "
            f"trace cannot hold: {exc}"
        ) from None
    return line


def checked_sink(sink: EventSink) -> EventSink:
    """``sink`` behind the trace readers' check (:func:`stored_line`): what a plug-in emits
    reaches a printed trace or dashboard only as a trace file could hold it, so ``--trace``
    refuses what ``--trace-file`` refuses, with the same message, never a traceback."""

    def emit(event: StepEvent) -> None:
        stored_line(event)
        sink(event)

    return emit


class TraceLineError(ValueError):
    """One trace line that is not a step event a reader accepts (the message says why)."""


def event_of_line(line: str) -> StepEvent:
    """The step event one trace line holds, checked as every trace reader checks it.

    Exact types (a ``reason`` of the known kinds, ...), finite numbers, no unknown fields,
    counts within range, no control characters in any text; :class:`TraceLineError` says
    what is wrong. The reader checks each line with it and :class:`TraceWriter` each line it
    writes, so a run never writes a trace its readers refuse (issue 32, A8).
    """
    try:
        event = _EVENTS.validate_json(line)
    except ValidationError as exc:
        if exc.errors()[0]["type"] == "dataclass_type":
            raise TraceLineError("expected a JSON object (one step event)") from None
        raise TraceLineError(f"not a step event: {_first(exc)}") from None
    why = _event_problem(event, line)
    if why is not None:
        raise TraceLineError(f"not a step event: {why}")
    return event


def _lines(path: Path) -> Iterator[tuple[int, str]]:
    """(number, text) of each line of ``path``, the lines ``str.splitlines`` of the whole text
    would give, read one line at a time (bounded memory); the size cap and UTF-8 checks are
    :func:`~cogarch.files.regular.read_utf8`'s, with the same messages."""
    try:
        fh = open_regular(path)
    except FileNotFoundError:
        raise TraceFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise TraceFileError(f"{path}: is a folder") from None
    except OSError as exc:
        raise TraceFileError(f"{path}: cannot read: {exc.strerror}") from None
    return _split(path, fh)


def _split(path: Path, fh: IO[bytes]) -> Iterator[tuple[int, str]]:
    n = offset = 0
    with fh:
        while True:
            try:
                raw = fh.readline(MAX_TRACE_BYTES + 1 - offset)
            except IsADirectoryError:
                raise TraceFileError(f"{path}: is a folder") from None
            except OSError as exc:
                raise TraceFileError(f"{path}: cannot read: {exc.strerror}") from None
            if not raw:
                return
            if offset + len(raw) > MAX_TRACE_BYTES:  # bytes read: st_size can lie
                raise TraceFileError(f"{path}: larger than {MAX_TRACE_BYTES // 2**20} MB")
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise TraceFileError(
                    f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                    f"{offset + exc.start})"
                ) from None
            offset += len(raw)
            # b"\n" never occurs inside a UTF-8 sequence, and every break splitlines knows
            # ends within such a line, so the pieces are the whole text's lines
            for line in text.splitlines():
                n += 1
                yield n, line


def _missing_envelope(line: str) -> str | None:
    """A stored event must carry its whole envelope (the defaults are for agents, not files),
    and name no key twice."""
    try:
        data = loads_unique(line)
    except RecursionError:
        return "nested too deeply"
    except ValueError as exc:
        return str(exc)
    missing = [k for k in ENVELOPE if k not in data]
    return f"missing field(s) {', '.join(missing)}" if missing else None


def _first(exc: ValidationError) -> str:
    """The first error of ``exc`` as ``field: reason`` (JSON syntax errors keep their column)."""
    err = exc.errors(include_url=False)[0]
    where = ".".join(str(p) for p in err["loc"])
    msg = str(err["msg"]).replace("recursion limit exceeded", "nested too deeply")
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {msg}{more}" if where else f"{msg}{more}"


#: What a line must hold before any of its text can hold a control character or an integer
#: be too large: an escape that may stand for one (``\u``, ``\b``, ``\f``, ``\r``), a
#: character outside printable ASCII, or 19 digits in a row. Lines without any (nearly all) skip the
#: walk over every string, which costs more than parsing the line.
_MAYBE_UNSAFE = re.compile(r"\\[ubfr]|[^\x20-\x7e]|[0-9]{19}")


def _event_problem(event: StepEvent, line: str) -> str | None:
    """What the types cannot say: counts within range, text free of control characters."""
    if not 0 <= event.step <= MAX_STEPS:
        return f"step: must be 0 to {MAX_STEPS:,}"
    if event.categories is not None and not 0 <= event.categories <= MAX_STEPS:
        return f"categories: must be 0 to {MAX_STEPS:,}"
    if _MAYBE_UNSAFE.search(line) is None:
        return None
    return _control_text(event.to_dict())


def _control_text(data: Any) -> str | None:
    """A message when any string in ``data`` holds a control character (terminal safety)."""
    for v in scalars(data):
        if isinstance(v, str) and escape_controls(v) != v:
            return f"text {shown(v)} holds control characters"
        elif isinstance(v, int) and not isinstance(v, bool) and abs(v) > MAX_JSON_INT:
            return f"an integer is too large (at most {MAX_JSON_INT} in magnitude)"
    return None


def _json_line(path: Path, n: int, line: str) -> Any:
    return loads_json(line, source=f"{path}:{n}" if n > 1 else str(path), error=TraceFileError)
