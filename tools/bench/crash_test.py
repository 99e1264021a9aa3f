"""Kill ``cogarch run --checkpoint`` and ``cogarch sweep`` at random moments, resume, compare.

Each case runs once uninterrupted, then again under kill -9 at seeded random moments (during
start-up, mid-run, while a checkpoint or an output is being written), each drawn as a fraction
of the uninterrupted run's wall time, so that kills land on fast and slow machines alike; each
time restarting with ``--resume`` (``run``) or the same command (``sweep``) until a restart
finishes. The
outputs must be byte-identical to the uninterrupted run's (result records minus their timing
keys), and nothing may be left behind: no temporaries, no checkpoint or partial trace, no
process of the killed command's session.

    python tools/bench/crash_test.py --kills 40 --seed 1          # the larger run
    python tools/bench/crash_test.py --agents ml,q --kills 5      # a quick one

The test suite runs a few kills per case (tests/test_checkpoint.py); this tool runs many.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TIMING_KEYS = ("steps_per_second", "elapsed_seconds")
TEMP_PREFIX = ".cogarch-"


@dataclass
class Outcome:
    """One case: how often it was killed, and everything that differed or was left behind."""

    name: str
    kills: int = 0
    attempts: int = 0
    problems: list[str] = field(default_factory=list)


def _env(key_file: Path) -> dict[str, str]:
    path = str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": path, "COGARCH_CHECKPOINT_KEY": str(key_file)}


def _cogarch(args: list[str], env: dict[str, str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "cogarch", *args],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its session id is its pid: leftovers are found by session
    )


def session_members(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid`` (Linux /proc; empty elsewhere)."""
    out: list[int] = []
    proc = Path("/proc")
    if not proc.is_dir():
        return out
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[4]) == sid:
            out.append(int(entry.name))
    return out


def _wait_session_empty(sid: int, timeout: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not session_members(sid):
            return True
        time.sleep(0.05)
    return False


def _record(path: Path) -> dict:
    data = json.loads(path.read_text())
    for key in TIMING_KEYS:
        data.pop(key, None)
    return data


def _leftovers(folder: Path, expected: set[str]) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name not in expected)


def _killed_until_done(
    outcome: Outcome,
    first: list[str],
    again: list[str] | None,
    *,
    ready: Path | None,
    kills: int,
    rng: random.Random,
    delays: tuple[float, float],
    env: dict[str, str],
) -> None:
    """Start, kill -9 after a random delay, restart (``again`` once ``ready`` exists) until a
    start is left to finish; every killed command's session must end."""
    for n in range(kills + 1):
        args = again if again is not None and ready is not None and ready.exists() else first
        proc = _cogarch(args, env)
        outcome.attempts += 1
        last = n == kills
        try:
            rc = proc.wait(timeout=None if last else rng.uniform(*delays))
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            outcome.kills += 1
            if not _wait_session_empty(proc.pid):
                outcome.problems.append(f"processes outlived kill {outcome.kills}")
            continue
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        if rc != 0 or "Traceback" in err:
            outcome.problems.append(f"a start ended with exit {rc}: {err.strip()[-500:]}")
            return
        if not last:  # finished before its kill: the remaining kills start it again afresh
            continue
    return


def _reference(
    argv: list[str], env: dict[str, str], moments: tuple[float, float]
) -> tuple[subprocess.CompletedProcess[bytes], tuple[float, float]]:
    """Run the uninterrupted command: the finished process, and the range of kill delays in
    seconds (``moments``, fractions of its wall time)."""
    start = time.monotonic()
    done = subprocess.run(argv, env=env, capture_output=True)
    seconds = time.monotonic() - start
    return done, (moments[0] * seconds, moments[1] * seconds)


def keeps_graph(agent: str) -> bool:
    """Whether ``agent`` (a name or NAME@PRESET) keeps a concept graph to save."""
    from cogarch.agents import AgentSpec, agent_entry

    cls, _ = agent_entry(AgentSpec.parse(agent).name).classes()
    return hasattr(cls, "concept_graph")


def crash_run(
    work: Path,
    agent: str,
    *,
    kills: int,
    rng: random.Random,
    scenario: str = "paper-6",
    steps: int = 6000,
    every: int = 200,
    moments: tuple[float, float] = (0.05, 0.8),
) -> Outcome:
    """``cogarch run`` of ``agent`` killed ``kills`` times, resumed each time, compared."""
    outcome = Outcome(f"run {agent} {scenario} {steps} steps")
    env = _env(work / "key")
    graph = keeps_graph(agent)

    def args(folder: Path) -> list[str]:
        a = ["run", scenario, "-a", agent, "--steps", str(steps), "--quiet",
             "--out", str(folder / "r.json"), "--trace-file", str(folder / "t.jsonl")]
        return a + (["--save-graph", str(folder / "g.json")] if graph else [])

    ref, crash = work / f"{agent}-ref", work / f"{agent}-crash"
    ref.mkdir(parents=True)
    crash.mkdir(parents=True)
    done, delays = _reference([sys.executable, "-m", "cogarch", *args(ref)], env, moments)
    if done.returncode != 0:
        outcome.problems.append(f"the uninterrupted run failed: {done.stderr.decode()[-500:]}")
        return outcome
    ck = crash / "ck"
    cp = ["--checkpoint-every", str(every)]
    # every start continues the latest checkpoint, or starts afresh while none exists yet
    _killed_until_done(outcome, args(crash) + ["--checkpoint", str(ck), *cp],
                       args(crash) + ["--resume", str(ck), *cp], ready=ck, kills=kills,
                       rng=rng, delays=delays, env=env)
    if outcome.problems:
        return outcome
    names = {"r.json", "t.jsonl"} | ({"g.json"} if graph else set())
    left = _leftovers(crash, names)
    if left:
        outcome.problems.append(f"left behind: {left}")
    if _record(ref / "r.json") != _record(crash / "r.json"):
        outcome.problems.append("result records differ")
    for name in names - {"r.json"}:
        if (ref / name).read_bytes() != (crash / name).read_bytes():
            outcome.problems.append(f"{name} differs")
    return outcome


def crash_sweep(
    work: Path,
    *,
    kills: int,
    rng: random.Random,
    flags: tuple[str, ...] = ("--levels", "3", "--agents", "q,random", "--seeds", "2",
                              "--steps", "20000", "--workers", "2"),
    moments: tuple[float, float] = (0.05, 0.8),
) -> Outcome:
    """``cogarch sweep`` killed ``kills`` times, restarted each time (it resumes), compared."""
    outcome = Outcome("sweep " + " ".join(flags))
    env = _env(work / "key")
    ref, crash = work / "sweep-ref", work / "sweep-crash"
    base = ["sweep", *flags, "--quiet"]
    done, delays = _reference(
        [sys.executable, "-m", "cogarch", *base, "--out", str(ref)], env, moments
    )
    if done.returncode != 0:
        outcome.problems.append(f"the uninterrupted sweep failed: {done.stderr.decode()[-500:]}")
        return outcome
    _killed_until_done(outcome, [*base, "--out", str(crash)], None, ready=None, kills=kills,
                       rng=rng, delays=delays, env=env)
    if outcome.problems:
        return outcome
    ref_files = sorted(p.relative_to(ref) for p in ref.rglob("*") if p.is_file())
    crash_files = sorted(p.relative_to(crash) for p in crash.rglob("*") if p.is_file())
    if ref_files != crash_files:
        extra = sorted(set(map(str, crash_files)) ^ set(map(str, ref_files)))
        outcome.problems.append(f"files differ: {extra[:10]}")
        return outcome
    for rel in ref_files:
        a, b = ref / rel, crash / rel
        if rel.suffix == ".json" and rel.parts[0] == "runs":
            same = _record(a) == _record(b)
        else:
            same = a.read_bytes() == b.read_bytes()
        if not same:
            outcome.problems.append(f"{rel} differs")
    return outcome


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--agents", default="ml,q,falcon,dyna,oracle,random")
    ap.add_argument("--kills", type=int, default=20, help="kills per case")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--no-sweep", action="store_true")
    ap.add_argument("--work", type=Path, default=None, help="folder (default: a temporary one)")
    ns = ap.parse_args(argv)
    import tempfile

    rng = random.Random(ns.seed)
    with tempfile.TemporaryDirectory() as tmp:
        work = ns.work or Path(tmp)
        outcomes = [crash_run(work, a, kills=ns.kills, rng=rng, steps=ns.steps)
                    for a in ns.agents.split(",")]
        if not ns.no_sweep:
            outcomes.append(crash_sweep(work, kills=ns.kills, rng=rng))
    bad = 0
    for o in outcomes:
        status = "ok" if not o.problems else "FAILED: " + "; ".join(o.problems)
        print(f"{o.name}: {o.kills} kills, {o.attempts} starts: {status}")
        bad += bool(o.problems)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
