"""Where runs execute: in this process, on a local process pool, or on a Dask cluster.

Every backend maps :func:`cogarch.experiments.tasks.execute` over tasks and yields
``(task, record)`` as runs finish (in any order). A run's result depends only on its task, so
every backend gives the same records for the same sweep; only the timing fields differ.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from cogarch.run.record import Record
from cogarch.errors import FieldError
from cogarch.experiments.tasks import execute
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import check_workers

Execute = Callable[[RunSpec], Record]

#: Seconds to wait for a Dask scheduler before giving up (an unreachable address fails fast).
DEFAULT_CONNECT_TIMEOUT = 10.0


class Backend(Protocol):
    """Runs tasks; a context manager so pools and clients are always shut down."""

    name: str

    def map_unordered(
        self, tasks: Iterable[RunSpec], fn: Execute = execute
    ) -> Iterator[tuple[RunSpec, Record]]: ...

    def __enter__(self) -> Backend: ...

    def __exit__(self, *exc: object) -> None: ...


class SerialBackend:
    """Runs every task in this process, one after the other (``--workers 1``)."""

    name = "serial"

    def map_unordered(
        self, tasks: Iterable[RunSpec], fn: Execute = execute
    ) -> Iterator[tuple[RunSpec, Record]]:
        for task in tasks:
            yield task, fn(task)

    def __enter__(self) -> SerialBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        return None


def end_with_parent(parent: int) -> None:
    """In a pool worker: die when ``parent`` does (even by kill -9), instead of lingering.

    Linux asks the kernel (``PR_SET_PDEATHSIG``); elsewhere a daemon thread polls the parent.
    Ctrl-C (SIGINT to the whole process group) is left to the parent, which stops the workers
    itself: a worker interrupted mid-run would only print a traceback.
    """
    import signal
    import sys
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
        if os.getppid() != parent:  # the parent died before prctl took effect
            os._exit(1)
        return

    def watch() -> None:
        import time

        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _start_resource_tracker() -> None:
    """Start multiprocessing's resource tracker with SIGHUP ignored (the disposition survives
    its exec), before any worker: a hangup of the process group would otherwise kill it, and
    the tracker started in its place prints ``KeyError: '/mp-...'`` tracebacks for the
    semaphores it never saw. It still ends when this process does (its pipe closes)."""
    import signal
    import threading

    if not hasattr(signal, "SIGHUP") or threading.current_thread() is not threading.main_thread():
        return  # no SIGHUP (Windows), or signal handlers cannot be set from this thread
    from multiprocessing import resource_tracker

    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        resource_tracker.ensure_running()
    finally:
        signal.signal(signal.SIGHUP, old)


class LocalBackend:
    """A pool of ``workers`` processes on this machine.

    Processes are started with ``spawn`` (not ``fork``): the parent runs a progress-bar thread,
    and a forked child could inherit a lock that thread holds. At most ``2 * workers`` tasks are
    in flight, so a stopped sweep loses little work and memory stays flat.
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        self.workers = check_workers(workers)
        self._pool: ProcessPoolExecutor | None = None
        self._stopped: list[tuple[RunSpec, Record]] = []

    def __enter__(self) -> LocalBackend:
        _start_resource_tracker()
        ctx = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=ctx,
            initializer=end_with_parent,
            initargs=(os.getpid(),),
        )
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            if exc and exc[0] is not None:
                # Stopped (a signal, Ctrl-C, a failed run): end the runs in flight now rather
                # than wait for them (minutes, and their results would be thrown away).
                for process in list(getattr(self._pool, "_processes", {}).values()):
                    if process.is_alive():
                        process.terminate()
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._stopped = []

    def finished_on_stop(self) -> list[tuple[RunSpec, Record]]:
        """Runs that had finished, but were not yet handed over, when the mapping was stopped."""
        return list(self._stopped)

    def map_unordered(
        self, tasks: Iterable[RunSpec], fn: Execute = execute
    ) -> Iterator[tuple[RunSpec, Record]]:
        assert self._pool is not None, "use LocalBackend as a context manager"
        pending: dict[Future[Record], RunSpec] = {}
        queue = iter(tasks)
        limit = 2 * self.workers

        def top_up() -> None:
            for task in queue:
                pending[self._pool.submit(fn, task)] = task  # type: ignore[union-attr]
                if len(pending) >= limit:
                    break

        self._stopped = []
        try:
            top_up()
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    task = pending.pop(fut)
                    yield task, fut.result()
                top_up()
        except BaseException:  # stopped: keep what finished, for the caller to save
            self._stopped = [
                (task, fut.result())
                for fut, task in pending.items()
                if fut.done() and not fut.cancelled() and fut.exception() is None
            ]
            raise


class DaskBackend:
    """A Dask cluster: an existing scheduler at ``address``, or a local cluster when None.

    Workers need ``cogarch`` importable (same version); results come back to this process,
    which writes every file, so workers need no shared disk.
    """

    name = "dask"

    def __init__(
        self, address: str | None, *, workers: int = 1, timeout: float = DEFAULT_CONNECT_TIMEOUT
    ) -> None:
        self.address, self.workers, self.timeout = address, workers, timeout
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskBackend:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise FieldError(
                "backend", "dask needs dask and distributed: pip install 'cogarch[dask]'"
            ) from None
        if self.address is None:
            self._cluster = LocalCluster(
                n_workers=self.workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            self._client = Client(self._cluster)
            return self
        try:
            self._client = Client(self.address, timeout=self.timeout)
        except (OSError, TimeoutError) as exc:
            raise FieldError(
                "scheduler",
                f"cannot reach a Dask scheduler within {self.timeout:g} s "
                f"({type(exc).__name__}: {exc})",
                value=str(self.address),
            ) from None
        except ValueError as exc:  # a malformed address
            raise FieldError("scheduler", str(exc), value=str(self.address)) from None
        except Exception as exc:  # something answered, but it is not a Dask scheduler
            raise FieldError(
                "scheduler",
                f"not a usable Dask scheduler ({type(exc).__name__}: {str(exc)[:200]})",
                value=str(self.address),
            ) from None
        return self

    @property
    def client(self) -> Any:
        """The ``distributed`` client while the backend is entered (for tasks other than
        runs: a tuning study's workers)."""
        assert self._client is not None, "use DaskBackend as a context manager"
        return self._client

    def __exit__(self, *exc: object) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def map_unordered(
        self, tasks: Iterable[RunSpec], fn: Execute = execute
    ) -> Iterator[tuple[RunSpec, Record]]:
        from distributed import as_completed

        assert self._client is not None, "use DaskBackend as a context manager"
        tasks = list(tasks)
        if not tasks:
            return
        # pure=False: equal tasks are still separate runs; the key keeps the task's id readable.
        futures = [
            self._client.submit(fn, t, pure=False, key=f"cogarch-{t.run_id}-{i}")
            for i, t in enumerate(tasks)
        ]
        by_key = {f.key: t for f, t in zip(futures, tasks, strict=True)}
        for fut, record in as_completed(futures, with_results=True):
            yield by_key[fut.key], record


def make_backend(
    name: str,
    *,
    workers: int,
    scheduler: str | None = None,
    timeout: float = DEFAULT_CONNECT_TIMEOUT,
) -> Backend:
    """The backend for ``--backend NAME``: ``local`` (``--workers 1``: in-process) or ``dask``."""
    check_workers(workers)
    if name == "local":
        if scheduler is not None:
            raise FieldError("scheduler", "only applies to backend dask")
        return SerialBackend() if workers == 1 else LocalBackend(workers)
    if name == "dask":
        import importlib.util

        if importlib.util.find_spec("distributed") is None:  # say so now, before any output
            raise FieldError(
                "backend", "dask needs dask and distributed: pip install 'cogarch[dask]'"
            )
        return DaskBackend(scheduler, workers=workers, timeout=timeout)
    raise FieldError("backend", "expected local or dask", value=repr(name))
