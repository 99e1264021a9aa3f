"""TD-FALCON (Tan, Lu & Xiao 2008) on the resource world: fusion ART + temporal-difference Q values.

Per step: read Q(s, a) for every visible action in one batched readout, act epsilon-greedily,
then read Q(s', .) once (it gives the TD target and, patched with what learning changed, the
next choice), compute Q_new with the bounded rule and let the network learn (s, a, Q_new).
Options: SARSA, the unbounded rule with clipping, direct code access (one search per step).

The reward is the shared one scaled by a bound B on P_p and clipped to [0, 1], the range fusion
ART's reward field holds: r = max(0, 1 - P_p / B) (:func:`cogarch.rl.bounded_reward`). B is the
sum of the pains' divisors (``pain_scale``, :func:`cogarch.rl.pain_divisors`), which also scale
the pain readings of the state: by default each pain's ``max`` or 5 x its threshold, whichever
is lower (a pain the run reaches); ``pain_scale: cap`` divides by the caps as before issue 28.
In the paper's chains (threshold 0.2, cap 1) both give B = 1 and r = 1 - P_p.
"""

from __future__ import annotations

import numpy as np

from cogarch.agents.falcon.encoding import reward_vector, state_vector
from cogarch.agents.falcon.fusion_art import FusionART, Readout, SparseReadout, StateTerms
from cogarch.agents.falcon.params import FalconParams
from cogarch.rl import (
    EpsilonSchedule,
    bounded_reward,
    epsilon_greedy,
    pain_divisors,
    rl_event,
    top_candidates,
)
from cogarch.agents.tabular import StageActions, choose, visible_max
from cogarch.events import EventSink, Learned, Reason
from cogarch.world import Knowledge, Observation


def td_target(r: float, q_next: float, *, discount: float, target: str) -> float:
    """The TD target: (1 - gamma) r + gamma Q' (scaled), r (immediate) or r + gamma Q' (unscaled).

    With r and Q' in [0, 1] the scaled and immediate targets stay in [0, 1], which the bounded
    rule assumes; the unscaled one (cogarch 0.1) reaches 1 + gamma.
    """
    if target == "scaled":
        return (1.0 - discount) * r + discount * q_next
    if target == "immediate":
        return r
    return r + discount * q_next


def q_update(q: float, td: float, *, alpha: float, bounded: bool) -> float:
    """Bounded rule Q + alpha TD (1 - Q), or unbounded Q + alpha TD; clipped to [0, 1].

    With a target and Q in [0, 1] the bounded rule never leaves [0, 1] (Q moves towards the
    target by at most alpha (1 - Q) of the gap); the clip guards the unscaled target.
    """
    new = q + alpha * td * (1.0 - q) if bounded else q + alpha * td
    return min(1.0, max(0.0, new))


class TDFalconAgent:
    """The comparable reinforcement learner; it keeps no concept graph."""

    name = "falcon"

    def __init__(self, params: FalconParams | None = None) -> None:
        self.params = params or FalconParams()

    # -- protocol -----------------------------------------------------------------------------

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        p = self.params
        self._k, self._rng, self._emit = knowledge, rng, emit
        direct = p.direct_access
        self.net = FusionART(
            state_dim=self.state_size(knowledge),
            action_dim=knowledge.n_actions,
            alpha=(p.da_alpha,) * 3 if direct else p.choice_alpha,
            gamma=p.contribution,
            beta=p.beta,
            rho=p.da_vigilance if direct else p.vigilance,
            track_step=p.track_step,
            overwrite=p.overwrite,
            capacity=p.capacity,
            initial_capacity=p.initial_capacity,
        )
        self.steps = 0  # actions taken (epsilon follows them)
        self.schedule = EpsilonSchedule.of(p, horizon=knowledge.steps)
        self._valid = StageActions()
        # the reward field holds [0, 1]: the shared reward scaled by a bound on P_p, the sum of
        # the divisors the state's pain readings use
        self._divisors = pain_divisors(knowledge, p.pain_scale)
        self._bound = sum(self._divisors)
        self._obs: Observation | None = None  # the observation _terms/_readout describe
        self._terms: StateTerms | None = None
        self._readout: Readout | SparseReadout | None = None
        self._pending: int | None = None  # SARSA: the next action, chosen while learning
        self._q_sa = p.initial_q
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    @property
    def epsilon(self) -> float:
        """Exploration rate now (the shared schedule, after ``steps`` actions)."""
        return self.schedule(self.steps)

    def act(self, observation: Observation) -> int:
        st = self._state(observation)
        actions, mask = self._valid(observation.visible)
        if self._pending is not None:
            a, self._pending = self._pending, None
        else:
            a, self._reason = self._choose(st, actions, mask)
        self._q_sa = self._q_of(st, actions, a)
        self.steps += 1
        return a

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        p, net = self.params, self.net
        reason, shown = self._reason, self._shown  # of this step's decision
        r = bounded_reward(before, after, p.reward, bound=self._bound)
        st = self._state(before)
        st_next = net.state_terms(self.encode(after))
        actions_next, mask_next = self._valid(after.visible)
        if p.rule == "sarsa":
            self._obs, self._terms, self._readout = after, st_next, None
            a_next, self._reason = self._choose(st_next, actions_next, mask_next)
            self._pending = a_next
            q_next = self._q_of(st_next, actions_next, a_next)
        elif p.direct_access:
            q_next = net.direct_access(st_next, actions_next, default=p.initial_q)[1]
        else:
            readout_next = net.readout(
                st_next, actions_next, default=p.initial_q, vigilance=p.performance_vigilance
            )
            if isinstance(readout_next, SparseReadout):
                q_next = visible_max(readout_next.row, actions_next, mask_next)
            else:
                q_next = float(readout_next.q.max())
        q = self._q_sa
        td = td_target(r, q_next, discount=p.discount, target=p.target) - q
        q_new = q_update(q, td, alpha=p.td_alpha, bounded=p.bounded)
        j, kind = net.learn(st, action, reward_vector(q_new))
        net.refresh(st_next, j)
        self._obs, self._terms, self._readout = after, st_next, None
        if self._emit is not None:
            self._emit(
                rl_event(
                    reason=reason,
                    q_values=shown,
                    td_error=td,
                    epsilon=self.epsilon,
                    reward=r,
                    learned=(Learned("category", f"category {j}", kind, float(j)),),
                    categories=net.n,
                    extra={"q_new": q_new},
                )
            )

    # -- encoding (one place, so experiments can vary it) ---------------------------------------

    def state_size(self, knowledge: Knowledge) -> int:
        """Inputs of the state channel: 2 x (resources + pains), complement-coded."""
        return 2 * (len(knowledge.resources) + len(knowledge.pains))

    def encode(self, obs: Observation) -> np.ndarray:
        """The state channel's input for ``obs`` (:func:`~.encoding.state_vector`)."""
        return state_vector(obs, self._divisors)

    # -- internals ------------------------------------------------------------------------------

    def _state(self, obs: Observation) -> StateTerms:
        """State terms of ``obs`` (kept from the last learning step when it is that state)."""
        if self._obs is not obs or self._terms is None:
            self._obs, self._terms, self._readout = (
                obs,
                self.net.state_terms(self.encode(obs)),
                None,
            )
        return self._terms

    def _all_q(self, st: StateTerms, actions: np.ndarray) -> Readout | SparseReadout:
        if self._readout is None or self._readout.actions is not actions:
            p = self.params
            self._readout = self.net.readout(
                st, actions, default=p.initial_q, vigilance=p.performance_vigilance
            )
        return self._readout

    def _choose(
        self, st: StateTerms, actions: np.ndarray, mask: np.ndarray
    ) -> tuple[int, Reason]:
        """Epsilon-greedy over the visible actions, ties broken at random."""
        rng, p = self._rng, self.params
        if p.direct_access:
            explore = rng.random() < self.epsilon
            a_da, q_da, _ = self.net.direct_access(st, actions, default=p.initial_q)
            if self._emit is not None and a_da is not None:
                self._shown = ((self._k.label(a_da), q_da),)
            if explore or a_da is None:  # an uncommitted winner names no action
                return int(actions[int(rng.integers(len(actions)))]), "explore"
            return a_da, "exploit"
        ro = self._all_q(st, actions)
        if self._emit is not None:
            self._shown = top_candidates(self._k, actions, ro.q, p.top_q)
        if isinstance(ro, SparseReadout):  # many actions: the same choice in O(nodes)
            return choose(ro.row, actions, mask, epsilon=self.epsilon, rng=rng)
        return epsilon_greedy(ro.q, actions, epsilon=self.epsilon, rng=rng)

    def _q_of(self, st: StateTerms, actions: np.ndarray, a: int) -> float:
        """Q(s, a) from the current network."""
        p = self.params
        if p.direct_access:
            one = np.array([a], dtype=np.int64)
            return float(
                self.net.readout(st, one, default=p.initial_q, vigilance=p.performance_vigilance).q[
                    0
                ]
            )
        ro = self._all_q(st, actions)
        if isinstance(ro, SparseReadout):
            return float(ro.row[a])
        return float(ro.q[int(np.searchsorted(actions, a))])
