"""Regenerate the reference concept graphs in knowledge/: the ML agent on each shipped scenario.

    python tools/regen/make_knowledge.py           # write knowledge/paper-6.json ... paper-18.json
    python tools/regen/make_knowledge.py --check   # exit 1 if a committed graph is stale

Each graph is what ``cogarch run scenarios/NAME.yaml --agent ml --save-graph knowledge/NAME.json``
learns with the file's own steps, seed and mode, plus graph attributes that say how it was made
(agent, mode, seed, steps, learned_all_at, and a hash of the scenario), so a test can tell when
a scenario or the agent changed (cogarch.paper.shipped makes them). tests/test_knowledge.py checks
the committed files are current.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cogarch.paper.shipped import KNOWLEDGE_SCENARIOS, knowledge_text

ROOT = Path(__file__).resolve().parents[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args()
    stale = []
    for name in KNOWLEDGE_SCENARIOS:
        path = ROOT / "knowledge" / f"{name}.json"
        text = knowledge_text(ROOT, name)
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != text:
                stale.append(str(path.relative_to(ROOT)))
            continue
        from cogarch.files.atomic import write_text_atomic

        write_text_atomic(path, text)
        print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print("stale (run python tools/regen/make_knowledge.py): " + ", ".join(stale),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
