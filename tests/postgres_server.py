"""A throwaway PostgreSQL server for the tests: Debian's ``postgresql`` binaries, a data folder
and a Unix socket in a temporary folder, password authentication, torn down at the end.

PostgreSQL refuses to run as root, so under root the server runs as ``nobody`` (through
``runuser``); the tests connect over the socket as the server's superuser ``tuner``.
:func:`start` raises :class:`Unavailable` with the reason when no server can be started
(no binaries, no driver, no way to drop root), and the tests skip with it.
"""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

#: The superuser the tests connect as, and its password.
USER = "tuner"
PASSWORD = "s3cret-pw-4711"
#: Where Debian puts the server's binaries (newest version first).
BIN_GLOB = "/usr/lib/postgresql/*/bin"


class Unavailable(Exception):
    """No server can be started here (the reason is the message)."""


@dataclass(frozen=True)
class Server:
    """A running server: its socket folder and a URL maker."""

    socket_dir: Path

    def url(self, database: str = "postgres", *, password: str = PASSWORD,
            user: str = USER) -> str:
        return f"postgresql://{user}:{password}@/{database}?host={self.socket_dir}"

    def execute(self, sql: str, database: str = "postgres") -> None:
        """Run ``sql`` as the superuser (autocommit: CREATE DATABASE needs it)."""
        import psycopg

        with psycopg.connect(host=str(self.socket_dir), dbname=database, user=USER,
                             password=PASSWORD, autocommit=True) as conn:
            conn.execute(sql)  # type: ignore[arg-type]


def _bin() -> Path:
    found = sorted(glob.glob(BIN_GLOB), reverse=True)
    for folder in found:
        if (Path(folder) / "initdb").exists() and (Path(folder) / "pg_ctl").exists():
            return Path(folder)
    if shutil.which("initdb") and shutil.which("pg_ctl"):
        return Path(shutil.which("initdb") or "").parent
    raise Unavailable("PostgreSQL's initdb and pg_ctl are not installed (apt-get install "
                      "postgresql)")


def _as_server_user() -> list[str]:
    if os.geteuid() != 0:
        return []
    if shutil.which("runuser") is None:
        raise Unavailable("running as root and runuser is missing: cannot start PostgreSQL")
    return ["runuser", "-u", "nobody", "--"]


@contextmanager
def start() -> Iterator[Server]:
    """Start a server; stop it and remove its folder at the end."""
    try:
        import psycopg  # noqa: F401
    except ImportError:
        raise Unavailable("psycopg 3 is not installed (pip install 'cogarch[postgres]')") from None
    bindir = _bin()
    prefix = _as_server_user()
    root = Path(tempfile.mkdtemp(prefix="cogarch-pg-", dir="/tmp"))
    data, sock, log, pwfile = root / "data", root / "sock", root / "log", root / "pw"
    try:
        sock.mkdir()
        pwfile.write_text(PASSWORD + "\n")
        os.chmod(root, 0o755)
        if prefix:
            import pwd

            nobody = pwd.getpwnam("nobody")
            for path in (root, sock, pwfile):
                os.chown(path, nobody.pw_uid, nobody.pw_gid)
        env = {**os.environ, "LC_ALL": "C"}
        made = subprocess.run(
            [*prefix, str(bindir / "initdb"), "-D", str(data), "-U", USER, "-A", "scram-sha-256",
             "--pwfile", str(pwfile), "-E", "UTF8", "--no-sync"],
            capture_output=True, text=True, env=env, timeout=120,
        )
        if made.returncode != 0:
            raise Unavailable(f"initdb failed: {made.stderr.strip().splitlines()[-1:]}")
        started = subprocess.run(
            [*prefix, str(bindir / "pg_ctl"), "-D", str(data), "-l", str(log), "-w", "-t", "60",
             "-o", f"-k {sock} -c listen_addresses='' -c fsync=off", "start"],
            capture_output=True, text=True, env=env, timeout=120,
        )
        if started.returncode != 0:
            raise Unavailable(f"pg_ctl start failed: {started.stderr.strip()[-300:]}")
        try:
            yield Server(sock)
        finally:
            subprocess.run([*prefix, str(bindir / "pg_ctl"), "-D", str(data), "-m", "immediate",
                            "-w", "stop"], capture_output=True, env=env, timeout=120)
    finally:
        shutil.rmtree(root, ignore_errors=True)
