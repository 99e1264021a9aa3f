"""artlib 0.1.12's ``TD_FALCON`` wrapped as a cogarch agent: the speed peer of our ``falcon``.

artlib is *not* a dependency of cogarch (it pulls scipy, scikit-learn, matplotlib and numba); it
is the optional extra ``bench`` and is imported only here, by the benchmark tools.
:func:`load_artlib` raises :class:`ArtlibMissing` with the install command when it is absent.

How artlib is driven (the reference TD-FALCON settings as far as artlib allows; by default
taken from our ``falcon``'s parameters with :meth:`PeerSettings.like`; docs/performance.md):

- three ``FuzzyART`` modules (state, action, reward) with learning vigilances rho_S = 0.2,
  rho_R = 0.5, choice alpha 0.1 and fast learning beta = 1, and rho_A = 1.0 (see
  :class:`PeerSettings` for why not 0.2); ``set_data_bounds`` on every module before the first
  fit (inputs already lie in [0, 1]);
- equal channel contributions (artlib requires gamma to sum to 1, so 1/3 each: the same choice
  order as the reference's 1, 1, 1);
- state = each resource's availability (0 where not visible) and each primitive pain, action =
  one-hot over every (sensor, motor) pair, reward = 1 - P_p; every channel complement-coded (the
  action too, which artlib's FuzzyART requires and the reference does not do);
- SARSA, the only rule artlib has, with ``td_alpha`` 0.5 and ``td_lambda`` (artlib's discount)
  0.5; match tracking ``MT+`` with the reference's step 0.001;
- the caller's epsilon-greedy (artlib has no exploration): epsilon 0.5, minus 0.0005 per step,
  floor 0.005; when exploiting, one artlib prediction per valid action (``get_rewards`` on one
  row per candidate), ties broken at random. Before the first fit every Q is 0 (artlib's own
  convention in ``calculate_SARSA``), so the first choice is a random tie-break.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

from cogarch.events import EventSink
from cogarch.world import Knowledge, Observation

#: The artlib release the benchmark was written against (pyproject extra ``bench``).
ARTLIB_VERSION = "0.1.12"
INSTALL_HINT = f"pip install 'cogarch[bench]'  (or: pip install artlib=={ARTLIB_VERSION})"


class ArtlibMissing(RuntimeError):
    """artlib cannot be imported; the message says how to install it."""


class PeerOverBudget(RuntimeError):
    """The peer ran past its deadline; ``steps`` says how many steps it finished."""

    def __init__(self, steps: int) -> None:
        super().__init__(f"artlib peer stopped at its time budget after {steps} steps")
        self.steps = steps


def load_artlib() -> ModuleType:
    """Import artlib or raise :class:`ArtlibMissing` naming the cause and the fix."""
    try:
        import artlib
    except Exception as exc:  # ImportError, or a broken install of one of its dependencies
        raise ArtlibMissing(
            f"artlib is not importable ({type(exc).__name__}: {exc}); install it with "
            f"{INSTALL_HINT}"
        ) from exc
    return artlib


def artlib_version() -> str | None:
    """The installed artlib version, or None."""
    try:
        from importlib.metadata import version

        return version("artlib")
    except Exception:
        return None


@dataclass(frozen=True)
class PeerSettings:
    """The TD-FALCON settings artlib can express; defaults are the reference's.

    ``rho[1]`` (action vigilance) is 1.0, not the reference's 0.2: artlib complement-codes the
    one-hot action, so two different actions match at 1 - 2/n (0.94 for 36 pairs) and any
    vigilance below that lets one node code several actions. 1.0 is the value at which a node
    codes exactly one action, which is what the reference's 0.2 does on a plain one-hot; the
    literal 0.2 collapses artlib to a handful of nodes (docs/performance.md).
    """

    rho: tuple[float, float, float] = (0.2, 1.0, 0.5)  # learning vigilance (S, A, R)
    choice_alpha: tuple[float, float, float] = (0.1, 0.1, 0.1)
    beta: float = 1.0
    td_alpha: float = 0.5
    discount: float = 0.5  # artlib's td_lambda; the reference's value for a reward every step
    match_tracking_step: float = 0.001
    epsilon: float = 0.5
    epsilon_decay: float = 0.0005  # per step
    epsilon_min: float = 0.005

    @classmethod
    def like(cls, params: Any) -> PeerSettings:
        """The peer set up as our falcon's parameters say (attributes of ``FalconParams``)."""
        d = cls()
        vig = tuple(getattr(params, "vigilance", (d.rho[0], 0.2, d.rho[2])))
        # Our default schedule follows the run's length, which the peer is not told (it runs a
        # few hundred steps for speed); it keeps its per-step decay unless one is set.
        decay = getattr(params, "epsilon_decay", None)
        alpha = tuple(getattr(params, "choice_alpha", d.choice_alpha))
        return cls(
            rho=(float(vig[0]), d.rho[1], float(vig[2])),
            choice_alpha=(float(alpha[0]), float(alpha[1]), float(alpha[2])),
            beta=float(getattr(params, "beta", d.beta)),
            td_alpha=float(getattr(params, "td_alpha", d.td_alpha)),
            discount=float(getattr(params, "discount", d.discount)),
            match_tracking_step=float(getattr(params, "track_step", d.match_tracking_step)),
            epsilon=float(getattr(params, "epsilon", d.epsilon)),
            epsilon_decay=d.epsilon_decay if decay is None else float(decay),
            epsilon_min=float(getattr(params, "epsilon_min", d.epsilon_min)),
        )


class ArtlibTDFalcon:
    """artlib's TD_FALCON behind the cogarch Agent protocol (SARSA: picks a' while learning)."""

    name = "artlib_td_falcon"

    def __init__(self, settings: PeerSettings | None = None, *, budget_s: float | None = None):
        self.settings = settings or PeerSettings()
        self._budget_s = budget_s
        self._artlib = load_artlib()

    # -- protocol ---------------------------------------------------------------------------

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        s, art = self.settings, self._artlib
        self._rng = rng
        n_state = len(knowledge.resources) + len(knowledge.pains)
        n_actions = knowledge.n_actions
        modules = []
        for rho, alpha, dims in zip(s.rho, s.choice_alpha, (n_state, n_actions, 1), strict=True):
            module = art.FuzzyART(rho=float(rho), alpha=float(alpha), beta=float(s.beta))
            module.set_data_bounds(np.zeros(dims), np.ones(dims))
            modules.append(module)
        self.td = art.TD_FALCON(
            *modules,
            gamma_values=np.array([1 / 3, 1 / 3, 1 / 3]),
            channel_dims=[2 * n_state, 2 * n_actions, 2],
            td_alpha=s.td_alpha,
            td_lambda=s.discount,
        )
        eye = np.eye(n_actions)
        self._action_cc = np.hstack([eye, 1.0 - eye])  # row a = complement-coded one-hot(a)
        self._epsilon = s.epsilon
        self._pending: tuple[Observation, int] | None = None
        self.steps = 0
        self._deadline = None if self._budget_s is None else time.perf_counter() + self._budget_s

    def act(self, observation: Observation) -> int:
        if self._pending is not None and self._pending[0] is observation:
            return self._pending[1]
        return self._choose(observation)

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        reward = min(1.0, max(0.0, 1.0 - after.pain))
        next_action = self._choose(after)
        states = np.vstack([self._state(before), self._state(after)])
        actions = self._action_cc[[action, next_action]]
        # Only the first row's reward enters SARSA; the second row is s', a'.
        rewards = np.array([[reward, 1.0 - reward], [0.5, 0.5]])
        s_fit, a_fit, r_fit = self.td.calculate_SARSA(states, actions, rewards)
        data = self.td.fusion_art.join_channel_data([s_fit, a_fit, r_fit])
        self.td.fusion_art.partial_fit(data, epsilon=self.settings.match_tracking_step)
        self._pending = (after, next_action)
        s = self.settings
        self._epsilon = max(s.epsilon_min, self._epsilon - s.epsilon_decay)
        self.steps += 1
        if self._deadline is not None and time.perf_counter() > self._deadline:
            raise PeerOverBudget(self.steps)

    # -- internals --------------------------------------------------------------------------

    @property
    def n_categories(self) -> int:
        """Committed F2 nodes (artlib has no uncommitted node)."""
        return int(self.td.fusion_art.n_clusters)

    @property
    def actions_per_node(self) -> int:
        """Most actions any node codes (1 means the action channel discriminates fully)."""
        if not self._fitted() or not self.td.fusion_art.modules[1].W:
            return 0
        w = np.asarray(self.td.fusion_art.modules[1].W)
        # The complement half of a node is below 1 exactly at the actions its box spans.
        return int((w[:, w.shape[1] // 2 :] < 1.0).sum(axis=1).max())

    def _fitted(self) -> bool:
        return hasattr(self.td.fusion_art.modules[0], "W")

    def _state(self, obs: Observation) -> np.ndarray:
        x = np.clip(np.array(obs.availability + obs.pains, dtype=float), 0.0, 1.0)
        return np.concatenate([x, 1.0 - x])

    def _choose(self, obs: Observation) -> int:
        actions = obs.visible.actions
        if self._rng.random() < self._epsilon or not self._fitted():
            return actions[int(self._rng.integers(len(actions)))]
        q = self.q_values(obs)
        best = np.flatnonzero(q == q.max())
        return actions[int(best[self._rng.integers(len(best))])]

    def q_values(self, obs: Observation) -> np.ndarray:
        """artlib's Q(s, a) for every visible action (one prediction per candidate)."""
        actions = list(obs.visible.actions)
        states = np.repeat(self._state(obs)[None, :], len(actions), axis=0)
        return np.asarray(self.td.get_rewards(states, self._action_cc[actions]), float).ravel()


def describe(s: PeerSettings | None = None) -> dict[str, Any]:
    """The peer's settings, for the benchmark's JSON."""
    s = s or PeerSettings()
    return {
        "artlib_version": artlib_version(),
        "modules": "FuzzyART x3 (state, action, reward), every channel complement-coded",
        "rho": list(s.rho),
        "choice_alpha": list(s.choice_alpha),
        "beta": s.beta,
        "gamma_values": [1 / 3, 1 / 3, 1 / 3],
        "rule": "SARSA (artlib has no Q-learning)",
        "td_alpha": s.td_alpha,
        "td_lambda_discount": s.discount,
        "match_tracking": f"MT+ epsilon {s.match_tracking_step}",
        "exploration": (
            f"epsilon-greedy by the caller: {s.epsilon} minus {s.epsilon_decay} per step, "
            f"floor {s.epsilon_min}"
        ),
        "reward": "1 - P_p after the step",
    }
