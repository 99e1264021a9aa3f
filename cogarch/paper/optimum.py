"""The exact pain floor of a small world: the average-pain optimal policy on the true model.

The world of a scenario (its last stage, where every rule is visible) is a finite Markov
decision process once its use counters are bounded: the state is every primitive pain in units
of its rate (``n_p = pain_p / rate_p``, capped at ``max_p / rate_p``) and the use counter
``k_c`` of every resource some rule consumes; an action is one rule, or a pair that does
nothing. A rule consuming c succeeds with probability ``exp(-k_c / tau_c)`` (then ``k_c += 1``),
and on success restores and relieves; then every pain grows by one unit. The cost of a step is
the pain after it, ``sum_p rate_p * n_p`` — the quantity every agent's ``tail_pain`` averages.

The counters are bounded at ``K`` two ways, giving two models that bracket the true optimum:

- *upper*: a rule may not consume at ``k_c = K``. Every policy of this model is a policy of
  the real world (it simply never uses a resource with ``K`` units gone), so its optimal
  average pain is achieved in the real world.
- *lower*: consuming at ``k_c = K`` succeeds with probability ``exp(-K / tau_c)`` and leaves
  ``k_c = K``. More of a resource is never worse (a coupling argument: from fewer used units
  every success of the other run is also a success, and the state stays below it), so this
  model's optimum is at most the real world's.

Both are solved by relative value iteration with the aperiodicity transform
``h <- h + step * (T h - h)``; at every iteration ``min(T h - h) <= g* <= max(T h - h)``, so the
reported gains are bounds, not estimates. When the two models agree to ``tol`` the floor is
exact. Only worlds whose pains move in whole units of their rate and whose resources move in
whole units qualify (every built-in chain does); others raise :class:`FloorError`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.errors import CogarchError
from cogarch.events import EventSink
from cogarch.scenario.model import PainSpec, Scenario
from cogarch.world import Knowledge, Observation, World
from cogarch.world.rules import Rule, RuleTable

#: Largest model solved by default (states of one bounded model).
MAX_STATES = 4_000_000
#: Iterations of value iteration before giving up on ``tol``.
MAX_ITERATIONS = 200_000


class FloorError(CogarchError):
    """A world the exact floor cannot be computed for (too large, or not in whole units)."""


@dataclass(frozen=True)
class FloorModel:
    """The bounded MDP of a world: states in mixed radix (pains, then counters), actions."""

    scenario: str
    variant: str  # "upper" or "lower"
    max_used: int  # K
    pain_units: tuple[int, ...]  # N_p per pain
    rates: tuple[float, ...]
    resources: tuple[int, ...]  # world resource index of each tracked counter
    taus: tuple[float, ...]
    action_ids: tuple[int, ...]  # one world action id per model action
    action_labels: tuple[str, ...]
    cost: np.ndarray  # pain after arriving in each state
    success: np.ndarray  # (A, S) next state on success
    failure: np.ndarray  # (A, S) next state on failure (= success where it cannot fail)
    p_success: np.ndarray  # (A, S)
    allowed: np.ndarray  # (A, S) bool
    initial: int  # state at step 0

    @property
    def n_states(self) -> int:
        return int(self.cost.shape[0])

    def state_of(self, pains: tuple[float, ...], used: tuple[int, ...]) -> int:
        """The state index of pain values and tracked use counters (clipped to the model)."""
        index, radix = 0, 1
        digits = [
            min(n, max(0, round(v / r))) for v, r, n in zip(pains, self.rates, self.pain_units)
        ] + [min(self.max_used, max(0, k)) for k in used]
        sizes = [n + 1 for n in self.pain_units] + [self.max_used + 1] * len(self.resources)
        for d, size in zip(reversed(digits), reversed(sizes)):
            index += d * radix
            radix *= size
        return index


@dataclass(frozen=True)
class Floor:
    """The optimal average pain of a world, bracketed: ``lower <= g* <= gain``."""

    scenario: str
    gain: float  # optimal average pain of the upper model: achieved by ``policy``
    lower: float  # optimal average pain of the lower model: no policy does better
    max_used: int
    states: int
    policy: np.ndarray  # model action per state of the upper model
    model: FloorModel

    @property
    def gap(self) -> float:
        return self.gain - self.lower

    def is_exact(self, tol: float = 1e-6) -> bool:
        return self.gap <= tol


def rate_bound(scenario: Scenario) -> float:
    """The pain no policy can go below after any step: every pain grows by its rate after it.

    Relief cannot take a pain below zero, so after a step pain p is at least
    ``min(rate_p, max_p)``; the sum over pains bounds every agent's tail pain from below.
    """
    return sum(min(p.rate, p.max) for p in scenario.pains.values())


def _units(value: float, unit: float, what: str) -> int:
    n = round(value / unit)
    if n < 0 or abs(n * unit - value) > 1e-9 * max(1.0, abs(value)):
        raise FloorError(f"{what} = {value} is not a whole number of units of {unit}")
    return int(n)


@dataclass(frozen=True)
class _Parts:
    """What the floor reads of a world's last stage, each checked to be in whole units."""

    rules: RuleTable
    specs: tuple[PainSpec, ...]  # one per pain, in the table's order
    units: tuple[int, ...]  # N_p: each pain's max in units of its rate
    initial_pains: tuple[int, ...]  # each pain's initial value in units of its rate
    stage_rules: tuple[Rule, ...]  # the rules of the last stage
    idle: tuple[int, ...]  # the last stage's actions no rule uses
    tracked: tuple[int, ...]  # world resource index of each tracked counter
    taus: tuple[float, ...]
    initial_used: tuple[int, ...]


def _parts(scenario: Scenario, *, max_used: int) -> _Parts:
    """The pains, rules and counters of ``scenario``'s last stage, or :class:`FloorError`."""
    rt = World(scenario, mode="normal").rules
    stage = rt.stages[-1]
    specs = tuple(scenario.pains[p] for p in rt.pains)
    for name, spec in zip(rt.pains, specs):
        if spec.rate <= 0:
            raise FloorError(f"pains.{name}.rate is 0: the floor needs pains that grow")
    units = tuple(_units(p.max, p.rate, f"pains.{n}.max") for n, p in zip(rt.pains, specs))
    init_pains = tuple(
        _units(min(p.initial, p.max), p.rate, f"pains.{n}.initial") for n, p in zip(rt.pains, specs)
    )
    rules = tuple(r for r in rt.rules if r.action in set(stage.actions))
    if any(len(r.consumes) > 1 or r.requires or r.units != (1,) * len(r.consumes)
           for r in rules):
        raise FloorError(
            f"{scenario.name}: a rule uses several resources or units, or requires one; the "
            "exact floor is for one-resource rules"
        )
    tracked = tuple(sorted({c for r in rules for c in r.consumes if c in stage.resources}))
    k0 = tuple(scenario.resources[rt.resources[c]].initial_used for c in tracked)
    if any(k > max_used for k in k0):
        raise FloorError(f"an initial_used is above max_used {max_used}")
    rule_actions = {r.action for r in rules}
    return _Parts(
        rules=rt,
        specs=specs,
        units=units,
        initial_pains=init_pains,
        stage_rules=rules,
        idle=tuple(a for a in stage.actions if a not in rule_actions),
        tracked=tracked,
        taus=tuple(scenario.resources[rt.resources[c]].tau for c in tracked),
        initial_used=k0,
    )


@dataclass(frozen=True)
class _Space:
    """The states in mixed radix: every state's digits (pains, then counters) as arrays."""

    units: tuple[int, ...]  # N_p per pain: the digits ``grow`` caps
    digits: tuple[np.ndarray, ...]  # one array per digit, over all states in index order
    strides: np.ndarray

    @property
    def n_states(self) -> int:
        return int(self.digits[0].shape[0])

    def index(self, digits: Sequence[np.ndarray]) -> np.ndarray:
        """The state index of every state's (changed) digits."""
        out = np.zeros(self.n_states, dtype=np.int64)
        for x, s in zip(digits, self.strides):
            out += x * s
        return out

    def grow(self, digits: Sequence[np.ndarray]) -> list[np.ndarray]:
        """The digits after every pain grows by one unit (capped at its max)."""
        n_p = len(self.units)
        return [np.minimum(self.units[i], digits[i] + 1) for i in range(n_p)] + list(
            digits[n_p:]
        )


def _space(parts: _Parts, *, max_used: int, name: str) -> _Space:
    """The state space of ``parts`` with counters up to ``max_used``, or :class:`FloorError`."""
    sizes = [n + 1 for n in parts.units] + [max_used + 1] * len(parts.tracked)
    n_states = math.prod(sizes)
    if n_states > MAX_STATES:
        raise FloorError(
            f"{name}: {n_states:,} states at max_used {max_used} (limit {MAX_STATES:,});"
            " the exact floor is for small worlds"
        )
    digits = np.indices(sizes, dtype=np.int64).reshape(len(sizes), -1)
    strides = np.cumprod([1, *sizes[::-1]])[:-1][::-1].astype(np.int64)
    return _Space(
        units=parts.units, digits=tuple(digits[i] for i in range(len(sizes))), strides=strides
    )


@dataclass(frozen=True)
class _Move:
    """One model action over every state: the next state on success, its chance, allowed."""

    action: int
    label: str
    success: np.ndarray
    p_success: np.ndarray
    allowed: np.ndarray


def _rule_move(
    rule: Rule, *, parts: _Parts, space: _Space, max_used: int, variant: str
) -> _Move:
    """What ``rule`` does from every state: consume, restore, relieve, then every pain grows."""
    col = {c: i for i, c in enumerate(parts.tracked)}
    n_p, n_states = len(parts.units), space.n_states
    d = list(space.digits)
    p = np.ones(n_states)
    ok = np.ones(n_states, dtype=bool)
    if rule.consumes and rule.consumes[0] in col:
        j = n_p + col[rule.consumes[0]]
        p = np.exp(-d[j] / parts.taus[col[rule.consumes[0]]])
        at_cap = d[j] >= max_used
        if variant == "upper":
            ok = ~at_cap
        d[j] = np.minimum(max_used, d[j] + 1)
    label = parts.rules.label(rule.action)
    if rule.restores is not None and rule.restores in col:
        j = n_p + col[rule.restores]
        amount = max_used if rule.amount is None else _units(rule.amount, 1.0, f"{label} amount")
        d[j] = np.maximum(0, d[j] - amount)
    if rule.relieves is not None:
        i = rule.relieves
        if rule.amount is None:
            d[i] = np.zeros_like(d[i])
        else:
            d[i] = np.maximum(0, d[i] - _units(rule.amount, parts.specs[i].rate, "relief amount"))
    return _Move(
        action=rule.action, label=label, success=space.index(space.grow(d)), p_success=p,
        allowed=ok,
    )


def _idle_move(action: int, *, space: _Space) -> _Move:
    """A pair that does nothing: every pain grows, from every state."""
    return _Move(
        action=action,
        label="(a pair that does nothing)",
        success=space.index(space.grow(space.digits)),
        p_success=np.ones(space.n_states),
        allowed=np.ones(space.n_states, dtype=bool),
    )


def build_model(scenario: Scenario, *, max_used: int, variant: str = "upper") -> FloorModel:
    """The bounded MDP of ``scenario``'s last stage (see the module docstring)."""
    if variant not in ("upper", "lower"):
        raise ValueError(f"variant {variant!r}: expected 'upper' or 'lower'")
    if max_used < 1:
        raise FloorError(f"max_used {max_used}: expected at least 1")
    parts = _parts(scenario, max_used=max_used)
    space = _space(parts, max_used=max_used, name=scenario.name)
    fail_next = space.index(space.grow(space.digits))
    cost = np.zeros(space.n_states)
    for i, spec in enumerate(parts.specs):
        cost += spec.rate * space.digits[i]
    moves = [
        _rule_move(r, parts=parts, space=space, max_used=max_used, variant=variant)
        for r in parts.stage_rules
    ]
    if parts.idle:
        moves.append(_idle_move(parts.idle[0], space=space))
    allowed = np.array([m.allowed for m in moves])
    if not allowed.any(axis=0).all():
        raise FloorError(
            f"{scenario.name}: some state has no allowed action at max_used {max_used}"
        )
    model = FloorModel(
        scenario=scenario.name,
        variant=variant,
        max_used=max_used,
        pain_units=parts.units,
        rates=tuple(p.rate for p in parts.specs),
        resources=parts.tracked,
        taus=parts.taus,
        action_ids=tuple(m.action for m in moves),
        action_labels=tuple(m.label for m in moves),
        cost=cost,
        success=np.array([m.success for m in moves]),
        failure=np.array([fail_next for _ in moves]),
        p_success=np.array([m.p_success for m in moves]),
        allowed=allowed,
        initial=0,
    )
    return _with_initial(model, parts.initial_pains, parts.initial_used)


def _with_initial(model: FloorModel, pains: tuple[int, ...], used: tuple[int, ...]) -> FloorModel:
    rates = model.rates
    state = model.state_of(tuple(n * r for n, r in zip(pains, rates)), used)
    return FloorModel(**{**model.__dict__, "initial": state})


def solve(
    model: FloorModel,
    *,
    tol: float = 1e-10,
    step: float = 0.9,
    max_iterations: int = MAX_ITERATIONS,
) -> tuple[float, float, np.ndarray, int]:
    """Relative value iteration: ``(lower bound, upper bound of g*, greedy policy, iterations)``.

    Stops when the bounds are within ``tol``; raises :class:`FloorError` if they never are.
    """
    h = np.zeros(model.n_states)
    p = model.p_success
    fail_p = 1.0 - p
    penalty = np.where(model.allowed, 0.0, math.inf)
    certain = bool((p == 1.0).all())
    lo, hi = -math.inf, math.inf
    for it in range(1, max_iterations + 1):
        u = model.cost + h
        q = u[model.success]
        if not certain:
            q *= p
            q += fail_p * u[model.failure]
        q += penalty
        diff = q.min(axis=0) - h
        lo, hi = float(diff.min()), float(diff.max())
        if hi - lo <= tol:
            return lo, hi, q.argmin(axis=0), it
        h += step * diff
        h -= h[0]
    raise FloorError(
        f"{model.scenario}: value iteration did not converge in {max_iterations:,} iterations"
        f" (bounds {lo:.6g}-{hi:.6g})"
    )


def exact_floor(scenario: Scenario, *, max_used: int | None = None, tol: float = 1e-10) -> Floor:
    """The optimal average pain of ``scenario``'s world, bracketed by the two bounded models.

    ``max_used`` (K) defaults to ``ceil(4 * tau)`` of the largest tau, where a resource is down
    to ``exp(-4) = 1.8 %``; :meth:`Floor.is_exact` says whether that was enough.
    """
    if max_used is None:
        taus = [r.tau for r in scenario.resources.values()] or [1.0]
        max_used = max(2, math.ceil(4 * max(taus)))
    upper = build_model(scenario, max_used=max_used, variant="upper")
    _, g_hi_u, policy, _ = solve(upper, tol=tol)
    lower = build_model(scenario, max_used=max_used, variant="lower")
    g_lo_l, _, _, _ = solve(lower, tol=tol)
    return Floor(
        scenario=scenario.name,
        gain=g_hi_u,
        lower=g_lo_l,
        max_used=max_used,
        states=upper.n_states,
        policy=policy,
        model=upper,
    )


class FloorPolicyAgent:
    """Plays a floor's optimal policy in the real world (privileged: it was built from the rules).

    Reads each observation's pains and availabilities back into the model's state
    (``k_c = -tau_c ln f_c``); for ``normal`` worlds, whose every rule is visible from step 0.
    """

    name = "floor"
    privileged = True  # built from the rules

    def __init__(self, floor: Floor) -> None:
        self.floor = floor
        self._model = floor.model

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._rng = rng

    def act(self, observation: Observation) -> int:
        m = self._model
        used = []
        for c, tau in zip(m.resources, m.taus):
            f = observation.availability[c]
            used.append(m.max_used if f <= 0.0 else round(-tau * math.log(f)))
        state = m.state_of(observation.pains, tuple(used))
        return m.action_ids[int(self.floor.policy[state])]

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        """The policy is fixed: nothing to learn."""
