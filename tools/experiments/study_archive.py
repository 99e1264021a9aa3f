"""Keep a reproduce work folder's studies as archives that outlive the machine, and rebuild them.

    python tools/experiments/study_archive.py save WORK knowledge/studies
    python tools/experiments/study_archive.py load knowledge/studies WORK

``save`` writes each study of ``WORK/tune/`` (``NAME/study.db``) as ``DIR/NAME.jsonl.gz``
(:mod:`cogarch.tuning.archive`); run it while no study of the folder runs. ``load`` rebuilds
each archive of ``DIR`` as ``WORK/tune/NAME/study.db`` where that study is not there yet, so
``cogarch reproduce --work WORK`` (or the study's own ``cogarch tune``) goes on from it exactly
as the archived study would have. Bad input exits 2 with one line naming the file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cogarch.errors import CogarchError

SUFFIX = ".jsonl.gz"


def save(work: Path, to: Path) -> None:
    import optuna

    from cogarch.paper.tuned import STUDIES_DIR
    from cogarch.tuning.archive import write_archive
    from cogarch.tuning.storage import STUDY_DB, STUDY_NAME

    optuna.logging.set_verbosity(optuna.logging.ERROR)
    folders = sorted(p.parent for p in (work / STUDIES_DIR).glob(f"*/{STUDY_DB}"))
    if not folders:
        raise CogarchError(f"{work / STUDIES_DIR}: no study (NAME/{STUDY_DB}) to save")
    to.mkdir(parents=True, exist_ok=True)
    for folder in folders:
        study = optuna.load_study(study_name=STUDY_NAME,
                                  storage=f"sqlite:///{(folder / STUDY_DB).resolve()}")
        n = write_archive(study, to / f"{folder.name}{SUFFIX}")
        print(f"{folder.name}: {n} trials -> {to / (folder.name + SUFFIX)}")


def load(archives: Path, work: Path) -> None:
    import optuna

    from cogarch.paper.tuned import STUDIES_DIR
    from cogarch.tuning.archive import read_archive
    from cogarch.tuning.storage import STUDY_DB

    optuna.logging.set_verbosity(optuna.logging.ERROR)
    files = sorted(archives.glob(f"*{SUFFIX}"))
    if not files:
        raise CogarchError(f"{archives}: no study archive (*{SUFFIX})")
    for path in files:
        folder = work / STUDIES_DIR / path.name.removesuffix(SUFFIX)
        if (folder / STUDY_DB).exists():
            print(f"{folder.name}: kept the study already there")
            continue
        study = read_archive(path, folder)
        print(f"{folder.name}: rebuilt {len(study.trials)} trials from {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save", help="write WORK/tune/*/study.db as DIR/NAME.jsonl.gz")
    s.add_argument("work", type=Path)
    s.add_argument("to", type=Path)
    ld = sub.add_parser("load", help="rebuild DIR/NAME.jsonl.gz as WORK/tune/NAME/study.db")
    ld.add_argument("archives", type=Path)
    ld.add_argument("work", type=Path)
    args = ap.parse_args()
    try:
        if args.command == "save":
            save(args.work, args.to)
        else:
            load(args.archives, args.work)
    except CogarchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
