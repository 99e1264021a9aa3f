"""Checkpoint files: a run's whole state at a step, signed, so a killed run continues exactly.

A checkpoint holds everything the rest of a run depends on: the world (its generator, pains,
availabilities, graded stage), the agent (tables, graphs, its generator, its schedule), the
pain summary so far (:mod:`cogarch.run.pain`) and the evaluation's state.
:func:`cogarch.run.loop.run_spec` writes one every ``every`` steps and continues from one,
through the same path for every agent; the result record, saved graph and trace file of the
continued run are byte-identical to an uninterrupted run's (``tests/test_checkpoint.py`` kills
runs at random steps to show it).

Format and why: the state is a pickle, because the agents' state is arbitrary Python (networkx
graphs, numpy generators, dicts of arrays) and one generic path keeps every agent, including
agents of one's own, checkpointable without a per-agent serializer that could drift from the
agent. Unpickling runs code, so a pickle is never read blindly: the file is signed with
HMAC-SHA256 under a per-user secret key (:func:`checkpoint_key`, a 0600 file created on first
use; a key others can read or write is refused, as ssh refuses such keys), and only a file
whose signature verifies is unpickled. Anyone who can write the key file can already run code
as that user, so a checkpoint from anyone else (a shared folder, a download) is refused, as is
a damaged or truncated one. The signature covers a JSON header that binds the file to its run
(scenario hash, agent and parameters, mode, seed, steps, cogarch's version and a digest of its
source files); the header is read (strict JSON, no pickle) and compared first, so a checkpoint
of another run gets a message naming what differs. Checkpoints are for continuing a run on the
same installation, not for exchanging results (result files and graphs are for that). Writes
are atomic (temporary + rename).

The deep agents (dqn, ppo) set ``checkpoints = False``: their networks draw from torch's global
generators, which are not part of the agent, so a continued run would not be identical; they
refuse ``--checkpoint`` rather than continue differently.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import secrets
import shlex
import stat
import struct
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from cogarch import __version__
from cogarch.errors import CogarchError
from cogarch.files.atomic import atomic_path, output_error
from cogarch.files.strictjson import loads_json
from cogarch.files.regular import open_regular, read_capped, read_regular_bytes

MAGIC = b"COGARCH-CHECKPOINT\n"
FORMAT_VERSION = 1
#: Environment variable naming the key file (default: under XDG_STATE_HOME).
KEY_ENV = "COGARCH_CHECKPOINT_KEY"
_LEN = struct.Struct(">Q")
_TAG = hashlib.sha256().digest_size
#: Largest checkpoint header (the JSON part); the state itself is bounded by the run.
MAX_HEADER_BYTES = 1 * 2**20
#: Largest checkpoint file read: far above any run's state (a 1,000-level falcon run's is
#: tens of MB), and a cap, so a link to ``/dev/zero`` cannot fill the memory.
MAX_CHECKPOINT_BYTES = 2048 * 2**20
#: Default steps between checkpoints: a paper run's checkpoint costs a few milliseconds.
CHECKPOINT_EVERY = 1_000


class CheckpointError(CogarchError):
    """A checkpoint that cannot be used: another run's, damaged, unsigned, or unreadable."""


@cache
def code_digest() -> str:
    """SHA-256 over cogarch's own source files: a checkpoint continues only with the same code."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode("utf-8") + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def key_path() -> Path:
    """Where the signing key lives: ``$COGARCH_CHECKPOINT_KEY``, else the XDG state folder."""
    explicit = os.environ.get(KEY_ENV)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local",
                                                            "state")
    return Path(base) / "cogarch" / "checkpoint.key"


def checkpoint_key() -> bytes:
    """The per-user secret that signs checkpoints; created (mode 0600) on first use.

    An existing key is used only when it is private, as ssh treats its keys: a regular file,
    owned by this user, neither readable nor writable by group or others. Whoever can read the
    key can sign a checkpoint that runs code on ``--resume``, so a shared key is refused.
    """
    path = key_path()
    key = _read_key(path)
    if len(key) >= 32:
        return key
    try:
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:  # another process made it meanwhile, or it is too short
        if path.is_symlink() and not path.exists():  # never created through a link
            raise CheckpointError(
                f"checkpoint key {path}: a symlink to {os.readlink(path)}, which does not "
                "exist; point it at your key or remove it to make a new one"
            ) from None
        key = _read_key(path)
        if len(key) >= 32:
            return key
        raise CheckpointError(
            f"checkpoint key {path}: shorter than 32 bytes; remove it to make a new one "
            "(existing checkpoints then no longer verify)"
        ) from None
    except OSError as exc:
        raise CheckpointError(f"checkpoint key {path}: cannot create: {exc.strerror}") from None
    key = secrets.token_bytes(32)
    with os.fdopen(fd, "wb") as fh:
        fh.write(key)
    return key


#: Largest key file read (a key is 32 bytes; more is not a key of ours).
_MAX_KEY_BYTES = 4096


def _read_key(path: Path) -> bytes:
    """The bytes of the key file (empty when there is none), refused unless it is private."""
    try:
        with open_regular(path) as fh:
            st = os.fstat(fh.fileno())
            problem = _key_problem(st.st_mode, st.st_uid)
            if problem is not None:
                raise CheckpointError(
                    f"checkpoint key {path}: {problem}; whoever can read or change it can make "
                    f"a checkpoint that runs code here, so it is not used; fix it with: "
                    f"chmod 600 {shlex.quote(str(path))}"
                    + ("" if st.st_uid == _uid() else " (and chown it to yourself)")
                    + ", or remove it to make a new key"
                )
            data = read_capped(fh, _MAX_KEY_BYTES)
    except FileNotFoundError:
        return b""
    except OSError as exc:
        raise CheckpointError(f"checkpoint key {path}: cannot read: {exc.strerror}") from None
    if data is None:
        raise CheckpointError(f"checkpoint key {path}: larger than {_MAX_KEY_BYTES} bytes")
    return data


def _uid() -> int:
    return os.getuid() if hasattr(os, "getuid") else -1


def _key_problem(mode: int, uid: int) -> str | None:
    """Why a key file with ``mode`` owned by ``uid`` is not private, or None."""
    if not hasattr(os, "getuid"):
        return None  # no POSIX modes to check (Windows)
    if uid != _uid():
        return f"owned by user {uid}, not by you"
    if mode & 0o077:
        return f"mode {stat.S_IMODE(mode):04o} lets group or others read or write it"
    return None


def _sign(key: bytes, header: bytes, state: bytes) -> bytes:
    mac = hmac.new(key, MAGIC, hashlib.sha256)
    mac.update(_LEN.pack(len(header)) + header + _LEN.pack(len(state)))
    mac.update(state)
    return mac.digest()


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint's header (``step``, ``run`` binding, ``extra``) and its pickled state."""

    header: dict[str, Any]
    state: bytes

    @property
    def step(self) -> int:
        return int(self.header["step"])


def write_checkpoint(path: Path, *, header: dict[str, Any], state: bytes) -> None:
    """Write a signed checkpoint, whole or nothing."""
    head = json.dumps(
        {"format": "cogarch-checkpoint", "version": FORMAT_VERSION, **header},
        allow_nan=False, sort_keys=True, separators=(",", ":"),
    ).encode("utf-8")
    tag = _sign(checkpoint_key(), head, state)
    with atomic_path(path) as tmp, tmp.open("wb") as fh:
        fh.write(MAGIC + _LEN.pack(len(head)) + head + _LEN.pack(len(state)))
        fh.write(state)
        fh.write(tag)


def read_checkpoint(path: Path, *, binding: dict[str, Any]) -> Checkpoint:
    """Read ``path``, refuse it unless it belongs to ``binding``'s run and its signature holds."""
    try:
        raw = read_regular_bytes(path, MAX_CHECKPOINT_BYTES)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except IsADirectoryError:
        raise CheckpointError(f"{path}: is a folder, not a checkpoint") from None
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read: {exc.strerror}") from None
    except ValueError as exc:
        raise CheckpointError(f"{path}: {exc}, not a checkpoint of this cogarch") from None
    if not raw.startswith(MAGIC):
        raise CheckpointError(f"{path}: not a cogarch checkpoint")
    at = len(MAGIC)
    head_len, at = _length(raw, at, path)
    if head_len > MAX_HEADER_BYTES or at + head_len > len(raw):
        raise CheckpointError(f"{path}: truncated or damaged checkpoint (header)")
    head = raw[at : at + head_len]
    at += head_len
    header = loads_json(head, source=str(path), error=CheckpointError)
    if not isinstance(header, dict) or header.get("format") != "cogarch-checkpoint":
        raise CheckpointError(f"{path}: not a cogarch checkpoint (bad header)")
    if header.get("version") != FORMAT_VERSION:
        raise CheckpointError(
            f"{path}: checkpoint format {header.get('version')!r} is not supported "
            f"(this cogarch reads {FORMAT_VERSION})"
        )
    _check_binding(path, header, binding)
    state_len, at = _length(raw, at, path)
    if at + state_len + _TAG != len(raw):
        raise CheckpointError(f"{path}: truncated or damaged checkpoint (state)")
    state = raw[at : at + state_len]
    if not hmac.compare_digest(raw[at + state_len :], _sign(checkpoint_key(), head, state)):
        raise CheckpointError(
            f"{path}: signature does not verify: the file is damaged or was not written by "
            f"this user's cogarch (key {key_path()}); it is not read"
        )
    step = header.get("step")
    if not isinstance(step, int) or isinstance(step, bool) or not 0 <= step:
        raise CheckpointError(f"{path}: bad step in checkpoint header")
    return Checkpoint(header, state)


def _length(raw: bytes, at: int, path: Path) -> tuple[int, int]:
    if at + _LEN.size > len(raw):
        raise CheckpointError(f"{path}: truncated or damaged checkpoint")
    return _LEN.unpack_from(raw, at)[0], at + _LEN.size


#: Binding fields, in the order they are compared, with how a mismatch is named.
_WHAT = {
    "cogarch": "cogarch version",
    "code": "cogarch's source files (same version, changed code)",
    "scenario": "scenario",
    "scenario_hash": "scenario contents",
    "agent": "agent",
    "params": "agent parameters",
    "mode": "mode",
    "seed": "seed",
    "steps": "steps",
    "extra": "outputs and warm start",
}


def run_binding(spec: Any, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """What a checkpoint of ``spec`` (a :class:`~cogarch.run.spec.RunSpec`) is bound to."""
    return {
        "cogarch": __version__,
        "code": code_digest(),
        "scenario": spec.scenario_name,
        "scenario_hash": spec.scenario_hash,
        "agent": spec.label,
        "params": spec.set_params(),
        "mode": spec.mode,
        "seed": spec.seed,
        "steps": spec.steps,
        "extra": dict(extra or {}),
    }


def _check_binding(path: Path, header: dict[str, Any], binding: dict[str, Any]) -> None:
    run = header.get("run")
    if not isinstance(run, dict):
        raise CheckpointError(f"{path}: not a cogarch checkpoint (no run in its header)")
    for key, what in _WHAT.items():
        if run.get(key) != binding.get(key):
            if key in ("code", "scenario_hash"):
                shown = "differ"
            else:
                shown = f"{_short(run.get(key))} there, {_short(binding.get(key))} here"
            raise CheckpointError(
                f"{path}: checkpoint of another run ({what}: {shown}); give the command that "
                "wrote it, or start afresh with --checkpoint"
            )


def _short(value: Any) -> str:
    from cogarch.text import clip, escape_controls

    return escape_controls(clip(json.dumps(value, sort_keys=True), 200))


def remove_checkpoint(path: Path) -> None:
    """Remove a finished run's checkpoint (its run needs it no more)."""
    try:
        Path(path).unlink(missing_ok=True)
    except OSError as exc:
        raise output_error(Path(path), exc) from None
