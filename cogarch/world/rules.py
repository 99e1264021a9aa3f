"""The compiled rule table and stage schedule of a scenario: names become indices.

A goal is a (sensor, motor) pair; its action id is ``sensor_index * n_motors + motor_index``
(the paper's pair id). The rule table is hidden from every learner; only the world, the oracle
and the evaluation read it.

The table is *sealed* while a non-privileged agent runs: the runner enters
:func:`sealed_rules` around the agent's reset and the run loop, and every attribute read of a
:class:`RuleTable` or :class:`Rule` then raises :class:`RulesSealedError`, however the object was
reached (an import, a reference, the garbage collector). The world reads only the plain copies
it made when it was built, so it runs unchanged inside the seal.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any

from cogarch.scenario.model import Mode, Scenario

_SEALED: ContextVar[bool] = ContextVar("cogarch_rules_sealed", default=False)


class RulesSealedError(RuntimeError):
    """Code running inside a non-privileged agent's run read the rule table."""


@contextmanager
def sealed_rules(active: bool = True) -> Iterator[None]:
    """While active, reading any :class:`RuleTable` or :class:`Rule` raises."""
    token = _SEALED.set(active)
    try:
        yield
    finally:
        _SEALED.reset(token)


class _Sealable:
    """Attribute reads raise while :func:`sealed_rules` is active."""

    __slots__ = ()

    def __getattribute__(self, name: str) -> Any:
        if name != "__class__" and _SEALED.get():
            raise RulesSealedError(
                f"{object.__getattribute__(self, '__class__').__name__}.{name} read during a "
                "run of a non-privileged agent: learners may not read the rules"
            )
        return object.__getattribute__(self, name)


@dataclass(frozen=True, slots=True)
class Rule(_Sealable):
    """One compiled rule. Indices refer to :class:`RuleTable`'s name tuples."""

    sensor: int
    motor: int
    action: int
    relieves: int | None
    restores: int | None
    #: Resources one success uses, in the file's order, and the units of each (parallel).
    consumes: tuple[int, ...]
    amount: float | None  # None: all of it (pain to 0, use counter to 0)
    units: tuple[int, ...] = ()
    #: Resources it needs but keeps (a tool, a place): found or not, never used up.
    requires: tuple[int, ...] = ()


@dataclass(frozen=True, slots=True)
class Stage:
    """What is visible from step ``at`` on (cumulative over earlier stages).

    The visible pairs are not stored: at 1,000 levels a graded world has 1,000 stages of up to
    a million pairs each. :attr:`actions` builds them when asked (the world asks once per stage
    it reaches), so a rule table is O(stages x names) in memory, about 50 MB at the limits.
    """

    at: int
    sensors: frozenset[int]
    motors: frozenset[int]
    resources: frozenset[int]  # introduced resources; the others are plentiful and hidden
    n_motors: int

    @property
    def actions(self) -> tuple[int, ...]:
        """Visible (sensor, motor) pairs as action ids, sorted."""
        ms = sorted(self.motors)
        nm = self.n_motors
        return tuple(s * nm + m for s in sorted(self.sensors) for m in ms)


@dataclass(frozen=True)
class RuleTable(_Sealable):
    """The scenario's names, rules indexed by action, and its stage schedule."""

    sensors: tuple[str, ...]
    motors: tuple[str, ...]
    pains: tuple[str, ...]
    resources: tuple[str, ...]
    rules: tuple[Rule, ...]
    by_action: dict[int, Rule]
    stages: tuple[Stage, ...]
    mode: Mode

    @property
    def n_actions(self) -> int:
        return len(self.sensors) * len(self.motors)

    def action(self, sensor: str, motor: str) -> int:
        return self.sensors.index(sensor) * len(self.motors) + self.motors.index(motor)

    def label(self, action: int) -> str:
        """``Motor@Sensor``, e.g. ``Eat@Food``."""
        s, m = divmod(action, len(self.motors))
        return f"{self.motors[m]}@{self.sensors[s]}"


def compile_rules(scenario: Scenario, *, mode: Mode | None = None) -> RuleTable:
    """Compile a checked scenario. ``mode`` overrides the scenario's ``environment.mode``."""
    sensors = tuple(scenario.sensors)
    motors = tuple(scenario.motors)
    pains = tuple(scenario.pains)
    resources = tuple(scenario.resources)
    s_ix = {n: i for i, n in enumerate(sensors)}
    m_ix = {n: i for i, n in enumerate(motors)}
    p_ix = {n: i for i, n in enumerate(pains)}
    r_ix = {n: i for i, n in enumerate(resources)}

    def opt(table: dict[str, int], name: str | None) -> int | None:
        return None if name is None else table[name]

    rules = tuple(
        Rule(
            sensor=s_ix[r.sensor],
            motor=m_ix[r.motor],
            action=s_ix[r.sensor] * len(motors) + m_ix[r.motor],
            relieves=opt(p_ix, r.relieves),
            restores=opt(r_ix, r.restores),
            consumes=tuple(r_ix[c] for c in r.uses()),
            units=tuple(r.uses().values()),
            requires=tuple(r_ix[c] for c in r.needs()),
            amount=r.amount,
        )
        for r in scenario.rules
    )
    mode = mode or scenario.environment.mode
    groups: list[tuple[int, list[str], list[str]]]
    if mode == "normal":
        groups = [(0, list(sensors), [])]
    elif scenario.environment.stages is not None:
        groups = _explicit_groups(scenario, s_ix)
    else:
        groups = _default_groups(rules, sensors, scenario.environment.every)
    stages = _stages(groups, rules, sensors, motors)
    return RuleTable(
        sensors=sensors,
        motors=motors,
        pains=pains,
        resources=resources,
        rules=rules,
        by_action={r.action: r for r in rules},
        stages=stages,
        mode=mode,
    )


def rule_depths(rules: tuple[Rule, ...]) -> dict[int, int]:
    """Depth of each rule's sensor in the dependency structure.

    Rules that relieve a pain are depth 0; a rule restoring a resource consumed or required by
    a rule of depth d is depth d + 1 (the smallest such). Rules reached from no pain are left
    out.
    """
    # Plain tuples read once, and rules indexed by what they restore: a breadth-first walk in
    # O(rules), where a scan of every rule per depth was O(depth x rules) through the seal's
    # attribute hook (seconds at 1,000 levels). Each frontier keeps the table's order.
    plain = [(r.action, r.sensor, r.relieves, r.restores, (*r.consumes, *r.requires))
             for r in rules]
    restoring: dict[int, list[int]] = {}
    for i, (_, _, _, restores, _) in enumerate(plain):
        if restores is not None:
            restoring.setdefault(restores, []).append(i)
    depth: dict[int, int] = {}
    frontier = [i for i, row in enumerate(plain) if row[2] is not None]
    d = 0
    seen: set[int] = set()
    while frontier:
        consumed: set[int] = set()
        for i in frontier:
            action, sensor, _, _, consumes = plain[i]
            if action in seen:
                continue
            seen.add(action)
            depth.setdefault(sensor, d)
            consumed.update(consumes)
        frontier = sorted(
            i for c in consumed for i in restoring.get(c, ()) if plain[i][0] not in seen
        )
        d += 1
    return depth


def _default_groups(
    rules: tuple[Rule, ...], sensors: tuple[str, ...], every: int
) -> list[tuple[int, list[str], list[str]]]:
    """Chain order: depths 0 and 1 at step 0, then one more depth level every ``every`` steps."""
    depth = rule_depths(rules)
    deepest = max(depth.values(), default=0)
    groups: list[tuple[int, list[str], list[str]]] = [
        (0, [sensors[s] for s, d in depth.items() if d <= 1], [])
    ]
    for level in range(2, deepest + 1):
        groups.append(
            ((level - 1) * every, [sensors[s] for s, d in depth.items() if d == level], [])
        )
    return groups


def _explicit_groups(
    scenario: Scenario, s_ix: dict[str, int]
) -> list[tuple[int, list[str], list[str]]]:
    assert scenario.environment.stages is not None
    return [
        (
            st.at,
            [n for n in st.add if n in s_ix],
            [n for n in st.add if n not in s_ix],
        )
        for st in scenario.environment.stages
    ]


def _stages(
    groups: list[tuple[int, list[str], list[str]]],
    rules: tuple[Rule, ...],
    sensors: tuple[str, ...],
    motors: tuple[str, ...],
) -> tuple[Stage, ...]:
    """Accumulate stage groups into cumulative visibility.

    Motors become visible with the first visible sensor that has a rule using them, or when a
    stage names them; sensors and motors reached no other way appear with the last stage. A
    resource is introduced when a visible rule restores it, or, if no rule restores it, when a
    visible rule consumes or requires it.
    """
    s_ix = {n: i for i, n in enumerate(sensors)}
    m_ix = {n: i for i, n in enumerate(motors)}
    restorable = {r.restores for r in rules if r.restores is not None}
    # Visibility only grows, so each rule is added once, when its sensor first shows: O(rules +
    # stages x names) where a scan of every rule per stage was O(stages x rules).
    by_sensor: dict[int, list[tuple[int, int | None, tuple[int, ...]]]] = {}
    for r in rules:
        by_sensor.setdefault(r.sensor, []).append((r.motor, r.restores,
                                                   (*r.consumes, *r.requires)))
    vis_s: set[int] = set()
    vis_m: set[int] = set()
    rule_motors: set[int] = set()
    introduced: set[int] = set()
    out: list[Stage] = []
    for n, (at, s_names, m_names) in enumerate(groups):
        shown = set(vis_s)
        vis_s |= {s_ix[x] for x in s_names}
        vis_m |= {m_ix[x] for x in m_names}
        if n == len(groups) - 1:
            vis_s = set(range(len(sensors)))
            vis_m = set(range(len(motors)))
        for s in vis_s - shown:
            for motor, restores, consumes in by_sensor.get(s, ()):
                rule_motors.add(motor)
                if restores is not None:
                    introduced.add(restores)
                introduced.update(c for c in consumes if c not in restorable)
        vis_m |= rule_motors
        out.append(
            Stage(
                at=at,
                sensors=frozenset(vis_s),
                motors=frozenset(vis_m),
                resources=frozenset(x for x in introduced if x is not None),
                n_motors=len(motors),
            )
        )
    return tuple(out)
