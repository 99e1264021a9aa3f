"""Crafter (Hafner 2021) as a cogarch world: the local view as sensors, macro-actions as motors.

The adapter meets :class:`~cogarch.world.protocol.WorldProtocol`, so every agent runs on it as
on a YAML world. It needs the ``crafter`` extra (``pip install "cogarch[crafter]"``); Crafter
simulates every primitive step with its own rules and dynamics, nothing here is tuned.

- **Sensors**: the kinds of things inside the player's own local view, the 9 x 7 cells Crafter
  draws around the player (4 columns left and right, 3 rows up and down), never the map outside
  it: its materials (water, grass, stone, path, sand, tree, lava, coal, iron, diamond, table,
  furnace), its creatures (cow, zombie, skeleton, arrow, plant) and the ``player`` itself.
  The visible pairs are the visible sensors x every motor; each distinct set of visible sensors
  is one :class:`~cogarch.world.core.Visibility` with its own ``stage`` id (ids in order of first
  appearance), so agents that cache per stage see every change.
- **Motors**: macro-actions. ``Motor@Sensor`` first goes to the nearest visible cell holding the
  sensor's kind and faces it: a breadth-first search over (cell, facing) states of the view,
  where a move into a free cell (grass, sand or path, no creature; never lava) moves there and
  faces that way, and a move into a blocked cell only turns; the search ends in a state whose
  faced cell holds the kind, ties broken by the move order left, right, up, down. The path is
  searched again before every primitive step (creatures move). Then the motor acts: ``Do`` does
  ``do`` until the inventory or the achievements change or the faced cell no longer holds the
  kind, at most :data:`MAX_HITS` times (a cow takes 3 hits, a zombie 5); ``Place*`` and
  ``Make*`` do their one primitive action; ``Sleep`` sleeps until the player wakes (Crafter
  keeps a sleeping player asleep until its energy is full); ``Noop`` does one ``noop``;
  ``Explore`` walks up to :data:`EXPLORE_STEPS` cells in a direction drawn from the world's
  generator, stopping before a cell it cannot enter or lava (Crafter lets the player walk
  into lava, which kills it). ``@player`` needs no approach. A macro that cannot start
  (its kind is not in view, or no path reaches it) spends one ``noop``.
- A macro spends the primitive steps it takes, at most :data:`MAX_MACRO_STEPS`, and stops early
  when the player's health drops (a creature attacks, lava, starvation), when the episode ends
  or when the run's budget of primitive steps is spent.
- **Pains**: Crafter's four needs, from its own 0-9 values: ``hunger`` = (9 - food) / 9,
  ``thirst`` = (9 - drink) / 9, ``fatigue`` = (9 - energy) / 9, ``injury`` = (9 - health) / 9,
  each in [0, 1], moved only by Crafter's dynamics (the scenario's rates are descriptive).
- **Resources**: the inventory items other than the needs, availability = count / 9 (Crafter
  caps every item at 9), exactly 0 without any; and two places, ``table`` and ``furnace``,
  availability 1 while one is in the view, else 0.
- **Episodes**: Crafter ends one when the player dies or after ``length`` steps; the next step
  starts a new world (Crafter seeds episode e of seed s with ``hash((s, e))``) and the agents
  keep what they learned. Observation ``step`` counts primitive steps over the whole run, as the
  scoreboard counts them; ``path`` holds P_p after each primitive step of a macro.

The rule table (:func:`crafter_scenario`'s rules, read from Crafter's ``data.yaml``) is the truth
the oracle plans with and ``graph check`` compares against; learners never see it.
"""

from __future__ import annotations

import collections
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import crafter  # the extra: this module is imported only for a crafter world
import numpy as np

from cogarch.scenario.crafter import (
    ACHIEVEMENTS,
    ITEM_MAX,
    ITEMS,
    MOTORS,
    NEEDS,
    PRIMITIVE_MOTORS,
    PLACES,
    RESOURCES,
    SENSORS,
)
from cogarch.scenario.model import Mode, Scenario
from cogarch.world.core import Knowledge, Observation, Visibility
from cogarch.world.rules import RuleTable, Stage, compile_rules

#: Half the local view: Crafter's 9 x 9 view less its 2 inventory rows is 9 x 7 cells.
VIEW_HALF = (4, 3)
#: At most this many ``do`` per ``Do`` macro (a zombie has 5 health, a sword-less hit does 1).
MAX_HITS = 5
#: Cells an ``Explore`` macro walks in one direction.
EXPLORE_STEPS = 4
#: Primitive steps one macro may take (a path across the view is at most 14 moves; sleeping
#: from energy 0 to 9 takes about 100 steps).
MAX_MACRO_STEPS = 200
#: Move directions in Crafter's action order: left, right, up, down.
_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))
_WALKABLE = frozenset(("grass", "sand", "path"))
#: The view's shape, (columns, rows), and its centre cell (the player's) in flat order.
_VIEW = (2 * VIEW_HALF[0] + 1, 2 * VIEW_HALF[1] + 1)
_CENTRE = VIEW_HALF[0] * _VIEW[1] + VIEW_HALF[1]
#: A facing (dx, dy) -> its move's index in :data:`_MOVES`.
_FACING = {move: m for m, move in enumerate(_MOVES)}
#: State ``cell * 4 + m`` -> the cell one move ``m`` from ``cell`` in the view, -1 outside it.
_NEIGHBOUR = tuple(
    (i + dx) * _VIEW[1] + (j + dy) if 0 <= i + dx < _VIEW[0] and 0 <= j + dy < _VIEW[1] else -1
    for i in range(_VIEW[0]) for j in range(_VIEW[1]) for dx, dy in _MOVES
)
#: Crafter's material ids, as its World numbers them (0 is no material), and the walkable ones.
_MATERIAL_IDS = {name: i for i, name in enumerate(crafter.constants.materials, start=1)}
_MATERIAL_NAMES = frozenset(_MATERIAL_IDS)
_WALKABLE_IDS = np.zeros(256, dtype=bool)  # Crafter's material map is uint8
_WALKABLE_IDS[[_MATERIAL_IDS[name] for name in sorted(_WALKABLE)]] = True


@dataclass
class _Episode:
    """What one episode has done so far: Crafter's own stats file keeps the same."""

    length: int = 0
    reward: float = 0.0
    achievements: dict[str, int] = field(default_factory=dict)
    #: Achievement -> the run's step count when this episode first unlocked it.
    unlocked: dict[str, int] = field(default_factory=dict)
    #: The run's step count when the episode ended (None while it runs).
    end: int | None = None


class CrafterWorld:
    """One Crafter run as a cogarch world (see the module docstring for the contract)."""

    def __init__(self, scenario: Scenario, *, mode: Mode | None = None) -> None:
        spec = scenario.world
        if spec is None or spec.kind != "crafter":
            raise ValueError(f"scenario {scenario.name!r} is not a crafter world")
        self.scenario = scenario
        self.rules: RuleTable = compile_rules(scenario, mode="normal")
        self.mode: Mode = "normal"  # Crafter reveals what it reveals: there are no stages
        self.area = spec.area
        self.length = spec.length
        self.primitive = spec.actions == "primitive"
        self._motors = PRIMITIVE_MOTORS if self.primitive else MOTORS
        self._s_ix = {name: i for i, name in enumerate(SENSORS)}
        #: Crafter's material id, or object class, -> its sensor id (classes added when seen).
        self._kind_ix = self._material_ix()
        self._n_motors = len(self._motors)
        self._n_actions = len(SENSORS) * self._n_motors
        self._visibility: dict[frozenset[int], Visibility] = {}
        self._resources = frozenset(range(len(RESOURCES)))
        self._env: Any = None
        self._rng: np.random.Generator | None = None
        self._done = False
        self._reward = 0.0

    def _material_ix(self) -> dict[Any, int]:
        return {i: self._s_ix[name] for name, i in _MATERIAL_IDS.items()}

    def __setstate__(self, state: dict[str, Any]) -> None:
        """A checkpoint's world; one written before the adapter kept these gets them here."""
        self.__dict__.update(state)
        if "_kind_ix" not in state:
            self._kind_ix = self._material_ix()
        if "_seen" not in state and state.get("_env") is not None:
            self._seen = self._snapshot()
        for episode in state.get("_episodes", ()):  # (their unlocks before it are not known)
            episode.__dict__.setdefault("unlocked", {})
            episode.__dict__.setdefault("end", None)

    def knowledge(self) -> Knowledge:
        """Names and sizes; the thresholds and caps of the four needs' pains."""
        sc = self.scenario
        return Knowledge(
            scenario=sc.name,
            sensors=SENSORS,
            motors=self._motors,
            pains=tuple(NEEDS),
            resources=RESOURCES,
            pain_thresholds=tuple(sc.pains[p].threshold for p in NEEDS),
            pain_max=tuple(sc.pains[p].max for p in NEEDS),
            steps=sc.steps,
        )

    # -- the loop -------------------------------------------------------------------------------

    def reset(self, *, rng: np.random.Generator, steps: int | None = None) -> Observation:
        """A new run: Crafter seeded from ``rng``, its first episode's world generated."""
        self._rng = rng
        self._budget = steps
        seed = int(rng.integers(2**31 - 1))
        self._env = SymbolicEnv(area=(self.area, self.area), length=self.length, seed=seed)
        self._t = 0
        self._episodes: list[_Episode] = []
        self._unlocked_at: dict[str, int] = {}
        self._actions = {name: i for i, name in enumerate(crafter.constants.actions)}
        self._start_episode()
        return self._observe(last_action=None, before=None, path=())

    def step(self, action: int) -> Observation:
        """Do one macro; the observation after its last primitive step."""
        if self._env is None:
            raise RuntimeError("CrafterWorld.step called before CrafterWorld.reset")
        if not 0 <= action < self._n_actions:
            raise ValueError(f"action {action} is not in 0..{self._n_actions - 1}")
        if self._done:
            self._start_episode()
            before = self._snapshot()
        else:  # only a step moves Crafter: the world is as the last observation saw it
            before = self._seen
        self._reward = 0.0
        sensor, motor = divmod(action, self._n_motors)
        if self.primitive:  # Crafter's own action, whatever the sensor
            path: list[float] = []
            self._primitive(PRIMITIVE_MOTORS[motor], path, self._player.health)
        else:
            path = self._macro(SENSORS[sensor], MOTORS[motor])
        return self._observe(last_action=action, before=before, path=tuple(path))

    def summary(self) -> dict[str, Any]:
        """Crafter's metrics of the run, as its analysis computes them (:func:`crafter_metrics`)."""
        finished = self._episodes if self._done else self._episodes[:-1]
        return crafter_metrics(
            [e.achievements for e in finished],
            lengths=[e.length for e in finished],
            rewards=[e.reward for e in finished],
            unlocked_at=self._unlocked_at,
            unlocks={name: [e.unlocked[name] for e in self._episodes if name in e.unlocked]
                     for name in ACHIEVEMENTS},
            episode_ends=[int(e.end) for e in finished if e.end is not None],
        )

    # -- macros ---------------------------------------------------------------------------------

    def _macro(self, kind: str, motor: str) -> list[float]:
        """Run ``motor`` at the nearest ``kind``; P_p after each primitive step taken."""
        path: list[float] = []
        health = self._player.health
        facing_needed = kind != "player"
        if facing_needed:
            while len(path) < MAX_MACRO_STEPS and not self._faces(kind):
                move = self._next_move(kind)
                if move is None:
                    break
                if not self._primitive(move, path, health):
                    return path
            if not self._faces(kind):
                if not path:
                    self._primitive("noop", path, health)
                return path
        if motor == "Do":
            hits = 0
            while hits < MAX_HITS and (not facing_needed or self._faces(kind)):
                stats = self._progress()
                hits += 1
                if not self._primitive("do", path, health) or self._progress() != stats:
                    break
        elif motor == "Sleep":
            if self._primitive("sleep", path, health):
                while self._player.sleeping and len(path) < MAX_MACRO_STEPS:
                    if not self._primitive("noop", path, health):
                        break
        elif motor == "Noop":
            self._primitive("noop", path, health)
        elif motor == "Explore":
            assert self._rng is not None
            dx, dy = _MOVES[int(self._rng.integers(4))]
            move = ("move_left", "move_right", "move_up", "move_down")[_MOVES.index((dx, dy))]
            for _ in range(EXPLORE_STEPS):
                x, y = (int(v) for v in self._player.pos)
                if not self._free(x + dx, y + dy):  # blocked, or lava: never walk into it
                    break
                if not self._primitive(move, path, health):
                    break
        else:
            self._primitive(_PRIMITIVE[motor], path, health)
        if not path:
            self._primitive("noop", path, health)
        return path

    def _primitive(self, name: str, path: list[float], health: int) -> bool:
        """One Crafter step; False when the macro must stop (health fell, episode or budget
        over)."""
        _, reward, done, info = self._env.step(self._actions[name])
        self._t += 1
        self._reward += float(reward)
        ep = self._current
        ep.length += 1
        ep.reward += float(reward)
        achievements = info["achievements"]
        if achievements != ep.achievements:  # a count moved: perhaps a first unlock
            for achievement, count in achievements.items():
                if count > 0 and not ep.achievements.get(achievement, 0):
                    ep.unlocked[achievement] = self._t  # the episode's first
                    self._unlocked_at.setdefault(achievement, self._t)  # the run's first
            ep.achievements = achievements
        path.append(sum(self._pain_values()))
        if done:
            self._done = True
            ep.end = self._t
            return False
        if self._budget is not None and self._t >= self._budget:
            return False
        return self._player.health >= health

    def _faces(self, kind: str) -> bool:
        p = self._player
        x, y = int(p.pos[0] + p.facing[0]), int(p.pos[1] + p.facing[1])
        return _in_view(p.pos, x, y) and kind in self._kinds_at(x, y)

    def _next_move(self, kind: str) -> str | None:
        """The first move of a shortest (cell, facing) path to a state facing ``kind``.

        The view's cells are read once into two flat grids (free to enter; holding ``kind``),
        cell ``i * height + j`` at column ``i``, row ``j`` of the view; a state is
        ``cell * 4 + facing`` (a facing is its move's index in :data:`_MOVES`), and the
        breadth-first search reads only the grids and the view's fixed neighbour table.
        """
        free, holds = self._grids(kind)
        if not any(holds):
            return None  # nothing to face: the search would visit every state and find none
        p = self._player
        start = _CENTRE * 4 + _FACING[int(p.facing[0]), int(p.facing[1])]
        first = [-2] * len(_NEIGHBOUR)  # -2: not reached; -1: the start; else the first move
        first[start] = -1
        queue = deque((start,))
        pop, push = queue.popleft, queue.append
        while queue:
            state = pop()
            ahead = _NEIGHBOUR[state]  # the cell this state faces, -1 outside the view
            if state != start and ahead >= 0 and holds[ahead]:
                return _MOVE_NAMES[first[state]]
            came = first[state]
            base = state - (state & 3)  # this cell's state facing left: its moves follow
            cell = base >> 2
            for m in range(4):
                target = _NEIGHBOUR[base + m]
                nxt = (target if target >= 0 and free[target] else cell) * 4 + m
                if first[nxt] == -2:
                    first[nxt] = m if came == -1 else came
                    push(nxt)
        return None

    def _grids(self, kind: str) -> tuple[list[bool], list[bool]]:
        """The view's cells free to enter and holding ``kind``, flat (see :meth:`_next_move`).

        Free: grass, sand or path with no object (the player's own cell counts as free: it
        walks away from it); cells outside the world are neither free nor hold anything.
        """
        w = self._env._world
        p = self._player
        hx, hy = VIEW_HALF
        px, py = int(p.pos[0]), int(p.pos[1])
        x0, y0 = px - hx, py - hy
        (ax, ay), (width, height) = w.area, _VIEW
        cx0, cx1, cy0, cy1 = max(0, x0), min(ax, x0 + width), max(0, y0), min(ay, y0 + height)
        mat = w._mat_map[cx0:cx1, cy0:cy1]
        obj = w._obj_map[cx0:cx1, cy0:cy1]
        window = (slice(cx0 - x0, cx1 - x0), slice(cy0 - y0, cy1 - y0))
        free = np.zeros(_VIEW, dtype=bool)
        free[window] = _WALKABLE_IDS[mat] & (obj == 0)
        free[hx, hy] = _WALKABLE_IDS[w._mat_map[px, py]]
        holds = np.zeros(_VIEW, dtype=bool)
        if kind in _MATERIAL_NAMES:
            holds[window] = mat == _MATERIAL_IDS[kind]
        else:
            for i, j in zip(*np.nonzero(obj)):
                if type(w._objects[int(obj[i, j])]).__name__.lower() == kind:
                    holds[cx0 - x0 + int(i), cy0 - y0 + int(j)] = True
        return free.ravel().tolist(), holds.ravel().tolist()

    # -- reading Crafter's state ------------------------------------------------------------------

    def _free(self, x: int, y: int) -> bool:
        w = self._env._world
        if not (0 <= x < w.area[0] and 0 <= y < w.area[1]):
            return False
        i = int(w._obj_map[x, y])  # the player's own cell is free: it walks away from it
        free = i == 0 or w._objects[i] is self._player
        return free and w._mat_names[int(w._mat_map[x, y])] in _WALKABLE

    def _kinds_at(self, x: int, y: int) -> tuple[str, ...]:
        w = self._env._world
        if not (0 <= x < w.area[0] and 0 <= y < w.area[1]):
            return ()
        material = w._mat_names[int(w._mat_map[x, y])]
        obj = w._objects[w._obj_map[x, y]] if w._obj_map[x, y] else None
        kinds = (material,) if material else ()
        return kinds + ((type(obj).__name__.lower(),) if obj is not None else ())

    def _visible_kinds(self) -> frozenset[int]:
        """The sensor ids of every kind inside the 9 x 7 view (the player always)."""
        w = self._env._world
        px, py = self._player.pos.tolist()
        (hx, hy), (ax, ay) = VIEW_HALF, w.area
        x0, x1 = max(0, px - hx), min(ax, px + hx + 1)
        y0, y1 = max(0, py - hy), min(ay, py + hy + 1)
        ix = self._kind_ix
        # Crafter's material map is uint8: its bytes are the ids; 0 is no material
        out = {ix[m] for m in set(w._mat_map[x0:x1, y0:y1].tobytes()) if m}
        objects = w._obj_map[x0:x1, y0:y1]
        for i in objects[objects != 0].tolist():
            kind = type(w._objects[i])
            out.add(ix[kind] if kind in ix else self._creature_ix(kind))
        return frozenset(out)

    def _creature_ix(self, kind: type) -> int:
        """The sensor id of a Crafter object class (its name lower-cased), remembered."""
        ix = self._kind_ix[kind] = self._s_ix[kind.__name__.lower()]
        return ix

    def _progress(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        p = self._player
        return tuple(p.inventory.values()), tuple(p.achievements.values())

    def _pain_values(self) -> tuple[float, ...]:
        inv = self._player.inventory
        return ((ITEM_MAX - inv["food"]) / ITEM_MAX, (ITEM_MAX - inv["drink"]) / ITEM_MAX,
                (ITEM_MAX - inv["energy"]) / ITEM_MAX, (ITEM_MAX - inv["health"]) / ITEM_MAX)

    def _availability(self, sensors: frozenset[int]) -> tuple[float, ...]:
        inv = self._player.inventory
        items = tuple(inv[name] / ITEM_MAX for name in ITEMS)
        return items + tuple(1.0 if self._s_ix[name] in sensors else 0.0 for name in PLACES)

    def _snapshot(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self._pain_values(), self._availability(self._visible_kinds())

    def _observe(
        self,
        *,
        last_action: int | None,
        before: tuple[tuple[float, ...], tuple[float, ...]] | None,
        path: tuple[float, ...],
    ) -> Observation:
        sensors = self._visible_kinds()
        pains, availability = self._pain_values(), self._availability(sensors)
        self._seen = pains, availability
        relieved: tuple[tuple[int, float], ...] = ()
        changed: tuple[tuple[int, float], ...] = ()
        if before is not None:
            relieved = tuple((i, b - a) for i, (b, a) in enumerate(zip(before[0], pains)) if a < b)
            changed = tuple(
                (c, a - b) for c, (b, a) in enumerate(zip(before[1], availability)) if a != b
            )
        return Observation(self._t, pains, availability, self._visible(sensors), last_action,
                           relieved, changed, path, self._reward if before is not None else 0.0)

    def _visible(self, sensors: frozenset[int]) -> Visibility:
        vis = self._visibility.get(sensors)
        if vis is None:
            stage = Stage(at=self._t, sensors=sensors, motors=frozenset(range(self._n_motors)),
                          resources=self._resources, n_motors=self._n_motors)
            vis = Visibility.of(len(self._visibility), stage, self._n_actions)
            self._visibility[sensors] = vis
        return vis

    def _start_episode(self) -> None:
        self._env.reset()
        self._player = self._env._player
        self._current = _Episode(achievements=dict.fromkeys(ACHIEVEMENTS, 0))
        self._episodes.append(self._current)
        self._done = False


def _in_view(pos: Any, x: int, y: int) -> bool:
    return abs(x - int(pos[0])) <= VIEW_HALF[0] and abs(y - int(pos[1])) <= VIEW_HALF[1]


_MOVE_NAMES = ("move_left", "move_right", "move_up", "move_down")
#: Place and make motors: their one primitive action.
_PRIMITIVE = {
    "PlaceStone": "place_stone", "PlaceTable": "place_table", "PlaceFurnace": "place_furnace",
    "PlacePlant": "place_plant", "MakeWoodPickaxe": "make_wood_pickaxe",
    "MakeStonePickaxe": "make_stone_pickaxe", "MakeIronPickaxe": "make_iron_pickaxe",
    "MakeWoodSword": "make_wood_sword", "MakeStoneSword": "make_stone_sword",
    "MakeIronSword": "make_iron_sword",
}


class _InsertionOrdered(dict[object, None]):
    """A set of objects that iterates in the order they were added (a dict's keys)."""

    def add(self, item: object) -> None:
        self[item] = None

    def remove(self, item: object) -> None:
        del self[item]


class DeterministicWorld(crafter.engine.World):
    """Crafter's world with its chunks' creature sets iterated in insertion order.

    Crafter keeps each chunk's objects in a ``set``, whose order follows the objects' hashes,
    that is their memory addresses, and picks a creature to despawn by its index in that
    order: two processes given one seed then play different games. With insertion order the
    same seed gives the same run bit for bit in any process; every rule is Crafter's own.
    """

    def reset(self, seed: Any = None) -> None:
        super().reset(seed)
        self._chunks: collections.defaultdict[Any, _InsertionOrdered] = (
            collections.defaultdict(_InsertionOrdered)
        )


class SymbolicEnv(crafter.Env):
    """Crafter's own Env, every rule and dynamic as it is, without drawing the image (symbolic
    agents read the world, and the picture was most of a step's cost) and with its world's
    creature order deterministic (:class:`DeterministicWorld`). Module-level classes, so a
    run's state pickles into a checkpoint."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._world.__class__ = DeterministicWorld  # the views keep their reference to it
        self._world.reset()

    def render(self, size: Any = None) -> None:
        return None


def crafter_metrics(
    achievements: list[dict[str, int]],
    *,
    lengths: list[int],
    rewards: list[float],
    unlocked_at: dict[str, int] | None = None,
    unlocks: dict[str, list[int]] | None = None,
    episode_ends: list[int] | None = None,
) -> dict[str, Any]:
    """Crafter's metrics over finished episodes, as its ``analysis/common.py`` computes them.

    The success rate of an achievement is the percentage of episodes in which it was unlocked
    at least once (``compute_success_rates``); the score is their geometric mean with an offset
    of 1 %, exp(mean(ln(1 + rate))) - 1 (``compute_scores``). With no finished episode every
    rate and the score are None.

    Beside them, when they happened (every step a count of primitive steps over the run, as
    ``unlocked_at``, the run's first unlock of each achievement, counts them): ``unlocks``, per
    achievement unlocked at least once, the step at which each episode that unlocked it first
    did (the running episode's too), in order; ``episode_ends``, the step at which each
    finished episode ended. The run page draws them (``cogarch report``).
    """
    n = len(achievements)
    rates: dict[str, float | None] = {}
    for name in ACHIEVEMENTS:
        rates[name] = None if n == 0 else 100.0 * sum(
            1 for ep in achievements if ep.get(name, 0) >= 1) / n
    return {
        "kind": "crafter",
        "episodes": n,
        "success_rates": rates,
        "score": crafter_score([r for r in rates.values() if r is not None]) if n else None,
        "episode_reward": None if n == 0 else float(np.mean(rewards)),
        "episode_length": None if n == 0 else float(np.mean(lengths)),
        "unlocked_at": dict(sorted((unlocked_at or {}).items())),
        "unlocks": {name: list(steps) for name, steps in (unlocks or {}).items() if steps},
        "episode_ends": list(episode_ends or ()),
    }


def crafter_score(percents: list[float]) -> float:
    """The Crafter score of success rates in percent: exp(mean(ln(1 + p))) - 1."""
    if not percents:
        raise ValueError("the Crafter score needs at least one success rate")
    return math.exp(sum(math.log1p(p) for p in percents) / len(percents)) - 1.0
