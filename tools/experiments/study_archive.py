"""Keep a reproduce work folder's studies as archives that outlive the machine, and rebuild them.

    python tools/experiments/study_archive.py save WORK knowledge/studies
    python tools/experiments/study_archive.py load knowledge/studies WORK

``save`` writes each study of ``WORK`` (the contest's ``tune/NAME/study.db``, the floors'
searches) as ``DIR/tune/NAME.jsonl.gz`` and so on (:mod:`cogarch.tuning.archive`); run it while
no study of the folder runs. ``load`` rebuilds each archive of ``DIR`` as its study folder in
``WORK`` where that study is not there yet. ``cogarch reproduce --studies DIR`` does both on
its own (rebuild first, save what ran at the end or at a stop); this script is for studies run
by other means. Bad input exits 2 with one line naming the file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cogarch.errors import CogarchError


def main() -> None:
    from cogarch.paper.reproduce import study_folders
    from cogarch.tuning.archive import load_studies, save_studies

    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save", help="write WORK's studies as DIR/.../NAME.jsonl.gz")
    s.add_argument("work", type=Path)
    s.add_argument("to", type=Path)
    ld = sub.add_parser("load", help="rebuild DIR/.../NAME.jsonl.gz as WORK's study folders")
    ld.add_argument("archives", type=Path)
    ld.add_argument("work", type=Path)
    args = ap.parse_args()
    try:
        if args.command == "save":
            folders = study_folders(args.work)
            if not folders:
                raise CogarchError(f"{args.work}: holds no study of a reproduction")
            for path in save_studies(folders, root=args.work, to=args.to):
                print(f"wrote {path}")
        else:
            if not args.archives.is_dir():
                raise CogarchError(f"{args.archives}: not a folder of study archives")
            for folder in load_studies(args.archives, root=args.work):
                print(f"rebuilt {folder}")
    except CogarchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
