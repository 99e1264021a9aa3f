"""Whole-or-nothing file writes: readers never see a half-written file, failures leave none.

Every way writing can fail (disk full, the folder removed mid-run, no permission) becomes an
:class:`~cogarch.errors.OutputError` naming the file and the reason, after the temporary is
removed. JSON is written strictly (RFC 8259): results hold no NaN or infinity (scenarios bound
every magnitude so none can arise), and :func:`dumps_strict` refuses one rather than write
``NaN``, which other parsers reject.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO

from pydantic_core import from_json

from cogarch.errors import FieldError, OutputError, UsageError
from cogarch.text import shown


class PendingFile:
    """A temporary file beside ``path``: :meth:`commit` makes it ``path``, :meth:`discard` drops it.

    The committed file gets the usual mode (0666 less the umask), not mkstemp's private 0600.
    """

    def __init__(self, path: Path, *, suffix: str = "") -> None:
        self.path = Path(path)
        folder = self.path.parent if str(self.path.parent) else Path(".")
        _refuse_special(self.path)
        remove_stale_temporaries(folder)
        # The file and its entry in _PENDING appear together: a signal in between would leave
        # a temporary nothing knows of.
        with _signals_deferred():
            try:
                prefix = f"{TEMP_PREFIX}{os.getpid()}-"
                fd, name = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=suffix)
            except OSError as exc:
                raise output_error(self.path, exc) from None
            os.close(fd)
            self.tmp = Path(name)
            _PENDING.add(name)

    def commit(self) -> None:
        why = output_problem(self.path)  # it may have become a device or FIFO meanwhile
        if why is not None:
            self.discard()
            raise OutputError(f"cannot write {self.path}: {why}")
        try:
            os.chmod(self.tmp, committed_mode())
            os.replace(self.tmp, self.path)
        except OSError as exc:
            self.discard()
            raise output_error(self.path, exc) from None
        _PENDING.discard(str(self.tmp))

    def discard(self) -> None:
        try:
            self.tmp.unlink(missing_ok=True)
        except OSError:
            pass  # the folder itself is gone or unreadable: nothing left to remove
        _PENDING.discard(str(self.tmp))


def _refuse_special(path: Path) -> None:
    why = output_problem(path)
    if why is not None:
        raise OutputError(f"cannot write {path}: {why}")


#: Temporaries this process made and has neither committed nor discarded yet.
_PENDING: set[str] = set()
_DEFERRED = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGALRM")
    if hasattr(signal, name)
)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT, SIGTERM, SIGHUP and SIGALRM until the block is done (main thread only)."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not (
        threading.main_thread()
    ):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def remove_pending_temporaries() -> None:
    """Remove every temporary this process still holds (a stop request cut its writer short:
    one that came while it was being set up, before it could clean up after itself)."""
    for name in list(_PENDING):
        try:
            os.unlink(name)
        except OSError:
            pass
        _PENDING.discard(name)


#: Name prefix of every temporary file (then the writing process's id and a random part); a
#: later run in the same folder removes those whose process is gone (killed with -9).
TEMP_PREFIX = ".cogarch-"
_CLEANED: set[str] = set()


def remove_stale_temporaries(folder: Path) -> None:
    """Remove ``.cogarch-PID-*`` files in ``folder`` whose process no longer runs (once each)."""
    key = os.path.realpath(folder)
    if key in _CLEANED:
        return
    _CLEANED.add(key)
    try:
        names = [e.name for e in os.scandir(folder) if e.name.startswith(TEMP_PREFIX)]
    except OSError:
        return
    for name in names:
        pid_text = name[len(TEMP_PREFIX) :].partition("-")[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        try:
            os.unlink(os.path.join(folder, name))
        except OSError:
            pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def output_error(path: Path, exc: OSError) -> OutputError:
    """``exc`` (from writing ``path``) as a message naming the file and the reason."""
    return OutputError(f"cannot write {path}: {exc.strerror or exc}")


@contextmanager
def atomic_path(path: Path, *, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; it becomes ``path`` on success, else is removed."""
    pending = PendingFile(path, suffix=suffix)
    try:
        yield pending.tmp
    except OSError as exc:
        pending.discard()
        raise output_error(Path(path), exc) from None
    except BaseException:
        pending.discard()
        raise
    pending.commit()


def committed_mode() -> int:
    """The mode a finished output file gets: 0666 less the umask (as ``open`` would give)."""
    return 0o666 & ~_umask()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class NotRegularFileError(OSError):
    """An input or output path that is a device, FIFO, socket or folder, not a regular file."""


def file_kind(mode: int) -> str | None:
    """What a ``st_mode`` is when it is not a regular file ("a folder", "a FIFO", ...), or None."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def open_regular(path: str | os.PathLike[str]) -> BinaryIO:
    """Open ``path`` for reading only if it is a regular file (checked on the open file).

    Opened with ``O_NONBLOCK`` so a FIFO with no writer cannot block the open; the type is taken
    from ``fstat`` of the open descriptor (a symlink to ``/dev/zero`` counts as the device), so
    nothing can swap the file between the check and the read. Raises ``FileNotFoundError``,
    ``IsADirectoryError``, :class:`NotRegularFileError` or another ``OSError``.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags | getattr(os, "O_CLOEXEC", 0))
    try:
        kind = file_kind(os.fstat(fd).st_mode)
        if kind == "a folder":
            raise IsADirectoryError(errno.EISDIR, "is a folder", str(path))
        if kind is not None:
            raise NotRegularFileError(errno.EINVAL, f"is {kind}, not a regular file", str(path))
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_capped(fh: BinaryIO, max_bytes: int) -> bytes | None:
    """At most ``max_bytes`` of ``fh``, or None when it holds more (bytes read are counted:
    ``st_size`` can lie, it is 0 for special files and grows while a file is written)."""
    data = fh.read(max_bytes + 1)
    return None if len(data) > max_bytes else data


def read_regular_bytes(path: str | os.PathLike[str], max_bytes: int) -> bytes:
    """The bytes of the regular file ``path``; ``ValueError`` when it holds more than
    ``max_bytes``; the ``OSError`` s of :func:`open_regular` otherwise."""
    with open_regular(path) as fh:
        data = read_capped(fh, max_bytes)
    if data is None:
        raise ValueError(f"larger than {_size(max_bytes)}")
    return data


def _size(n: int) -> str:
    return f"{n // 2**20} MB" if n >= 2**20 else f"{n:,} bytes"


#: Cap of :func:`read_utf8` when its caller names none (no input of cogarch comes near it).
MAX_READ_BYTES = 1024 * 2**20


def read_utf8(path: Path, error: type[Exception], *, max_bytes: int | None = None) -> str:
    """The text of ``path``; every way reading it can fail raises ``error`` naming the file.

    Only a regular file is read (a FIFO or device is refused at once), at most ``max_bytes``.
    """
    cap = MAX_READ_BYTES if max_bytes is None else max_bytes
    try:
        raw = read_regular_bytes(path, cap)
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder") from None
    except NotRegularFileError as exc:
        raise error(f"{path}: cannot read: {exc.strerror}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror}") from None
    except ValueError as exc:
        raise error(f"{path}: {exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None


def write_text_atomic(path: Path, text: str) -> None:
    """Write the whole file or nothing."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def dumps_strict(data: Any, *, where: Path | str, **options: Any) -> str:
    """``json.dumps`` without NaN or infinity: a non-finite number is an OutputError."""
    try:
        return json.dumps(data, allow_nan=False, **options)
    except ValueError as exc:
        raise OutputError(
            f"cannot write {where}: {exc} (results are strict JSON, without NaN or infinity)"
        ) from None


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented strict JSON, whole or nothing."""
    write_text_atomic(path, dumps_strict(data, where=path, indent=2, sort_keys=False) + "\n")


#: Largest integer magnitude in any JSON input (counts, steps, seeds all fit in 63 bits).
MAX_JSON_INT = 2**63
_JSON_REASONS = {
    "recursion limit exceeded": "nested too deeply",
    "number out of range": "number too long or too large",
}
_AT = re.compile(r"^(?P<msg>.*?) at line (?P<line>\d+) column (?P<col>\d+)$")


def loads_json(text: str | bytes, *, source: str, error: type[Exception]) -> Any:
    """Strict JSON (RFC 8259) with bounded nesting and numbers; ``error`` names the place.

    The parser (pydantic-core's) stops at a fixed nesting depth instead of recursing until
    Python's limit, refuses ``NaN``/``Infinity`` and integers of thousands of digits; after it,
    numbers that overflow to infinity, integers beyond :data:`MAX_JSON_INT` and strings with
    lone surrogates (``"\\ud800"``, not text) are refused too.
    """
    try:
        data = from_json(text, allow_inf_nan=False)
    except ValueError as exc:
        m = _AT.match(str(exc))
        if m is None:
            raise error(f"{source}: not valid JSON: {exc}") from None
        why = _JSON_REASONS.get(m["msg"], m["msg"])
        line, col = int(m["line"]), max(1, int(m["col"]))
        raise error(f"{source}:{line}:{col}: not valid JSON: {why}") from None
    problem = _unsafe_value(data) or duplicate_key(text)
    if problem is not None:
        raise error(f"{source}: {problem}")
    return data


class _Duplicate(Exception):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` that refuses an object naming one key twice."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Duplicate(key)
        out[key] = value
    return out


def loads_unique(text: str | bytes) -> Any:
    """``json.loads`` that raises ``ValueError`` for an object with a key given twice (RFC 8259
    leaves the meaning open: one reader keeps the first value, another the last). Call it on
    text a bounded parser accepted (:func:`loads_json`): ``json.loads`` recurses."""
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs)
    except _Duplicate as dup:
        raise ValueError(
            f"the key {shown(dup.key)} appears twice in one object (refused: readers "
            "disagree on which value counts)"
        ) from None


def duplicate_key(text: str | bytes) -> str | None:
    """Why ``text`` (JSON already accepted by a strict parser) is refused for a duplicate key,
    or None."""
    try:
        loads_unique(text)
    except RecursionError:
        return "nested too deeply"
    except ValueError as exc:
        return str(exc) if "appears twice" in str(exc) else None
    return None


def scalars(data: Any) -> Iterator[Any]:
    """Every key and non-container value inside nested dicts, lists and tuples.

    Iterative (no recursion, so any depth of JSON is safe); a depth-first order that is fixed
    for the same data, so the first value a check refuses is always the same one.
    """
    stack = [data]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            stack.extend(v.keys())
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)
        else:
            yield v


def _unsafe_value(data: Any) -> str | None:
    """Why ``data`` (parsed JSON) holds a value we refuse, or None."""
    for v in scalars(data):
        if isinstance(v, float):
            if not math.isfinite(v):
                return "a number is too large (beyond the floating-point range)"
        elif isinstance(v, int) and not isinstance(v, bool):
            if abs(v) > MAX_JSON_INT:
                return f"an integer is too large (at most {MAX_JSON_INT} in magnitude)"
        elif isinstance(v, str):
            try:
                v.encode("utf-8")
            except UnicodeEncodeError:
                return "a string holds a lone surrogate escape (\\ud800-\\udfff): not text"
    return None


def input_problem(path: Path) -> str | None:
    """Why ``path`` cannot be read as an input file, or None: it exists and is a regular file
    (also through a symlink). A missing file is the reader's to report."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"cannot check it ({exc.strerror or exc})"
    kind = file_kind(mode)
    return None if kind is None else f"is {kind}, not a regular file"


def output_problem(path: Path) -> str | None:
    """Why ``path`` must not be replaced by an output, or None: only a new path or a regular
    file (also through a symlink) is ever replaced; a device, FIFO, socket or folder is not."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None  # a new path (or a dangling symlink, which the rename replaces)
    except OSError as exc:
        return f"cannot check it ({exc.strerror or exc})"
    kind = file_kind(mode)
    return None if kind is None else f"is {kind}, not a regular file; it is not replaced"


def check_writable(path: Path, field: str = "out") -> None:
    """Fail before the run, not after it, when ``path`` cannot be written: a
    :class:`~cogarch.errors.FieldError` naming ``field`` (the CLI shows its flag)."""
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise FieldError(field, f"folder {parent} does not exist", value=str(path))
    if path.is_dir():
        raise FieldError(field, "is a folder", value=str(path))
    why = output_problem(path)
    if why is not None:
        raise FieldError(field, why, value=str(path))
    if not os.access(parent, os.W_OK):
        raise FieldError(field, f"folder {parent} is not writable", value=str(path))


def check_distinct(**paths: Path | None) -> None:
    """Refuse two options naming the same file: one output would silently replace the other.

    Keyword names are the options' names with ``_`` for ``-`` (``save_graph`` is --save-graph).
    """
    seen: dict[str, str] = {}
    for option, path in paths.items():
        if path is None:
            continue
        flag = "--" + option.replace("_", "-")
        key = os.path.realpath(path)
        if key in seen:
            raise UsageError(f"{seen[key]} and {flag} both name {path}: give each its own file")
        for key_seen, other in seen.items():
            if os.path.exists(key) and os.path.exists(key_seen) and os.path.samefile(key, key_seen):
                raise UsageError(f"{other} and {flag} both name {path} (the same file)")
        seen[key] = flag


@contextmanager
def folder_lock(folder: Path, *, name: str, field: str, busy: str) -> Iterator[None]:
    """Hold the advisory lock ``folder/name`` while the block runs, so that two processes do
    not both write ``folder``: the second one gets a :class:`~cogarch.errors.FieldError` of
    ``field`` saying ``busy`` (the folder is its value).

    The lock file is a regular file in ``folder``: opened without following a symlink (a link
    there is refused, so nothing is created or locked outside the folder), never waited on (a
    FIFO or device there is refused), made when missing and removed when the block ends. Where
    the platform has no advisory locks (no ``fcntl``) the block runs unguarded.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on the platforms cogarch is tested on
        yield
        return
    path = folder / name
    for _ in range(100):
        fd = _open_lock(path, folder, field)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise FieldError(field, busy, value=str(folder)) from None
        except OSError as exc:
            os.close(fd)
            raise output_error(path, exc) from None
        if _still_at(fd, path):
            break
        os.close(fd)  # the holder that just ended removed it: lock the file made since
    else:  # pragma: no cover - someone replaces the file a hundred times in a row
        raise FieldError(field, f"{name} keeps being replaced; is another program using it?",
                         value=str(folder))
    try:
        yield
    finally:
        try:
            os.unlink(path)  # still held: a process waiting on this file sees it is gone
        except OSError:
            pass
        os.close(fd)


def _open_lock(path: Path, folder: Path, field: str) -> int:
    """The lock file's descriptor: a regular file, never a symlink's target or a FIFO."""
    flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_CLOEXEC", 0), 0o644)
    except IsADirectoryError:
        raise FieldError(field, f"{path.name} is a folder, not a lock file; remove it",
                         value=str(folder)) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise FieldError(
                field, f"{path.name} is a symlink; a lock file is never followed out of its "
                "folder: remove it", value=str(folder)) from None
        raise output_error(path, exc) from None
    kind = file_kind(os.fstat(fd).st_mode)
    if kind is not None:
        os.close(fd)
        raise FieldError(field, f"{path.name} is {kind}, not a lock file; remove it",
                         value=str(folder))
    return fd


def _still_at(fd: int, path: Path) -> bool:
    """Whether ``path`` still names the file open as ``fd`` (not removed or replaced)."""
    try:
        now = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    held = os.fstat(fd)
    return (now.st_dev, now.st_ino) == (held.st_dev, held.st_ino)
