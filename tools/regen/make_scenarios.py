"""Write the shipped chain scenarios (scenarios/paper-N.yaml) from the built-in generator.

    python tools/regen/make_scenarios.py            # paper-6, -10, -14, -18
    python tools/regen/make_scenarios.py --levels 8 --out scenarios/chain-8.yaml

The files are generated (cogarch.paper.shipped) so they cannot drift from the built-ins;
tests/test_builtin.py checks that the committed files are current.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cogarch.scenario.model import MODES
from cogarch.scenario.builtin import chain_scenario
from cogarch.paper.shipped import scenario_files, scenario_text

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--levels", type=int, help="write one N-level chain instead")
    ap.add_argument("--out", type=Path, help="with --levels: the file to write")
    ap.add_argument("--mode", choices=list(MODES), default="graded")
    args = ap.parse_args()
    if args.levels is not None:
        out = args.out or Path(f"chain-{args.levels}.yaml")
        sc = chain_scenario(args.levels, mode=args.mode, name=f"chain-{args.levels}")
        out.write_text(scenario_text(sc, out), encoding="utf-8")
        print(f"wrote {out}")
        return
    for rel, text in scenario_files().items():
        (ROOT / rel).write_text(text, encoding="utf-8")
        print(f"wrote {rel}")


if __name__ == "__main__":
    main()
