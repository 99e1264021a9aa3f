"""Reproduce the paper's Figs. 2-4: ``python tools/reproduce_paper.py [cogarch reproduce flags]``.

The same as ``cogarch reproduce``; works from a fresh clone without installing the package
(matplotlib is still needed: ``pip install -e '.[plot]'``). Default: 5 seeds on 2 workers,
results in ``docs/results.md`` and ``docs/figures/``, run files in ``runs/reproduce``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

if __name__ == "__main__":
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    command = [sys.executable, "-m", "cogarch", "reproduce", *sys.argv[1:]]
    sys.exit(subprocess.run(command, env=env, check=False).returncode)
