"""Regressions of issue 25's independent attack: each test names its finding (F1, F2, ...).

Special files as outputs (F1) and inputs (F14/F15), a folder among a sweep's temporaries (F12),
a shared checkpoint key (F13). Each failed before its fix: a device or FIFO was replaced by the
renamed temporary, a FIFO blocked its reader forever, ``/dev/zero`` was read until memory ran
out, a folder named like a temporary crashed a rerun, a world-readable key was used.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import resource
import signal
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from cogarch.errors import OutputError
from cogarch.files.regular import read_utf8
from cogarch.files.atomic import write_text_atomic
from tests.cli_helpers import cli

ROOT = Path(__file__).resolve().parent.parent
KNOWLEDGE = ROOT / "knowledge" / "paper-6.json"
SMALL_SWEEP = "levels: [2]\nmodes: [normal]\nagents: [oracle]\nseeds: 1\nsteps: 20\n"


class Hung(Exception):
    """The command under test blocked (the alarm went off)."""


@contextlib.contextmanager
def deadline(seconds: int) -> Iterator[None]:
    """Raise :class:`Hung` when the block takes longer than ``seconds`` (a blocked open)."""

    def fire(_signum: int, _frame: object) -> None:
        raise Hung(f"blocked for more than {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def special(tmp_path: Path, kind: str, suffix: str = ".json") -> Path:
    """A FIFO, a character device (like /dev/null: 1,3) or a folder, made under ``tmp_path``."""
    path = tmp_path / f"target-{kind}{suffix}"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        try:
            os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        except (PermissionError, OSError) as exc:
            pytest.skip(f"cannot make a device node here: {exc}")
    else:
        path.mkdir()
    return path


def same_kind(path: Path, kind: str) -> bool:
    mode = os.lstat(path).st_mode
    return {"fifo": stat.S_ISFIFO, "device": stat.S_ISCHR, "folder": stat.S_ISDIR}[kind](mode)


# --- F1: only a regular file or a new path is ever replaced -----------------------------------


@pytest.mark.parametrize("kind", ["fifo", "device", "folder"])
@pytest.mark.parametrize("flag", ["--out", "--save-graph", "--trace-file"])
def test_f1_run_refuses_a_special_output_before_the_run(tmp_path, capsys, kind, flag):
    target = special(tmp_path, kind, ".jsonl" if flag == "--trace-file" else ".json")
    other = tmp_path / "other.json"
    args = ["run", "paper-6", "--steps", "20", "--quiet", flag, str(target)]
    if flag != "--out":
        args += ["--out", str(other)]
    with deadline(20):
        code, _, err = cli(args, capsys)
    assert code == 2, err
    assert err.startswith(f"error: {flag} ") and "Traceback" not in err
    assert "folder" in err if kind == "folder" else "not a regular file" in err
    assert same_kind(target, kind) and not other.exists()


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_f1_graph_export_and_compare_plot_refuse_a_special_output(tmp_path, capsys, kind):
    target = special(tmp_path, kind)
    with deadline(20):
        code, _, err = cli(["graph", "export", str(KNOWLEDGE), str(target)], capsys)
    assert code == 2 and "not a regular file" in err and same_kind(target, kind)
    with deadline(20):
        code, _, err = cli(
            ["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1", "--steps", "20",
             "--quiet", "--plot", str(target)],
            capsys,
        )
    assert code == 2 and "--plot" in err and same_kind(target, kind)


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_f1_the_atomic_writer_never_renames_over_a_special_file(tmp_path, kind):
    target = special(tmp_path, kind)
    with pytest.raises(OutputError, match="not a regular file"):
        write_text_atomic(target, "x")
    assert same_kind(target, kind)
    assert not list(tmp_path.glob(".cogarch-*"))


def test_f1_a_sweep_run_file_that_is_a_fifo_is_refused(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    run_file = next((out / "runs").glob("*.json"))
    run_file.unlink()
    os.mkfifo(run_file)
    with deadline(20):
        code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"],
                           capsys)
    assert code == 2 and "not a regular file" in err
    assert stat.S_ISFIFO(os.lstat(run_file).st_mode)


def test_f1_a_regular_file_and_a_new_path_are_still_written(tmp_path, capsys):
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    old.write_text("stale")
    for target in (old, new):
        assert cli(["run", "paper-6", "--steps", "20", "--quiet", "--out", str(target)],
                   capsys)[0] == 0
        assert target.read_text().startswith("{")


# --- F14/F15: only regular files are read, with a cap on the bytes read ------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["validate", "{f}"],
        ["run", "{f}", "--steps", "10", "--quiet"],
        ["graph", "show", "{f}"],
        ["trace", "show", "{f}"],
        ["run", "paper-6", "--steps", "10", "--quiet", "--load-graph", "{f}"],
        ["run", "paper-6", "-a", "q", "--steps", "10", "--quiet", "--resume", "{f}"],
        ["sweep", "{f}", "--quiet", "--out", "{tmp}/o"],
    ],
    ids=["scenario", "run-scenario", "graph", "trace", "load-graph", "resume", "sweep-file"],
)
def test_f15_a_fifo_as_input_exits_2_at_once(tmp_path, capsys, args):
    fifo = tmp_path / ("pipe.jsonl" if "trace" in args else "pipe.json")
    os.mkfifo(fifo)
    argv = [a.format(f=fifo, tmp=tmp_path) for a in args]
    with deadline(10):
        code, out, err = cli(argv, capsys)
    assert code == 2, (out, err)
    assert "not a regular file" in out + err and "Traceback" not in err


def test_f15_a_fifo_as_a_sweep_manifest_exits_2_at_once(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    (out / "runs").mkdir(parents=True)
    os.mkfifo(out / "manifest.json")
    with deadline(10):
        code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"],
                           capsys)
    assert code == 2 and "not a regular file" in err


def _cogarch_capped(args: list[str]) -> subprocess.CompletedProcess[str]:
    """``cogarch ARGS`` in a child limited to 1 GiB of address space and 60 s."""

    def limit() -> None:  # pragma: no cover - runs in the child
        resource.setrlimit(resource.RLIMIT_AS, (2**30 * 3, 2**30 * 3))

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "cogarch", *args], capture_output=True, text=True, timeout=60,
        preexec_fn=limit, env=env,
    )


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize(
    "args",
    [
        ["graph", "show", "{f}"],
        ["trace", "show", "{f}"],
        ["run", "paper-6", "-a", "q", "--steps", "10", "--quiet", "--resume", "{f}"],
    ],
    ids=["graph", "trace", "resume"],
)
def test_f14_a_link_to_dev_zero_is_refused_not_read_until_memory_runs_out(tmp_path, args):
    link = tmp_path / "zero.json"
    link.symlink_to("/dev/zero")
    done = _cogarch_capped([a.format(f=link) for a in args])
    assert done.returncode == 2, done.stderr[-2000:]
    assert "not a regular file" in done.stderr and "Traceback" not in done.stderr


def test_f14_the_cap_counts_bytes_read_not_the_reported_size(tmp_path, monkeypatch):
    big = tmp_path / "big.json"
    big.write_bytes(b" " * 2048)
    with pytest.raises(ValueError, match="larger than"):
        read_utf8(big, ValueError, max_bytes=1024)
    # st_size may say 0 (special files, /proc): the bytes read still count
    real_stat = os.stat
    monkeypatch.setattr(os, "fstat", lambda fd: _zero_size(real_stat(fd)))
    with pytest.raises(ValueError, match="larger than"):
        read_utf8(big, ValueError, max_bytes=1024)


def _zero_size(st: os.stat_result) -> os.stat_result:
    fields = list(st)
    fields[stat.ST_SIZE] = 0
    return os.stat_result(fields)


# --- F12: a folder named like a temporary in a sweep folder -----------------------------------


def test_f12_a_folder_named_like_a_temporary_does_not_break_a_rerun(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    stray = out / "runs" / ".cogarch-999999-dir"
    stray.mkdir()
    code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)
    assert code == 0, err
    assert stray.is_dir()  # not ours to remove


# --- F13: a checkpoint key others can read or write is refused --------------------------------


@pytest.mark.parametrize("mode", [0o644, 0o666, 0o620])
def test_f13_a_shared_checkpoint_key_is_refused_with_the_chmod_to_fix_it(
    tmp_path, capsys, monkeypatch, mode
):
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


# --- F7: every user string is printed as text, never as rich markup ---------------------------

MARKUP = "[/]"


def test_f7_graph_export_to_a_name_with_markup(tmp_path, capsys):
    (tmp_path / "x[").mkdir()  # "x[/].json" is the file "].json" in the folder "x["
    out = tmp_path / f"x{MARKUP}.json"
    code, stdout, err = cli(["graph", "export", str(KNOWLEDGE), str(out)], capsys)
    assert code == 0, err
    assert f"wrote {out}" in stdout and out.is_file()


def test_f7_graph_check_and_show_of_a_graph_whose_scenario_is_markup(tmp_path, capsys):
    data = json.loads(KNOWLEDGE.read_text())
    data["graph"]["scenario"] = MARKUP
    (tmp_path / "g[").mkdir()
    path = tmp_path / f"g{MARKUP}.json"
    path.write_text(json.dumps(data))
    code, stdout, err = cli(["graph", "check", str(path), "paper-6"], capsys)
    assert code == 0, err
    assert f"learned on '{MARKUP}'" in err and "Traceback" not in err
    code, stdout, err = cli(["graph", "show", str(path)], capsys)
    assert code == 0 and MARKUP in stdout, err


def test_f7_trace_show_of_a_trace_whose_header_names_markup(tmp_path, capsys):
    trace = tmp_path / "t.jsonl"
    assert cli(["run", "paper-6", "--steps", "5", "--quiet", "--trace-file", str(trace)],
               capsys)[0] == 0
    lines = trace.read_text().splitlines()
    header = json.loads(lines[0])
    header["scenario"] = MARKUP
    trace.write_text("\n".join([json.dumps(header), *lines[1:]]) + "\n")
    code, stdout, err = cli(["trace", "show", str(trace)], capsys)
    assert code == 0, err
    assert MARKUP in stdout


def test_f7_run_of_a_scenario_file_in_a_markup_folder_and_compare_plot(tmp_path, capsys):
    (tmp_path / "s[").mkdir()
    scenario = tmp_path / f"s{MARKUP}paper.yaml"
    scenario.write_text((ROOT / "scenarios" / "two-pains.yaml").read_text())
    code, stdout, err = cli(["run", str(scenario), "--steps", "20", "--trace"], capsys)
    assert code == 0, err
    (tmp_path / "p[").mkdir()
    plot = tmp_path / f"p{MARKUP}x.png"
    code, stdout, err = cli(
        ["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1", "--steps", "20",
         "--workers", "1", "--plot", str(plot)],
        capsys,
    )
    assert code == 0, err
    assert plot.is_file() and f"wrote {plot}" in stdout


def test_f7_sweep_out_folder_with_markup(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    (tmp_path / "m[").mkdir()
    out = tmp_path / f"m{MARKUP}x"
    code, stdout, err = cli(["sweep", str(spec), "--out", str(out), "--workers", "1"], capsys)
    assert code == 0, err
    assert f"wrote {out}/summary.csv" in stdout


# --- F17 and issue 22 item 4: agents of one's own held to the protocol ------------------------


@pytest.mark.parametrize(
    ("cls", "said"),
    [
        ("MinusOne", "returned -1 from act at step 0: not an action id (0..35)"),
        ("Huge", "returned 1000000000000000000000000000000 from act at step 0"),
        ("Text", "returned '0' (str) from act at step 0: expected an action id"),
        ("Nothing", "returned None (NoneType) from act"),
        ("Float", "returned 0.0 (float) from act"),
        ("Bool", "returned True (bool) from act"),
        ("RaisesInAct", "act raised ValueError: boom (at step 0)"),
        ("RaisesInLearn", "learn raised KeyError: 'missing' (at step 0)"),
        ("RaisesInReset", "reset raised RuntimeError: no reset"),
        ("ExitsInAct", "act raised SystemExit: 3 (at step 0)"),
    ],
)
def test_f17_a_plugin_that_breaks_the_protocol_is_an_agent_error(capsys, cls, said):
    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet"], capsys)
    assert code == 2, err
    assert err.startswith(f"error: agent {name!r}") and said in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("cls", "said"),
    [("EmitsTwice", "emitted more than one event at step 0 (at most one per step)"),
     ("EmitsText", "emitted 'explore' (str) at step 0: expected a cogarch.events.StepEvent")],
)
def test_f17_a_plugin_that_emits_bad_events_is_an_agent_error(tmp_path, capsys, cls, said):
    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet",
                        "--trace-file", str(tmp_path / "t.jsonl")], capsys)
    assert code == 2, err
    assert err.startswith(f"error: agent {name!r} {said}"), err
    assert not (tmp_path / "t.jsonl").exists()


@pytest.mark.parametrize(
    ("module", "said"),
    [("exits_on_import", "SystemExit: 7"), ("interrupts_on_import", "KeyboardInterrupt")],
)
def test_f17_a_plugin_that_exits_while_imported_is_an_error(capsys, module, said):
    code, _, err = cli(
        ["run", "paper-6", "--agent", f"tests.plugins.{module}:X", "--steps", "20", "--quiet"],
        capsys,
    )
    assert code == 2, err
    assert err.startswith("error: --agent: ") and f"importing tests.plugins.{module} failed" in err
    assert said in err


def test_f17_invisible_actions_are_counted_and_reported_at_the_end(capsys):
    code, _, err = cli(
        ["run", "paper-6", "--agent", "tests.plugins.broken:Invisible", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 0, err
    assert "chose an action that was not visible 20 times (first at step 0)" in err
    code, _, err = cli(
        ["run", "paper-6", "--agent", "tests.plugins.broken:NumpyVisible", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 0 and "not visible" not in err, err


def test_f17_a_sweep_of_a_broken_plugin_exits_2(tmp_path, capsys):
    code, _, err = cli(
        ["sweep", "--levels", "2", "--modes", "normal", "--agents", "tests.plugins.broken:Float",
         "--seeds", "1", "--steps", "20", "--workers", "1", "--quiet",
         "--out", str(tmp_path / "o")],
        capsys,
    )
    assert code == 2, err
    assert "error: agent 'tests.plugins.broken:Float' returned 0.0 (float)" in err


# --- F2: every float parameter bounded so that what it reaches stays finite -------------------


def test_f2_a_huge_float_parameter_is_refused_naming_it(tmp_path, capsys):
    text = (ROOT / "scenarios" / "two-pains.yaml").read_text()
    path = tmp_path / "s.yaml"
    path.write_text(
        text + "agents: {dyna: {initial_q: 1.0e308}, falcon: {contribution: [1.0e308, 1, 1]}}\n"
    )
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 2
    assert "agents.dyna.initial_q: must be at most 1,000,000 in magnitude" in out + err
    assert "agents.falcon.contribution: must be at most 1,000,000" in out + err
    code, _, err = cli(
        ["run", "paper-6", "-a", "dyna", "--set", "initial_q=1.0e+308", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 2 and "initial_q: must be at most 1,000,000" in err


def _float_extremes(cls: type) -> list[tuple[str, object]]:
    """(field, value) at each open end of each float parameter: the bound, or the tiniest
    positive float where the field must only be > 0."""
    from annotated_types import Ge, Gt, Le, Lt

    from cogarch.agents.base import MAX_FLOAT

    out: list[tuple[str, object]] = []
    for name, f in cls.model_fields.items():  # type: ignore[attr-defined]
        if f.annotation not in (float, float | None):
            continue
        lower = [m for m in f.metadata if isinstance(m, Gt | Ge)]
        if not any(isinstance(m, Lt | Le) for m in f.metadata):
            out.append((name, MAX_FLOAT))
        if not lower:
            out.append((name, -MAX_FLOAT))
        elif any(isinstance(m, Gt) and m.gt == 0 for m in lower):
            out.append((name, 5e-324))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("agent", ["q", "dyna", "falcon", "ml", "oracle"])
def test_f2_every_float_parameter_at_its_bound_keeps_the_run_finite(agent):
    import json as json_module
    import warnings

    import numpy as np

    from cogarch.agents import AGENTS
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.builtin import resolve_scenario

    sc = resolve_scenario("paper-6")
    cases = _float_extremes(AGENTS[agent].classes()[1])
    if agent == "falcon":
        cases += [("contribution", [1e6] * 3), ("choice_alpha", [1e6] * 3),
                  ("choice_alpha", [5e-324] * 3)]
    assert cases
    for name, value in cases:
        events: list = []
        spec = RunSpec.build(sc, agent=agent, steps=300, overrides={name: value})
        with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise",
                                                    divide="raise"):
            warnings.simplefilter("error")
            result = run_spec(spec, scenario=sc, emit=events.append)
        json_module.dumps(result.record, allow_nan=False)  # no NaN or infinity anywhere
        for e in events:
            json_module.dumps(e.to_dict(), allow_nan=False)


# --- F5, F11: trace steps in order, each once; no duplicate JSON keys; header types ------------


@pytest.fixture
def five_steps(tmp_path, capsys) -> list[str]:
    """The lines of a 5-step trace: the header, then steps 0..4."""
    trace = tmp_path / "five.jsonl"
    assert cli(["run", "paper-6", "--steps", "5", "--quiet", "--trace-file", str(trace)],
               capsys)[0] == 0
    return trace.read_text().splitlines()


@pytest.mark.parametrize(
    ("order", "args", "said"),
    [
        ([0, 2, 1, 3, 4], [], "step 2 where step 1 belongs"),
        ([0, 1, 1, 2, 3, 4], [], "step 1 where step 2 belongs"),
        ([0, 4, 1, 2, 3], ["--steps", "0:4"], "step 4 where step 1 belongs"),
        ([1, 2, 3, 4], [], "step 1 where step 0 belongs"),
    ],
    ids=["swapped", "repeated", "window", "no-step-0"],
)
def test_f5_a_trace_with_steps_out_of_order_or_repeated_is_refused(
    tmp_path, capsys, five_steps, order, args, said
):
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join([five_steps[0], *(five_steps[1 + i] for i in order)]) + "\n")
    code, _, err = cli(["trace", "show", str(path), *args], capsys)
    assert code == 2, err
    assert said in err and "bad.jsonl:" in err


def test_f5_duplicate_keys_are_refused_in_trace_lines_graphs_and_json(tmp_path, capsys,
                                                                       five_steps):
    from cogarch.files.strictjson import loads_json

    with pytest.raises(ValueError, match="'a' appears twice"):
        loads_json('{"b": {"a": 1, "a": 2}}', source="x.json", error=ValueError)
    header = five_steps[0].replace('"seed":', '"seed": 9, "seed":')
    event = five_steps[1].replace('"step":0', '"step":3,"step":0')
    assert header != five_steps[0] and event != five_steps[1]
    for lines in ([header, *five_steps[1:]], [five_steps[0], event, *five_steps[2:]]):
        path = tmp_path / "dup.jsonl"
        path.write_text("\n".join(lines) + "\n")
        code, _, err = cli(["trace", "show", str(path)], capsys)
        assert code == 2 and "appears twice" in err, err
    graph = tmp_path / "dup.json"
    graph.write_text(KNOWLEDGE.read_text().replace('"seed": 1,', '"seed": 1, "seed": 2,', 1))
    code, _, err = cli(["graph", "show", str(graph)], capsys)
    assert code == 2 and "'seed' appears twice" in err


@pytest.mark.parametrize("seed", ['"x"', "-1", "1.5", "true"])
def test_f11_a_trace_header_with_a_wrong_typed_field_is_an_error(tmp_path, capsys, five_steps,
                                                                 seed):
    header = json.loads(five_steps[0])
    path = tmp_path / "h.jsonl"
    text = json.dumps(header).replace(f'"seed": {header["seed"]}', f'"seed": {seed}')
    path.write_text("\n".join([text, *five_steps[1:]]) + "\n")
    code, _, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2, err
    assert "h.jsonl:1: bad trace header: seed" in err and "Traceback" not in err


# --- F8, F10: bounded nesting and integers in graph files; writers write what readers read -----


def test_f8_deeply_nested_json_in_a_gexf_description_is_an_error(tmp_path, capsys):
    gexf = tmp_path / "k.gexf"
    assert cli(["graph", "export", str(KNOWLEDGE), str(gexf)], capsys)[0] == 0
    text = gexf.read_text()
    start = text.index("<description>") + len("<description>")
    end = text.index("</description>")
    deep = '{"a": ' + "[" * 5000 + "]" * 5000 + "}"
    gexf.write_text(text[:start] + deep + text[end:])
    for args in (["graph", "show", str(gexf)], ["graph", "check", str(gexf), "paper-6"],
                 ["graph", "export", str(gexf), str(tmp_path / "o.json")],
                 ["run", "paper-6", "--steps", "10", "--quiet", "--load-graph", str(gexf)]):
        code, _, err = cli(args, capsys)
        assert code == 2 and "nested too deeply" in err, (args, err)
    assert not (tmp_path / "o.json").exists()


def test_f8_a_400_digit_integer_in_graphml_is_an_error(tmp_path, capsys):
    graphml = tmp_path / "k.graphml"
    assert cli(["graph", "export", str(KNOWLEDGE), str(graphml)], capsys)[0] == 0
    text = graphml.read_text()
    key = re.search(r'<key id="(d\d+)" for="edge" attr.name="tries"', text)
    assert key is not None
    text, n = re.subn(f'<data key="{key[1]}">[0-9]+</data>',
                      f'<data key="{key[1]}">{"9" * 400}</data>', text, count=1)
    assert n == 1
    graphml.write_text(text)
    code, _, err = cli(["run", "paper-6", "--steps", "10", "--quiet", "--load-graph",
                        str(graphml)], capsys)
    assert code == 2 and "field 'tries'" in err and "Traceback" not in err, err


def test_f10_a_float_in_an_integer_graph_field_is_refused_and_never_written(tmp_path, capsys):
    from cogarch.errors import OutputError
    from cogarch.graphio import read_graph, write_graph

    bad = tmp_path / "bad.json"
    text, n = re.subn(r'"tries": [0-9]+', '"tries": 1e300', KNOWLEDGE.read_text(), count=1)
    assert n == 1  # the reference graph has a tries count to corrupt
    bad.write_text(text)
    code, _, err = cli(["graph", "export", str(bad), str(tmp_path / "out.graphml")], capsys)
    assert code == 2 and "field 'tries' must be an integer" in err, err
    assert not (tmp_path / "out.graphml").exists()
    graph = read_graph(KNOWLEDGE)
    u, v = next(iter(graph.edges))
    graph.edges[u, v]["tries"] = 10**300  # built in memory: the writer refuses it too
    for suffix in (".json", ".graphml", ".gexf"):
        with pytest.raises(OutputError, match="out of range"):
            write_graph(graph, tmp_path / f"w{suffix}")
    assert not list(tmp_path.glob("w.*"))


# --- F9, F18 and issue 22 item 5: --set read like a scenario file, clear messages -------------


def test_f18_set_values_are_yaml_1_2_like_scenario_files(capsys, tmp_path):
    from cogarch.run.spec import parse_overrides

    got = parse_overrides(["eta=1e-3", "x=1E6", "y=[1e-3, 2]", "z=sarsa", "w=true"], ["ml"])
    assert got == {"ml": {"eta": 0.001, "x": 1e6, "y": [0.001, 2], "z": "sarsa", "w": True}}
    out = tmp_path / "r.json"
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", "eta=1e-3",
                        "--out", str(out)], capsys)
    assert code == 0, err
    assert json.loads(out.read_text())["overrides"] == {"eta": 0.001}


@pytest.mark.parametrize(
    ("value", "said"),
    [("[" * 10_000, "nesting depth"), ("9" * 5000, "number too long"),
     ("[" * 40 + "]" * 40, "nested more than 32 levels deep"), ("1\nq: 2", "spans lines")],
    ids=["brackets", "digits", "deep-list", "newline"],
)
def test_f9_set_values_with_deep_brackets_or_long_numbers_are_errors(capsys, value, said):
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", f"eta={value}"],
                       capsys)
    assert code == 2, err
    assert err.startswith("error: --set ") and said in err and "Traceback" not in err
    assert len(err) < 1000


def test_issue22_set_of_an_unknown_key_lists_the_keys_with_did_you_mean(capsys):
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", "et=0.3"], capsys)
    assert code == 2
    assert "agent 'ml' has no parameter 'et' (did you mean 'eta'? its parameters: " in err
    assert "eta_failure" in err and "Extra inputs" not in err


def test_issue22_a_bad_preset_names_agent_not_set(capsys):
    code, _, err = cli(["run", "paper-6", "--agent", "falcon@nope", "--steps", "20", "--quiet"],
                       capsys)
    assert code == 2
    assert err.startswith("error: --agent: 'falcon@nope': unknown preset 'nope'")
    assert "--set" not in err


def test_f18_too_many_resources_says_how_many(tmp_path, capsys):
    lines = ["format: 1", "name: big", "steps: 50", "sensors: [Food]", "motors: [Eat]",
             "pains: {hunger: {rate: 0.1}}", "resources:"]
    lines += [f"  r{i}: {{tau: 2}}" for i in range(1001)]
    lines += ["rules:", "  - {sensor: Food, motor: Eat, relieves: hunger}"]
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n")
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 2
    assert "resources: at most 1000 items allowed, got 1001" in out + err


@pytest.mark.parametrize("command", ["sweep", "compare"])
def test_f18_sweep_and_compare_without_the_rl_extra_exit_2_up_front(
    command, monkeypatch, capsys, tmp_path
):
    import importlib.util

    from cogarch.agents.deep import torchutil

    real = importlib.util.find_spec
    monkeypatch.setattr(torchutil.importlib.util, "find_spec",
                        lambda m: None if m == "stable_baselines3" else real(m))
    out = tmp_path / "o"
    args = (["sweep", "--levels", "2", "--modes", "normal"] if command == "sweep"
            else ["compare", "paper-6"])
    code, _, err = cli([*args, "--agents", "oracle,dqn", "--seeds", "1", "--steps", "20",
                        "--quiet", "--out", str(out)], capsys)
    assert code == 2, err
    # torch is named too where it is missing as well (the README's set-up has no rl extra)
    assert re.search(r"dqn needs (torch, )?stable-baselines3: pip install 'cogarch\[rl\]'", err)
    assert not out.exists()


# --- F3: a checkpoint binds the partial trace by a digest of its content ----------------------


def test_f3_a_partial_trace_edited_before_the_mark_is_refused_on_resume(tmp_path):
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


# --- F4: what a sweep record's checksum guards against, said and checked ------------------------


def test_f4_a_record_with_an_emptied_curve_is_redone_even_when_resealed(tmp_path, capsys):
    from cogarch.experiments.records import seal

    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    run_file = next((out / "runs").glob("*.json"))
    record = json.loads(run_file.read_text())
    record["pain_moving_average"] = []
    run_file.write_text(json.dumps(seal(record)))  # a recomputed checksum
    code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)
    assert code == 0
    assert "redoing this run: pain_moving_average does not end" in err
    assert json.loads(run_file.read_text())["pain_moving_average"]


def test_f4_the_records_docstring_says_the_checksum_is_no_signature():
    from cogarch.experiments import records

    doc = " ".join((records.__doc__ or "").split())
    assert "hand-made ``tail_pain``) or a damaged copy is noticed" not in doc
    assert "It is not a signature" in doc and "whoever can write the sweep folder" in doc


# --- F16: a signal to a sweep's own PID stops its workers at once, finished runs kept -----------


def _sweep_in_flight(tmp_path: Path) -> tuple[subprocess.Popen[str], Path]:
    """A sweep of one long run (minutes) and one short one on 2 workers, once the short one is
    on disk; the long run is then in flight."""
    import time

    text = (ROOT / "scenarios" / "paper-6.yaml").read_text()
    for name, steps in (("long", 20_000_000), ("short", 300)):
        body = re.sub(r"(?m)^steps: .*$", f"steps: {steps}", text)
        (tmp_path / f"{name}.yaml").write_text(re.sub(r"(?m)^name: .*$", f"name: {name}", body))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sweep", "--scenarios",
         f"{tmp_path / 'long.yaml'},{tmp_path / 'short.yaml'}", "--agents", "ml",
         "--seeds", "1", "--workers", "2", "--quiet", "--out", str(out)],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    deadline_at = time.monotonic() + 120
    while not list((out / "runs").glob("*.json")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline_at, "the short run did not finish"
        time.sleep(0.2)
    time.sleep(1.0)  # the long runs are well under way
    return proc, out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "group"),
    [(signal.SIGTERM, False), (signal.SIGINT, False), (signal.SIGHUP, True)],
    ids=["term-pid", "int-pid", "hup-group"],
)
def test_f16_a_signal_stops_a_sweep_within_2_s_keeping_finished_runs(tmp_path, sig, group):
    import time

    proc, out = _sweep_in_flight(tmp_path)
    kept = sorted(p.name for p in (out / "runs").glob("*.json"))
    start = time.monotonic()
    if group:
        os.killpg(proc.pid, sig)
    else:
        os.kill(proc.pid, sig)
    try:
        _, err = proc.communicate(timeout=30)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    took = time.monotonic() - start
    assert proc.returncode == 128 + sig, err
    assert took < 2.5, f"took {took:.1f} s"
    assert "Traceback" not in err and "KeyError" not in err, err
    assert sorted(p.name for p in (out / "runs").glob("*.json")) == kept
    assert not list(out.rglob(".cogarch-*"))


# --- F6: trace views stream in bounded memory; the writer stops at the readers' cap -----------


def test_f6_the_trace_writer_stops_at_the_readers_cap(tmp_path, capsys, monkeypatch):
    import cogarch.trace.jsonl as jsonl

    small = tmp_path / "small.jsonl"
    assert cli(["run", "paper-6", "--steps", "30", "--quiet", "--trace-file", str(small)],
               capsys)[0] == 0
    size = small.stat().st_size
    monkeypatch.setattr(jsonl, "MAX_TRACE_BYTES", size)  # exactly this file: still written
    again = tmp_path / "again.jsonl"
    assert cli(["run", "paper-6", "--steps", "30", "--quiet", "--trace-file", str(again)],
               capsys)[0] == 0
    assert again.read_bytes() == small.read_bytes()
    assert cli(["trace", "show", str(again)], capsys)[0] == 0  # and read
    big = tmp_path / "big.jsonl"
    code, _, err = cli(["run", "paper-6", "--steps", "31", "--quiet", "--trace-file", str(big)],
                       capsys)
    assert code == 2 and "the trace would be larger than" in err, err
    assert not big.exists() and not list(tmp_path.glob(".cogarch-*"))


def test_f6_a_whole_trace_view_checks_every_line_before_printing(tmp_path, capsys, five_steps):
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join([*five_steps, '{"step": "x"}']) + "\n")
    code, out, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2 and "t.jsonl:7: not a step event" in err
    assert out == ""  # nothing printed before the error


def _peak_of_trace_show(trace: Path, *flags: str) -> int:
    """Peak resident memory (bytes) of ``cogarch trace show TRACE FLAGS`` in a fresh process."""
    probe = (
        "import resource, runpy, sys\n"
        "sys.argv = ['cogarch', 'trace', 'show', *sys.argv[1:]]\n"
        "try:\n    runpy.run_module('cogarch', run_name='__main__')\n"
        "except SystemExit as e:\n    assert not e.code, e.code\n"
        "sys.stderr.write(str(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe, str(trace), *flags],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    return int(done.stderr.strip().splitlines()[-1])


@pytest.mark.slow
def test_f6_a_trace_view_holds_far_less_than_the_file_in_memory(tmp_path, capsys):
    small, trace = tmp_path / "small.jsonl", tmp_path / "long.jsonl"
    for path, steps in ((small, "10"), (trace, "25000")):
        assert cli(["run", "paper-6", "--steps", steps, "--quiet", "--trace-file", str(path)],
                   capsys)[0] == 0
    size = trace.stat().st_size
    assert size > 10 * 2**20
    baseline = _peak_of_trace_show(small, "--events")
    peak = _peak_of_trace_show(trace, "--events")  # reads every line, prints a few
    # before: about 3.8 times the file on top of the interpreter
    assert peak - baseline < size // 2, f"{(peak - baseline) / 2**20:.0f} MB more for " \
        f"a {size / 2**20:.0f} MB file"
