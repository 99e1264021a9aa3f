"""Which steps a trace shows: a step window ``A:B`` and a level (every step, or events only)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from cogarch.errors import FieldError
from cogarch.events import Learned, StepEvent
from cogarch.trace.explain import motive
from cogarch.trace.explain import short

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


def parse_window(text: str, *, field: str = "steps") -> Window:
    """``"A:B"``, ``"A:"`` or ``":B"`` as a :class:`Window`; a FieldError naming ``field``."""
    m = _WINDOW.match(text)
    if m is None:
        raise FieldError(field, "expected A:B (steps A to B-1), A: or :B", value=repr(text))
    start = int(m[1]) if m[1] else 0
    stop = int(m[2]) if m[2] else None
    if stop is not None and stop <= start:
        raise FieldError(field, "B must be greater than A", value=repr(text))
    return Window(start, stop)


def parse_level(text: str, *, field: str = "trace_level") -> Level:
    """``all`` or ``events``; a FieldError naming ``field`` otherwise."""
    if text not in LEVELS:
        raise FieldError(field, "expected all or events", value=repr(text))
    return text


#: Learned kinds that add to what the agent knows (weight and bias changes only tune it).
NEW_KINDS = frozenset({"node", "edge", "abstract_pain"})
#: A TD-FALCON category counts when it was made (or a full network replaced one), not when an
#: existing one was updated: TD-FALCON updates a category on every step.
NEW_CATEGORY = frozenset({"created", "replaced", "new"})


def is_new(item: Learned) -> bool:
    return item.kind in NEW_KINDS or (item.kind == "category" and item.detail in NEW_CATEGORY)


def shown_because(
    event: StepEvent, *, won_before: set[str], kinds_before: set[str]
) -> list[str]:
    """Why a step is an event (empty: it is not). Three rules, each bounded:

    - it learned something new (a node, an edge, an abstract pain, a new TD-FALCON category):
      at most a few dozen steps in a run, however long;
    - a pain wins for the first time: at most one step per pain;
    - a kind of choice is made for the first time (planned, bored, curious, exploring, explore,
      exploit, ...): at most one step per kind.

    Weight and bias updates alone do not count, and neither does a winner that merely changes
    back to one that has won before: the ML agent does both on nearly every step (its winner
    alternates between hunger and the lack of a resource), so counting them would make
    ``events`` almost the same as ``all``.
    """
    why: list[str] = []
    if any(is_new(x) for x in event.learned):
        why.append("learned something new")
    if event.winner is not None and event.winner not in won_before:
        why.append(f"{short(event.winner)} wins for the first time")
    kind = motive(event)
    if kind not in kinds_before:
        why.append(f"first {kind} step")
    return why


class StepSelector:
    """Decides, event by event, which steps to show. Feed it every event, in order.

    Hidden steps (outside the window) still count as seen, so a window never changes which
    later steps are events. ``reasons`` holds why the last event was selected at level events.
    """

    def __init__(self, *, level: Level = "all", window: Window | None = None) -> None:
        self.level = level
        self.window = window or Window()
        self._won: set[str] = set()
        self._kinds: set[str] = set()
        self.reasons: list[str] = []

    def __call__(self, event: StepEvent) -> bool:
        self.reasons = shown_because(event, won_before=self._won, kinds_before=self._kinds)
        if event.winner is not None:
            self._won.add(event.winner)
        self._kinds.add(motive(event))
        if event.step not in self.window:
            return False
        return self.level == "all" or bool(self.reasons)
