"""What the tabular and fusion-ART learners share beyond :mod:`cogarch.rl`: Q rows.

The reward, readings, state encodings, observation vector, exploration and step events every RL
learner shares live in :mod:`cogarch.rl`, below both the agents and the Gymnasium env. Here:

- **Q rows** (:func:`q_row`, :class:`SparseRow`): a state's row of Q values, dense up to
  :data:`DENSE_ROW_MAX` actions, else only the values set.
"""

from __future__ import annotations

from typing import Any

import numpy as np



#: Largest action count for which a tabular learner keeps a full row per state (8 bytes an
#: action: 32 KB a row); above it a row holds only the values it was given (:class:`SparseRow`).
#: paper-18 has 324 actions; a 1,000-level chain has 10^6, where full rows took gigabytes.
DENSE_ROW_MAX = 4096


class SparseRow:
    """A row of Q values over every action id holding only the values set; the rest ``initial``.

    Indexing is a dense row's: ``row[a]`` a value, ``row[a] = v``, and ``row[actions]`` (an
    array of sorted, distinct action ids) the values of those actions as an array, so the
    learners use either kind unchanged and compute the same numbers.
    """

    __slots__ = ("initial", "values")

    def __init__(self, initial: float) -> None:
        self.initial = initial
        self.values: dict[int, float] = {}

    def __getitem__(self, index: int | np.integer | np.ndarray) -> Any:
        if isinstance(index, np.ndarray):
            return self.over(index)
        return self.values.get(int(index), self.initial)

    def __setitem__(self, index: int | np.integer, value: float) -> None:
        self.values[int(index)] = value

    def over(self, actions: np.ndarray) -> np.ndarray:
        """The values of ``actions`` (sorted, distinct ids): stored ones, else ``initial``."""
        q = np.full(len(actions), self.initial)
        values = self.values
        if values:
            keys = np.fromiter(values.keys(), dtype=np.int64, count=len(values))
            vals = np.fromiter(values.values(), dtype=float, count=len(values))
            pos = np.searchsorted(actions, keys)
            inside = pos < len(actions)
            inside[inside] = actions[pos[inside]] == keys[inside]
            q[pos[inside]] = vals[inside]
        return q


def q_row(n_actions: int, initial: float) -> np.ndarray | SparseRow:
    """A new state's row: a full array for up to :data:`DENSE_ROW_MAX` actions, else sparse."""
    if n_actions <= DENSE_ROW_MAX:
        return np.full(n_actions, initial)
    return SparseRow(initial)


__all__ = [
    "DENSE_ROW_MAX",
    "SparseRow",
    "q_row",
]
