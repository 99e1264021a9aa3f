"""How a study draws its trials: each from its place in the study's sequence and the seed.

Each trial takes a **position**: the smallest place in the sequence that no other trial holds,
failed trials holding none. A killed or stopped trial fails and its place is taken by the next
trial, so the sequence has no holes and no place twice (two workers that pick at one moment
settle it: the later-numbered trial picks again, :func:`take_position`).

The trial at position ``k`` draws with a sampler built for it alone and seeded from the
study's seed and ``k`` (:func:`position_seed`): a TPE sampler (its first
:data:`SAMPLER_STARTUP` trials at random), or for a small finite space the ``k``-th point of
the grid in an order drawn from the seed. So a study run one trial at a time is a function of
its seed whatever interrupts it: the trial at ``k`` sees the same finished trials and draws
with the same seed after a resume as without one. With several workers the trial at ``k``
still draws with the same seed, but the trials finished when it starts depend on timing.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from cogarch.agents.search import Choice, Dimension, FloatRange, IntRange, dimension_name
from cogarch.tuning.storage import TuneError

if TYPE_CHECKING:
    import optuna
    from optuna.distributions import BaseDistribution
    from optuna.trial import FrozenTrial, TrialState

#: Trials the TPE sampler draws at random before it models the results.
SAMPLER_STARTUP = 5
#: Most points of a finite space searched point by point (:func:`grid_of`).
MAX_GRID = 100
#: The user attribute holding a trial's place in the sequence.
POSITION = "position"
#: Seconds a trial waits, when other trials run, for their picks of a position to be recorded.
SETTLE_SECONDS = 0.3
#: Picks a trial makes before giving up (each one lost to an earlier trial's pick).
MAX_PICKS = 50


def grid_of(dims: tuple[Dimension, ...]) -> dict[str, list[Any]] | None:
    """Every point of ``dims`` by dimension name when each is finite (integers, a stepped
    float, a choice) and there are at most :data:`MAX_GRID` points; else None."""
    grid: dict[str, list[Any]] = {}
    size = 1
    for dim in dims:
        if isinstance(dim, IntRange) and not dim.log:
            values: list[Any] = list(range(dim.low, dim.high + 1))
        elif isinstance(dim, FloatRange) and dim.step is not None and not dim.log:
            n = int(round((dim.high - dim.low) / dim.step))
            values = [round(dim.low + k * dim.step, 10) for k in range(n + 1)]
        elif isinstance(dim, Choice):
            values = list(dim.values)
        else:
            return None
        grid[dimension_name(dim)] = values
        size *= len(values)
    return grid if size <= MAX_GRID else None


def grid_points(grid: dict[str, list[Any]], *, seed: int) -> list[dict[str, Any]]:
    """Every point of ``grid`` once, in an order drawn from ``seed``."""
    import numpy as np

    names = list(grid)
    points = [dict(zip(names, values, strict=True))
              for values in itertools.product(*(grid[n] for n in names))]
    order = np.random.default_rng(seed).permutation(len(points))
    return [points[i] for i in order]


def position_seed(seed: int, position: int) -> int:
    """The seed of the sampler that draws the trial at ``position`` of a study seeded ``seed``."""
    import numpy as np

    return int(np.random.SeedSequence([seed, position]).generate_state(1)[0])


def position_of(trial: FrozenTrial) -> int | None:
    """A trial's place in its study's sequence (None: it never took one)."""
    value = trial.user_attrs.get(POSITION)
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def _holders(study: optuna.Study, trial: FrozenTrial) -> dict[int, list[int]]:
    """Positions held by the study's other trials that have not failed: position -> numbers."""
    from optuna.trial import TrialState

    held: dict[int, list[int]] = {}
    for t in study._storage.get_all_trials(study._study_id, deepcopy=False):
        k = position_of(t)
        if t.number != trial.number and t.state != TrialState.FAIL and k is not None:
            held.setdefault(k, []).append(t.number)
    return held


def take_position(study: optuna.Study, trial: FrozenTrial) -> int:
    """Give ``trial`` the smallest position no other trial holds (failed ones hold none), and
    record it.

    Two workers asking at one moment may pick the same one: once the trial has recorded its
    pick, and the others running have had :data:`SETTLE_SECONDS` to record theirs, a trial
    that shares its position with an earlier-numbered one picks again.
    """
    import time

    from optuna.trial import TrialState

    for _ in range(MAX_PICKS):
        held = _holders(study, trial)
        k = next(k for k in itertools.count() if k not in held)
        study._storage.set_trial_user_attr(trial._trial_id, POSITION, k)
        others = [t for t in study._storage.get_all_trials(study._study_id, deepcopy=False)
                  if t.number != trial.number and t.state == TrialState.RUNNING]
        if not others:  # one worker: nobody to share a pick with
            return k
        time.sleep(SETTLE_SECONDS)
        if not any(n < trial.number for n in _holders(study, trial).get(k, [])):
            return k
    raise TuneError(f"trial {trial.number}: no free place in the sequence after {MAX_PICKS} picks")


class _GridPoint:
    """Draws one grid point (a sampler's ``sample_independent``, for :class:`SequenceSampler`)."""

    def __init__(self, point: dict[str, Any] | None) -> None:
        self.point = point

    def value(self, name: str) -> Any:
        if self.point is None:
            raise TuneError("every point of the grid has its place: no trial left to draw")
        return self.point[name]


def sequence_sampler(dims: tuple[Dimension, ...], *, seed: int) -> optuna.samplers.BaseSampler:
    """The sampler of a study seeded ``seed`` over ``dims``: each trial drawn from its position
    (see the module's docstring)."""
    import optuna

    grid = grid_of(dims)
    points = None if grid is None else grid_points(grid, seed=seed)

    class SequenceSampler(optuna.samplers.BaseSampler):
        """Rebuilds its sampler for every trial, seeded from the study's seed and the trial's
        position; a grid's ``k``-th point for the trial at ``k``."""

        def __init__(self) -> None:
            self._inner: optuna.samplers.BaseSampler | None = None
            self._point: _GridPoint | None = None

        def before_trial(self, study: optuna.Study, trial: FrozenTrial) -> None:
            k = take_position(study, trial)
            if points is not None:
                self._point = _GridPoint(points[k] if k < len(points) else None)
                self._inner = None
                return
            self._inner = optuna.samplers.TPESampler(
                seed=position_seed(seed, k), n_startup_trials=SAMPLER_STARTUP
            )
            self._inner.before_trial(study, trial)

        def infer_relative_search_space(
            self, study: optuna.Study, trial: FrozenTrial
        ) -> dict[str, BaseDistribution]:
            if self._inner is None:
                return {}
            return self._inner.infer_relative_search_space(study, trial)

        def sample_relative(
            self, study: optuna.Study, trial: FrozenTrial,
            search_space: dict[str, BaseDistribution],
        ) -> dict[str, Any]:
            if self._inner is None:
                return {}
            return self._inner.sample_relative(study, trial, search_space)

        def sample_independent(
            self, study: optuna.Study, trial: FrozenTrial, param_name: str,
            param_distribution: BaseDistribution,
        ) -> Any:
            if self._point is not None:
                return self._point.value(param_name)
            assert self._inner is not None, "before_trial builds the trial's sampler"
            return self._inner.sample_independent(study, trial, param_name, param_distribution)

        def after_trial(
            self, study: optuna.Study, trial: FrozenTrial, state: TrialState,
            values: Sequence[float] | None,
        ) -> None:
            if self._inner is not None:
                self._inner.after_trial(study, trial, state, values)

    return SequenceSampler()


__all__ = [
    "MAX_GRID",
    "POSITION",
    "SAMPLER_STARTUP",
    "grid_of",
    "grid_points",
    "position_of",
    "position_seed",
    "sequence_sampler",
    "take_position",
]
