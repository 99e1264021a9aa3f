"""The rules between one run's options hold in the library (RunRequest.check), not only in the
``cogarch run`` command; the CLI maps their errors to exit 2 with the same messages."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.agents import AgentSpec
from cogarch.errors import FieldError, UsageError
from cogarch.cli.runplan import RunRequest
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario


@pytest.mark.parametrize(("request_", "message"), [
    (RunRequest(checkpoint_every=10), "--checkpoint-every needs --checkpoint (or --resume)"),
    (RunRequest(checkpoint=Path("ck"), checkpoint_every=0),
     "--checkpoint-every 0: must be 1 to 100,000,000"),
    (RunRequest(checkpoint=Path("ck"), trace=True),
     "--checkpoint/--resume continue the result, the saved graph and the trace file; the "
     "printed trace and the live dashboard cannot be continued (use --trace-file)"),
    (RunRequest(resume=Path("ck"), live=True), "--checkpoint/--resume continue the result"),
    (RunRequest(live=True, quiet=True),
     "--live and --quiet: --live draws a dashboard, --quiet prints nothing; give one of them"),
    (RunRequest(live=True, trace_steps="1:5"),
     "--live draws a dashboard; it cannot be combined with --trace, --trace-level or "
     "--trace-steps (use --trace-file to keep the steps)"),
    (RunRequest(trace_file=Path("t.txt")), "--trace-file t.txt: expected a .jsonl file"),
    (RunRequest(out=Path("a.json"), trace_file=Path("a.json")),
     "--out and --trace-file both name a.json: give each its own file"),
    (RunRequest(trace_file=Path("t.jsonl"), checkpoint=Path("t.jsonl.partial")),
     "--checkpoint and --trace-partial both name t.jsonl.partial: give each its own file"),
])
def test_the_flag_rules_are_the_librarys(request_, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UsageError) as err:
        request_.check()
    assert str(err.value).startswith(message)


def test_seed_steps_and_mode_are_checked_first_naming_the_field(tmp_path):
    with pytest.raises(FieldError) as err:
        RunRequest(steps=0, checkpoint_every=5).check()
    assert err.value.field == "steps"
    with pytest.raises(FieldError, match="^mode 'fast'"):
        RunRequest(mode="fast", seed=-1).check()
    with pytest.raises(FieldError, match="^seed -1"):
        RunRequest(seed=-1).check()


def test_a_checked_plan_parses_the_agent_once_and_builds_the_run(tmp_path):
    plan = RunRequest(agent="ml@extended", sets=("eta=0.5",), steps=40, seed=3,
                      resume=tmp_path / "ck").check()
    assert plan.agent == AgentSpec("ml", "extended") and dict(plan.overrides) == {"eta": 0.5}
    assert plan.request.checkpoint_path == tmp_path / "ck"
    sc = chain_scenario(3)
    assert plan.spec(sc) == RunSpec.build(sc, agent="ml@extended", steps=40, seed=3,
                                          overrides={"eta": 0.5})
    with pytest.raises(FieldError, match="agent 'ml' is not in this run|'x' is not in this run"):
        RunRequest(sets=("x.eta=1",)).check()
    assert RunRequest().check().checkpoints(plan.spec(sc)) is None


@pytest.mark.parametrize("kind", ["device", "fifo", "folder"])
def test_a_resume_file_that_is_not_a_regular_file_is_refused_as_an_input(tmp_path, kind):
    """Issue 32: ``--resume`` names a file to read first; a device there is "not a regular
    file", not "not replaced" (as if it were only an output)."""
    import os

    path = {"device": Path("/dev/null"), "fifo": tmp_path / "ck", "folder": tmp_path}[kind]
    if kind == "fifo":
        os.mkfifo(path)
    with pytest.raises(UsageError) as err:
        RunRequest(resume=path).check()
    said = str(err.value)
    assert said.startswith(f"--resume {path}: is a ") and "not a regular file" in said
    assert "not replaced" not in said and said.endswith("(expected a checkpoint file)")


def test_a_checkpointed_warm_start_reads_its_graph_once(tmp_path, monkeypatch):
    """The checkpoint binds the run to the graph's digest, taken from the one read of it."""
    import hashlib

    import cogarch.files.regular as regular
    from cogarch.scenario.builtin import resolve_scenario

    graph = Path(__file__).resolve().parent.parent / "knowledge" / "paper-6.json"
    reads: list[str] = []
    real = regular.open_regular

    def counted(p, *args, **kwargs):
        reads.append(str(p))
        return real(p, *args, **kwargs)

    monkeypatch.setattr(regular, "open_regular", counted)
    plan = RunRequest(agent="ml", steps=50, load_graph=graph,
                      checkpoint=tmp_path / "ck").check()
    checkpoints = plan.checkpoints(plan.spec(resolve_scenario("paper-6")))
    assert checkpoints is not None
    digest = hashlib.sha256(graph.read_bytes()).hexdigest()
    assert checkpoints.binding["extra"]["load_graph"] == digest
    assert reads.count(str(graph)) == 1


def test_params_files_merge_in_order_and_set_wins_per_key(tmp_path):
    """One pass over the overrides: the files in the order given (later wins), ``--set`` last."""
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("agents:\n  q:\n    bins: 2\n    alpha: 0.3\n    discount: 0.8\n")
    second.write_text("agents:\n  q:\n    alpha: 0.4\n")
    plan = RunRequest(agent="q", params_files=(first, second), sets=("discount=0.9",)).check()
    assert dict(plan.overrides) == {"bins": 2, "alpha": 0.4, "discount": 0.9}


def test_two_bad_inputs_report_the_one_checked_first(tmp_path, monkeypatch):
    """The order errors come in: ``--set``, then each ``--params`` file, then the outputs, then
    the graph to save, then the warm-start graph (its format before its file)."""
    from cogarch.errors import GraphFileError
    from cogarch.run.params import ParamsFileError

    monkeypatch.chdir(tmp_path)
    bad_params = tmp_path / "p.yaml"
    bad_params.write_text("agents:\n  q:\n    bins: 0\n")
    clash = {"out": Path("a.json"), "trace_file": Path("a.json")}
    with pytest.raises(FieldError) as field:
        RunRequest(agent="q", sets=("bins",), params_files=(bad_params,)).check()
    assert field.value.field == "set"
    with pytest.raises(ParamsFileError, match=r"p\.yaml:3:11: agents\.q\.bins"):
        RunRequest(agent="q", params_files=(bad_params, tmp_path / "none.yaml"),
                   **clash).check()
    with pytest.raises(ParamsFileError, match="none.yaml: cannot read file"):
        RunRequest(agent="q", params_files=(tmp_path / "none.yaml", bad_params)).check()
    with pytest.raises(UsageError, match="--out and --trace-file both name a.json"):
        RunRequest(save_graph=Path("g.bad"), **clash).check()
    with pytest.raises(GraphFileError, match="g.bad: unknown graph format '.bad'"):
        RunRequest(save_graph=Path("g.bad"), load_graph=tmp_path / "none.json").check()
    with pytest.raises(GraphFileError, match="none.dot: Graphviz DOT .* written, not read"):
        RunRequest(load_graph=tmp_path / "none.dot").check()
    with pytest.raises(GraphFileError, match="none.json: no such file"):
        RunRequest(load_graph=tmp_path / "none.json").check()
