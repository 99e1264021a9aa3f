"""Choosing the steps of a trace: the A:B window and the events level."""

from __future__ import annotations

import pytest
from trace_samples import ml_events

from cogarch.errors import FieldError
from cogarch.trace import StepSelector, Window, parse_level, parse_window


@pytest.mark.parametrize(
    ("text", "window"),
    [
        ("3:7", Window(3, 7)),
        ("3:", Window(3, None)),
        (":7", Window(0, 7)),
        (" 0 : 1 ", Window(0, 1)),
    ],
)
def test_window_forms(text, window):
    assert parse_window(text) == window


@pytest.mark.parametrize("text", ["3", "a:b", "-1:4", "7:3", "4:4", "1:2:3", ""])
def test_bad_windows_are_field_errors(text):
    with pytest.raises(FieldError, match="^steps ") as info:
        parse_window(text)
    assert info.value.field == "steps"  # the library names the field; cli/ maps it to a flag
    with pytest.raises(FieldError) as info:
        parse_window(text, field="trace_steps")
    assert info.value.named("--trace-steps").startswith(f"--trace-steps {text!r}: ")


def test_window_is_half_open():
    w = Window(2, 4)
    assert [s for s in range(6) if s in w] == [2, 3]
    assert 10**9 in Window(5)


def test_level_names():
    assert parse_level("events") == "events"
    with pytest.raises(FieldError, match="expected all or events") as info:
        parse_level("some")
    assert info.value.field == "trace_level"


def test_hidden_steps_still_count_as_seen():
    # Step 3 is lack of food's first win; with the window starting at 4 it is hidden, and step
    # 4 (the same winner, nothing learned) must not count as a first win. Step 5 is bored.
    select = StepSelector(level="events", window=Window(4))
    assert [select(e) for e in ml_events()] == [False, False, False, False, False, True]


def test_events_level_without_window():
    select = StepSelector(level="events")
    assert [select(e) for e in ml_events()] == [True, True, True, True, False, True]


def test_a_winner_that_alternates_is_shown_once_per_pain():
    from cogarch.events import StepEvent

    select = StepSelector(level="events")
    shown = [
        select(StepEvent(step=i, agent="ml", action="Eat@Food", reason="planned",
                         winner=("pain:hunger", "abstract:food")[i % 2]))
        for i in range(1000)
    ]
    assert [i for i, s in enumerate(shown) if s] == [0, 1]


def test_weight_and_bias_updates_alone_are_not_events():
    from cogarch.events import Learned, StepEvent

    def step(i: int, *learned: Learned) -> StepEvent:
        return StepEvent(step=i, agent="x", action="Eat@Food", reason="planned",
                         winner="pain:hunger", learned=learned)

    select = StepSelector(level="events")
    shown = [
        select(step(0)),  # first step
        select(step(1, Learned("weight", "goal:Eat@Food -relieves-> pain:hunger", "", 0.6),
                    Learned("bias", "abstract:food", "", 0.4))),
        select(step(2, Learned("category", "category 3", "updated", 3.0))),
        select(step(3, Learned("category", "category 4", "created", 4.0))),
        select(step(4, Learned("node", "resource:money"))),
        select(step(5)),
    ]
    assert shown == [True, False, False, True, True, False]
