"""Option parsing the run commands share: lists, seeds, ``--set``, backends, progress bars."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import typer

from cogarch.cli.common import err_console
from cogarch.errors import UsageError
from cogarch.scenario.model import MAX_LEVELS

SET_HELP = "Agent parameter KEY=VALUE (or AGENT.KEY=VALUE); repeatable."
#: What a SCENARIO argument takes, as every command's help says it.
SCENARIO_HELP = (
    f"A scenario file (.yaml) or a built-in chain paper-N, N from 1 to {MAX_LEVELS} (the "
    "paper's sizes: paper-6, paper-10, paper-14, paper-18)."
)


def agent_help(default: str = "ml") -> str:
    """``--agent``'s help, from the registry: every agent, presets, and one's own."""
    from cogarch.agents import AGENTS

    names = [default, *(name for name in AGENTS if name != default)]
    extra = [e.name for e in AGENTS.values() if e.summary.endswith("extra rl")]
    needs = f" ({' and '.join(extra)} need the rl extra)" if extra else ""
    return (
        f"Agent: {', '.join(names)}{needs}; NAME@PRESET for a preset, e.g. ml@extended; "
        "package.module:Class for an agent of your own."
    )


# The options several commands declare, each declared here once, as the metadata of a
# parameter's ``Annotated[TYPE, ...]`` (typer copies it for each use); the default is the
# parameter's own ``= VALUE``.
def workers_option(*, help: str = "Parallel runs (default: CPU count).") -> Any:
    """``--workers/-w N``: how many runs at once."""
    return typer.Option("--workers", "-w", help=help)


def backend_option() -> Any:
    """``--backend local|dask``."""
    return typer.Option("--backend", help="local (process pool) or dask.")


def scheduler_option(*, help: str = "Dask scheduler address.") -> Any:
    """``--scheduler ADDRESS`` of a Dask cluster."""
    return typer.Option("--scheduler", help=help)


def connect_timeout_option() -> Any:
    """``--connect-timeout SECONDS`` for the Dask scheduler."""
    return typer.Option("--connect-timeout", help="Seconds to wait for the Dask scheduler.")


def set_option() -> Any:
    """``--set KEY=VALUE``, repeatable: agent parameters."""
    return typer.Option("--set", help=SET_HELP)


def mode_option() -> Any:
    """``--mode normal|graded``, defaulting to the scenario file's."""
    return typer.Option("--mode", help="normal or graded (default: the file's).")


def seed_list_option() -> Any:
    """``--seed-list LIST``: explicit seeds."""
    return typer.Option("--seed-list", help="Explicit seeds, e.g. 1,2,3.")


def seeds_option(*, help: str = "Number of seeds.") -> Any:
    """``--seeds K``: how many seeds, derived from ``--base-seed``."""
    return typer.Option("--seeds", help=help)


def base_seed_option(*, help: str = "Root of the derived seeds.") -> Any:
    """``--base-seed S``: the root the seeds of ``--seeds`` are derived from."""
    return typer.Option("--base-seed", help=help)


def steps_option(*, help: str = "Steps per run (default: each scenario's).") -> Any:
    """``--steps N``, defaulting to the scenario's own."""
    return typer.Option("--steps", help=help)


def quiet_option(*, help: str = "No progress bar, no table.") -> Any:
    """``--quiet/-q``: print nothing but errors and the closing lines."""
    return typer.Option("--quiet", "-q", help=help)


#: The options whose help every command shares, as parameter types.
BackendName = Annotated[str, backend_option()]
ConnectTimeout = Annotated[float, connect_timeout_option()]
ModeName = Annotated[str | None, mode_option()]
SeedList = Annotated[str | None, seed_list_option()]
SetValues = Annotated[list[str] | None, set_option()]


def split_names(value: str | None, flag: str) -> list[str] | None:
    """``"ml,falcon"`` -> ``["ml", "falcon"]``; None stays None; an empty list is an error."""
    if value is None:
        return None
    names = [v.strip() for v in value.split(",") if v.strip()]
    if not names:
        raise UsageError(f"{flag}: empty list")
    return names


def split_ints(value: str | None, flag: str) -> list[int] | None:
    names = split_names(value, flag)
    if names is None:
        return None
    try:
        return [int(v) for v in names]
    except ValueError:
        raise UsageError(f"{flag} {value!r}: expected integers separated by commas") from None


def seeds_from_flags(seeds: int | None, seed_list: str | None) -> int | list[int] | None:
    """The seeds ``--seeds K`` or ``--seed-list A,B,...`` ask for (not both), checked against
    the library's limits; None when neither flag is given."""
    from cogarch.scenario.model import SEED_BITS, check_seed_count, seed_in_range

    if seeds is not None and seed_list is not None:
        raise UsageError("give --seeds (a count) or --seed-list, not both")
    if seeds is not None:
        return check_seed_count(seeds)
    explicit = split_ints(seed_list, "--seed-list")
    if explicit is not None and not all(seed_in_range(s) for s in explicit):
        raise UsageError(f"--seed-list: seeds must be 0 to 2**{SEED_BITS} - 1")
    return explicit


def backend_from_flags(
    backend: str, workers: int | None, scheduler: str | None, timeout: float
) -> Any:
    from cogarch.experiments.backends import make_backend

    if timeout <= 0:
        raise UsageError(f"--connect-timeout {timeout:g}: expected a positive number of seconds")
    return make_backend(
        backend,
        workers=default_workers() if workers is None else workers,
        scheduler=scheduler,
        timeout=timeout,
    )


def default_workers() -> int:
    return os.cpu_count() or 1


@contextmanager
def progress_bar(total: int, what: str, *, quiet: bool) -> Iterator[Callable[..., None]]:
    """A rich progress bar over runs; yields the ``on_result`` callback that advances it.

    Only on a terminal: piped or redirected, a bar cannot be redrawn and would leave its last
    frame in the log (or a ``0/1`` frame before an error).
    """
    if quiet or not err_console.is_terminal:
        yield lambda task, record, skipped: None
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        TextColumn("{task.fields[last]}"),
        console=err_console,
        transient=False,
    ) as bar:
        job = bar.add_task(what, total=total, last="")
        skipped = 0

        def on_result(task: Any, record: dict[str, Any], was_skipped: bool) -> None:
            nonlocal skipped
            skipped += was_skipped
            note = f"{skipped} already done" if was_skipped else task.run_id
            bar.update(job, advance=1, last=note)

        yield on_result


def has_graph(records: Any) -> bool:
    """Whether the agent of these result records keeps a concept graph."""
    return any(r.get("graph") for r in records)


def fmt_stat(stat: Any, *, applies: bool = True) -> str:
    """``median [min-max] k/K`` of a step count over seeds, ``never 0/K``, or, for a measure
    that does not apply to the agent (``applies=False``), ``n/a (no graph)``."""
    from cogarch.experiments.aggregate import NO_GRAPH  # numpy: not at the CLI's start-up

    return stat.count_text() if applies else NO_GRAPH
