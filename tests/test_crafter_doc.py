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


def test_the_chain_check_takes_any_ground_a_table_may_stand_on():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "crafter_doc", ROOT / "tools" / "regen" / "crafter_doc.py")
    assert spec is not None and spec.loader is not None
    doc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(doc)
    rules = [r for _, names in doc.CHAIN for r in names]
    learned = {r: "learned" for r in rules if r not in ("PlaceTable@grass", "PlaceTable@path")}
    assert doc._chain_text(learned).endswith("the graph holds the whole chain.")
    assert "table (PlaceTable@sand) learned" in doc._chain_text(learned)
    missing = {**learned, "MakeWoodPickaxe@table": "missing"}
    text = doc._chain_text(missing)
    assert "wood pickaxe (MakeWoodPickaxe@table) missing" in text
    assert text.endswith("the graph holds 4 of its 5 links.")
