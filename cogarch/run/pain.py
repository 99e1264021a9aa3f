"""A run's pain, summarised as it goes: memory that does not grow with the run's length.

The loop writes each step's pain P_p into a fixed buffer of :data:`CHUNK` steps (an
``array('d')``: storing a float in it costs a few nanoseconds, in a numpy array tens); every
full buffer is folded into the summary with numpy (a few nanoseconds a step) and reused. The summary
keeps what the record needs (reference section 6), not the series:

- the **moving average** (window :data:`~cogarch.metrics.DEFAULT_WINDOW`) from a running
  cumulative sum continued across buffers, so every average has the bits of
  :func:`cogarch.metrics.moving_average` over the whole series (a cumulative sum is sequential);
- **converged_at** from the last step whose average was at or above the threshold;
- the **curve**: the average every 100 steps and at the last step, as the record always had
  it, up to 200,000 steps; a longer run keeps every 200th, 400th, ... step's instead, at most
  :data:`MAX_CURVE_POINTS` + 1 points (:func:`curve_every`);
- the **total** (for ``mean_pain``) and the **tail window's sum** (for ``tail_pain``): numpy's
  sum of each buffer's part, the parts added with Neumaier's compensation. A run of at most
  :data:`CHUNK` steps has one part, so both have exactly the bits of ``pain.mean()`` and
  ``pain[-n:].mean()``; a longer run may differ from a whole-series numpy sum in the last bit.

A run a callback may stop (:attr:`cogarch.run.callbacks.Callback.stops`) does not know where
its tail window starts until it stops; it keeps the buffers that may still hold it (at most the
last quarter of the steps run, 2 bytes a step on average). ``keep=True`` keeps every buffer, for
callers that want the whole series (:attr:`cogarch.run.loop.RunResult.pain`).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable
from typing import Any, TextIO

import numpy as np

from cogarch.metrics import CURVE_EVERY, DEFAULT_WINDOW

#: Steps per buffer: 2 MB of float64; a run this long or shorter is summed exactly as before.
CHUNK = 1 << 18
#: The curve's bound: a run keeps at most this many points plus its last step's.
MAX_CURVE_POINTS = 2_000
#: Receives each folded buffer: (steps done before it, its pain values, their moving average).
CurveSink = Callable[[int, np.ndarray, np.ndarray], None]


def curve_every(steps: int, every: int = CURVE_EVERY) -> int:
    """Steps between two curve points of a run of ``steps`` steps: ``every`` (100) up to
    ``every * MAX_CURVE_POINTS`` steps (200,000), else ``every`` doubled as often as it takes
    to keep the curve within :data:`MAX_CURVE_POINTS` points (a run doubles it as it goes,
    dropping every other point, so its curve depends on the steps it ran, not on its plan)."""
    stride = every
    while steps // stride > MAX_CURVE_POINTS:
        stride *= 2
    return stride


def csv_sink(fh: TextIO) -> CurveSink:
    """A sink writing ``step,pain,moving_average`` lines to ``fh`` (a header first); ``step``
    counts the steps done, as the record's curve does, and values are Python's shortest
    exact repr."""
    fh.write("step,pain,moving_average\n")

    def write(start: int, values: np.ndarray, average: np.ndarray) -> None:
        fh.writelines(
            f"{start + i + 1},{p!r},{a!r}\n"
            for i, (p, a) in enumerate(zip(values.tolist(), average.tolist(), strict=True))
        )

    return write


def tail_count(steps: int, fraction: float = 0.25) -> int:
    """Steps in the tail window of a run of ``steps`` steps (as :func:`~cogarch.metrics.tail_pain`
    counts them)."""
    return max(1, round(steps * fraction))


def _buffer(planned: int) -> array[float]:
    """A zeroed buffer of :data:`CHUNK` steps, or of ``planned`` for a shorter run."""
    return array("d", bytes(8 * min(CHUNK, max(planned, 1))))


class _Sum:
    """A float sum with Neumaier's compensation; its first term is kept exactly."""

    __slots__ = ("high", "low")

    def __init__(self) -> None:
        self.high, self.low = 0.0, 0.0

    def add(self, x: float) -> None:
        s = self.high + x
        if abs(self.high) >= abs(x):
            self.low += (self.high - s) + x
        else:
            self.low += (x - s) + self.high
        self.high = s

    def value(self) -> float:
        return self.high + self.low


def _parts_sum(parts: list[np.ndarray]) -> float:
    acc = _Sum()
    for part in parts:
        if len(part):
            acc.add(float(np.sum(part)))
    return acc.value()


class PainSummary:
    """The online summary of one run's pain; :meth:`fold` takes each full buffer.

    ``planned`` is the run's planned length, ``threshold`` the sum of the pains' thresholds;
    ``open_ended`` says a callback may stop the run early; ``keep`` keeps the whole series;
    ``sink`` receives every folded buffer (``cogarch run --curve``).
    """

    def __init__(
        self,
        *,
        planned: int,
        threshold: float,
        open_ended: bool = False,
        keep: bool = False,
        sink: CurveSink | None = None,
        window: int = DEFAULT_WINDOW,
    ) -> None:
        self.planned, self.threshold, self.window = planned, threshold, window
        self.open_ended, self.keep, self.sink = open_ended, keep, sink
        self.every = CURVE_EVERY  # doubled whenever the curve outgrows MAX_CURVE_POINTS
        self.buf = _buffer(planned)
        self.start = 0  # steps folded so far: buf[0] is step `start`'s pain
        self._cums = np.zeros(1)  # the cumulative sums c[start - window .. start] (c[0] = 0)
        self._total = _Sum()
        self._tail = _Sum()  # of the planned tail window, for a run that runs its length
        self._tail_from = planned - tail_count(planned)
        self._held: list[tuple[int, np.ndarray]] = []  # (first step, values) kept
        self._last_above: int | None = None  # last step whose average was >= threshold
        self._last_average = math.nan
        self.curve: list[list[float]] = []

    # -- folding ---------------------------------------------------------------------------

    def fold(self, n: int) -> None:
        """Take the first ``n`` values of the buffer as the next ``n`` steps' pain."""
        if n <= 0:
            return
        values = self.values(n)
        start, w = self.start, self.window
        cums = np.concatenate((self._cums[:-1], np.cumsum(np.concatenate((self._cums[-1:],
                                                                          values)))))
        base = start + 1 - len(self._cums)  # cums[i] is c[base + i]
        done = np.arange(start + 1, start + n + 1)  # steps done after each value
        lo = np.maximum(done - w, 0)
        average = (cums[done - base] - cums[lo - base]) / (done - lo)
        above = np.flatnonzero(average >= self.threshold)
        if len(above):
            self._last_above = start + int(above[-1])
        first = -(-(start + 1) // self.every) * self.every
        self.curve.extend(
            [s, round(float(average[s - start - 1]), 6)]
            for s in range(first, start + n + 1, self.every)
        )
        while len(self.curve) > MAX_CURVE_POINTS:
            self.every *= 2
            self.curve = [p for p in self.curve if p[0] % self.every == 0]
        self._last_average = float(average[-1])
        self._total.add(float(np.sum(values)))
        if not self.open_ended and start + n > self._tail_from:
            self._tail.add(float(np.sum(values[max(self._tail_from - start, 0):])))
        if self.keep or self.open_ended:
            self._held.append((start, values.copy()))
            self._drop_held(start + n)
        if self.sink is not None:
            self.sink(start, values, average)
        self._cums = cums[-(w + 1):]
        self.start = start + n

    def values(self, n: int) -> np.ndarray:
        """The buffer's first ``n`` values as a numpy array (a view: no copy)."""
        return np.frombuffer(self.buf, dtype=float, count=n)

    def _drop_held(self, done: int) -> None:
        if self.keep:
            return
        tail_from = done - tail_count(done)  # never decreases as the run goes on
        while self._held and self._held[0][0] + len(self._held[0][1]) <= tail_from:
            self._held.pop(0)

    # -- reading ---------------------------------------------------------------------------

    def total(self) -> float:
        """The pain summed over the steps folded."""
        return self._total.value()

    def mean_through(self, t: int) -> float:
        """Mean pain of the first ``t`` steps (``t`` at least the steps folded)."""
        acc = _Sum()
        acc.add(self._total.value())
        acc.add(float(np.sum(self.values(t - self.start))))
        return acc.value() / t

    def series(self) -> np.ndarray:
        """The whole pain series (a summary built with ``keep=True``, after :meth:`fold`)."""
        if not self.keep:
            raise ValueError("this run did not keep its pain series (keep=False)")
        if not self._held:
            return np.empty(0)
        return np.concatenate([v for _, v in self._held])

    def outcome(self) -> dict[str, Any]:
        """The record's pain fields over the steps folded (reference section 6)."""
        ran = self.start
        if ran == 0:
            raise ValueError("no steps to score")
        if ran != self.planned and not (self.open_ended or self.keep):
            raise ValueError(f"a run of {self.planned} planned steps stopped after {ran}, "
                             "but was not summarised as open-ended")
        k = tail_count(ran)
        if self.open_ended or ran != self.planned:
            tail = _parts_sum([v[max(ran - k - s, 0):] for s, v in self._held
                               if s + len(v) > ran - k])
        else:
            tail = self._tail.value()
        last = self._last_above
        curve = list(self.curve)
        if not curve or curve[-1][0] != ran:
            curve.append([ran, round(self._last_average, 6)])
        return {
            "converged_at": 0 if last is None else (last + 1 if last + 1 < ran else None),
            "tail_pain": round(tail / k, 6),
            "mean_pain": round(self._total.value() / ran, 6),
            "pain_moving_average": curve,
        }

    # -- pickling (checkpoints) --------------------------------------------------------------

    def state_at(self, t: int) -> PainSummary:
        """A picklable copy of the summary at ``t`` steps done (values not yet folded kept)."""
        copy = PainSummary.__new__(PainSummary)
        copy.__dict__.update(self.__dict__)
        copy.buf = self.buf[: t - self.start]  # a copy: array slices are
        copy._held = list(self._held)
        copy.curve = list(self.curve)
        copy.sink = None  # a file of this process; the resumed run gives its own
        return copy

    def resume(self, *, sink: CurveSink | None = None) -> None:
        """Continue this summary, restored from a checkpoint: its buffer back to full size with
        the values not yet folded in front, and the resumed run's ``sink``."""
        filled = len(self.buf)
        buf = _buffer(self.planned)
        buf[:filled] = self.buf
        self.buf, self.sink = buf, sink
