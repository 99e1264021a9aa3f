"""Reading inputs: only regular files, opened without blocking, with a cap on what is read.

A FIFO, device, socket or folder named as an input is refused at once; the type is taken from
the open descriptor, so nothing can swap the file between the check and the read.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path
from typing import BinaryIO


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
