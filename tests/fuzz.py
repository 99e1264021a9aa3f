"""Larger fuzzing runs than the test suite's: seeded mutations of every reader's seed files.

    python tests/fuzz.py --count 20000 [--seed 1] [--readers scenario,trace]

Reports, per reader, how many inputs were accepted, refused with a message (CogarchError), and
crashed (any other exception: each crash's input is saved under --keep for a regression test).
Exit status 1 when anything crashed.
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.fuzz_corpus import check, mutate, seeds  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--count", type=int, default=2000, help="mutations per reader")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--readers", default=None, help="comma list (default: all)")
    ap.add_argument("--keep", type=Path, default=Path("fuzz-crashes"))
    args = ap.parse_args()
    crashed = 0
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        table = seeds(tmp)
        names = args.readers.split(",") if args.readers else sorted(table)
        for reader in names:
            read, files = table[reader]
            rng = random.Random(f"{args.seed}-{reader}")
            crashes = 0
            start = time.perf_counter()
            for i in range(args.count):
                data = mutate(rng.choice(files), rng)
                try:
                    check(read, data, tmp)
                except Exception as exc:  # noqa: BLE001 - counting crashes is the point
                    crashes += 1
                    args.keep.mkdir(exist_ok=True)
                    (args.keep / f"{reader}-{args.seed}-{i}.bin").write_bytes(data)
                    print(f"{reader} #{i}: {type(exc).__name__}: {str(exc)[:200]}")
            secs = time.perf_counter() - start
            print(f"{reader}: {args.count} inputs, {crashes} crashes, {secs:.1f} s", flush=True)
            crashed += crashes
    sys.exit(1 if crashed else 0)


if __name__ == "__main__":
    main()
