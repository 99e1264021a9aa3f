"""Folder locks: one process at a time writes a study or sweep folder.

The lock is an advisory ``flock`` on a regular file inside the folder, never followed out of
it, removed when the holder ends.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from cogarch.errors import FieldError
from cogarch.files.atomic import output_error
from cogarch.files.regular import file_kind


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
    held = acquire(folder, name=name, field=field, busy=busy)
    try:
        yield
    finally:
        release(held)


@dataclass(frozen=True)
class Held:
    """A lock :func:`acquire` took: its file and descriptor (None: no advisory locks here)."""

    path: Path
    fd: int | None


def acquire(folder: Path, *, name: str, field: str, busy: str) -> Held:
    """Take the lock ``folder/name`` (see :func:`folder_lock`); give it back with
    :func:`release`. Apart from the block, so a caller can tell a refused lock from an error
    of its own work."""
    path = folder / name
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on the platforms cogarch is tested on
        return Held(path, None)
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
            return Held(path, fd)
        os.close(fd)  # the holder that just ended removed it: lock the file made since
    # pragma: no cover - someone replaces the file a hundred times in a row
    raise FieldError(field, f"{name} keeps being replaced; is another program using it?",
                     value=str(folder))


def release(held: Held) -> None:
    """Remove the lock file, still holding it (a process waiting on it sees it is gone), unless
    its path now names another file; then let it go."""
    if held.fd is None:
        return
    try:
        if _still_at(held.fd, held.path):
            os.unlink(held.path)
    except OSError:
        pass
    os.close(held.fd)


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
