"""Checks of output paths before a run starts: the folder exists and is writable, the path is
a new one or a regular file, and no two options name the same file."""

from __future__ import annotations

import os
from pathlib import Path

from cogarch.errors import FieldError, UsageError
from cogarch.files.regular import file_kind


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


def shown_path(path: Path, *, root: str = "WORK") -> str:
    """``path`` as a pasted command may show it: relative to the current folder when it is
    under it, else ``root`` and its last two parts (``WORK/tune/q-paper-10``), so no machine's
    folders reach a page."""
    full = Path(os.path.abspath(path))
    try:
        return full.relative_to(Path.cwd()).as_posix() or "."
    except ValueError:
        return "/".join((root, *full.parts[-2:]))
