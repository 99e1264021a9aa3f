"""Safe rendering of user text (cogarch.text): controls escaped, long strings clipped."""

from __future__ import annotations

import pytest

from cogarch.text import escape_controls, shown


@pytest.mark.parametrize(
    ("raw", "escaped"),
    [
        ("a\u202eb", "a\\u202eb"),  # right-to-left override
        ("\u2066x\u2069", "\\u2066x\\u2069"),  # left-to-right isolate ... pop isolate
        ("\u200f\u061c", "\\u200f\\u061c"),
        ("\x1b[31m", "\\x1b[31m"),
        ("line\nnext\ttab", "line\nnext\ttab"),
        ("café ✓", "café ✓"),
    ],
)
def test_bidi_and_terminal_controls_are_shown_as_escapes(raw, escaped):
    """Issue 32: U+202E and the other bidirectional controls reach no terminal as they are."""
    assert escape_controls(raw) == escaped


def test_a_shown_value_holds_no_bidi_control():
    assert "\u202e" not in shown("x\u202e" * 100)
