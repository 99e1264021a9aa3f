"""Checkpoints: a run stopped or killed at any moment continues to byte-identical outputs.

In-process, runs of every agent are stopped at seeded random steps (with a half-written trace
line, as a kill leaves one) and continued, several times each; through the CLI,
``tools/bench/crash_test.py`` kills ``run --checkpoint`` and ``sweep`` with SIGKILL at seeded random
moments (a few kills here; the tool runs many). A checkpoint of another run, a damaged, truncated
or unsigned one is refused with exit 2.
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import cli
from cogarch.run import checkpoint as ck_module
from cogarch.run.checkpoint import CheckpointError, read_checkpoint, run_binding
from cogarch.run.contract import ContractError, check_agent
from cogarch.graphio import json_io
from cogarch.run.callbacks import CheckAction
from cogarch.run.record import TIMING_KEYS
from cogarch.run.checkpointing import Checkpoints
from cogarch.run.loop import run_spec
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario, resolve_scenario
from cogarch.trace.jsonl import TraceWriter, read_trace

ROOT = Path(__file__).resolve().parent.parent
AGENTS = ["ml", "falcon", "q", "dyna", "oracle", "random"]
EVERY = 97  # not a divisor of the stop steps: a continued run redoes the steps after its checkpoint


class Stop(Exception):
    """Stops a run part-way, as a kill would."""


def _header(spec: RunSpec) -> dict:
    return {"scenario": spec.scenario_name, "agent": spec.label, "mode": spec.mode,
            "seed": spec.seed, "steps": spec.steps}


def _outputs(folder: Path, result) -> tuple[dict, bytes, str | None]:
    record = {k: v for k, v in result.record.items() if k not in TIMING_KEYS}
    graph = None if result.graph is None else json_io.dumps(result.graph)
    return record, (folder / "t.jsonl").read_bytes(), graph


def _whole(spec: RunSpec, sc, folder: Path):
    folder.mkdir()
    with TraceWriter(folder / "t.jsonl", _header(spec)) as writer:
        result = run_spec(spec, scenario=sc, emit=writer)
    return _outputs(folder, result)


def _segment(spec: RunSpec, sc, folder: Path, *, stop: int | None, resume: bool):
    """One start of a checkpointed run; raises Stop at step ``stop`` (if given)."""
    ck = folder / "ck"
    cps = Checkpoints.at(ck, spec, every=EVERY, resume=ck if resume else None)
    mark = None if cps.resume is None else cps.resume.header["trace"]

    def check(t, obs, action):
        if t == stop:
            raise Stop

    partial = folder / "t.jsonl.partial"
    with TraceWriter(folder / "t.jsonl", _header(spec), partial=partial, resume=mark) as writer:
        cps.trace = writer
        return run_spec(spec, scenario=sc, emit=writer, callbacks=[CheckAction(check), cps])


@pytest.mark.parametrize("mode", ["graded", "normal"])
@pytest.mark.parametrize(
    "agent", [pytest.param(a, marks=pytest.mark.slow) if a == "falcon" else a for a in AGENTS]
)
def test_runs_stopped_at_random_steps_continue_to_identical_outputs(tmp_path, agent, mode):
    sc = chain_scenario(6, mode=mode)
    spec = RunSpec.build(sc, agent=agent, steps=1200, seed=3)
    whole = _whole(spec, sc, tmp_path / "whole")
    rng = random.Random(f"{agent}-{mode}")
    folder = tmp_path / "crash"
    folder.mkdir()
    stops = sorted(rng.sample(range(1, spec.steps), 3))
    resume = False
    for stop in stops:
        with pytest.raises(Stop):
            _segment(spec, sc, folder, stop=stop, resume=resume)
        if rng.random() < 0.5:  # a kill can leave half a line after the last flush
            with (folder / "t.jsonl.partial").open("a") as fh:
                fh.write('{"step": 9999, "age')
        resume = (folder / "ck").exists()
    result = _segment(spec, sc, folder, stop=None, resume=resume)
    assert _outputs(folder, result) == whole
    assert sorted(p.name for p in folder.iterdir()) == ["ck", "t.jsonl"]  # the CLI removes ck
    read_trace(folder / "t.jsonl")  # and it reads back


def test_ml_with_explore_context_continues_to_identical_outputs(tmp_path):
    # The context probes' state (gaps, consumer searches, the stage) is part of the checkpoint.
    sc = chain_scenario(10, mode="graded")
    spec = RunSpec.build(sc, agent="ml@extended", steps=4_200, seed=2,
                         overrides={"explore": "context"})
    whole = _whole(spec, sc, tmp_path / "whole")
    folder = tmp_path / "crash"
    folder.mkdir()
    resume = False
    for stop in (1_501, 3_998):
        with pytest.raises(Stop):
            _segment(spec, sc, folder, stop=stop, resume=resume)
        resume = (folder / "ck").exists()
    result = _segment(spec, sc, folder, stop=None, resume=resume)
    assert _outputs(folder, result) == whole


def test_a_run_stopped_before_its_first_checkpoint_continues_from_step_0(tmp_path):
    sc = chain_scenario(3)
    spec = RunSpec.build(sc, agent="q", steps=300)
    whole = _whole(spec, sc, tmp_path / "whole")
    folder = tmp_path / "crash"
    folder.mkdir()
    with pytest.raises(Stop):
        _segment(spec, sc, folder, stop=5, resume=False)
    assert read_checkpoint(folder / "ck", binding=run_binding(spec)).step == 0
    assert _outputs(folder, _segment(spec, sc, folder, stop=None, resume=True)) == whole


def _tools_module(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / "bench" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_kill_9_at_random_moments_then_resume_gives_identical_outputs(tmp_path):
    crash = _tools_module("crash_test")
    rng = random.Random(15)
    outcomes = [
        crash.crash_run(tmp_path, "ml", kills=3, rng=rng, steps=4000, every=150),
        crash.crash_run(tmp_path, "q", kills=2, rng=rng, steps=4000, every=150),
        crash.crash_sweep(tmp_path, kills=2, rng=rng,
                          flags=("--levels", "3", "--agents", "q,random", "--seeds", "2",
                                 "--steps", "10000", "--workers", "2")),
    ]
    for outcome in outcomes:
        assert outcome.problems == [], outcome.name
        # Kill moments are fractions (at most 0.8) of the uninterrupted run's time, so the first
        # start, which does all the work, is always killed: on a fast machine as on a slow one.
        assert outcome.kills >= 1, outcome.name


def test_crash_test_saves_a_graph_only_for_agents_that_keep_one():
    # The tool once passed --save-graph to the oracle, so its default run failed at once.
    crash = _tools_module("crash_test")
    assert [crash.keeps_graph(a) for a in ("ml", "ml@paper", "oracle", "q", "falcon")] == [
        True, True, False, False, False,
    ]


# --- refusals: another run's checkpoint, damaged files, agents that cannot be continued -----


@pytest.fixture
def stopped(tmp_path):
    """A paper-6 q run of 3,000 steps checkpointed and stopped at step 1,234 (as the CLI would
    have written it: no trace file, no warm start)."""
    sc = resolve_scenario("paper-6")
    spec = RunSpec.build(sc, agent="q", steps=3000)
    path = tmp_path / "ck"
    cps = Checkpoints.at(path, spec, every=500, extra={"trace_file": False, "load_graph": None})

    def check(t, obs, action):
        if t == 1234:
            raise Stop

    with pytest.raises(Stop):
        run_spec(spec, scenario=sc, callbacks=[CheckAction(check), cps])
    return path


def test_the_cli_continues_a_checkpoint_to_the_uninterrupted_record(tmp_path, capsys, stopped):
    base = ["run", "paper-6", "-a", "q", "--steps", "3000", "--quiet"]
    assert cli([*base, "--out", str(tmp_path / "a.json")], capsys)[0] == 0
    code, _, err = cli([*base, "--resume", str(stopped), "--out", str(tmp_path / "b.json")],
                       capsys)
    assert code == 0, err
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    for key in TIMING_KEYS:
        a.pop(key), b.pop(key)
    assert a == b
    assert not stopped.exists()  # finished: the checkpoint is removed


@pytest.mark.parametrize(
    ("flags", "what"),
    [
        (["--seed", "5"], "seed: 1 there, 5 here"),
        (["--steps", "3001"], "steps: 3000 there, 3001 here"),
        (["-a", "falcon"], 'agent: "q" there, "falcon" here'),
        (["-a", "q@cogarch-0.1"], "agent"),
        (["--set", "alpha=0.4"], 'agent parameters: {} there, {"alpha": 0.4} here'),
        (["--mode", "normal"], "mode"),
        (["--trace-file", "{tmp}/t.jsonl"], "outputs and warm start"),
    ],
)
def test_a_checkpoint_of_another_run_is_refused(tmp_path, capsys, stopped, flags, what):
    flags = [f.replace("{tmp}", str(tmp_path)) for f in flags]
    args = ["run", "paper-6", "-a", "q", "--steps", "3000", "--quiet", *flags]
    code, _, err = cli([*args, "--resume", str(stopped)], capsys)
    assert code == 2
    assert "checkpoint of another run" in err and what in err
    assert "Traceback" not in err and stopped.exists()


def test_a_checkpoint_of_another_scenario_version_or_code_is_refused(stopped, monkeypatch):
    spec = RunSpec.build(resolve_scenario("paper-6"), agent="q", steps=3000)
    extra = {"trace_file": False, "load_graph": None}
    other = RunSpec.build(resolve_scenario("paper-10"), agent="q", steps=3000)
    with pytest.raises(CheckpointError, match="scenario"):
        read_checkpoint(stopped, binding=run_binding(other, extra))
    monkeypatch.setattr(ck_module, "__version__", "9.9.9")
    with pytest.raises(CheckpointError, match="cogarch version"):
        read_checkpoint(stopped, binding=run_binding(spec, extra))
    monkeypatch.undo()
    monkeypatch.setattr(ck_module, "code_digest", lambda: "0" * 64)
    with pytest.raises(CheckpointError, match="source files"):
        read_checkpoint(stopped, binding=run_binding(spec, extra))


def _damaged(raw: bytes) -> dict[str, bytes]:
    flipped = bytearray(raw)
    flipped[len(raw) // 2] ^= 0x01
    return {
        "empty": b"",
        "garbage": b"not a checkpoint at all",
        "header only": raw[:40],
        "half": raw[: len(raw) // 2],
        "one byte short": raw[:-1],
        "one byte more": raw + b"x",
        "a flipped bit": bytes(flipped),
    }


@pytest.mark.parametrize(
    "case",
    ["empty", "garbage", "header only", "half", "one byte short", "one byte more",
     "a flipped bit"],
)
def test_a_damaged_checkpoint_is_exit_2_never_a_traceback(tmp_path, capsys, stopped, case):
    bad = tmp_path / "bad"
    bad.write_bytes(_damaged(stopped.read_bytes())[case])
    code, _, err = cli(["run", "paper-6", "-a", "q", "--steps", "3000", "--quiet",
                        "--resume", str(bad)], capsys)
    assert code == 2 and err.startswith("error: ") and "Traceback" not in err


def test_a_checkpoint_signed_with_another_key_is_not_unpickled(stopped, monkeypatch, tmp_path):
    monkeypatch.setenv("COGARCH_CHECKPOINT_KEY", str(tmp_path / "someone-else.key"))
    import pickle

    loads = []
    monkeypatch.setattr(pickle, "loads", lambda *a, **k: loads.append(a))
    spec = RunSpec.build(resolve_scenario("paper-6"), agent="q", steps=3000)
    with pytest.raises(CheckpointError, match="signature does not verify"):
        read_checkpoint(stopped, binding=run_binding(spec, {"trace_file": False,
                                                            "load_graph": None}))
    assert loads == []


def test_the_key_file_is_private(tmp_path, monkeypatch):
    key = tmp_path / "sub" / "k"
    monkeypatch.setenv("COGARCH_CHECKPOINT_KEY", str(key))
    first = ck_module.checkpoint_key()
    assert len(first) == 32 and key.stat().st_mode & 0o777 == 0o600
    assert ck_module.checkpoint_key() == first


def test_a_dangling_key_symlink_is_named_and_never_followed(tmp_path, monkeypatch):
    """Issue 32: a link to nowhere said "shorter than 32 bytes"; its target is not created."""
    key, target = tmp_path / "k", tmp_path / "elsewhere" / "key"
    key.symlink_to(target)
    monkeypatch.setenv("COGARCH_CHECKPOINT_KEY", str(key))
    with pytest.raises(ck_module.CheckpointError) as err:
        ck_module.checkpoint_key()
    assert str(err.value) == (
        f"checkpoint key {key}: a symlink to {target}, which does not exist; point it at your "
        "key or remove it to make a new one"
    )
    assert not target.exists() and not target.parent.exists()


@pytest.mark.parametrize(
    "flags",
    [
        ["--checkpoint-every", "10"],
        ["--checkpoint", "{tmp}/c", "--checkpoint-every", "0"],
        ["--checkpoint", "{tmp}/c", "--trace"],
        ["--checkpoint", "{tmp}/c", "--live"],
        ["--checkpoint", "{tmp}/c", "--out", "{tmp}/c"],
        ["--checkpoint", "{tmp}/nofolder/c"],
        ["--resume", "{tmp}/missing"],
    ],
)
def test_bad_checkpoint_flags_are_exit_2(tmp_path, capsys, flags):
    flags = [f.replace("{tmp}", str(tmp_path)) for f in flags]
    code, _, err = cli(["run", "paper-6", "--steps", "100", "--quiet", *flags], capsys)
    assert code == 2 and "Traceback" not in err


class _TorchLike:
    """Stands for dqn/ppo: state outside the agent, so it refuses to be checkpointed."""

    name = "torchlike"
    checkpoints = False
    checkpoint_refusal = "its state is not all in the agent"

    def reset(self, *, knowledge, rng, emit=None):
        pass

    def act(self, observation):
        return observation.visible.actions[0]

    def learn(self, before, action, after):
        pass


def test_an_agent_that_opts_out_refuses_checkpoints(tmp_path):
    sc = chain_scenario(3)
    spec = RunSpec.of_built_agent(sc, "torchlike", steps=10)
    with pytest.raises(CheckpointError, match="cannot be checkpointed: its state"):
        run_spec(spec, scenario=sc, agent=_TorchLike(),
                 callbacks=[Checkpoints.at(tmp_path / "c", spec, every=5)])
    assert not (tmp_path / "c").exists()


_HIDDEN = {"rng": np.random.default_rng(0)}


class _HiddenState:
    """Seeds and draws from a module-level generator, which a checkpoint does not hold:
    deterministic from a reset, but not continued from a checkpoint; the contract says so."""

    name = "hidden"

    def reset(self, *, knowledge, rng, emit=None):
        _HIDDEN["rng"] = np.random.default_rng(int(rng.integers(2**32)))

    def act(self, observation):
        actions = observation.visible.actions
        return actions[int(_HIDDEN["rng"].integers(len(actions)))]

    def learn(self, before, action, after):
        pass


def test_the_contract_checker_catches_state_a_checkpoint_misses():
    with pytest.raises(ContractError, match="checkpoint"):
        check_agent(_HiddenState, chain_scenario(6), steps=60)


@pytest.mark.parametrize("mode", [0o644, 0o666, 0o620])
def test_a_shared_checkpoint_key_is_refused_with_the_chmod_to_fix_it(
    tmp_path, capsys, monkeypatch, mode
):
    """Issue 25's attack, finding F13: a checkpoint key others can read or write is refused."""
    key = tmp_path / "shared.key"
    key.write_bytes(os.urandom(32))
    key.chmod(mode)
    monkeypatch.setenv("COGARCH_CHECKPOINT_KEY", str(key))
    code, _, err = cli(
        ["run", "paper-6", "-a", "q", "--steps", "20", "--quiet",
         "--checkpoint", str(tmp_path / "c"), "--checkpoint-every", "10"],
        capsys,
    )
    assert code == 2, err
    assert f"mode {mode:04o}" in err and f"chmod 600 {key}" in err
    assert not (tmp_path / "c").exists()
    key.chmod(0o600)
    code, _, err = cli(
        ["run", "paper-6", "-a", "q", "--steps", "20", "--quiet",
         "--checkpoint", str(tmp_path / "c"), "--checkpoint-every", "10"],
        capsys,
    )
    assert code == 0, err


def test_a_partial_trace_edited_before_the_mark_is_refused_on_resume(tmp_path):
    """Issue 25's attack, finding F3:
    a checkpoint binds the partial trace by a digest of its content."""
    from cogarch.run.checkpointing import Checkpoints
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.run.callbacks import CheckAction
    from cogarch.trace.jsonl import TraceFileError, TraceWriter

    class Stop(Exception):
        pass

    sc = chain_scenario(6)
    spec = RunSpec.build(sc, agent="q", steps=400, seed=3)
    header = {"scenario": spec.scenario_name, "agent": spec.label, "mode": spec.mode,
              "seed": spec.seed, "steps": spec.steps}
    ck, partial, final = tmp_path / "ck", tmp_path / "t.jsonl.partial", tmp_path / "t.jsonl"

    def segment(resume: bool, stop: int | None):
        cps = Checkpoints.at(ck, spec, every=100, resume=ck if resume else None)
        mark = None if cps.resume is None else cps.resume.header["trace"]

        def check(t, obs, action):
            if t == stop:
                raise Stop

        with TraceWriter(final, header, partial=partial, resume=mark) as writer:
            cps.trace = writer
            return run_spec(spec, scenario=sc, emit=writer, callbacks=[CheckAction(check), cps])

    with pytest.raises(Stop):
        segment(False, 250)  # checkpoints at steps 0, 100, 200
    lines = partial.read_text().splitlines()
    edited = lines[51].replace('"value":0.', '"value":1.', 1)  # a pain 0.02 becomes 1.02
    assert edited != lines[51] and len(edited) == len(lines[51])  # only a digest can tell
    lines[51] = edited
    partial.write_text("\n".join(lines) + "\n")
    with pytest.raises(TraceFileError, match="changed or damaged"):
        segment(True, None)
    assert not final.exists()
