"""Which steps a trace shows: a step window ``A:B`` and a level (every step, or events only)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from cogarch.errors import UsageError
from cogarch.events import Learned, StepEvent

Level = Literal["all", "events"]
LEVELS: tuple[Level, ...] = ("all", "events")

_WINDOW = re.compile(r"^\s*(\d*)\s*:\s*(\d*)\s*$")


@dataclass(frozen=True, slots=True)
class Window:
    """Steps ``start <= step < stop`` (0-based, like a Python slice); ``stop`` None = to the end."""

    start: int = 0
    stop: int | None = None

    def __contains__(self, step: int) -> bool:
        return step >= self.start and (self.stop is None or step < self.stop)

    def __str__(self) -> str:
        return f"{self.start}:{'' if self.stop is None else self.stop}"


def parse_window(text: str, *, option: str = "--steps") -> Window:
    """``"A:B"``, ``"A:"`` or ``":B"`` as a :class:`Window`; UsageError otherwise."""
    m = _WINDOW.match(text)
    if m is None:
        raise UsageError(f"{option} {text!r}: expected A:B (steps A to B-1), A: or :B")
    start = int(m[1]) if m[1] else 0
    stop = int(m[2]) if m[2] else None
    if stop is not None and stop <= start:
        raise UsageError(f"{option} {text!r}: B must be greater than A")
    return Window(start, stop)


def parse_level(text: str, *, option: str = "--trace-level") -> Level:
    if text not in LEVELS:
        raise UsageError(f"{option} {text!r}: expected all or events")
    return text  # type: ignore[return-value]


#: Learned kinds that add to what the agent knows (weight and bias changes only tune it).
NEW_KINDS = frozenset({"node", "edge", "abstract_pain"})
#: A TD-FALCON category counts when it was made (or a full network replaced one), not when an
#: existing one was updated: TD-FALCON updates a category on every step.
NEW_CATEGORY = frozenset({"created", "replaced", "new"})


def is_new(item: Learned) -> bool:
    return item.kind in NEW_KINDS or (item.kind == "category" and item.detail in NEW_CATEGORY)


def is_event(event: StepEvent, previous_winner: str | None) -> bool:
    """A step worth showing at level ``events``: something new was learned (a node, an edge, an
    abstract pain, a category), or the winning pain changed.

    Weight and bias updates alone do not count: the ML agent makes them on nearly every step, so
    counting them would make ``events`` almost the same as ``all``.
    """
    return any(is_new(x) for x in event.learned) or event.winner != previous_winner


class StepSelector:
    """Decides, event by event, which steps to show. Feed it every event, in order.

    The winner is compared with the previous *event's* winner (shown or not), so hiding steps
    never changes which later steps count as events. The first step counts as a change.
    """

    def __init__(self, *, level: Level = "all", window: Window | None = None) -> None:
        self.level = level
        self.window = window or Window()
        self._previous: str | None = None
        self._first = True

    def __call__(self, event: StepEvent) -> bool:
        changed = self._first or is_event(event, self._previous)
        self._first = False
        self._previous = event.winner
        if event.step not in self.window:
            return False
        return self.level == "all" or changed
