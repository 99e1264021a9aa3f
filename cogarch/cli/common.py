"""Helpers shared by the commands: consoles, atomic writes, argument checks."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from rich.console import Console

from cogarch.errors import UsageError

#: Results and tables go to stdout; errors go to stderr.
console = Console()
err_console = Console(stderr=True)


def check_writable(path: Path, what: str = "--out") -> None:
    """Fail before the run, not after it, when ``path`` cannot be written."""
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"{what} {path}: folder {parent} does not exist")
    if path.is_dir():
        raise UsageError(f"{what} {path}: is a folder")
    if not os.access(parent, os.W_OK):
        raise UsageError(f"{what} {path}: folder {parent} is not writable")


def write_text_atomic(path: Path, text: str) -> None:
    """Write the whole file or nothing: a temporary file in the same folder, then rename."""
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=".cogarch-")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: Path, data: Any) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")
