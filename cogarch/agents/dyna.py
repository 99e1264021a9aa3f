"""Dyna-Q with prioritized sweeping (Sutton & Barto 2018, section 8.4; Moore & Atkeson 1993).

A model-based tabular learner on the same discretised state as ``q``: it learns a model of the
world from every real step and plans on it, as the ML agent does, but with neither pains nor
concepts. Per step:

1. **Model.** The visited pair's counts: visits n(s, a), summed reward, successor counts
   n(s, a, s'). The world is stochastic (a rule succeeds with probability f_c) and the binned
   state hides part of it, so the model is the sample average, not the last outcome (S&B's
   tabular Dyna-Q keeps the last outcome because its example worlds are deterministic).
2. **Direct update.** Q(s, a) = r_bar + gamma sum_s' p(s' | s, a) V(s'), V(s') = max over the
   actions seen visible at s': the full backup of the visited pair from its model (for a pair
   seen once it is the one-step Q-learning target).
3. **Sweeping.** A change of V(s) by dV gives each predecessor (s_bar, a_bar) of s the priority
   gamma p(s | s_bar, a_bar) |dV| (Moore & Atkeson's bound on its backup's change); pairs above
   ``theta`` enter a max-priority queue, and up to ``planning_steps`` of them are popped and
   backed up, each one's change of V queuing its own predecessors.

Exploration, reward, state encoding and events are the ones every RL learner shares
(:mod:`cogarch.rl`); initial values are optimistic as in ``q`` (1 / (1 -
gamma), the largest return), so every visible pair is tried in each state.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams
from cogarch.agents.reinforcement import SparseRow
from cogarch.rl import (
    EPSILON_FLOOR,
    EPSILON_START,
    EXPLORE_FRACTION,
    Bins,
    Discount,
    Epsilon,
    EpsilonDecay,
    EpsilonMin,
    EpsilonSchedule,
    ExploreFraction,
    PainBins,
    PainScaleField,
    Readings,
    Reward,
    StateEncoding,
    TopQ,
    reward,
    rl_event,
    top_candidates,
)
from cogarch.agents.tabular import StageActions, StateKeys, choose, tabular_row, visible_max
from cogarch.events import EventSink, Reason
from cogarch.world import Knowledge, Observation


#: The defaults before the saturated contest (issue 28), every field pinned, so
#: ``dyna@untuned`` repeats runs at them bit for bit whatever the defaults become.
DYNA_UNTUNED: dict[str, Any] = {
    "bins": 5, "readings": "all", "pain_bins": None, "pain_scale": "reach", "discount": 0.9,
    "initial_q": None, "planning_steps": 10, "theta": 1e-4, "epsilon": 0.5,
    "explore_fraction": 0.5, "epsilon_decay": None, "epsilon_min": 0.005, "reward": "level",
    "top_q": 5,
}
#: ``default`` is what ``dyna`` runs with: the fields' own defaults, overlaid by this entry's
#: values (empty today); making another setting the default is this one entry (``q``'s are
#: declared the same way).
DYNA_PRESETS: dict[str, dict[str, Any]] = {"default": {}, "untuned": DYNA_UNTUNED}


class DynaParams(AgentParams):
    """Dyna-Q's parameters; the shared ones (state, discount, exploration, reward) as in ``q``."""

    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = DYNA_PRESETS

    preset: Literal["default", "untuned"] = Field(
        default="default",
        description="Named defaults: default, or untuned (the defaults before the saturated "
        "contest, every field pinned); explicit fields override the preset.",
    )
    bins: Bins = 5
    readings: Readings = "all"
    pain_bins: PainBins = None
    pain_scale: PainScaleField = "reach"
    discount: Discount = 0.9
    initial_q: float | None = Field(
        default=None,
        description="Q of a pair never visited; default 1 / (1 - discount), the largest return.",
    )
    planning_steps: int = Field(
        default=10, ge=0, le=10_000, description="Most queued backups per real step (n)."
    )
    theta: float = Field(
        default=1e-4, ge=0.0, description="Priority a pair needs to enter the sweeping queue."
    )
    epsilon: Epsilon = EPSILON_START
    explore_fraction: ExploreFraction = EXPLORE_FRACTION
    epsilon_decay: EpsilonDecay = None
    epsilon_min: EpsilonMin = EPSILON_FLOOR
    reward: Reward = "level"
    top_q: TopQ = 5

    #: What ``cogarch tune dyna`` searches (:mod:`cogarch.agents.search`); Dyna-Q has no
    #: learning rate (its backups are full expectations over the sample-average model).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.BINS,
        search.READINGS,
        search.PAIN_BINS,
        search.DISCOUNT,
        search.EXPLORE,
        search.INITIAL_Q,
        search.IntRange(
            "planning_steps", 0, 30,
            why="Queued backups per real step: 0 is one-step learning from the model, the "
            "default 10; a step's cost grows with n, so 30 (three times the default) bounds a "
            "trial's time.",
        ),
    )


class SweepingModel:
    """Tabular Q values, a sample-average model and the prioritized-sweeping queue.

    States are small ints (``add_state``); a pair is ``s * n_actions + a``. Plain data and
    plain loops, no world: the agent feeds it transitions, the tests feed it hand-made ones.
    """

    def __init__(
        self, *, n_actions: int, discount: float, initial_q: float, theta: float
    ) -> None:
        self.n_actions, self.discount, self.initial_q, self.theta = (
            n_actions,
            discount,
            initial_q,
            theta,
        )
        # per state: Q over every action id (only the values set, at 10^6 actions)
        self.q: list[np.ndarray | SparseRow] = []
        self.v: list[float] = []  # per state: max Q over its visible actions
        self.visible: list[np.ndarray] = []  # per state: the visible action ids last seen there
        self.masks: list[np.ndarray | None] = []  # their bool masks by action id, if known
        self.visits: dict[int, int] = {}  # pair -> n(s, a)
        self.reward_sum: dict[int, float] = {}  # pair -> summed reward
        self.successors: dict[int, dict[int, int]] = {}  # pair -> {s': n(s, a, s')}
        self.predecessors: list[dict[int, None]] = []  # per state: pairs that led to it
        self.queued: dict[int, float] = {}  # pair -> its priority in the queue
        self._heap: list[tuple[float, int, int]] = []  # (-priority, insertion no., pair)
        self._pushes = 0

    # -- states ----------------------------------------------------------------------------------

    def add_state(self, visible: np.ndarray, mask: np.ndarray | None = None) -> int:
        """A new state with the given visible actions (``mask``: theirs); returns its index."""
        self.q.append(tabular_row(self.n_actions, self.initial_q))
        self.visible.append(visible)
        self.masks.append(mask)
        self.v.append(self.initial_q)
        self.predecessors.append({})
        return len(self.q) - 1

    def see(self, s: int, visible: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Record the actions visible at ``s`` now; if they changed, so may V(s)."""
        if self.visible[s] is not visible:
            self.visible[s], self.masks[s] = visible, mask
            self._revalue(s)

    # -- model and backups -----------------------------------------------------------------------

    def backup(self, sa: int) -> float:
        """r_bar + gamma sum_s' p(s' | s, a) V(s') from the model of pair ``sa``."""
        acc = 0.0
        v = self.v
        for s2, c in self.successors[sa].items():
            acc += c * v[s2]
        return (self.reward_sum[sa] + self.discount * acc) / self.visits[sa]

    def observe(self, s: int, a: int, r: float, s2: int) -> None:
        """A real transition: update the model, then back the pair up (the direct update)."""
        sa = s * self.n_actions + a
        n = self.visits.get(sa)
        if n is None:
            self.visits[sa], self.reward_sum[sa], self.successors[sa] = 1, r, {s2: 1}
        else:
            self.visits[sa] = n + 1
            self.reward_sum[sa] += r
            succ = self.successors[sa]
            succ[s2] = succ.get(s2, 0) + 1
        self.predecessors[s2][sa] = None
        self.queued.pop(sa, None)  # backed up now; a queued entry would be stale
        self._update(sa)

    def plan(self, n: int) -> int:
        """Pop and back up up to ``n`` queued pairs, highest priority first; returns how many."""
        done, heap, queued = 0, self._heap, self.queued
        while done < n and heap:
            neg, _, sa = heapq.heappop(heap)
            if queued.get(sa) != -neg:
                continue  # superseded by a higher priority, or already backed up
            del queued[sa]
            self._update(sa)
            done += 1
        return done

    def _update(self, sa: int) -> None:
        s, a = divmod(sa, self.n_actions)
        row, value = self.q[s], self.backup(sa)
        before, row[a] = float(row[a]), value
        old = self.v[s]
        if value >= old:  # a was visible at s (it was taken there), so it is the new max
            self._changed(s, old, value)
        elif before == old:  # the max may have fallen
            self._revalue(s)

    def _revalue(self, s: int) -> None:
        """Recompute V(s) from the visible actions' Q values."""
        self._changed(s, self.v[s], visible_max(self.q[s], self.visible[s], self.masks[s]))

    def _changed(self, s: int, old: float, new: float) -> None:
        """Set V(s); queue its predecessors by how much their backups can change."""
        self.v[s] = new
        dv = abs(new - old)
        if dv == 0.0:
            return
        g, theta, queued = self.discount * dv, self.theta, self.queued
        for sa in self.predecessors[s]:
            pr = g * self.successors[sa][s] / self.visits[sa]
            if pr > theta and pr > queued.get(sa, 0.0):
                queued[sa] = pr
                self._pushes += 1
                heapq.heappush(self._heap, (-pr, self._pushes, sa))

    @property
    def pairs(self) -> int:
        """Pairs in the model (visited at least once)."""
        return len(self.visits)


class DynaAgent:
    """Dyna-Q with prioritized sweeping over the binned availabilities and pains."""

    name = "dyna"

    def __init__(self, params: DynaParams | None = None) -> None:
        self.params = params or DynaParams()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        p = self.params
        self._k, self._rng, self._emit = knowledge, rng, emit
        q0 = 1.0 / (1.0 - p.discount) if p.initial_q is None else p.initial_q
        self.model = SweepingModel(
            n_actions=knowledge.n_actions, discount=p.discount, initial_q=q0, theta=p.theta
        )
        self.index: dict[bytes, int] = {}  # state key -> state number
        self.steps = 0
        self.schedule = EpsilonSchedule.of(p, horizon=knowledge.steps)
        self._valid = StageActions()
        self._keys = StateKeys(
            StateEncoding.of(knowledge, bins=p.bins, readings=p.readings, pain_bins=p.pain_bins,
                             pain_scale=p.pain_scale)
        )
        self._last: tuple[Observation, int] | None = None  # the observation last indexed
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    @property
    def epsilon(self) -> float:
        return self.schedule(self.steps)

    def state(self, obs: Observation) -> int:
        """The state number of ``obs`` (its binned readings), noting its visible actions."""
        if self._last is not None and self._last[0] is obs:
            return self._last[1]
        key = self._keys(obs)
        visible, mask = self._valid(obs.visible)
        s = self.index.get(key)
        if s is None:
            s = self.index[key] = self.model.add_state(visible, mask)
        else:
            self.model.see(s, visible, mask)
        self._last = (obs, s)
        return s

    def act(self, observation: Observation) -> int:
        s = self.state(observation)
        actions, mask = self._valid(observation.visible)
        row = self.model.q[s]
        if self._emit is not None:
            self._shown = top_candidates(self._k, actions, row[actions], self.params.top_q)
        a, self._reason = choose(row, actions, mask, epsilon=self.schedule(self.steps),
                                 rng=self._rng)
        self.steps += 1
        return a

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        p, m = self.params, self.model
        s = self.state(before)
        r = reward(before, after, p.reward)
        s2 = self.state(after)
        td = r + p.discount * m.v[s2] - float(m.q[s][action])  # the one-step TD error
        m.observe(s, action, r, s2)
        planned = m.plan(p.planning_steps)
        if self._emit is not None:
            self._emit(
                rl_event(
                    reason=self._reason,
                    q_values=self._shown,
                    td_error=td,
                    epsilon=self.epsilon,
                    reward=r,
                    extra={
                        "states": len(m.q),
                        "model_pairs": m.pairs,
                        "planning_updates": planned,
                        "queued": len(m.queued),
                    },
                )
            )
