"""The fusion-ART core of TD-FALCON: state, action and reward channels over one category field.

Textbook operations (reference ``td-falcon.md``, "One fusion-ART cycle") are plain functions
over numpy arrays (:func:`choice_values`, :func:`match_values`, :func:`learn_template`); the
:class:`FusionART` network keeps its category weights in preallocated arrays, grown
geometrically up to a capacity, and answers the two questions TD-FALCON asks every step in
batched form: the Q readout for every valid action at once and the resonance search that
learns one (state, action, Q) triple.

Speed rests on one invariant: while every committed node's action template is a unit one-hot
vector (always true with one-hot action inputs, commits that copy the input and an action
vigilance above 0), the choice of node j for action a is ``S_j + [a == a_j] * c`` with
``c = gamma_A / (alpha_A + 1)``, so the winner for every action is found with one grouped max
over the nodes instead of a nodes x actions matrix. Any other action template switches to the
general matrix path, which gives the same winners (tested).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from cogarch.agents.reinforcement import SparseRow

#: What learning did to the network: a new node, a node refined, a node overwritten by the
#: reference's exact-state rule, or a node replaced at capacity (least recently learned).
LearnKind = Literal["created", "updated", "overwritten", "replaced"]
#: State templates and inputs are single precision: the per-step AND over every node is
#: memory-bound, and readings in [0, 1] need no more than 24 bits of mantissa.
STATE_DTYPE = np.float32
_VISIT = 24  # stoppers visited one by one before the resonance search sorts every node
S, A, R = 0, 1, 2  # channel indices: state, action, reward


# -- textbook operations ------------------------------------------------------------------------


def choice_values(
    inputs: Sequence[np.ndarray | None],
    weights: Sequence[np.ndarray],
    *,
    alpha: Sequence[float],
    gamma: Sequence[float],
) -> np.ndarray:
    """T_j = sum_k gamma_k |x_k AND w_jk| / (alpha_k + |w_jk|) over the channels given an input.

    ``weights[k]`` is (nodes, dim_k); AND is the element-wise min and |.| the sum.
    """
    total: np.ndarray | None = None
    for k, (x, w) in enumerate(zip(inputs, weights, strict=True)):
        if x is None:
            continue
        term = gamma[k] * np.minimum(w, x).sum(axis=-1) / (alpha[k] + w.sum(axis=-1))
        total = term if total is None else total + term
    if total is None:
        raise ValueError("choice needs at least one channel")
    return total


def match_values(
    inputs: Sequence[np.ndarray | None], templates: Sequence[np.ndarray]
) -> list[float]:
    """m_k = |x_k AND w_k| / |x_k| for one node (1 for an all-zero or absent input)."""
    out = []
    for x, w in zip(inputs, templates, strict=True):
        norm = 0.0 if x is None else float(x.sum())
        out.append(1.0 if x is None or norm == 0.0 else float(np.minimum(x, w).sum()) / norm)
    return out


def learn_template(w: np.ndarray, x: np.ndarray, beta: float) -> np.ndarray:
    """w' = (1 - beta) w + beta (x AND w); beta = 1 is fast learning."""
    return (1.0 - beta) * w + beta * np.minimum(x, w)


def complement(values: np.ndarray) -> np.ndarray:
    """Complement coding (s, 1 - s) of readings in [0, 1]."""
    return np.concatenate([values, 1.0 - values])


def _norm(x: np.ndarray) -> float:
    """|x| summed in the same order as the batched overlaps (so an exact match gives m = 1.0)."""
    return float(x[:, None].sum(axis=0)[0])


# -- the network --------------------------------------------------------------------------------


@dataclass(slots=True)
class StateTerms:
    """Per-node state-channel quantities for one state input, kept in step with the network.

    ``overlap[j] = |x_S AND w_jS|`` (match numerator) and ``choice[j] = gamma_S * overlap /
    (alpha_S + |w_jS|)``; computed once per state and patched when learning changes one node.
    """

    x: np.ndarray
    norm: float  # |x_S|
    overlap: np.ndarray
    choice: np.ndarray
    uncommitted: float  # state term of the uncommitted node


@dataclass(frozen=True, slots=True)
class Readout:
    """Q values of candidate actions and the winning node of each (``n`` = uncommitted)."""

    actions: np.ndarray
    q: np.ndarray
    winners: np.ndarray


#: Above this many candidate actions the one-hot readout is sparse (:class:`SparseReadout`).
SPARSE_READOUT_MIN = 4096


class SparseReadout:
    """The one-hot readout over many actions, in O(nodes): an action with no node of its own
    gets the value of "another action" (the best node overall, or the uncommitted one), the
    same for all of them; ``row`` holds that value as its initial one and the others' values.
    ``q`` is the dense array the full readout gives (built on demand, for traces)."""

    __slots__ = ("actions", "row", "_q")

    def __init__(self, actions: np.ndarray, row: SparseRow) -> None:
        self.actions, self.row = actions, row
        self._q: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        if self._q is None:
            self._q = self.row.over(self.actions)
        return self._q


class FusionART:
    """A fusion-ART network over (state, one-hot action, complement-coded reward) inputs.

    Nodes ``0 .. n-1`` are committed; node ``n`` is the one uncommitted node (all weights 1,
    never stored). Arrays start at ``initial_capacity`` rows and double up to ``capacity``; a
    commit at capacity replaces the least recently learned node instead (documented policy).

    A committed node's action template has at most one non-zero weight: it starts as the
    one-hot input, and learning (``(1 - beta) w + beta min(x, w)``) never makes a zero weight
    non-zero. So it is stored as that weight's action (``hot_a``, -1 when none is left) and value
    (``hot_v``), not as a row over every action: a 1,000-level chain has 10^6 actions, where full
    rows took 8 MB a node. Every readout computes the numbers the full rows gave.
    """

    def __init__(
        self,
        *,
        state_dim: int,
        action_dim: int,
        alpha: Sequence[float] = (0.1, 0.1, 0.1),
        gamma: Sequence[float] = (1.0, 1.0, 1.0),
        beta: float = 1.0,
        rho: Sequence[float] = (0.2, 0.2, 0.5),
        track_step: float = 0.001,
        overwrite: Literal["state", "state_action"] = "state",
        capacity: int = 9999,
        initial_capacity: int = 256,
    ) -> None:
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.state_dim, self.action_dim = state_dim, action_dim
        self.alpha = tuple(float(a) for a in alpha)
        self.gamma = tuple(float(g) for g in gamma)
        self.beta = float(beta)
        self.rho = tuple(float(r) for r in rho)
        self.track_step = float(track_step)
        self.overwrite = overwrite
        self.capacity = capacity
        self.n = 0
        self.clock = 0  # learning calls so far (for least-recently-learned replacement)
        self._general = 0  # committed nodes whose action template is not a unit one-hot
        self._c = self.gamma[A] * 1.0 / (self.alpha[A] + 1.0)  # action term of a one-hot match
        # Node storage, (re)sized by _allocate.
        self.ws_t: np.ndarray
        self.hot_a: np.ndarray  # the action of a node's one non-zero action weight, or -1
        self.hot_v: np.ndarray  # that weight (1.0 for a one-hot template)
        self.wr_t: np.ndarray
        self.norm_s: np.ndarray
        self.norm_a: np.ndarray
        self.norm_r: np.ndarray
        self.acts: np.ndarray
        self.used: np.ndarray
        self._best = np.empty(action_dim)  # scratch of the grouped readout
        self._win = np.empty(action_dim, dtype=np.int64)
        self._allocate(min(initial_capacity, capacity))

    # -- storage --------------------------------------------------------------------------------

    def _allocate(self, rows: int) -> None:
        old = self.n
        # State templates are stored transposed (dim, rows): the per-step AND over all nodes then
        # reduces over a short leading axis with long contiguous rows, which numpy does fast.
        ws_t = np.ones((self.state_dim, rows), dtype=STATE_DTYPE)
        hot_a, hot_v = np.full(rows, -1, dtype=np.int64), np.zeros(rows)
        wr_t = np.zeros((2, rows))
        norm_s, norm_a, norm_r = np.zeros(rows), np.zeros(rows), np.zeros(rows)
        acts, used = np.full(rows, -1, dtype=np.int64), np.zeros(rows, dtype=np.int64)
        if old:
            ws_t[:, :old], wr_t[:, :old] = self.ws_t[:, :old], self.wr_t[:, :old]
            hot_a[:old], hot_v[:old] = self.hot_a[:old], self.hot_v[:old]
            norm_s[:old], norm_a[:old], norm_r[:old] = (
                self.norm_s[:old],
                self.norm_a[:old],
                self.norm_r[:old],
            )
            acts[:old], used[:old] = self.acts[:old], self.used[:old]
        self.ws_t, self.wr_t = ws_t, wr_t
        self.hot_a, self.hot_v = hot_a, hot_v
        self.norm_s, self.norm_a, self.norm_r = norm_s, norm_a, norm_r
        self.acts, self.used = acts, used
        self._buf = np.empty((self.state_dim, rows), dtype=STATE_DTYPE)

    @property
    def allocated(self) -> int:
        return self.ws_t.shape[1]

    def template(self, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(w_S, w_A, w_R) of committed node ``j`` (copies; w_A as a full row)."""
        wa = np.zeros(self.action_dim)
        if self.hot_a[j] >= 0:
            wa[self.hot_a[j]] = self.hot_v[j]
        return self.ws_t[:, j].copy(), wa, self.wr_t[:, j].copy()

    def action_weights(self, actions: np.ndarray) -> np.ndarray:
        """w_A of every committed node at each of ``actions``: shape (n, len(actions))."""
        n = self.n
        hot = self.hot_a[:n, None] == np.asarray(actions, dtype=np.int64)[None, :]
        return np.where(hot, self.hot_v[:n, None], 0.0)

    def action_weight(self, action: int) -> np.ndarray:
        """w_A of every committed node at ``action``."""
        n = self.n
        return np.where(self.hot_a[:n] == action, self.hot_v[:n], 0.0)

    @property
    def one_hot(self) -> bool:
        """True while the fast grouped readout applies (every action template a unit one-hot)."""
        return self._general == 0

    def _set_node(self, j: int, ws: np.ndarray, action: int, weight: float, wr: np.ndarray) -> None:
        """Node ``j`` := (ws, w_A with ``weight`` at ``action`` and zeros elsewhere, wr)."""
        if j < self.n and self.acts[j] < 0:  # a committed general node is being rewritten
            self._general -= 1
        if weight == 0.0:
            action, weight = -1, 0.0
        self.ws_t[:, j], self.wr_t[:, j] = ws, wr
        self.hot_a[j], self.hot_v[j] = action, weight
        self.norm_s[j], self.norm_a[j], self.norm_r[j] = _norm(ws), weight, wr.sum()
        if action >= 0 and weight == 1.0:
            self.acts[j] = action
        else:
            self.acts[j] = -1
            self._general += 1
        self.used[j] = self.clock

    # -- state channel --------------------------------------------------------------------------

    def state_terms(self, x: np.ndarray) -> StateTerms:
        """The state-channel overlap and choice term of every committed node for input ``x``."""
        x = np.asarray(x, dtype=STATE_DTYPE)
        n = self.n
        buf = self._buf[:, :n]
        np.minimum(self.ws_t[:, :n], x[:, None], out=buf)
        overlap = buf.sum(axis=0)
        choice = self.gamma[S] * overlap / (self.alpha[S] + self.norm_s[:n])
        norm = _norm(x)
        unc = self.gamma[S] * norm / (self.alpha[S] + self.state_dim)
        return StateTerms(x, norm, overlap, choice, unc)

    def refresh(self, st: StateTerms, j: int) -> None:
        """Bring ``st`` up to date after node ``j`` changed or was appended."""
        ov = np.minimum(self.ws_t[:, j : j + 1], st.x[:, None]).sum(axis=0)
        ch = self.gamma[S] * ov / (self.alpha[S] + self.norm_s[j : j + 1])
        if j == len(st.overlap):
            st.overlap = np.concatenate([st.overlap, ov])
            st.choice = np.concatenate([st.choice, ch])
        else:
            st.overlap[j], st.choice[j] = ov[0], ch[0]

    # -- Q readout ------------------------------------------------------------------------------

    def uncommitted_action_term(self) -> float:
        """Action term of the uncommitted node (all ones) for a one-hot action input."""
        return self.gamma[A] * 1.0 / (self.alpha[A] + self.action_dim)

    def readout(
        self,
        st: StateTerms,
        actions: np.ndarray,
        *,
        default: float = 0.5,
        vigilance: Sequence[float] = (0.0, 0.0, 0.0),
        general: bool = False,
        sparse_min: int | None = None,
    ) -> Readout | SparseReadout:
        """Q(s, a) = w_R[0] of the winner for each action (S and A channels), ``default`` when
        the uncommitted node wins. ``vigilance`` is the performance vigilance (nodes that fail
        it cannot win). ``general=True`` forces the nodes x actions path (for tests). Over more
        than ``sparse_min`` actions (default :data:`SPARSE_READOUT_MIN`) a one-hot network
        answers with a :class:`SparseReadout`, the same values in O(nodes)."""
        actions = np.asarray(actions, dtype=np.int64)
        n = self.n
        t_unc = st.uncommitted + self.uncommitted_action_term()
        sparse = len(actions) > (SPARSE_READOUT_MIN if sparse_min is None else sparse_min)
        if n == 0:
            if sparse and not general:
                return SparseReadout(actions, SparseRow(default))
            return Readout(
                actions, np.full(len(actions), default), np.zeros(len(actions), np.int64)
            )
        allowed = self._performance_mask(st, vigilance)
        if sparse and not general and self.one_hot:
            return self._readout_sparse(st, actions, t_unc, allowed, vigilance[A] > 0.0, default)
        if general or not self.one_hot:
            winners = self._winners_general(st, actions, t_unc, allowed, vigilance[A])
        else:
            winners = self._winners_grouped(st, actions, t_unc, allowed, vigilance[A] > 0.0)
        committed = winners < n
        q = np.where(committed, self.wr_t[0, np.minimum(winners, n - 1)], default)
        return Readout(actions, q, winners)

    def _performance_mask(self, st: StateTerms, vigilance: Sequence[float]) -> np.ndarray | None:
        if vigilance[S] <= 0.0 and vigilance[R] <= 0.0:
            return None
        n = self.n
        m_s = st.overlap / st.norm if st.norm > 0 else np.ones(n)
        m_r = self.norm_r[:n] / 2.0  # reward input (1, 1): |x AND w| / |x| = (w0 + w1) / 2
        return (m_s >= vigilance[S]) & (m_r >= vigilance[R])

    def _winners_general(
        self,
        st: StateTerms,
        actions: np.ndarray,
        t_unc: float,
        allowed: np.ndarray | None,
        rho_a: float,
    ) -> np.ndarray:
        n = self.n
        wa = self.action_weights(actions)
        t = st.choice[:, None] + self.gamma[A] * wa / (self.alpha[A] + self.norm_a[:n, None])
        if allowed is not None:
            t[~allowed] = -np.inf
        if rho_a > 0.0:
            t[wa < rho_a] = -np.inf
        t = np.vstack([t, np.full((1, len(actions)), t_unc)])
        return t.argmax(axis=0)  # first maximum: ties go to the lower index

    def _winners_grouped(
        self,
        st: StateTerms,
        actions: np.ndarray,
        t_unc: float,
        allowed: np.ndarray | None,
        in_group_only: bool,
    ) -> np.ndarray:
        n = self.n
        acts = self.acts[:n]
        t_out = st.choice if allowed is None else np.where(allowed, st.choice, -np.inf)
        t_in = t_out + self._c  # exactly the general path's S term + A term for a match
        # Best node per action group, lowest index among equal choice values.
        best, win_in = self._best, self._win
        best.fill(-np.inf)
        np.maximum.at(best, acts, t_in)
        top = np.flatnonzero(t_in == best[acts])
        win_in.fill(n)
        np.minimum.at(win_in, acts[top], top)
        v, j = best[actions], win_in[actions]
        if not in_group_only:
            # The best node overall stands for "another action": for its own action the in-group
            # best is at least as good (it is in that group), so no runner-up is needed.
            j1 = int(t_out.argmax())
            v1 = t_out[j1]
            use_in = (v > v1) | ((v == v1) & (j < j1))
            v, j = np.where(use_in, v, v1), np.where(use_in, j, j1)
        return np.where(v >= t_unc, j, n)  # committed nodes win ties with the uncommitted one

    def _readout_sparse(
        self,
        st: StateTerms,
        actions: np.ndarray,
        t_unc: float,
        allowed: np.ndarray | None,
        in_group_only: bool,
        default: float,
    ) -> SparseReadout:
        """:meth:`_winners_grouped` and the Q lookup over the nodes' action groups only.

        The groups are the distinct actions of the nodes; the last entry of ``v``/``j`` is an
        action with no node (best -inf, winner ``n``), which every other visible action shares.
        Each step is the dense path's operation on a subset of its entries, so the values are
        the same floats.
        """
        n = self.n
        acts = self.acts[:n]
        t_out = st.choice if allowed is None else np.where(allowed, st.choice, -np.inf)
        t_in = t_out + self._c
        groups, inv = np.unique(acts, return_inverse=True)
        best = np.full(len(groups), -np.inf)
        np.maximum.at(best, inv, t_in)
        top = np.flatnonzero(t_in == best[inv])
        win = np.full(len(groups), n, dtype=np.int64)
        np.minimum.at(win, inv[top], top)
        pos = np.minimum(np.searchsorted(actions, groups), len(actions) - 1)
        seen = actions[pos] == groups
        v = np.append(best[seen], -np.inf)
        j = np.append(win[seen], n)
        if not in_group_only:
            j1 = int(t_out.argmax())
            v1 = t_out[j1]
            use_in = (v > v1) | ((v == v1) & (j < j1))
            v, j = np.where(use_in, v, v1), np.where(use_in, j, j1)
        winners = np.where(v >= t_unc, j, n)
        q = np.where(winners < n, self.wr_t[0, np.minimum(winners, n - 1)], default)
        values = q.tolist()
        row = SparseRow(values.pop())
        row.values = dict(zip(groups[seen].tolist(), values))
        return SparseReadout(actions, row)

    # -- learning -------------------------------------------------------------------------------

    def learn(
        self,
        st: StateTerms,
        action: int,
        reward: np.ndarray,
        *,
        rho: Sequence[float] | None = None,
    ) -> tuple[int, LearnKind]:
        """Resonance search for (x_S, onehot(action), reward) and template learning.

        Choice uses the S and A channels; a node resonates when every channel's match reaches its
        vigilance. On a reset, match tracking raises only the state vigilance to
        min(m_S + step, 1); a node whose state matches exactly (m_S = 1) but fails another channel
        is overwritten with the input (the reference code's rule). Returns (node, what happened).
        """
        rho_s, rho_a, rho_r = self.rho if rho is None else tuple(rho)
        self.clock += 1
        n = self.n
        t_unc = st.uncommitted + self.uncommitted_action_term()
        if n:
            if self.one_hot:
                m_a = (self.acts[:n] == action).astype(float)  # |onehot AND w| / |onehot|
                t = st.choice + self._c * m_a
            else:
                m_a = self.action_weight(action)
                t = st.choice + self.gamma[A] * m_a / (self.alpha[A] + self.norm_a[:n])
            r_norm = float(reward.sum())
            wr = self.wr_t
            m_r = (
                (np.minimum(wr[0, :n], reward[0]) + np.minimum(wr[1, :n], reward[1])) / r_norm
                if r_norm > 0
                else np.ones(n)
            )
            m_s = st.overlap / st.norm if st.norm > 0 else np.ones(n)
            hit = self._search(t, t_unc, m_s, m_a, m_r, (rho_s, rho_a, rho_r))
            if hit is not None:
                j, kind = hit
                if kind == "updated":
                    # w_A's one non-zero weight learns like the full row's would: against 1 at
                    # the input's action, against 0 (so it shrinks) at any other
                    hot, w = int(self.hot_a[j]), float(self.hot_v[j])
                    x = 1.0 if hot == action else 0.0
                    self._set_node(
                        j,
                        learn_template(self.ws_t[:, j], st.x, self.beta),
                        hot,
                        (1.0 - self.beta) * w + self.beta * min(x, w),
                        learn_template(self.wr_t[:, j], reward, self.beta),
                    )
                else:
                    self._set_node(j, st.x.copy(), action, 1.0, reward.copy())
                return j, kind
        return self._commit(st.x, action, reward)

    def _search(
        self,
        t: np.ndarray,
        t_unc: float,
        m_s: np.ndarray,
        m_a: np.ndarray,
        m_r: np.ndarray,
        rho: tuple[float, float, float],
    ) -> tuple[int, LearnKind] | None:
        """Walk the committed nodes in order of choice (ties: lower index first) until one
        resonates or is overwritten; None when the uncommitted node is reached first.

        Only failures change rho_S, so the state vigilance met by a candidate is
        max(rho_S, min(M + step, 1)) with M the largest m_S of all nodes before it in that order.
        Only nodes that could stop the search at all ("stoppers") are visited one by one.
        """
        rho_s, rho_a, rho_r = rho
        ok_a = m_a >= rho_a
        may_overwrite = m_s == 1.0
        if self.overwrite == "state_action":
            may_overwrite &= ok_a
        reachable = t >= t_unc
        stoppers = np.flatnonzero(
            reachable & ((ok_a & (m_r >= rho_r) & (m_s >= rho_s)) | may_overwrite)
        )
        if len(stoppers) == 0:
            return None
        stoppers = stoppers[np.lexsort((stoppers, -t[stoppers]))]
        if len(stoppers) > _VISIT:
            return self._search_sorted(t, reachable, m_s, ok_a, m_r, may_overwrite, rho)
        index = np.arange(len(t))
        for p in stoppers:
            tp = t[p]
            before = (t > tp) | ((t == tp) & (index < p))
            top = float(np.max(m_s, where=before, initial=-np.inf))
            met = max(rho_s, min(top + self.track_step, 1.0))
            if m_s[p] >= met and ok_a[p] and m_r[p] >= rho_r:
                return int(p), "updated"
            if may_overwrite[p]:
                return int(p), "overwritten"
        return None

    def _search_sorted(
        self,
        t: np.ndarray,
        reachable: np.ndarray,
        m_s: np.ndarray,
        ok_a: np.ndarray,
        m_r: np.ndarray,
        may_overwrite: np.ndarray,
        rho: tuple[float, float, float],
    ) -> tuple[int, LearnKind] | None:
        """The same search over a full sort of the reachable nodes (many stoppers)."""
        rho_s, _, rho_r = rho
        live = np.flatnonzero(reachable)
        idx = live[np.lexsort((live, -t[live]))]
        ms = m_s[idx]
        raised = np.maximum.accumulate(np.minimum(ms + self.track_step, 1.0))
        met = np.maximum(rho_s, np.concatenate(([-np.inf], raised[:-1])))
        resonant = (ms >= met) & ok_a[idx] & (m_r[idx] >= rho_r)
        stop = resonant | may_overwrite[idx]
        if not stop.any():
            return None
        i = int(stop.argmax())
        return int(idx[i]), "updated" if resonant[i] else "overwritten"

    def _commit(self, x: np.ndarray, action: int, reward: np.ndarray) -> tuple[int, LearnKind]:
        """The uncommitted node learns the input (w = x, w_A one-hot at ``action``), or at
        capacity the least recently learned node is replaced."""
        if self.n >= self.capacity:
            j = int(self.used[: self.n].argmin())
            self._set_node(j, x.copy(), action, 1.0, reward.copy())
            return j, "replaced"
        if self.n == self.allocated:
            self._allocate(min(2 * self.allocated, self.capacity))
        j = self.n
        self._set_node(j, x.copy(), action, 1.0, reward.copy())
        self.n += 1
        return j, "created"

    # -- direct code access -----------------------------------------------------------------------

    def direct_access(
        self, st: StateTerms, actions: np.ndarray, *, default: float = 0.5
    ) -> tuple[int | None, float, int]:
        """One search with S = state, A = ones over ``actions``, R = (1, 0), all three channels.

        Returns (action read from the winner's template among ``actions``, or None when the
        uncommitted node wins; the winner's Q = w_R[0] (``default`` if uncommitted); winner).
        """
        n = self.n
        actions = np.asarray(actions, dtype=np.int64)
        g_a, g_r = self.gamma[A], self.gamma[R]
        t_unc = (
            st.uncommitted
            + g_a * len(actions) / (self.alpha[A] + self.action_dim)
            + g_r * 1.0 / (self.alpha[R] + 2.0)
        )
        if n == 0:
            return None, default, 0
        if self.one_hot:
            valid = np.zeros(self.action_dim, dtype=bool)
            valid[actions] = True
            overlap_a = valid[self.acts[:n]].astype(float)
        else:
            overlap_a = self.action_weights(actions).sum(axis=1)
        t = (
            st.choice
            + g_a * overlap_a / (self.alpha[A] + self.norm_a[:n])
            + g_r * self.wr_t[0, :n] / (self.alpha[R] + self.norm_r[:n])
        )
        j = int(t.argmax())
        if not t[j] >= t_unc:
            return None, default, n
        w = np.where(actions == self.hot_a[j], self.hot_v[j], 0.0)
        if w.max() <= 0.0:
            return None, float(self.wr_t[0, j]), j
        return int(actions[int(w.argmax())]), float(self.wr_t[0, j]), j
