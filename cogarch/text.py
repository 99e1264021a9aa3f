"""Safe rendering of user-supplied text: no terminal control sequences, no megabyte messages.

Any string that came from an input file (a YAML key, a graph label, a trace action) may hold
escape sequences that would move the cursor, recolour or retitle the user's terminal,
bidirectional controls that would show it in another order than it is, or be a megabyte long.
Messages show such strings through :func:`shown` (quoted, clipped, escaped); whole messages
are passed through :func:`escape_controls` before they are printed.
"""

from __future__ import annotations

import re

#: C0 and C1 control characters and DEL, except newline and tab (they lay text out), and the
#: bidirectional controls (U+061C, U+200E, U+200F, U+202A to U+202E, U+2066 to U+2069): a
#: right-to-left override makes a terminal show text in another order than it is (issue 32).
_CONTROL = re.compile(
    "[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]"
)
#: Longest user string quoted whole in a message.
CLIP = 60


def escape_controls(text: str) -> str:
    """``text`` with every control character (but newline and tab) as a visible escape:
    ``\\x1b`` for those below U+0100, ``\\u202e`` for the bidirectional ones."""
    return _CONTROL.sub(_escape, text)


def _escape(match: re.Match[str]) -> str:
    code = ord(match.group())
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def clip(text: str, limit: int = CLIP) -> str:
    """At most ``limit`` characters of ``text``, saying how long it was when cut."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text):,} characters)"


def shown(value: object, limit: int = CLIP) -> str:
    """A user value for a message: ``repr``-quoted, clipped and free of control characters."""
    if isinstance(value, str):
        text = clip(value, limit)
        return escape_controls(repr(text) if text is value else repr(value[:limit]) + text[limit:])
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3 * limit:
        # str() of a huge int is slow and refused past 4,300 digits: estimate from the bits.
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1:,} digits"
    return escape_controls(clip(repr(value), limit))


__all__ = ["CLIP", "clip", "escape_controls", "shown"]
