"""What tabular Q and Dyna-Q share to step in time that does not grow with untried pairs.

At 1,000 levels a state's row has 10^6 actions, almost all never tried and at the initial value
(:class:`~cogarch.agents.reinforcement.SparseRow` stores only the values set). Reading the row
over every visible action to act or to take its maximum cost milliseconds a step. The functions
here compute the same results from the stored values alone:

- :func:`visible_max`: the maximum over the visible actions, exactly the dense ``row[actions]
  .max()`` (a maximum of the same floats).
- :func:`choose`: :func:`~cogarch.rl.epsilon_greedy` over ``row[actions]``
  with the same random draws in the same order: one uniform draw for explore/exploit, exploring
  ``integers(len(actions))``, exploiting a draw ``integers(ties)`` only when the maximum is
  tied, and the same tie (ties in ascending action order). The j-th tie among the untried
  actions is found by skipping the few stored actions that are not tied, in O(stored).
- :class:`StateKeys`: :meth:`cogarch.rl.StateEncoding.key` with the availability
  part cached: the world shares one availability tuple between the steps that change no
  resource, and the key's bytes are the availability part's then the pains' (bins are taken
  element by element), so the key is the same bytes.

Rows above ``DENSE_ROW_MAX`` actions are :class:`TrackedRow`: a sparse row that also keeps, sorted,
the actions whose value differs from the initial one (``off``) and how many values exceed it
(``above``). While no value exceeds the initial one (always so with the default optimistic
initial value 1 / (1 - gamma), the largest return), the maximum is the initial value, the ties
are every visible action not in ``off``, and the j-th of them is found by a binary search over
``off``: O(log stored) a step. Otherwise the O(stored) path below gives the same numbers. Dense
rows take the original array path unchanged.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Sequence

import numpy as np

from cogarch.agents import reinforcement
from cogarch.agents.reinforcement import SparseRow
from cogarch.events import Reason
from cogarch.rl import StateEncoding, epsilon_greedy
from cogarch.rl.state import bin_readings
from cogarch.world import Observation, Visibility


class StageActions:
    """Per graded stage, the visible action ids (sorted int64 array) and the stage's mask.

    The array is the sorted visible ids (``np.sort`` of them, which are already ascending),
    taken from the mask once per stage.
    """

    __slots__ = ("_stage", "_actions", "_mask")

    def __init__(self) -> None:
        self._stage: int | None = None
        self._actions = np.empty(0, dtype=np.int64)
        self._mask = np.empty(0, dtype=bool)

    def __call__(self, vis: Visibility) -> tuple[np.ndarray, np.ndarray]:
        if vis.stage != self._stage or len(self._mask) != len(vis.mask):
            self._stage = vis.stage
            self._actions = np.flatnonzero(vis.mask).astype(np.int64, copy=False)
            self._mask = vis.mask
        return self._actions, self._mask


class StateKeys:
    """:meth:`StateEncoding.key <cogarch.rl.StateEncoding.key>`, the availability part reused
    while the world's availability tuple is the same object.

    The key's bytes are the availability part's then the pains' (each reading is binned on its
    own by :func:`cogarch.rl.state.bin_readings`), so a key built from cached parts is the same
    bytes. The last two observations' keys are kept too (a step asks for before's and after's
    key).
    """

    __slots__ = ("_encoding", "_avail_bins", "_pain_bins", "_use_avail", "_use_pains",
                 "_avail", "_avail_key", "_last")

    def __init__(self, encoding: StateEncoding) -> None:
        self._encoding = encoding
        self._avail_bins = encoding.bins
        self._pain_bins = encoding.pain_bins_used
        self._use_avail = encoding.readings in ("all", "availability")
        self._use_pains = encoding.readings in ("all", "pains")
        self._avail: tuple[float, ...] | None = None
        self._avail_key = b""
        self._last: list[tuple[Observation, bytes]] = []

    def __call__(self, obs: Observation) -> bytes:
        for seen, key in self._last:
            if seen is obs:
                return key
        key = b""
        if self._use_avail:
            if obs.availability is not self._avail:
                self._avail_key = bin_readings(obs.availability, self._avail_bins)
                self._avail = obs.availability
            key = self._avail_key
        if self._use_pains and obs.pains:
            key += bin_readings(self._encoding.pain_readings(obs.pains), self._pain_bins)
        self._last = [self._last[-1], (obs, key)] if self._last else [(obs, key)]
        return key


class TrackedRow(SparseRow):
    """A :class:`SparseRow` that keeps what :func:`choose` needs to pick among untried actions.

    ``off``: the stored actions whose value is not ``initial``, sorted; ``above``: how many
    stored values exceed ``initial``. The fast path also needs every action in ``off`` to be
    visible (so their positions among the visible actions are known); a row checks that once
    per stage mask it is used with, and on each new entry of ``off`` against that mask.
    """

    __slots__ = ("off", "above", "_mask", "_ok")

    def __init__(self, initial: float) -> None:
        super().__init__(initial)
        self.off: list[int] = []
        self.above = 0
        self._mask: np.ndarray | None = None
        self._ok = True

    def __setitem__(self, index: int | np.integer, value: float) -> None:
        a = int(index)
        q0 = self.initial
        old = self.values.get(a, q0)
        self.values[a] = value
        self.above += (value > q0) - (old > q0)
        if (old != q0) != (value != q0):
            off = self.off
            if value != q0:
                off.insert(bisect_left(off, a), a)
                if self._mask is not None and not self._mask[a]:
                    self._ok = False
            else:
                del off[bisect_left(off, a)]

    def untried_max(self, actions: np.ndarray, mask: np.ndarray) -> bool:
        """True when the maximum over ``actions`` is ``initial``, tied by those not in ``off``."""
        if self._mask is not mask:
            self._mask = mask
            self._ok = all(mask[a] for a in self.off)
        return self._ok and self.above == 0 and len(actions) > len(self.off)

    def nth_untried(self, actions: np.ndarray, j: int) -> int:
        """The j-th (from 0) visible action not in ``off``, in ascending order.

        With c_k = position of off[k] among ``actions`` - k (non-decreasing: the untried ones
        before off[k]), the answer is actions[j + K], K the number of k with c_k <= j.
        """
        off = self.off
        contiguous = len(actions) == int(actions[-1]) + 1  # actions are 0..n-1: position = id
        lo, hi = 0, len(off)
        while lo < hi:
            mid = (lo + hi) // 2
            a = off[mid]
            pos = a if contiguous else int(actions.searchsorted(a))
            if pos - mid <= j:
                lo = mid + 1
            else:
                hi = mid
        return int(actions[j + lo])


def tabular_row(n_actions: int, initial: float) -> np.ndarray | TrackedRow:
    """A new state's row: a full array for up to ``DENSE_ROW_MAX`` actions, else tracked."""
    if n_actions <= reinforcement.DENSE_ROW_MAX:  # read here: tests lower the bound
        return np.full(n_actions, initial)
    return TrackedRow(initial)


def _stored_visible(
    row: SparseRow, actions: np.ndarray, mask: np.ndarray | None
) -> list[tuple[int, float]]:
    """(action id, value) of the row's stored values whose action is visible."""
    values = row.values
    if not values:
        return []
    if mask is not None:
        return [(a, v) for a, v in values.items() if mask[a]]
    n = len(actions)
    out = []
    for a, v in values.items():
        i = int(np.searchsorted(actions, a))
        if i < n and actions[i] == a:
            out.append((a, v))
    return out


def visible_max(
    row: np.ndarray | SparseRow, actions: np.ndarray, mask: np.ndarray | None = None
) -> float:
    """max of ``row[actions]`` (``actions`` sorted, distinct; ``mask`` their bool mask if known)."""
    if not isinstance(row, SparseRow):
        return float(row[actions].max())
    if isinstance(row, TrackedRow) and mask is not None and row.untried_max(actions, mask):
        return float(row.initial)
    stored = _stored_visible(row, actions, mask)
    best = max((v for _, v in stored), default=-np.inf)
    if len(stored) < len(actions) and row.initial > best:
        best = row.initial
    return float(best)


def choose(
    row: np.ndarray | SparseRow,
    actions: np.ndarray,
    mask: np.ndarray | None,
    *,
    epsilon: float,
    rng: np.random.Generator,
) -> tuple[int, Reason]:
    """``epsilon_greedy(row[actions], actions, ...)``: the same action and the same draws."""
    if not isinstance(row, SparseRow):
        return epsilon_greedy(row[actions], actions, epsilon=epsilon, rng=rng)
    if rng.random() < epsilon:
        return int(actions[int(rng.integers(len(actions)))]), "explore"
    if isinstance(row, TrackedRow) and mask is not None and row.untried_max(actions, mask):
        ties = len(actions) - len(row.off)
        j = 0 if ties == 1 else int(rng.integers(ties))
        return row.nth_untried(actions, j), "exploit"
    stored = _stored_visible(row, actions, mask)
    n, q0 = len(actions), row.initial
    best = max((v for _, v in stored), default=-np.inf)
    untried = n - len(stored)
    if untried > 0 and q0 > best:
        best = q0
    tied_stored = sorted(a for a, v in stored if v == best)
    tied_untried = untried if q0 == best else 0
    total = len(tied_stored) + tied_untried
    if total == 1:
        if tied_stored:
            return tied_stored[0], "exploit"
        return _nth_outside(actions, [a for a, _ in stored], 0), "exploit"
    j = int(rng.integers(total))
    if tied_untried == 0:
        return tied_stored[j], "exploit"
    # every visible action is tied except the stored ones of another value
    others = [a for a, v in stored if v != best]
    return _nth_outside(actions, others, j), "exploit"


def _nth_outside(actions: np.ndarray, excluded: Sequence[int], j: int) -> int:
    """The j-th (from 0) of ``actions`` in order, skipping the visible ids in ``excluded``."""
    p = j
    for e in sorted(bisect_left(actions, a) for a in excluded):
        if e <= p:
            p += 1
        else:
            break
    return int(actions[p])
