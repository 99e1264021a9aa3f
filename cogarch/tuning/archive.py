"""A study as one text file that outlives its database: every trial, in order, as JSON lines.

A study's ``study.db`` lives in a work folder, and a work folder is lost with its machine; the
contest's studies take more CPU hours than one session has. The archive keeps everything the
study's next trials depend on: each trial's state, parameters and their distributions, value,
intermediate values (what the pruner and TPE read) and attributes (its place in the sequence,
its overrides), and the study's own attributes (the setup it belongs to). Since each trial draws
from its place in the sequence and the study's seed (:mod:`cogarch.tuning.sampling`), a study
rebuilt from its archive goes on exactly as the archived one would have.

The file is gzip-compressed JSON lines written byte for byte the same for the same study (no
time stamp in the gzip header, keys sorted), so an archive under version control changes only
when the study does. The first line describes the study, each further line is one trial, in
trial-number order.
"""

from __future__ import annotations

import datetime as dt
import gzip
import json
import os
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.files.atomic import atomic_path
from cogarch.tuning.storage import STUDY_DB, StudyPlace, TuneError
from cogarch.tuning.study import read_study

if TYPE_CHECKING:
    import optuna
    from optuna.trial import FrozenTrial

#: An archive's file name ends so.
SUFFIX = ".jsonl.gz"
#: What the first line says the file is, and the version of its layout.
KIND = "cogarch-study-archive"
VERSION = 1


def _trial_line(t: FrozenTrial) -> dict[str, Any]:
    from optuna.distributions import distribution_to_json

    def when(d: dt.datetime | None) -> str | None:
        return None if d is None else d.isoformat()

    return {
        "number": t.number,
        "state": t.state.name,
        "value": t.value,
        "params": t.params,
        "distributions": {k: distribution_to_json(d) for k, d in t.distributions.items()},
        "intermediate": [[step, v] for step, v in sorted(t.intermediate_values.items())],
        "user_attrs": t.user_attrs,
        "system_attrs": t.system_attrs,
        "start": when(t.datetime_start),
        "complete": when(t.datetime_complete),
    }


def write_archive(study: optuna.Study, path: Path) -> int:
    """Write ``study`` to ``path`` (whole or nothing); the number of trials written."""
    trials = study.get_trials(deepcopy=False)
    head = {"kind": KIND, "version": VERSION, "name": study.study_name,
            "user_attrs": study.user_attrs}
    lines = [head, *(_trial_line(t) for t in sorted(trials, key=lambda t: t.number))]
    text = "".join(json.dumps(line, sort_keys=True, allow_nan=False) + "\n" for line in lines)
    with atomic_path(path) as tmp, open(tmp, "wb") as raw, \
            gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as gz:
        gz.write(text.encode("utf-8"))
    return len(trials)


def _read_lines(path: Path) -> list[dict[str, Any]]:
    """The archive's lines as JSON objects; a :class:`TuneError` naming the file (and the
    line) for a file that is missing, not gzip, or not an archive of this layout."""
    try:
        with gzip.open(path, "rt", encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        raise TuneError(f"{path}: no such study archive") from None
    except (OSError, EOFError, zlib.error, UnicodeDecodeError) as exc:
        raise TuneError(f"{path}: not a gzip-compressed study archive ({exc})") from None
    lines: list[dict[str, Any]] = []
    for i, line in enumerate(text.splitlines(), 1):
        try:
            item = json.loads(line)
        except json.JSONDecodeError as exc:
            raise TuneError(f"{path}: line {i}, column {exc.colno}: not JSON ({exc.msg})") \
                from None
        if not isinstance(item, dict):
            raise TuneError(f"{path}: line {i}: expected an object")
        lines.append(item)
    if not lines or lines[0].get("kind") != KIND:
        raise TuneError(f"{path}: line 1: not a cogarch study archive")
    if lines[0].get("version") != VERSION:
        raise TuneError(f"{path}: line 1: archive version {lines[0].get('version')!r}; this "
                        f"cogarch reads version {VERSION}")
    return lines


def _frozen(line: dict[str, Any], where: str) -> FrozenTrial:
    from optuna.distributions import json_to_distribution
    from optuna.trial import FrozenTrial, TrialState

    def when(s: str | None) -> dt.datetime | None:
        return None if s is None else dt.datetime.fromisoformat(s)

    try:
        return FrozenTrial(
            number=int(line["number"]),
            state=TrialState[line["state"]],
            value=line["value"],
            values=None,
            datetime_start=when(line["start"]),
            datetime_complete=when(line["complete"]),
            params=dict(line["params"]),
            distributions={k: json_to_distribution(d)
                           for k, d in line["distributions"].items()},
            user_attrs=dict(line["user_attrs"]),
            system_attrs=dict(line["system_attrs"]),
            intermediate_values={int(step): float(v) for step, v in line["intermediate"]},
            trial_id=0,  # the storage gives it its own
        )
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise TuneError(f"{where}: not a trial of a study archive ({exc!r})") from None


def read_archive(path: Path, folder: Path) -> optuna.Study:
    """Rebuild the archived study as ``folder``'s study (``folder/study.db``, which must not
    exist yet); the trials keep their numbers, states, values and attributes."""
    import optuna
    from optuna.study import StudyDirection

    lines = _read_lines(path)
    trials = [_frozen(line, f"{path}: line {i}") for i, line in enumerate(lines[1:], 2)]
    if [t.number for t in trials] != list(range(len(trials))):
        raise TuneError(f"{path}: its trials are not numbered 0, 1, 2, ... in order")
    for i, t in enumerate(trials, 2):
        try:
            t._validate()
        except ValueError as exc:
            raise TuneError(f"{path}: line {i}: {exc}") from None
    if (folder / STUDY_DB).exists():
        raise TuneError(f"{folder / STUDY_DB}: a study is there already; rebuild the archive "
                        "into an empty folder")
    folder.mkdir(parents=True, exist_ok=True)
    name = StudyPlace(folder).name
    with atomic_path(folder / STUDY_DB) as tmp:  # a failed rebuild leaves no study behind
        storage = optuna.storages.RDBStorage(f"sqlite:///{tmp.resolve()}")
        try:
            storage.create_new_study([StudyDirection.MINIMIZE], name)
            study = optuna.load_study(storage=storage, study_name=name)
            study.add_trials(trials)
            attrs = dict(lines[0].get("user_attrs") or {})
            for key, value in attrs.items():  # "format" last, as a new study writes it
                if key != "format":
                    study.set_user_attr(key, value)
            if "format" in attrs:
                study.set_user_attr("format", attrs["format"])
        finally:
            storage.engine.dispose()
    return read_study(folder)


def save_studies(folders: Sequence[Path], *, root: Path, to: Path,
                 since: float | None = None) -> list[Path]:
    """Archive each study folder under ``root`` as ``to/RELATIVE.jsonl.gz`` (its path below
    ``root``); with ``since`` (a time stamp), only those whose database changed after it.
    The archives written."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.ERROR)
    written = []
    for folder in folders:
        db = folder / STUDY_DB
        if since is not None and db.stat().st_mtime < since:
            continue
        path = to / (folder.relative_to(root).as_posix() + SUFFIX)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_archive(read_study(folder), path)
        written.append(path)
    return written


def load_studies(archives: Path, *, root: Path,
                 only: Sequence[Path] | None = None) -> list[Path]:
    """Rebuild each archive below ``archives`` as the study folder of the same path below
    ``root``, where that folder holds no study yet (one that does is left as it is); with
    ``only``, just those of these folders. The folders rebuilt."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.ERROR)
    wanted = None if only is None else {Path(os.path.abspath(f)) for f in only}
    rebuilt = []
    for path in sorted(archives.rglob(f"*{SUFFIX}")):
        folder = root / path.relative_to(archives).as_posix().removesuffix(SUFFIX)
        if wanted is not None and Path(os.path.abspath(folder)) not in wanted:
            continue
        if not (folder / STUDY_DB).exists():
            read_archive(path, folder)
            rebuilt.append(folder)
    return rebuilt


__all__ = ["KIND", "SUFFIX", "VERSION", "load_studies", "read_archive", "save_studies",
           "write_archive"]
