"""Agents of one's own, named on the command line as ``package.module:Class``.

The module is imported (the current folder is searched too, as ``python -m`` does), the class
checked for the agent protocol (``reset``, ``act``, ``learn``, a ``name``), and its parameters
taken from its ``Params`` attribute (a :class:`~cogarch.agents.base.AgentParams` subclass) when
it has one. docs/agents.md describes the protocol.

Such an agent is run through :class:`GuardedAgent`, which holds it to the protocol: an action
that is not an ``int`` action id, or an exception raised in ``reset``/``act``/``learn`` (or
while importing or building it), is an :class:`~cogarch.errors.AgentError` naming the agent
and the step (the CLI prints ``error: agent X ...`` and exits 2); an action id that is not
visible at the step is allowed (the step does nothing) and counted in
:attr:`GuardedAgent.invisible_actions`, which ``cogarch run`` reports when the run ends.
"""

from __future__ import annotations

import functools
import importlib
import os
import re
import sys
from typing import Any

import numpy as np

from cogarch.agents.base import AgentParams, NoParams
from cogarch.errors import AgentError, FieldError, StopRequest
from cogarch.text import shown
from cogarch.world.actions import action_problem

_PATH = re.compile(r"[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_]\w*")
#: What an agent class must have (docs/agents.md).
PROTOCOL = ("reset", "act", "learn")


def is_path(name: str) -> bool:
    """Whether an agent name is a ``package.module:Class`` path (built-in names have no ``:``)."""
    return ":" in name


@functools.cache
def load(path: str) -> tuple[type, type[AgentParams], bool]:
    """(class, parameter class, whether the class takes the parameters) of agent ``path``."""
    if not _PATH.fullmatch(path):
        raise FieldError("agent", f"{path!r}: expected a built-in name or package.module:Class")
    module_name, _, class_name = path.partition(":")
    module = _import(path, module_name)
    cls = getattr(module, class_name, None)
    if not isinstance(cls, type):
        raise FieldError("agent", f"{path!r}: module {module_name} has no class {class_name}")
    missing = [m for m in PROTOCOL if not callable(getattr(cls, m, None))]
    if missing or not isinstance(getattr(cls, "name", None), str):
        what = ", ".join([*missing, *([] if isinstance(getattr(cls, "name", None), str)
                                      else ["a str attribute name"])])
        raise FieldError(
            "agent", f"{path!r}: {class_name} is not an agent (missing {what}; see docs/agents.md)"
        )
    params = getattr(cls, "Params", None)
    if params is None:
        return cls, NoParams, False
    if not (isinstance(params, type) and issubclass(params, AgentParams)):
        raise FieldError(
            "agent", f"{path!r}: {class_name}.Params must subclass cogarch.agents.base.AgentParams"
        )
    return cls, params, True


def _import(path: str, module_name: str) -> object:
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        top = module_name.split(".")[0]
        here = os.getcwd()
        if exc.name is None or exc.name.split(".")[0] != top or here in sys.path:
            raise FieldError("agent", f"{path!r}: cannot import {module_name}: {exc}") from None
        sys.path.insert(0, here)  # like python -m: the current folder's packages
        return _import(path, module_name)
    except StopRequest:
        raise
    except BaseException as exc:  # the user's module failed while importing; even sys.exit()
        # or raise KeyboardInterrupt in it is its failure, reported as one (not a silent exit
        # 7 or 130)
        raise FieldError(
            "agent", f"{path!r}: importing {module_name} failed: {_failure(exc)}"
        ) from None


#: What the guard lets pass: the user's Ctrl-C and a signal's stop request. Everything else an
#: agent raises, SystemExit and GeneratorExit included, is its failure (issue 32, A7).
_PASSES = (KeyboardInterrupt, StopRequest, AgentError)


def _failure(exc: BaseException) -> str:
    """``TypeName: message`` of an exception an agent raised (``SystemExit: 3`` too)."""
    text = str(exc)
    return f"{type(exc).__name__}: {shown(text, 200)[1:-1]}" if text else type(exc).__name__


class GuardedAgent:
    """An agent of one's own, held to the protocol (see the module's docstring).

    Everything else (``name``, ``concept_graph``, ``graph_revision``, ``checkpoints``, ...) is
    the wrapped agent's; the checks change no action, so a run is the same with or without it.
    """

    def __init__(self, inner: Any, label: str) -> None:
        self._inner, self._label = inner, label
        self._n_actions = 0
        #: How many actions were valid ids but not visible at their step (each did nothing),
        #: and the first step that had one.
        self.invisible_actions = 0
        self.first_invisible_at: int | None = None

    @classmethod
    def build(cls, make: Any, label: str) -> GuardedAgent:
        """``make()`` (the class, with its parameters) wrapped; its exceptions are AgentErrors."""
        try:
            inner = make()
        except _PASSES:
            raise
        except BaseException as exc:  # the user's constructor failed
            raise AgentError(f"agent {label!r}: creating it failed: {_failure(exc)}") from None
        return cls(inner, label)

    def unwrap(self) -> Any:
        """The agent held to the protocol (whose capabilities these are)."""
        return self._inner

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("_inner", "_label", "_n_actions", "_step",
                                             "_emitted"):
            raise AttributeError(name)  # never delegate these (pickling, half-built copies)
        return getattr(self._inner, name)

    def _raised(self, method: str, step: int | None, exc: BaseException) -> AgentError:
        at = "" if step is None else f" (at step {step})"
        return AgentError(f"agent {self._label!r}: {method} raised {_failure(exc)}{at}")

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self._n_actions = int(knowledge.n_actions)
        self._step: int | None = None
        self._emitted = 0
        sink = None if emit is None else _GuardedSink(self, emit)
        try:
            self._inner.reset(knowledge=knowledge, rng=rng, emit=sink)
        except _PASSES:
            raise
        except BaseException as exc:  # the user's code failed (see _PASSES)
            raise self._raised("reset", None, exc) from None

    def emitted(self, event: Any) -> None:
        """Check one event the agent emits: a StepEvent, at most one per step."""
        from cogarch.events import StepEvent

        at = "" if self._step is None else f" at step {self._step}"
        if not isinstance(event, StepEvent):
            raise AgentError(
                f"agent {self._label!r} emitted {shown(event)} ({type(event).__name__}){at}: "
                "expected a cogarch.events.StepEvent"
            )
        self._emitted += 1
        if self._emitted > 1:
            raise AgentError(
                f"agent {self._label!r} emitted more than one event{at} (at most one per step)"
            )

    def act(self, observation: Any) -> int:
        step = observation.step
        self._step, self._emitted = step, 0
        try:
            action = self._inner.act(observation)
        except _PASSES:
            raise
        except BaseException as exc:  # the user's code failed (see _PASSES)
            raise self._raised("act", step, exc) from None
        problem = action_problem(action, self._n_actions)
        if problem is not None:
            value, why = problem
            raise AgentError(
                f"agent {self._label!r} returned {value} from act at step {step}: {why}"
            )
        action = int(action)
        if not observation.visible.mask[action]:
            self.invisible_actions += 1
            if self.first_invisible_at is None:
                self.first_invisible_at = step
        return action

    def learn(self, before: Any, action: int, after: Any) -> None:
        try:
            self._inner.learn(before, action, after)
        except _PASSES:
            raise
        except BaseException as exc:  # the user's code failed (see _PASSES)
            raise self._raised("learn", before.step, exc) from None

    def invisible_note(self) -> str | None:
        """A sentence for the end of the run when some actions were not visible, else None."""
        n = self.invisible_actions
        if n == 0:
            return None
        return (
            f"agent {self._label!r} chose an action that was not visible {n:,} "
            f"time{'s' if n > 1 else ''} (first at step {self.first_invisible_at}); "
            "such a step does nothing (observation.visible.actions lists the visible ones)"
        )


class _GuardedSink:
    """The event sink a guarded agent gets: each event checked, then passed on (picklable, so
    an agent that keeps its sink can still be checkpointed)."""

    def __init__(self, guard: GuardedAgent, emit: Any) -> None:
        self._guard, self._emit = guard, emit

    def __call__(self, event: Any) -> None:
        self._guard.emitted(event)
        self._emit(event)
