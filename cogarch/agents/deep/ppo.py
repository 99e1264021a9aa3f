"""Maskable PPO (sb3-contrib) as a cogarch agent: it learns online, one world step at a time.

The sb3-contrib model is driven step by step exactly as ``MaskablePPO.learn`` drives it
(``collect_rollouts`` with one environment and masking on), but over the run's own steps: each
transition goes into its rollout buffer with the visible-pair mask (a ``MaskableRolloutBuffer``
that stores each distinct mask once, :mod:`cogarch.agents.deep.rollout`); when ``n_steps``
transitions are in, the returns and advantages are computed (GAE, bootstrapped from the value of
the current observation: the world never ends) and sb3-contrib's own ``train`` runs ``n_epochs``
over the rollout. Defaults are sb3-contrib's published ``MaskablePPO`` defaults (its signature
and documentation, 2.x, the same as SB3's PPO). The action is drawn from the masked policy with
the agent's generator (sb3 would draw it from torch's global one); all other randomness is
seeded from that generator too (see :mod:`cogarch.agents.deep.torchutil`), so a seed gives the
same run on CPU. ``why`` is ``exploit`` when the draw is the policy's most probable visible pair,
else ``explore``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams
from cogarch.agents.deep.torchutil import NetArch, SB3Agent, require_rl, seeded
from cogarch.events import EventSink, Reason, StepEvent
from cogarch.rl import REWARD_HELP, DeepPainScaleField, RewardMode
from cogarch.world import Knowledge, Observation


class PPOParams(AgentParams):
    """sb3-contrib ``MaskablePPO`` arguments (defaults: its own) and cogarch's settings."""

    learning_rate: float = Field(default=3e-4, gt=0.0, le=1.0, description="Adam step size.")
    n_steps: int = Field(default=2048, ge=2, description="Steps per rollout before an update.")
    batch_size: int = Field(default=64, ge=2, description="Minibatch size.")
    n_epochs: int = Field(default=10, ge=1, description="Passes over each rollout.")
    gamma: float = Field(default=0.99, ge=0.0, le=1.0, description="Discount.")
    gae_lambda: float = Field(default=0.95, ge=0.0, le=1.0, description="GAE lambda.")
    clip_range: float = Field(default=0.2, gt=0.0, description="Policy ratio clip.")
    normalize_advantage: bool = Field(default=True, description="Normalise advantages.")
    ent_coef: float = Field(default=0.0, ge=0.0, description="Entropy bonus coefficient.")
    vf_coef: float = Field(default=0.5, ge=0.0, description="Value loss coefficient.")
    max_grad_norm: float = Field(default=0.5, gt=0.0, description="Gradient clipping norm.")
    target_kl: float | None = Field(default=None, gt=0.0, description="Early-stop KL, or none.")
    net_arch: NetArch = Field(default=(64, 64), description="Hidden sizes, policy and value nets.")
    reward: RewardMode = Field(default="level", description=REWARD_HELP)
    pain_scale: DeepPainScaleField = "reach"
    top_q: int = Field(default=5, ge=1, le=50, description="Candidates listed in trace events.")

    #: What ``cogarch tune ppo`` searches (:mod:`cogarch.agents.search`).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.DEEP_LEARNING_RATE,
        search.GAMMA,
        search.Choice(
            "n_steps", (256, 512, 1024, 2048),
            why="Steps per rollout: SB3's default 2,048 gives 10-25 updates in a run of these "
            "chains; 256 gives eight times as many on shorter evidence. Each is a multiple of "
            "the minibatch (64).",
        ),
        search.FloatRange(
            "ent_coef", 0.0, 0.05,
            why="An entropy bonus keeps the policy trying pairs as a graded world shows new "
            "levels; SB3's default is 0, and above 0.05 the bonus outweighs rewards of a few "
            "hundredths per step.",
        ),
        search.FloatRange(
            "clip_range", 0.1, 0.3,
            why="The policy-ratio clip around SB3's default 0.2, the range PPO's authors tried.",
        ),
    )


class PPOAgent(SB3Agent):
    name = "ppo"

    def __init__(self, params: PPOParams | None = None) -> None:
        self.params = params or PPOParams()
        require_rl(self.name, ("torch", "stable_baselines3", "sb3_contrib"))

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        from sb3_contrib import MaskablePPO

        from cogarch.agents.deep.rollout import MaskTableRolloutBuffer

        self._setup(knowledge, rng, emit, pain_scale=self.params.pain_scale)
        p = self.params
        model = self._model(
            MaskablePPO,
            net_arch=p.net_arch,
            learning_rate=p.learning_rate,
            n_steps=p.n_steps,
            batch_size=p.batch_size,
            n_epochs=p.n_epochs,
            gamma=p.gamma,
            gae_lambda=p.gae_lambda,
            clip_range=p.clip_range,
            normalize_advantage=p.normalize_advantage,
            ent_coef=p.ent_coef,
            vf_coef=p.vf_coef,
            max_grad_norm=p.max_grad_norm,
            target_kl=p.target_kl,
            rollout_buffer_class=MaskTableRolloutBuffer,
        )
        model.policy.set_training_mode(False)
        self.model = model
        self._episode_start = True
        self._pending: tuple[np.ndarray, Any, Any, float, float] | None = None
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    def act(self, observation: Observation) -> int:
        torch, policy = self._torch, self.model.policy
        x = self.layout.encode(observation)
        mask = observation.visible.mask
        with torch.no_grad():  # ActorCriticPolicy.forward, without torch's sampling
            latent_pi, latent_vf = policy.mlp_extractor(
                policy.extract_features(torch.as_tensor(x[None]))
            )
            logits = policy.action_net(latent_pi)[0].numpy().astype(np.float64)
            value = policy.value_net(latent_vf)
        logits[~mask] = -np.inf  # MaskableCategorical: masked pairs get probability 0
        logp = logits - (logits.max() + np.log(np.exp(logits - logits.max()).sum()))
        probs = np.exp(logp)
        cdf = np.cumsum(probs)
        a = int(np.searchsorted(cdf, self._rng.random() * cdf[-1], side="right"))
        a = min(a, len(probs) - 1)
        self._reason = "exploit" if probs[a] >= probs.max() else "explore"
        if self._emit is not None:
            actions = np.asarray(observation.visible.actions)
            top = actions[np.argsort(-probs[actions], kind="stable")[: self.params.top_q]]
            self._shown = tuple((self._k.label(int(b)), float(probs[b])) for b in top)
        log_prob = torch.tensor([logp[a]], dtype=torch.float32)
        self._pending = (x, value, log_prob, float(value[0, 0]), float(probs[a]))
        return a

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        p, m = self.params, self.model
        if self._pending is None:  # learn without act: evaluate the policy on ``before``
            self.act(before)
        assert self._pending is not None
        x, value, log_prob, v, prob = self._pending
        self._pending = None
        r = self._reward(before, after, p.reward)
        buf = m.rollout_buffer
        buf.add(
            x[None],
            np.array([[action]]),
            np.array([r]),
            np.array([self._episode_start]),
            value,
            log_prob,
            action_masks=before.visible.mask[None].copy(),
        )
        self._episode_start = False
        m.num_timesteps += 1
        if buf.full:
            torch = self._torch
            with torch.no_grad():
                last = m.policy.predict_values(torch.as_tensor(self.layout.encode(after)[None]))
            buf.compute_returns_and_advantage(last_values=last, dones=np.array([False]))
            m._update_current_progress_remaining(m.num_timesteps, self.total_steps)
            with seeded(self._rng):
                m.train()
            m.policy.set_training_mode(False)
            buf.reset()
        if self._emit is not None:
            extra: dict[str, Any] = {
                "value": v,
                "probability": prob,
                "reward": r,
                "updates": m._n_updates,
            }
            self._emit(
                StepEvent(  # the runner fills step, agent, action and outcome
                    reason=self._reason,
                    q_values=self._shown,
                    extra=extra,
                )
            )
