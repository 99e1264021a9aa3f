"""Metrics computed the same way for every agent (reference section 6)."""

from __future__ import annotations

import numpy as np

DEFAULT_WINDOW = 200
CURVE_EVERY = 100


def moving_average(pain: np.ndarray, window: int = DEFAULT_WINDOW) -> np.ndarray:
    """Trailing moving average; the first ``window - 1`` points average what exists so far."""
    pain = np.asarray(pain, dtype=float)
    c = np.cumsum(np.concatenate(([0.0], pain)))
    idx = np.arange(1, len(pain) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)


def converged_at(average: np.ndarray, threshold: float) -> int | None:
    """First step after which the moving average stays below ``threshold`` until the end."""
    above = np.flatnonzero(np.asarray(average) >= threshold)
    if len(above) == 0:
        return 0
    last = int(above[-1])
    return last + 1 if last + 1 < len(average) else None


def tail_pain(pain: np.ndarray, fraction: float = 0.25) -> float:
    """Mean pain over the last ``fraction`` of the steps."""
    pain = np.asarray(pain, dtype=float)
    n = max(1, round(len(pain) * fraction))
    return float(pain[-n:].mean())


def sample_curve(average: np.ndarray, every: int = CURVE_EVERY) -> list[list[float]]:
    """``[step, value]`` points at most every ``every`` steps, always including the last step.

    ``step`` counts steps done (1-based), so a point [100, v] is the average after 100 steps.
    """
    n = len(average)
    steps = list(range(every, n + 1, every))
    if not steps or steps[-1] != n:
        steps.append(n)
    return [[s, round(float(average[s - 1]), 6)] for s in steps if s >= 1]
