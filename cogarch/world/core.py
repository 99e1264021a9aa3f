"""The world simulator: the paper's resource world, stepped one (sensor, motor) pair at a time.

Semantics (reference section 2): a rule that consumes resource c succeeds with probability
f_c = exp(-k_c / tau_c) and then uses one unit (k_c += 1); a rule consuming nothing, or a
resource not yet introduced (graded worlds), always succeeds and leaves k unchanged. A rule
with several inputs (``consumes`` a list or a mapping of units, ``requires`` for what it needs
but keeps) succeeds when every introduced input is found, each with its own f_c, drawn in the
file's order; on success each consumed c uses its units, a required one stays as it was. On success
the rule restores (k_c' = max(0, k_c' - amount)) and/or relieves a pain. Then every primitive pain
grows by its rate, capped at its max. Step cost is independent of the number of rules: rules are
indexed by action.

Pains are kept on a decimal grid: every change of a pain is rounded to :data:`PAIN_DIGITS`
decimal places, so a pain that grows by 0.01 from 0 is exactly the threshold 0.2 after 20 steps
(summed as floats it is 0.19999999999999998 and stays below it for a step). The world, every
agent and the trace then compare the same numbers, and a threshold crossing does not depend on
how many float additions led there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cogarch.scenario.model import Mode, Scenario
from cogarch.world.rules import RuleTable, Stage, compile_rules

#: A rule as a step reads it: (consumed resource, units) pairs, required resources,
#: restored resource, relieved pain, amount.
_PlainRule = tuple[
    tuple[tuple[int, int], ...], tuple[int, ...], int | None, int | None, float | None
]

#: Decimal places a pain is rounded to after each change (far below any rate a scenario can
#: give, far above the float error of a sum of a few million steps).
PAIN_DIGITS = 12
#: Values a pain's growth memo holds before it starts again (a pain growing by 0.01 from 0 to
#: 1 visits about 100; relief amounts add a few grids more).
GROWTH_MEMO = 4096


@dataclass(frozen=True, slots=True)
class Visibility:
    """What the agent can see and do during one stage; shared between observations."""

    stage: int
    sensors: frozenset[int]
    motors: frozenset[int]
    resources: frozenset[int]
    actions: tuple[int, ...]
    mask: np.ndarray = field(compare=False, repr=False)  # bool per action id; read-only

    @classmethod
    def of(cls, index: int, stage: Stage, n_actions: int) -> Visibility:
        """Build a stage's visibility with numpy: the sensor x motor block of the action grid.

        ``actions`` equals :attr:`Stage.actions` (ids ascending, i.e. by sensor then motor);
        taking it from the mask costs milliseconds where a Python loop over a million pairs
        took a tenth of a second, once per stage a run reaches.
        """
        nm = stage.n_motors
        grid = np.zeros((n_actions // nm if nm else 0, nm), dtype=bool)
        if stage.sensors and stage.motors:
            rows = np.fromiter(stage.sensors, dtype=np.int64, count=len(stage.sensors))
            cols = np.fromiter(stage.motors, dtype=np.int64, count=len(stage.motors))
            grid[np.ix_(rows, cols)] = True
        mask = grid.reshape(n_actions)
        mask.setflags(write=False)
        actions = tuple(np.flatnonzero(mask).tolist())
        return cls(index, stage.sensors, stage.motors, stage.resources, actions, mask)


class Observation:
    """What every agent sees after a step (or at reset).

    ``availability`` has one entry per resource, 0.0 where the resource is not visible (not yet
    introduced); ``relieved`` and ``changed`` say what the last action did: (pain index, amount
    lowered) and (resource index, change of f_c). Pains are the values after the step.

    Immutable by convention: a plain class with ``__slots__``, not a frozen dataclass, because
    the world builds one per step and a frozen dataclass's constructor costs about four times
    as much (it sets each field through ``object.__setattr__``). Nothing assigns to an
    observation's fields; the parts that outlive a step (``pains``, ``availability``,
    ``visible``) are tuples and a frozen :class:`Visibility`, shared between observations
    while they do not change. Equality, hashing, ``repr`` and pickling are a dataclass's.
    """

    __slots__ = ("step", "pains", "availability", "visible", "last_action", "relieved",
                 "changed", "path", "reward")

    step: int
    pains: tuple[float, ...]
    availability: tuple[float, ...]
    visible: Visibility
    last_action: int | None
    relieved: tuple[tuple[int, float], ...]
    changed: tuple[tuple[int, float], ...]
    #: P_p after each primitive step the last action took, for a world whose actions take
    #: several (Crafter's macros); empty when it took one, whose P_p is :attr:`pain`.
    path: tuple[float, ...]
    #: The world's own reward of the last action, for learners that ask for it (the RL
    #: ``reward: world`` option): Crafter's; 0.0 in the resource world, which has none.
    reward: float

    def __init__(
        self,
        step: int,
        pains: tuple[float, ...],
        availability: tuple[float, ...],
        visible: Visibility,
        last_action: int | None = None,
        relieved: tuple[tuple[int, float], ...] = (),
        changed: tuple[tuple[int, float], ...] = (),
        path: tuple[float, ...] = (),
        reward: float = 0.0,
    ) -> None:
        self.step = step
        self.pains = pains
        self.availability = availability
        self.visible = visible
        self.last_action = last_action
        self.relieved = relieved
        self.changed = changed
        self.path = path
        self.reward = reward

    def _fields(self) -> tuple[object, ...]:
        return (self.step, self.pains, self.availability, self.visible, self.last_action,
                self.relieved, self.changed, self.path, self.reward)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def __repr__(self) -> str:
        names = self.__slots__
        return "Observation(" + ", ".join(
            f"{n}={v!r}" for n, v in zip(names, self._fields(), strict=True)
        ) + ")"

    def __reduce__(self) -> tuple[type[Observation], tuple[object, ...]]:
        return (Observation, self._fields())

    @property
    def pain(self) -> float:
        """P_p: the sum of the primitive pains."""
        return sum(self.pains)


@dataclass(frozen=True)
class Knowledge:
    """What an agent may know before it acts: names and sizes, never the rules."""

    scenario: str
    sensors: tuple[str, ...]
    motors: tuple[str, ...]
    pains: tuple[str, ...]
    resources: tuple[str, ...]
    pain_thresholds: tuple[float, ...]
    #: Each pain's cap (its ``max``), in :attr:`pains` order.
    pain_max: tuple[float, ...]
    steps: int

    @property
    def n_actions(self) -> int:
        return len(self.sensors) * len(self.motors)

    @property
    def pain_bound(self) -> float:
        """The world's bound on P_p: the sum of the pains' caps (P_p never exceeds it)."""
        return sum(self.pain_max)

    def action(self, sensor: int, motor: int) -> int:
        return sensor * len(self.motors) + motor

    def pair(self, action: int) -> tuple[int, int]:
        """(sensor index, motor index) of an action id."""
        return divmod(action, len(self.motors))

    def label(self, action: int) -> str:
        """``Motor@Sensor``, e.g. ``Eat@Food``."""
        s, m = divmod(action, len(self.motors))
        return f"{self.motors[m]}@{self.sensors[s]}"


class World:
    """One simulated world. ``reset`` with a generator, then ``step`` with action ids."""

    def __init__(self, scenario: Scenario, *, mode: Mode | None = None) -> None:
        self.scenario = scenario
        self.rules: RuleTable = compile_rules(scenario, mode=mode)
        self.mode: Mode = self.rules.mode
        self._tau = [scenario.resources[r].tau for r in self.rules.resources]
        self._k0 = [scenario.resources[r].initial_used for r in self.rules.resources]
        specs = [scenario.pains[p] for p in self.rules.pains]
        self._rate = [p.rate for p in specs]
        self._max = [p.max for p in specs]
        self._p0 = [min(p.initial, p.max) for p in specs]
        # Built when a run reaches the stage, and only the current one is kept: all stages of
        # a 1,000-level graded world at once would need hundreds of GB.
        self._visible: Visibility | None = None
        # Plain copies of what a step reads, so the world runs while the rule table is sealed.
        self._n_actions = self.rules.n_actions
        self._stages = self.rules.stages
        self._stage_at = [st.at for st in self._stages]
        self._by_action: dict[int, _PlainRule] = {
            r.action: (tuple(zip(r.consumes, r.units)), r.requires, r.restores, r.relieves,
                       r.amount)
            for r in self.rules.rules
        }
        self._rule_ids = np.fromiter(self._by_action, dtype=np.int64, count=len(self._by_action))
        self._rng: np.random.Generator | None = None

    def knowledge(self) -> Knowledge:
        """What an agent may be told about this world (no rules)."""
        return Knowledge(
            scenario=self.scenario.name,
            sensors=self.rules.sensors,
            motors=self.rules.motors,
            pains=self.rules.pains,
            resources=self.rules.resources,
            pain_thresholds=tuple(self.scenario.pains[p].threshold for p in self.rules.pains),
            pain_max=tuple(self.scenario.pains[p].max for p in self.rules.pains),
            steps=self.scenario.steps,
        )

    def summary(self) -> None:
        """The resource world has no metrics of its own beyond cogarch's pain metrics."""
        return None

    # -- the loop ---------------------------------------------------------------------------

    def reset(self, *, rng: np.random.Generator, steps: int | None = None) -> Observation:
        """Start a run: every counter and pain at its initial value, stage 0 (every action is
        one step, so the run's length ``steps`` changes nothing here)."""
        self._rng = rng
        self._t = 0
        self._k: list[float] = list(self._k0)
        self._f = [math.exp(-k / tau) for k, tau in zip(self._k, self._tau)]
        self._pains = list(self._p0)
        self._pains_t = tuple(self._pains)
        self._growing = self._growing_pains()
        self._grow: list[dict[float, float]] = [{} for _ in self._pains]
        self._stage = 0
        self._vis = self._visibility(0)
        self._set_introduced()
        self._live = self._live_rules()
        self._next_at = self._next_stage_at()
        return Observation(0, self._pains_t, self._avail_t, self._vis)

    def step(self, action: int) -> Observation:
        """Do one (sensor, motor) pair; return the observation after it."""
        if self._rng is None:
            raise RuntimeError("World.step called before World.reset")
        if not 0 <= action < self._n_actions:
            raise ValueError(f"action {action} is not in 0..{self._n_actions - 1}")
        relieved: tuple[tuple[int, float], ...] = ()
        changed: tuple[tuple[int, float], ...] = ()
        pains = self._pains
        rule = self._live.get(action)  # the stage's visible rules: no rule, no effect
        if rule is not None:
            relieved, changed = self._apply(rule, pains)
        # Only pains below their cap grow (a capped pain stays at max: max + rate >= max).
        growing = self._growing
        if growing:
            tops, grow = self._max, self._grow
            capped = False
            for i in growing:
                memo = grow[i]
                top = memo.get(pains[i])
                if top is None:
                    top = self._grown(i)
                pains[i] = top
                if top >= tops[i]:
                    capped = True
            if capped:
                self._growing = [i for i in growing if pains[i] < tops[i]]
            self._pains_t = tuple(pains)
        elif relieved:
            self._pains_t = tuple(pains)
        if changed:
            self._avail_t = tuple(self._avail)
        self._t += 1
        if self._t == self._next_at:
            self._advance_stage()
        return Observation(
            self._t, self._pains_t, self._avail_t, self._vis, action, relieved, changed
        )

    def _apply(
        self, rule: _PlainRule, pains: list[float]
    ) -> tuple[tuple[tuple[int, float], ...], tuple[tuple[int, float], ...]]:
        """Fire a visible rule (finding its inputs may fail); what it relieved and changed.

        Each input is found with its availability, drawn in the file's order (consumed, then
        required) until one is missing; a resource not yet introduced is plentiful.
        """
        relieved: tuple[tuple[int, float], ...] = ()
        uses, needs, r, p, rule_amount = rule
        introduced, f, rng = self._introduced, self._f, self._rng
        assert rng is not None
        for c, _ in uses:
            if introduced[c] and not rng.random() < f[c]:
                return relieved, ()
        for c in needs:
            if introduced[c] and not rng.random() < f[c]:
                return relieved, ()
        changed = [(c, self._use(c, +units)) for c, units in uses if introduced[c]]
        if r is not None and self._k[r] > 0:
            amount = self._k[r] if rule_amount is None else min(self._k[r], rule_amount)
            # A visible restorer always makes its resource introduced (see rules.py).
            changed.append((r, self._use(r, -amount)))
        if p is not None:
            before = pains[p]
            after = 0.0 if rule_amount is None else max(
                0.0, round(before - rule_amount, PAIN_DIGITS)
            )
            pains[p] = after
            if before > after:
                relieved = ((p, before - after),)
                if self._rate[p] > 0.0 and p not in self._growing:
                    self._growing.append(p)
        return relieved, tuple(changed)

    def _grown(self, i: int) -> float:
        """Pain ``i`` after one step's growth from its value now, remembered for the next time
        it has this value (``round`` costs more than the rest of a step; the memo holds at
        most :data:`GROWTH_MEMO` values a pain)."""
        memo, now = self._grow[i], self._pains[i]
        if len(memo) >= GROWTH_MEMO:
            memo.clear()
        memo[now] = grown = min(self._max[i], round(now + self._rate[i], PAIN_DIGITS))
        return grown

    # -- internals --------------------------------------------------------------------------

    def _use(self, c: int, units: float) -> float:
        """Change k_c by ``units`` (k stays >= 0); return the change of f_c."""
        old = self._f[c]
        self._k[c] = max(0.0, self._k[c] + units)
        self._f[c] = math.exp(-self._k[c] / self._tau[c])
        if self._introduced[c]:
            self._avail[c] = self._f[c]
        return self._f[c] - old

    def _set_introduced(self) -> None:
        """The stage's introduced resources and the availability list (0.0 where hidden).

        The list is kept up to date by :meth:`_use`, and its tuple, ``_avail_t``, rebuilt only
        on a step that changed a resource: the observations of other steps share it.
        """
        resources = self._vis.resources
        self._introduced = [i in resources for i in range(len(self._k))]
        f, intro = self._f, self._introduced
        self._avail = [f[i] if intro[i] else 0.0 for i in range(len(f))]
        self._avail_t = tuple(self._avail)

    def _growing_pains(self) -> list[int]:
        """The pains a step grows: positive rate, below the cap."""
        return [
            i for i, (p, rate, top) in enumerate(zip(self._pains, self._rate, self._max))
            if rate > 0.0 and p < top
        ]

    def _visibility(self, index: int) -> Visibility:
        """Stage ``index``'s visibility; the same object for every step of that stage."""
        if self._visible is None or self._visible.stage != index:
            self._visible = Visibility.of(index, self._stages[index], self._n_actions)
        return self._visible

    def _live_rules(self) -> dict[int, _PlainRule]:
        """The current stage's visible rules by action (a rule of a hidden pair does nothing)."""
        mask, by_action = self._vis.mask, self._by_action
        ids = self._rule_ids[mask[self._rule_ids]] if len(self._rule_ids) else self._rule_ids
        return {a: by_action[a] for a in ids.tolist()}

    def _next_stage_at(self) -> int:
        nxt = self._stage + 1
        return self._stage_at[nxt] if nxt < len(self._stage_at) else -1

    def _advance_stage(self) -> None:
        while self._t == self._next_at:
            self._stage += 1
            self._next_at = self._next_stage_at()
        self._vis = self._visibility(self._stage)
        self._live = self._live_rules()
        self._set_introduced()
