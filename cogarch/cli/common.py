"""Helpers shared by the commands: consoles and argument checks (atomic writes: cogarch.files)."""

from __future__ import annotations

import os
from pathlib import Path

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
