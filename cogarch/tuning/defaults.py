"""The learner's defaults' value on a study's tuning seeds, also after the defaults moved.

A sampled study's first trial is the learner's defaults (:func:`cogarch.tuning.study.open_study`
enqueues them, marked ``defaults``), and the contest reads "at defaults" from it. Trials hold
every searched field, so a study stays valid when the defaults change (issue 28 makes them the
best setting found): its trials mean what they meant. Only its defaults trial then names the
*old* defaults; :func:`defaults_value` notices that and gives the current defaults' value, from a
trial that tried them or from runs of them on the study's seeds.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from cogarch.run.params import overrides_key

if TYPE_CHECKING:
    import optuna

    from cogarch.tuning.study import TuneSetup


def mean_tail(setup: TuneSetup, overrides: Mapping[str, Any]) -> float:
    """The mean tail pain of ``overrides`` over ``setup``'s seeds, each run as a trial runs it
    (the same specs, so the same records), without pruning."""
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec

    tails = []
    for i, seed in enumerate(setup.seeds):
        spec = RunSpec.build(setup.scenario, agent=setup.agent, mode=setup.mode, seed_index=i,
                             seed=seed, steps=setup.steps, overrides=dict(overrides))
        tails.append(float(run_spec(spec, scenario=setup.scenario).record["tail_pain"]))
    return sum(tails) / len(tails)


def defaults_value(study: optuna.Study, setup: TuneSetup) -> float | None:
    """The current defaults' mean tail pain on the study's tuning seeds, or None where the study
    never tried its defaults (a grid, or defaults outside the search space).

    The study's defaults trial when it holds today's defaults; else a completed trial that
    tried them; else (the defaults changed and no trial hit them) runs of them now.
    """
    from optuna.trial import TrialState

    from cogarch.tuning.study import default_point, overrides_of

    done = sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)),
                  key=lambda t: t.number)
    marked = [t for t in done if t.user_attrs.get("defaults")]
    if not marked:
        return None
    dims, base = setup.space(), setup.base_values()
    point = default_point(dims, base)
    if point is None:  # today's defaults lie outside the space: no trial can hold them
        return mean_tail(setup, {})
    want = overrides_key(overrides_of(point, dims, base))
    for t in (marked[0], *done):
        if overrides_key(t.user_attrs.get("overrides") or {}) == want:
            return float(t.value)  # type: ignore[arg-type]
    return mean_tail(setup, {})
