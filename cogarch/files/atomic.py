"""Whole-or-nothing file writes: readers never see a half-written file, failures leave none.

Every way writing can fail (disk full, the folder removed mid-run, no permission) becomes an
:class:`~cogarch.errors.OutputError` naming the file and the reason, after the temporary is
removed.
"""

from __future__ import annotations

import os
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from cogarch.errors import OutputError
from cogarch.files.paths import output_problem
from cogarch.files.strictjson import dumps_strict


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


def write_text_atomic(path: Path, text: str) -> None:
    """Write the whole file or nothing."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented strict JSON, whole or nothing."""
    write_text_atomic(path, dumps_strict(data, where=path, indent=2, sort_keys=False) + "\n")
