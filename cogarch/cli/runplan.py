"""One run as a caller asks for it (:class:`RunRequest`) and as checked (:class:`RunPlan`).

The rules between a run's outputs live here, not in a command: which files must differ,
that ``checkpoint_every`` needs a checkpoint, that a checkpointed run cannot continue a printed
trace or a live dashboard, that a dashboard prints nothing under ``quiet``, the trace's level
and window, the graph files, and that resuming a run with a trace file needs the checkpoint's
trace mark. :meth:`RunRequest.check` applies them in one order (bad values and unwritable
paths fail before the scenario is read or anything is run) and parses the agent, its seed,
steps and mode once; errors are the project's :class:`~cogarch.errors.UsageError` (a
:class:`~cogarch.errors.FieldError` where one field is wrong), named as ``cogarch run``'s
options, so the CLI only maps them to exit status 2.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.agents import AgentSpec
from cogarch.run.checkpoint import CHECKPOINT_EVERY
from cogarch.errors import UsageError
from cogarch.files.paths import check_distinct, check_writable, input_problem
from cogarch.scenario.model import MAX_STEPS, check_mode, check_seed, check_steps
from cogarch.trace.select import Level, Window, parse_level, parse_window
from cogarch.run.warmstart import WarmStart

if TYPE_CHECKING:
    from cogarch.cli.graph_options import GraphOptions
    from cogarch.cli.trace_options import TraceOptions
    from cogarch.run.checkpointing import Checkpoints
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.model import Scenario

@dataclass(frozen=True)
class RunRequest:
    """What is asked of one run, unchecked: the options of ``cogarch run`` by field name.

    ``agent`` is ``NAME[@PRESET]`` as given; ``sets`` are ``KEY=VALUE`` items (``--set``);
    ``params_files`` parameter files (``--params``, later ones win, ``sets`` over them).
    """

    agent: str = "ml"
    mode: str | None = None
    steps: int | None = None
    seed: int | None = None
    sets: Sequence[str] = ()
    params_files: Sequence[Path] = ()
    out: Path | None = None
    quiet: bool = False
    trace: bool = False
    trace_level: str | None = None
    trace_steps: str | None = None
    live: bool = False
    trace_file: Path | None = None
    save_graph: Path | None = None
    load_graph: Path | None = None
    checkpoint: Path | None = None
    checkpoint_every: int | None = None
    resume: Path | None = None
    stop_when_learned: bool = False
    curve: Path | None = None

    @property
    def checkpoint_path(self) -> Path | None:
        """Where checkpoints go: ``checkpoint``, else the file resumed from."""
        return self.checkpoint if self.checkpoint is not None else self.resume

    @property
    def printed(self) -> bool:
        """Whether the steps are printed (``trace``, or a level or window given)."""
        return self.trace or self.trace_level is not None or self.trace_steps is not None

    def check(self) -> RunPlan:
        """Every rule of the request, in order; the checked plan (raises UsageError); the
        warm-start graph is read last (bad files fail here)."""
        from cogarch.graphio import graph_format
        from cogarch.run.overrides import agent_overrides

        if self.mode is not None:
            check_mode(self.mode)
        if self.steps is not None:
            check_steps(self.steps)
        if self.seed is not None:
            check_seed(self.seed)
        agent = AgentSpec.parse(self.agent)
        overrides = agent_overrides(sets=self.sets, files=self.params_files or None,
                                    agents=[agent.name])[agent.name]
        self._check_outputs()
        level, window = self._trace_selection()
        if self.save_graph is not None:
            graph_format(self.save_graph)
            check_writable(self.save_graph, "save_graph")
        warm = None if self.load_graph is None else WarmStart.read(self.load_graph,
                                                                   agent=agent.name)
        return RunPlan(request=self, agent=agent, overrides=overrides, trace_level=level,
                       trace_window=window, warm=warm)

    def _check_outputs(self) -> None:
        """The files the run writes (distinct, writable) and the rules between them: what a
        checkpointed run cannot continue, what ``--checkpoint-every`` needs, and that
        ``--live`` is not ``--quiet``."""
        ck_path = self.checkpoint_path
        partial = None if self.trace_file is None else self.trace_file.with_name(
            self.trace_file.name + ".partial"
        )
        check_distinct(out=self.out, save_graph=self.save_graph, trace_file=self.trace_file,
                       checkpoint=ck_path, trace_partial=partial if ck_path is not None else None,
                       curve=self.curve)
        if self.out is not None:
            check_writable(self.out)
        if self.curve is not None:
            check_writable(self.curve, "curve")
            if ck_path is not None:
                raise UsageError(
                    "--curve writes the run's pain in one go; a checkpointed run cannot "
                    "continue it (give --curve or --checkpoint/--resume)"
                )
        if self.checkpoint_every is not None:
            if ck_path is None:
                raise UsageError("--checkpoint-every needs --checkpoint (or --resume)")
            if not 1 <= self.checkpoint_every <= MAX_STEPS:
                raise UsageError(
                    f"--checkpoint-every {self.checkpoint_every}: must be 1 to {MAX_STEPS:,}"
                )
        if self.resume is not None and (why := input_problem(self.resume)) is not None:
            # an input first (the checkpoint to continue), so not "it is not replaced"
            raise UsageError(f"--resume {self.resume}: {why} (expected a checkpoint file)")
        if ck_path is not None:
            check_writable(ck_path, "checkpoint" if self.checkpoint is not None else "resume")
            if self.live or self.printed:
                raise UsageError(
                    "--checkpoint/--resume continue the result, the saved graph and the trace "
                    "file; the printed trace and the live dashboard cannot be continued (use "
                    "--trace-file)"
                )
        if self.live and self.quiet:
            raise UsageError(
                "--live and --quiet: --live draws a dashboard, --quiet prints nothing; give one "
                "of them"
            )

    def _trace_selection(self) -> tuple[Level | None, Window | None]:
        """The printed trace's level (None: no printed trace) and window; the trace file."""
        lvl = parse_level(self.trace_level) if self.trace_level is not None else None
        window = (
            parse_window(self.trace_steps, field="trace_steps")
            if self.trace_steps is not None else None
        )
        printed = self.trace or lvl is not None or window is not None
        if printed and self.live:
            raise UsageError("--live draws a dashboard; it cannot be combined with --trace, "
                             "--trace-level or --trace-steps (use --trace-file to keep the steps)")
        if self.trace_file is not None:
            if self.trace_file.suffix.lower() not in (".jsonl", ".ndjson"):
                raise UsageError(f"--trace-file {self.trace_file}: expected a .jsonl file")
            check_writable(self.trace_file, "trace_file")
        return ((lvl or "all") if printed else None), window


@dataclass(frozen=True)
class RunPlan:
    """A checked :class:`RunRequest`: the parsed agent, its overrides, what to trace, the
    warm-start graph; :meth:`spec` and :meth:`checkpoints` finish it once the scenario is
    known."""

    request: RunRequest
    agent: AgentSpec
    overrides: Mapping[str, Any] = field(default_factory=dict)
    trace_level: Level | None = None  # None: no printed trace
    trace_window: Window | None = None
    warm: WarmStart | None = None

    @property
    def traced(self) -> TraceOptions:
        """The trace outputs: the printed steps, the live dashboard, the trace file."""
        from cogarch.cli.trace_options import TraceOptions

        return TraceOptions(level=self.trace_level, window=self.trace_window,
                            live=self.request.live, file=self.request.trace_file)

    @property
    def graphs(self) -> GraphOptions:
        """The warm-start graph to apply and the graph file to write."""
        from cogarch.cli.graph_options import GraphOptions

        return GraphOptions(warm=self.warm, save=self.request.save_graph)

    def spec(self, scenario: Scenario) -> RunSpec:
        """The run of this plan on ``scenario`` (its defaults for mode, seed and steps)."""
        from cogarch.run.spec import RunSpec

        r = self.request
        return RunSpec.build(scenario, agent=self.agent, mode=r.mode, seed=r.seed,
                             steps=r.steps, overrides=self.overrides)

    def check_learner(self, spec: RunSpec) -> None:
        """``--stop-when-learned`` needs an agent with a concept graph (learned_all_at)."""
        from cogarch.agents import agent_entry, capabilities

        if not capabilities(agent_entry(spec.agent).classes()[0]).concept_graph:
            raise UsageError(
                f"--stop-when-learned: agent {spec.label!r} has no concept graph, so it never "
                "has a learned_all_at to stop at (use an agent with a graph, e.g. ml)"
            )

    def checkpoints(self, spec: RunSpec) -> Checkpoints | None:
        """The run's checkpoint settings (None without one); when resuming, the verified
        checkpoint to continue (another run's or a damaged file is a CheckpointError)."""
        from cogarch.run.checkpointing import Checkpoints

        r = self.request
        path = r.checkpoint_path
        if path is None:
            return None
        # the warm-start graph's digest, from the one read of it (check)
        extra: dict[str, Any] = {"trace_file": r.trace_file is not None,
                                 "load_graph": None if self.warm is None else self.warm.digest}
        if r.stop_when_learned:  # a run that may stop keeps another pain summary
            extra["stop_when_learned"] = True
        return Checkpoints.at(path, spec, every=r.checkpoint_every or CHECKPOINT_EVERY,
                              resume=r.resume, extra=extra)

    def trace_mark(self, checkpoints: Checkpoints | None) -> dict[str, int] | None:
        """Where the trace file of a resumed run goes on (None when not resuming); a trace file
        needs the checkpoint's mark of it."""
        if checkpoints is None or checkpoints.resume is None:
            return None
        mark = checkpoints.resume.header.get("trace")
        if self.request.trace_file is not None and not isinstance(mark, dict):
            raise UsageError(f"--resume {self.request.resume}: the checkpoint holds no trace "
                             "file's mark")
        return mark if isinstance(mark, dict) else None
