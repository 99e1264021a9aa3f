"""docs/crafter.md is what tools/regen/crafter_doc.py writes from the run files beside it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_the_crafter_page_is_generated_from_its_run_files():
    pytest.importorskip("crafter")  # the page checks its saved graph against data.yaml
    tool = ROOT / "tools" / "regen" / "crafter_doc.py"
    done = subprocess.run([sys.executable, str(tool), "--check"],
                          capture_output=True, text=True)
    assert done.returncode == 0, "docs/crafter.md is stale: run python tools/regen/crafter_doc.py"
