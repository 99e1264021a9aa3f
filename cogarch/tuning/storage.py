"""Where a study lives: its folder's own SQLite database, or a shared Optuna RDB storage.

- **The folder's database** (the default): ``DIR/study.db``, held by one command at a time
  through ``DIR/study.lock`` (:func:`folder_lock`); every path the study makes in its folder is
  a regular file or a new path, never a link followed out of it, a FIFO or a device
  (:func:`check_study_file`).
- **A shared storage** (``--storage URL``): PostgreSQL (through psycopg 3, the ``postgres``
  extra), MySQL or SQLite, which several ``cogarch tune`` processes, on one machine or many,
  work at once. No folder lock then: the database orders the workers, and a worker that dies
  is noticed by its missing heartbeat (:data:`HEARTBEAT_SECONDS`, :data:`GRACE_SECONDS`).
- **Bad input is one line**: an unreachable server, a wrong password, a database of another
  program, a URL of an unknown dialect or a driver that is not installed is a
  :class:`TuneError` naming the URL with its password masked (:func:`masked`), never
  SQLAlchemy's text or its web address.
"""

from __future__ import annotations

import os
import re
import stat
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.errors import CogarchError, FieldError

if TYPE_CHECKING:
    import optuna
    import sqlalchemy.engine

#: The name of the one study in a folder's ``study.db``.
STUDY_NAME = "cogarch-tune"
#: The folder's database and lock.
STUDY_DB = "study.db"
STUDY_LOCK = "study.lock"
#: Files SQLite may make next to the database (checked like the database itself).
SQLITE_COMPANIONS = ("-journal", "-wal", "-shm")
#: A shared storage's workers record a heartbeat this often while a trial runs (seconds)...
HEARTBEAT_SECONDS = 5
#: ... and a running trial whose heartbeat is older than this is a dead worker's (seconds).
GRACE_SECONDS = 30
#: Times a worker tries to open a new database whose tables another worker is making.
CREATE_ATTEMPTS = 5
#: Seconds to wait for a database server to answer.
CONNECT_TIMEOUT = 10
#: The storages a study may live in, and the driver each takes when the URL names none.
DIALECTS = {"postgresql": "psycopg", "mysql": None, "sqlite": None}
#: Tables Optuna's RDB storage makes; a database holding other tables and not these is
#: another program's.
OPTUNA_TABLES = frozenset({"studies", "trials", "version_info"})


class TuneError(CogarchError):
    """Bad input to a study: unknown agent, empty space, a database of another study."""


@dataclass(frozen=True)
class StudyPlace:
    """Where one study lives: ``folder`` (``best.yaml``, and the default database), the shared
    storage's ``url`` (None: ``folder/study.db``) and the study's ``name`` in it."""

    folder: Path
    url: str | None = None
    name: str = STUDY_NAME

    @property
    def shared(self) -> bool:
        """Whether the study is in a storage other processes may work at the same time."""
        return self.url is not None

    def shown(self) -> str:
        """The database as messages name it: the folder's file, or the URL with its password
        masked and the study's name."""
        if self.url is None:
            return str(self.folder / STUDY_DB)
        return f"{masked(self.url)} (study {self.name!r})"


def masked(url: str) -> str:
    """``url`` with its password replaced by ``***`` (also when SQLAlchemy cannot parse it)."""
    try:
        from sqlalchemy.engine import make_url

        return make_url(url).render_as_string(hide_password=True)
    except Exception:  # not a URL SQLAlchemy parses: mask whatever sits between : and @
        return re.sub(r"(://[^:/@]*:)[^@]*@", r"\1***@", url)


def check_study_file(path: Path) -> None:
    """Refuse ``path`` unless it is a regular file or does not exist: a symbolic link (even a
    dangling one, whose target opening it would create outside the folder), a folder, a FIFO,
    a device or a socket is a :class:`TuneError`."""
    from cogarch.files.regular import file_kind

    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise TuneError(f"{path}: cannot be read ({exc.strerror})") from None
    if stat.S_ISLNK(st.st_mode):
        raise TuneError(
            f"{path}: a symbolic link; a study's files must be regular files in its folder "
            "(remove it, or give another --out)"
        )
    kind = file_kind(st.st_mode)
    if kind is not None:
        raise TuneError(
            f"{path}: is {kind}, not a study file (remove it, or give another --out)"
        )


@contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold ``folder/study.lock`` while the study runs (two commands may not both run the
    folder's study), and remove it at the end: :func:`cogarch.files.lock.folder_lock`, with
    the study files' own check first and a study's wording for a refused lock."""
    from cogarch.files import lock

    path = folder / STUDY_LOCK
    check_study_file(path)
    try:
        held = lock.acquire(folder, name=STUDY_LOCK, field="--out",
                            busy="another cogarch tune is running this study")
    except FieldError as exc:  # a link or special file swapped in since the check, or busy
        raise TuneError(f"{folder}: {exc.reason}") from None
    try:
        yield
    finally:
        lock.release(held)


def parse_url(url: str) -> sqlalchemy.engine.URL:
    """``--storage URL`` as SQLAlchemy's URL, its dialect one of :data:`DIALECTS` and its
    driver installed (``postgresql://`` means psycopg 3, the ``postgres`` extra's driver)."""
    import sqlalchemy.exc
    from sqlalchemy.engine import make_url

    shown = masked(url)
    try:
        parsed = make_url(url)
    except (sqlalchemy.exc.ArgumentError, ValueError):
        raise TuneError(
            f"--storage {shown}: not a database URL (expected DIALECT://USER:PASSWORD@HOST/"
            "DATABASE, e.g. postgresql://tuner:PASSWORD@db.example/studies)"
        ) from None
    backend = parsed.get_backend_name()
    if backend == "postgres":
        backend = "postgresql"
    if backend not in DIALECTS:
        raise TuneError(
            f"--storage {shown}: unknown database dialect {backend!r} (expected "
            f"{', '.join(DIALECTS)})"
        )
    if parsed.get_driver_name() == parsed.get_backend_name() and DIALECTS[backend]:
        parsed = parsed.set(drivername=f"{backend}+{DIALECTS[backend]}")
    try:
        parsed.get_dialect().import_dbapi()
    except sqlalchemy.exc.NoSuchModuleError:
        raise TuneError(
            f"--storage {shown}: unknown database driver {parsed.drivername!r}"
        ) from None
    except ImportError as exc:
        raise TuneError(_missing_driver(shown, backend, exc)) from None
    return parsed


def _missing_driver(shown: str, backend: str, exc: ImportError) -> str:
    module = getattr(exc, "name", None) or "its driver"
    if backend == "postgresql":
        hint = "pip install 'cogarch[postgres]' (psycopg 3)"
    else:
        hint = f"install a Python driver for {backend} and name it in the URL ({backend}+DRIVER://)"
    return f"--storage {shown}: the database driver {module!r} is not installed: {hint}"


def engine_options(url: sqlalchemy.engine.URL) -> dict[str, Any]:
    """Connection options: wait :data:`CONNECT_TIMEOUT` for a server, and for SQLite wait for
    a reader (optuna-dashboard) holding the file rather than fail."""
    backend = url.get_backend_name()
    if backend == "sqlite":
        return {"connect_args": {"timeout": 60}}
    if backend == "postgresql" and url.get_driver_name() == "psycopg":
        return {"connect_args": {"connect_timeout": CONNECT_TIMEOUT}, "pool_pre_ping": True}
    if backend == "mysql":
        return {"connect_args": {"connect_timeout": CONNECT_TIMEOUT}, "pool_pre_ping": True}
    return {"pool_pre_ping": True}


def database_error(exc: BaseException, shown: str, password: str | None = None) -> TuneError:
    """One line for a database failure: what the driver said (its first line, the password
    and any web address removed), or what an authentication or missing-database code means;
    never SQLAlchemy's own text, its SQL or its web address."""
    if isinstance(exc, ImportError):
        return TuneError(f"{shown}: the database driver is not installed ({exc.name or exc})")
    orig = getattr(exc, "orig", None)
    code = getattr(orig, "sqlstate", None) or getattr(orig, "pgcode", None)
    if code in ("28P01", "28000"):
        why = "the server refused the user or password"
    elif code == "3D000":
        why = "the server has no such database"
    else:
        source = orig if orig is not None else exc
        text = str(source).strip()
        lines = text.splitlines()
        why = re.sub(r"\s*\(Background on this error at:[^)]*\)", "", lines[0] if lines else text)
        why = re.sub(r"https?://\S+", "", why).strip() or type(source).__name__
        if password:
            why = why.replace(password, "***")
    return TuneError(f"{shown}: cannot use the study's database: {why}")


def _tables(url: sqlalchemy.engine.URL, options: dict[str, Any]) -> list[str]:
    """The tables in the database at ``url`` (connecting once, then letting go)."""
    import sqlalchemy

    engine = sqlalchemy.create_engine(url, **options)
    try:
        with engine.connect() as conn:
            return list(sqlalchemy.inspect(conn).get_table_names())
    finally:
        engine.dispose()


def open_storage(
    place: StudyPlace,
    *,
    on_stale: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None = None,
) -> optuna.storages.RDBStorage:
    """Optuna's RDB storage for ``place``, after checking what it is.

    The folder's ``study.db`` (and SQLite's companion files) must be regular files or new; a
    database that holds tables and not Optuna's belongs to another program and is refused
    rather than given Optuna's tables. A shared storage records heartbeats, and ``on_stale``
    is called for each trial a dead worker left running once another worker fails it.
    """
    import optuna
    import sqlalchemy.exc

    if place.url is None:
        db = place.folder / STUDY_DB
        for path in (db, *(db.with_name(db.name + s) for s in SQLITE_COMPANIONS)):
            check_study_file(path)
        url = parse_url(f"sqlite:///{db.resolve()}")
    else:
        url = parse_url(place.url)
    shown = place.shown()
    options = engine_options(url)
    try:
        tables = _tables(url, options)
        if tables and not OPTUNA_TABLES <= set(tables):
            some = ", ".join(sorted(tables)[:5]) + (", ..." if len(tables) > 5 else "")
            raise TuneError(
                f"{shown}: a database of another program (tables {some}); give an empty "
                "database or one of Optuna's"
            )
        heartbeat: dict[str, Any] = {}
        if place.shared:
            heartbeat = {"heartbeat_interval": HEARTBEAT_SECONDS, "grace_period": GRACE_SECONDS,
                         "heartbeat_stale_trial_callback": on_stale}
        for attempt in range(CREATE_ATTEMPTS):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                    return optuna.storages.RDBStorage(
                        url.render_as_string(hide_password=False), engine_kwargs=options,
                        **heartbeat,
                    )
            except (sqlalchemy.exc.IntegrityError, sqlalchemy.exc.ProgrammingError):
                # two workers creating Optuna's tables at one moment: the loser finds them made
                if attempt + 1 == CREATE_ATTEMPTS:
                    raise
                time.sleep(0.2 * (attempt + 1))
        raise AssertionError("unreachable")
    except TuneError:
        raise
    except (sqlalchemy.exc.SQLAlchemyError, ImportError, RuntimeError, ValueError) as exc:
        raise database_error(exc, shown, url.password) from None


__all__ = [
    "STUDY_DB",
    "STUDY_LOCK",
    "STUDY_NAME",
    "StudyPlace",
    "TuneError",
    "check_study_file",
    "database_error",
    "folder_lock",
    "masked",
    "open_storage",
    "parse_url",
]
