"""Run a planned sweep: skip finished runs, execute the rest on a backend, write the results.

Layout of a sweep folder::

    manifest.json        what was asked (specs), scenario hashes, agent parameters, versions
    runs/RUN_ID.json     one result record per run (written atomically when the run ends)
    summary.csv          one row per run in plan order, without timing columns (and the
                         Crafter score and episodes when a run played Crafter)
    sweep.lock           only while a sweep runs here: a second one in the folder is refused

Resume: a run whose file exists and passes :func:`~cogarch.experiments.records.check_record`
(full schema, the planned task's identity, this version, its checksum) is finished and is not
run again; any other file is redone, with a note. Each file is written to a temporary name and
renamed, so a killed sweep leaves only whole files (a stray ``.cogarch-*`` temporary is removed
on the next start). The summary leaves out the timing fields, so a
resumed sweep's summary equals an uninterrupted one's byte for byte.
"""

from __future__ import annotations

import csv
import io
import platform
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from cogarch import __version__
from cogarch.errors import AgentError, CogarchError, FieldError, UsageError
from cogarch.experiments.backends import Backend
from cogarch.experiments.records import MAX_RUN_FILE_BYTES, check_record
from cogarch.files.atomic import TEMP_PREFIX, write_json_atomic, write_text_atomic
from cogarch.files.lock import folder_lock
from cogarch.files.strictjson import loads_json
from cogarch.files.paths import output_problem
from cogarch.files.regular import read_regular_bytes
from cogarch.run.record import OUTCOME_KEYS, Record, seal
from cogarch.run.spec import RunSpec

MANIFEST = "manifest.json"
SUMMARY = "summary.csv"
RUNS = "runs"
#: Held while a sweep writes its folder (removed at the end): a second sweep there is refused.
LOCK = "sweep.lock"
#: Columns of summary.csv: deterministic fields only (timing lives in the run files).
SUMMARY_COLUMNS = (
    "run_id",
    "scenario",
    "scenario_hash",
    "mode",
    "agent",
    "seed_index",
    *OUTCOME_KEYS,
    "graph_nodes",
    "graph_edges",
)
#: Columns added after those when a run of the sweep played Crafter: its score (%, as
#: Crafter's analysis computes it), finished episodes, and their mean reward and length
#: (empty for a run in a resource world). A sweep of resource worlds alone keeps the columns
#: above, so its summary does not change.
CRAFTER_COLUMNS = (
    "crafter_score",
    "crafter_episodes",
    "crafter_episode_reward",
    "crafter_episode_length",
)

#: Called once per run as it finishes (``skipped`` when it was already on disk).
OnResult = Callable[[RunSpec, Record, bool], None]
#: Called with a sentence for the user (a run file that will be redone, and why).
OnNote = Callable[[str], None]


class SweepError(CogarchError):
    """A run failed on its worker; finished runs are kept, so rerunning resumes.

    Not bad input, so the CLI exits 1 (and prints the one line, as for any CogarchError).
    """

    exit_status = 1


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep produced: the records in plan order, and how many ran or were skipped."""

    tasks: list[RunSpec]
    records: list[Record]
    ran: int
    skipped: int
    out_dir: Path | None


def run_sweep(
    tasks: Sequence[RunSpec],
    *,
    backend: Backend,
    out_dir: Path | None = None,
    specs: Sequence[dict[str, Any]] = (),
    on_result: OnResult | None = None,
    on_note: OnNote | None = None,
    replan: bool = False,
) -> SweepOutcome:
    """Run every task not yet finished in ``out_dir`` (all of them when ``out_dir`` is None).

    ``replan``: the folder may hold an earlier plan (a reproduction that grows its seeds or
    agents); its run files stay on disk, those still planned are reused, and the summary and
    manifest describe the new plan. Without it a folder of another sweep is refused.
    """
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):
        raise UsageError("the sweep plans the same run twice")
    with ExitStack() as held:
        with backend:  # connect first: an unreachable scheduler must fail before any file
            done, ran = _run(tasks, backend=backend, out_dir=out_dir, specs=specs,
                             on_result=on_result, on_note=on_note, replan=replan, held=held)
        records = [done[t.run_id] for t in tasks]
        if out_dir is not None:
            write_text_atomic(out_dir / SUMMARY, summary_csv(records))
            write_json_atomic(
                out_dir / MANIFEST,
                manifest(tasks, specs=specs, backend=backend, status="complete"),
            )
    return SweepOutcome(list(tasks), records, ran, len(tasks) - ran, out_dir)


def _run(
    tasks: Sequence[RunSpec],
    *,
    backend: Backend,
    out_dir: Path | None,
    specs: Sequence[dict[str, Any]],
    on_result: OnResult | None,
    on_note: OnNote | None,
    replan: bool,
    held: ExitStack,
) -> tuple[dict[str, Record], int]:
    """The runs of :func:`run_sweep` (the folder locked in ``held`` first): every record by
    run id, and how many ran now."""
    done: dict[str, Record] = {}
    if out_dir is not None:
        _make_folder(out_dir)
        held.enter_context(folder_lock(
            out_dir, name=LOCK, field="out",
            busy="another cogarch sweep is running in this folder; wait for it to end or "
            "choose another folder",
        ))
        _prepare(out_dir, tasks, replan=replan)
        done = _finished(out_dir, tasks, on_note or (lambda _text: None))
        write_json_atomic(
            out_dir / MANIFEST, manifest(tasks, specs=specs, backend=backend, status="running")
        )
    for task in tasks:
        if task.run_id in done and on_result is not None:
            on_result(task, done[task.run_id], True)
    # Longest runs first, so the pool does not end waiting on one long run; the order of
    # execution changes no result (each run depends only on its task).
    todo = sorted((t for t in tasks if t.run_id not in done), key=lambda t: -t.steps)
    ran = 0
    results = backend.map_unordered(todo)
    try:
        ran = _collect(results, out_dir, done, on_result)
    except BaseException:
        # Stopped (a signal, Ctrl-C) or a run failed: keep every run that had finished.
        close = getattr(results, "close", None)
        if close is not None:
            close()  # a generator: it sets aside what finished meanwhile
        if out_dir is not None:
            for task, record in getattr(backend, "finished_on_stop", list)():
                write_json_atomic(run_path(out_dir, task), seal(record))
        raise
    return done, ran


def _collect(
    results: Iterator[tuple[RunSpec, Record]],
    out_dir: Path | None,
    done: dict[str, Record],
    on_result: OnResult | None,
) -> int:
    """Seal, write and record each run as it finishes; how many ran."""
    ran = 0
    while True:
        try:
            task, record = next(results)
        except StopIteration:
            return ran
        except AgentError as exc:  # an agent of one's own broke the protocol: bad input
            raise AgentError(
                f"{exc} ({len(done)} finished runs are kept, rerun to resume)"
            ) from None
        except Exception as exc:
            raise SweepError(
                f"a run failed ({type(exc).__name__}: {exc}); "
                f"{len(done)} finished runs are kept, rerun to resume"
            ) from exc
        record = seal(record)
        if out_dir is not None:
            write_json_atomic(run_path(out_dir, task), record)
        done[task.run_id] = record
        ran += 1
        if on_result is not None:
            on_result(task, record, False)


def run_path(out_dir: Path, task: RunSpec) -> Path:
    return out_dir / RUNS / f"{task.run_id}.json"


def _make_folder(out_dir: Path) -> None:
    """Create the sweep folder and its ``runs/``; refuse a path that is not a folder."""
    if out_dir.exists() and not out_dir.is_dir():
        raise FieldError("out", "is a file, expected a folder", value=str(out_dir))
    try:
        (out_dir / RUNS).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FieldError(
            "out", f"cannot create it ({exc.strerror or exc})", value=str(out_dir)
        ) from None


def _prepare(out_dir: Path, tasks: Sequence[RunSpec], *, replan: bool = False) -> None:
    """Refuse a folder that holds a different sweep; drop stray temporaries (the folder is
    made and locked: no other sweep writes it)."""
    old = out_dir / MANIFEST
    if old.exists() or old.is_symlink():
        planned = _planned_runs(old)  # read even when replanning: a damaged file is an error
        if not replan and planned != [t.run_id for t in tasks]:
            raise FieldError(
                "out",
                "holds a different sweep (other scenarios, agents, seeds or steps); "
                "choose another folder or remove it",
                value=str(out_dir),
            )
    for folder in (out_dir / RUNS, out_dir):
        for stray in folder.glob(TEMP_PREFIX + "*"):
            if stray.is_dir() and not stray.is_symlink():
                continue  # no temporary of ours is a folder: someone else's, left alone
            stray.unlink(missing_ok=True)


def _planned_runs(path: Path) -> list[Any]:
    """The run ids an existing manifest lists; a file that is no sweep manifest is an error."""
    why = None
    try:
        raw = read_regular_bytes(path, MAX_RUN_FILE_BYTES)
        data = loads_json(raw, source=str(path), error=ValueError)
        if not (isinstance(data, dict) and data.get("kind") == "cogarch-sweep"):
            why = "not a cogarch sweep manifest"
        elif not isinstance(data.get("runs"), list):
            why = "its 'runs' is not a list"
        else:
            return list(data["runs"])
    except IsADirectoryError:
        why = "is a folder"
    except OSError as exc:
        why = f"cannot be read ({exc.strerror or exc})"
    except ValueError as exc:
        why = str(exc).removeprefix(f"{path}: ").removeprefix(f"{path}:")
    raise FieldError(
        "out",
        f"{path.name} is damaged or foreign ({why}); "
        "remove it (the run files are kept and checked) or choose another folder",
        value=str(path.parent),
    )


def _finished(out_dir: Path, tasks: Sequence[RunSpec], note: OnNote) -> dict[str, Record]:
    """Records of the planned runs already on disk that pass the check; the rest are redone."""
    done: dict[str, Record] = {}
    for task in tasks:
        path = run_path(out_dir, task)
        if not (path.exists() or path.is_symlink()):
            continue
        if path.is_dir():
            raise UsageError(f"{path}: is a folder where the run's result file goes; remove it")
        special = output_problem(path)
        if special is not None:
            raise UsageError(f"{path}: {special}; the run's result file goes here, remove it")
        try:
            raw = read_regular_bytes(path, MAX_RUN_FILE_BYTES)
            record = loads_json(raw, source=path.name, error=ValueError)
            why = check_record(record, task)
        except (OSError, ValueError) as exc:
            why = f"cannot be read ({getattr(exc, 'strerror', None) or exc})"
        if why is None:
            done[task.run_id] = record
        else:
            note(f"{path}: redoing this run: {why}")
    return done


def _crafter(record: Record) -> dict[str, Any] | None:
    world = record.get("world")
    return world if isinstance(world, dict) and world.get("kind") == "crafter" else None


def summary_columns(records: Sequence[Record]) -> tuple[str, ...]:
    """The summary's columns: :data:`SUMMARY_COLUMNS`, and :data:`CRAFTER_COLUMNS` when a
    record played Crafter."""
    crafter = any(_crafter(r) is not None for r in records)
    return SUMMARY_COLUMNS + (CRAFTER_COLUMNS if crafter else ())


def summary_rows(records: Sequence[Record]) -> list[dict[str, Any]]:
    """The summary's rows: the deterministic fields of each record."""
    columns = summary_columns(records)
    rows = []
    for r in records:
        graph = r.get("graph") or {}
        row = {k: r.get(k) for k in columns}
        row["graph_nodes"], row["graph_edges"] = graph.get("nodes"), graph.get("edges")
        if (world := _crafter(r)) is not None:
            for column in CRAFTER_COLUMNS:
                row[column] = world.get(column.removeprefix("crafter_"))
        rows.append(row)
    return rows


def summary_csv(records: Sequence[Record]) -> str:
    """``summary.csv`` text; an empty cell means null (never learned, never converged)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=summary_columns(records), lineterminator="\n")
    writer.writeheader()
    for row in summary_rows(records):
        writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return buf.getvalue()


def versions(*, dask: bool = False) -> dict[str, str]:
    """Versions that can change a result (and the backend's, when Dask ran it)."""
    names = ["numpy", "networkx", "pydantic"] + (["dask", "distributed"] if dask else [])
    out = {"cogarch": __version__, "python": platform.python_version()}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "missing"
    return out


def manifest(
    tasks: Sequence[RunSpec], *, specs: Sequence[dict[str, Any]], backend: Backend, status: str
) -> dict[str, Any]:
    """What the sweep was: its specs, scenario hashes and lengths, agent parameters, versions."""
    from cogarch.scenario.model import Scenario

    scenarios: dict[str, Any] = {}
    for t in tasks:
        if t.scenario_name in scenarios:
            continue
        sc = Scenario.model_validate(t.scenario)
        runs = {u.label: u for u in tasks if u.scenario_name == t.scenario_name}
        scenarios[t.scenario_name] = {
            "hash": t.scenario_hash,
            "default_steps": sc.steps,
            "rules": len(sc.rules),
            "agent_params": {
                label: runs[label].params(sc).model_dump(mode="json") for label in sorted(runs)
            },
        }
    return {
        "format": 1,
        "kind": "cogarch-sweep",
        "status": status,
        "specs": list(specs),
        "backend": {"name": backend.name, "workers": getattr(backend, "workers", 1)},
        "versions": versions(dask=backend.name == "dask"),
        "scenarios": scenarios,
        "runs": [t.run_id for t in tasks],
    }
