"""DQN (Stable-Baselines3) as a cogarch agent: it learns online, one world step at a time.

The SB3 model is driven step by step exactly as ``DQN.learn`` drives it (``collect_rollouts``
with one environment), but over the run's own steps: each transition goes into SB3's replay
buffer, ``_on_step`` updates the exploration rate and the target network, and every
``train_freq`` steps past ``learning_starts`` SB3's own ``train`` does ``gradient_steps``
updates. Defaults are SB3's published DQN defaults (the ``DQN`` signature and its documentation,
stable-baselines3 2.x: the Nature-DQN values with SB3's optimizer and learning rate); the
exploration schedule's horizon is the run's length, as ``learn(total_timesteps=steps)`` sets it.

One change for this world, named: actions are masked to the visible pairs (exploring draws
uniformly among them, exploiting takes the best visible Q), because an agent may only pick
visible pairs; SB3's DQN has no masks of its own, so its training target is left as SB3 computes
it (max over every action). Randomness comes only from the agent's generator (see
:mod:`cogarch.agents.deep.torchutil`), so a seed gives the same run on CPU.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams
from cogarch.agents.deep import factored, rowtrain
from cogarch.agents.deep.torchutil import NetArch, SB3Agent, require_rl, seeded
from cogarch.agents.tabular import StageActions
from cogarch.events import EventSink, Reason, StepEvent
from cogarch.rl import REWARD_HELP, DeepPainScaleField, RewardMode
from cogarch.world import Knowledge, Observation


class DQNParams(AgentParams):
    """SB3 ``DQN`` arguments (defaults: SB3's) and cogarch's reward and trace settings."""

    learning_rate: float = Field(default=1e-4, gt=0.0, le=1.0, description="Adam step size.")
    buffer_size: int = Field(default=1_000_000, ge=1, description="Replay buffer capacity.")
    learning_starts: int = Field(
        default=100, ge=0, description="Steps of uniform exploration before learning."
    )
    batch_size: int = Field(default=32, ge=1, description="Minibatch per gradient step.")
    tau: float = Field(default=1.0, gt=0.0, le=1.0, description="Target update coefficient.")
    gamma: float = Field(default=0.99, ge=0.0, le=1.0, description="Discount.")
    train_freq: int = Field(default=4, ge=1, description="Steps between training calls.")
    gradient_steps: int = Field(default=1, ge=1, description="Gradient steps per training call.")
    target_update_interval: int = Field(
        default=10_000, ge=1, description="Steps between target-network updates."
    )
    exploration_fraction: float = Field(
        default=0.1, ge=0.0, le=1.0, description="Share of the run over which epsilon falls."
    )
    exploration_initial_eps: float = Field(
        default=1.0, ge=0.0, le=1.0, description="First epsilon."
    )
    exploration_final_eps: float = Field(default=0.05, ge=0.0, le=1.0, description="Last epsilon.")
    max_grad_norm: float = Field(default=10.0, gt=0.0, description="Gradient clipping norm.")
    net_arch: NetArch = Field(default=(64, 64), description="Hidden layer sizes of the Q network.")
    head: Literal["pairs", "factored"] = Field(
        default="pairs",
        description=(
            "Output layer: 'pairs', one Q value per (sensor, motor) pair (SB3's network); "
            "'factored', Q(s, sensor@motor) = u_sensor(s) + v_motor(s), sensors + motors "
            "outputs instead of sensors x motors (a different learner, for very wide worlds)."
        ),
    )
    reward: RewardMode = Field(default="level", description=REWARD_HELP)
    pain_scale: DeepPainScaleField = "reach"
    top_q: int = Field(default=5, ge=1, le=50, description="Candidates listed in trace events.")

    #: What ``cogarch tune dqn`` searches (:mod:`cogarch.agents.search`).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.DEEP_LEARNING_RATE,
        search.GAMMA,
        search.FloatRange(
            "exploration_fraction", 0.05, 0.8,
            why="SB3's default 0.1 ends exploring at step 2,000 of a 20,000-step run, when a "
            "graded 6-level world has just shown its last level (at 18 levels: step 5,000 of "
            "50,000, before 8,000); past 0.8 epsilon is still high in the scored tail.",
        ),
        search.IntRange(
            "target_update_interval", 500, 20_000, log=True,
            why="SB3's Atari default 10,000 refreshes the target 2-5 times in a run of these "
            "chains; 500 refreshes it every 125 training calls, 20,000 once or twice a run.",
        ),
    )


class DQNAgent(SB3Agent):
    name = "dqn"

    def __init__(self, params: DQNParams | None = None) -> None:
        self.params = params or DQNParams()
        require_rl(self.name, ("torch", "stable_baselines3"))

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        from stable_baselines3 import DQN

        self._setup(knowledge, rng, emit, pain_scale=self.params.pain_scale)
        p = self.params
        head: dict[str, Any] = {}
        if p.head == "factored":
            head = {"policy": factored.factored_policy(),
                    "policy_kwargs": {"n_motors": len(knowledge.motors)}}
        model = self._model(
            DQN,
            net_arch=p.net_arch,
            **head,
            learning_rate=p.learning_rate,
            # A buffer longer than the run never wraps, so this changes nothing but memory.
            buffer_size=min(p.buffer_size, self.total_steps),
            learning_starts=p.learning_starts,
            batch_size=p.batch_size,
            tau=p.tau,
            gamma=p.gamma,
            train_freq=p.train_freq,
            gradient_steps=p.gradient_steps,
            target_update_interval=p.target_update_interval,
            exploration_fraction=p.exploration_fraction,
            exploration_initial_eps=p.exploration_initial_eps,
            exploration_final_eps=p.exploration_final_eps,
            max_grad_norm=p.max_grad_norm,
        )
        model.exploration_rate = p.exploration_initial_eps
        self.model = model
        # SB3's train, computed on the output rows it touches (the same numbers, bit for bit)
        # where the output layer is wide; SB3's own below that.
        wide = self._k.n_actions >= rowtrain.ROWS_FROM and rowtrain.applies(model)
        if p.head == "factored":
            self._train = factored.FactoredTrain(model).train
        else:
            self._train = rowtrain.RowTrain(model).train if wide else model.train
        self._x: np.ndarray | None = None
        self._valid = StageActions()  # the visible ids as an array, once per stage
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    @property
    def epsilon(self) -> float:
        """The exploration rate of the next decision (uniform before ``learning_starts``)."""
        m = self.model
        return 1.0 if m.num_timesteps < self.params.learning_starts else float(m.exploration_rate)

    def _q(self, x: np.ndarray) -> np.ndarray:
        with self._torch.no_grad():
            return self.model.q_net(self._torch.as_tensor(x[None]))[0].numpy()

    def _visible_q(self, x: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Q of the visible actions (sorted ids); every action when the stage shows them all."""
        q = self._q(x)
        return q if len(actions) == len(q) else q[actions]

    def act(self, observation: Observation) -> int:
        x = self._x = self.layout.encode(observation)
        actions = self._valid(observation.visible)[0]
        q = None
        if self._emit is not None:
            q = self._visible_q(x, actions)
            top = np.argsort(-q, kind="stable")[: self.params.top_q]
            self._shown = tuple((self._k.label(int(actions[i])), float(q[i])) for i in top)
        # One draw decides explore/exploit, as the shared masked epsilon-greedy does.
        if self._rng.random() < self.epsilon:
            self._reason = "explore"
            return int(actions[int(self._rng.integers(len(actions)))])
        if q is None:
            q = self._visible_q(x, actions)
        self._reason = "exploit"
        ties = np.flatnonzero(q == q.max())
        i = ties[0] if len(ties) == 1 else ties[int(self._rng.integers(len(ties)))]
        return int(actions[i])

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        p, m = self.params, self.model
        x = self._x if self._x is not None else self.layout.encode(before)
        x_next = self.layout.encode(after)
        r = self._reward(before, after, p.reward)
        epsilon = self.epsilon
        td = self._td_error(x, action, r, x_next) if self._emit is not None else None
        m.replay_buffer.add(
            x[None], x_next[None], np.array([action]), np.array([r]), np.array([False]), [{}]
        )
        m.num_timesteps += 1
        m._update_current_progress_remaining(m.num_timesteps, self.total_steps)
        m._on_step()
        if m.num_timesteps > p.learning_starts and m.num_timesteps % p.train_freq == 0:
            with seeded(self._rng):
                self._train(gradient_steps=p.gradient_steps, batch_size=p.batch_size)
        self._x = None
        if self._emit is not None:
            extra: dict[str, Any] = {"epsilon": epsilon, "reward": r, "updates": m._n_updates}
            self._emit(
                StepEvent(  # the runner fills step, agent, action and outcome
                    reason=self._reason,
                    q_values=self._shown,
                    td_error=td,
                    extra=extra,
                )
            )

    def _td_error(self, x: np.ndarray, action: int, r: float, x_next: np.ndarray) -> float:
        """r + gamma max_a' Q_target(s', a') - Q(s, a): the error SB3's next update would see."""
        torch = self._torch
        with torch.no_grad():
            q = float(self.model.q_net(torch.as_tensor(x[None]))[0, action])
            nxt = float(self.model.q_net_target(torch.as_tensor(x_next[None]))[0].max())
        return r + self.params.gamma * nxt - q
