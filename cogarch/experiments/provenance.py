"""Where a result came from: the code revision, the machine, the work it took.

Shared by the reproduction's report, sweeps' manifests and the benchmark script, so each is
computed one way.
"""

from __future__ import annotations

import os
from pathlib import Path

from cogarch.experiments.sweep import versions

__all__ = ["code_revision", "cpu_seconds", "cpus", "load_average", "versions"]


def code_revision() -> str:
    """The git commit the package was run from, and whether ``cogarch/`` had local changes."""
    import subprocess

    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short=12", "HEAD"],
            cwd=root,
            text=True,
            capture_output=True,
            check=True,
            timeout=10,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "cogarch"],
            cwd=root,
            text=True,
            capture_output=True,
            check=True,
            timeout=10,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "not a git checkout"
    return f"git {head}" + (" with local changes under cogarch/" if dirty.strip() else "")


def cpus() -> int:
    """CPUs of this machine (1 when unknown)."""
    return os.cpu_count() or 1


def cpu_seconds() -> float:
    """User + system time of this process and its reaped children (the pool's workers).

    Dask workers in other processes are not counted; the local pool is shut down (reaped)
    before this is read, so its workers are. NaN where ``resource`` is missing (Windows).
    """
    try:
        import resource
    except ImportError:
        return float("nan")
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def load_average() -> float:
    """The machine's 1-minute load average (other programs included); NaN where unknown."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
