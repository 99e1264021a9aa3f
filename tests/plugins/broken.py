"""Plug-in agents that each break the protocol one way: a bad action, or an exception."""

from __future__ import annotations

from typing import Any

import numpy as np


class _Agent:
    """Returns ``value`` from every ``act``; raises ``raises`` in the method ``where``."""

    name = "broken"
    value: Any = 0
    where = ""
    raises: BaseException | None = None

    def _maybe(self, method: str) -> None:
        if self.where == method and self.raises is not None:
            raise self.raises

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self._maybe("reset")

    def act(self, observation: Any) -> Any:
        self._maybe("act")
        return self.value

    def learn(self, before: Any, action: int, after: Any) -> None:
        self._maybe("learn")


class MinusOne(_Agent):
    value = -1


class Huge(_Agent):
    value = 10**30


class Text(_Agent):
    value = "0"


class Nothing(_Agent):
    value = None


class Float(_Agent):
    value = 0.0


class Bool(_Agent):
    value = True


class RaisesInAct(_Agent):
    where, raises = "act", ValueError("boom")


class RaisesInLearn(_Agent):
    where, raises = "learn", KeyError("missing")


class RaisesInReset(_Agent):
    where, raises = "reset", RuntimeError("no reset")


class ExitsInAct(_Agent):
    where, raises = "act", SystemExit(3)


class Invisible(_Agent):
    """Always the last action id, which paper-6 does not show at the start."""

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self.value = knowledge.n_actions - 1


class NumpyVisible(_Agent):
    """A numpy integer of a visible action: allowed (an int for every purpose)."""

    def act(self, observation: Any) -> Any:
        return np.int64(observation.visible.actions[0])


class EmitsTwice(_Agent):
    """Emits two events every step (the runner takes at most one)."""

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self._emit = emit

    def learn(self, before: Any, action: int, after: Any) -> None:
        from cogarch.events import StepEvent

        if self._emit is not None:
            self._emit(StepEvent())
            self._emit(StepEvent())


class EmitsText(_Agent):
    """Emits a string instead of a StepEvent."""

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self._emit = emit

    def learn(self, before: Any, action: int, after: Any) -> None:
        if self._emit is not None:
            self._emit("explore")


class ClosesInAct(_Agent):
    """Raises GeneratorExit (a BaseException, not an Exception) from ``act``."""

    where, raises = "act", GeneratorExit("closed")


class OwnBaseExceptionInLearn(_Agent):
    """Raises a BaseException subclass of its own from ``learn``."""

    class Escape(BaseException):
        pass

    where, raises = "learn", Escape("out")


class _Emits(_Agent):
    """Emits ``event()`` at every step."""

    def reset(self, *, knowledge: Any, rng: np.random.Generator, emit: Any = None) -> None:
        self._emit = emit

    def event(self) -> Any:
        raise NotImplementedError

    def learn(self, before: Any, action: int, after: Any) -> None:
        if self._emit is not None:
            self._emit(self.event())


class EmitsUnknownReason(_Emits):
    """A StepEvent whose reason is none of the kinds a trace holds."""

    def event(self) -> Any:
        from cogarch.events import StepEvent

        return StepEvent(reason="because")  # type: ignore[arg-type]


class EmitsControlPlan(_Emits):
    """A plan holding a terminal escape sequence."""

    def event(self) -> Any:
        from cogarch.events import StepEvent

        return StepEvent(reason="planned", plan=("\x1b[2Jpain:hunger",))


class LongWhy(_Emits):
    """A 100,000-character why with line breaks and an escape, at every step."""

    def event(self) -> Any:
        from cogarch.events import StepEvent

        return StepEvent(reason="exploit", why="\x1b[31m" + "because\n" * 12_500)
