"""What counts as an action id: the one check the plug-in guard and the Gymnasium env share.

An action id is an ``int`` (or numpy integer) in ``0..n_actions-1``. A ``bool`` is not one
(``True`` would silently be action 1), nor is a float (``1.5``) or a string (``'0'``), though
Python would convert each: an agent or a caller that hands over such a value has a bug the
run should name, not hide.
"""

from __future__ import annotations

import numpy as np

from cogarch.text import shown


def action_problem(action: object, n_actions: int) -> tuple[str, str] | None:
    """None when ``action`` is an action id of a world with ``n_actions`` actions; else the
    value as a message shows it and why it is not one."""
    if isinstance(action, bool | np.bool_) or not isinstance(action, int | np.integer):
        return (
            f"{shown(action)} ({type(action).__name__})",
            f"expected an action id, an int in 0..{n_actions - 1}",
        )
    if not 0 <= int(action) < n_actions:
        return shown(int(action)), f"not an action id (0..{n_actions - 1})"
    return None


__all__ = ["action_problem"]
