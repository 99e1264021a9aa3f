"""Reproduce the paper's Figs. 2-4: ``python tools/reproduce_paper.py [cogarch reproduce flags]``.

The same as ``cogarch reproduce``; works from a fresh clone without installing the package
(matplotlib is still needed: ``pip install -e '.[plot]'``). Default: 10 seeds on 2 workers,
results in ``docs/results.md`` and ``docs/figures/``, run files in ``runs/reproduce``.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cogarch.cli.main import main  # noqa: E402

if __name__ == "__main__":
    sys.argv = ["cogarch", "reproduce", *sys.argv[1:]]
    main()
