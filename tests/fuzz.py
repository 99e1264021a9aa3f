"""Larger fuzzing runs than the test suite's: seeded mutations of every reader's seed files.

    python tests/fuzz.py --count 20000 [--seed 1] [--readers scenario,trace]

Reports, per reader, how many inputs were accepted, refused with a message (CogarchError), and
crashed (any other exception, or a property of an accepted input broken: each crash's input is
saved under --keep for a regression test). Half the mutations keep the file well-formed
(reordered trace lines, nested JSON in a GEXF description, duplicate keys, resealed forged run
records; tests/fuzz_corpus.py). Then every path reader is given FIFOs, folders and links to
/dev/zero, which it must refuse within a second. Exit status 1 when anything crashed.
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

from tests.fuzz_corpus import (  # noqa: E402
    check,
    mutate_for,
    path_readers,
    seeds,
    special_files,
)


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
                data = mutate_for(reader, rng.choice(files), rng)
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
        crashed += _special(tmp)
    sys.exit(1 if crashed else 0)


def _special(tmp: Path) -> int:
    """Give every path reader FIFOs, folders and /dev/zero links; count those not refused."""
    from cogarch.errors import CogarchError

    readers, bad = path_readers(), 0
    for path in special_files(tmp / "special"):
        start = time.perf_counter()
        try:
            readers[path.suffix](path)
            outcome = "accepted"
        except CogarchError:
            outcome = None
        except Exception as exc:  # noqa: BLE001 - counting crashes is the point
            outcome = f"{type(exc).__name__}: {exc}"
        secs = time.perf_counter() - start
        if outcome is not None or secs > 1.0:
            bad += 1
            print(f"special {path.name}: {outcome or 'refused'} after {secs:.1f} s")
    print(f"special files: {bad} not refused at once", flush=True)
    return bad


if __name__ == "__main__":
    main()
