"""A Gymnasium environment over any cogarch scenario and mode: one life, cut by truncation only.

- Actions: ``Discrete(|S| x |M|)``, the world's action ids (``sensor * |M| + motor``);
  :meth:`CogarchEnv.action_masks` gives the visible pairs (the sb3-contrib convention). An
  invisible pair may be stepped: as in the world, it does nothing. A value that is not an action
  id (a bool, a float, a string, a number out of range) is a ValueError: the check the plug-in
  guard makes (:func:`cogarch.world.actions.action_problem`).
- Observation: the flat float32 vector of :class:`cogarch.rl.ObservationLayout` (availabilities,
  primitive pains, visible sensors, visible motors), the one the ``dqn`` and ``ppo`` agents see:
  each pain over its divisor under ``pain_scale`` (:func:`cogarch.rl.pain_divisors`; ``reach``,
  their default, divides by ``min(max, 5 x threshold)``, a pain a run reaches; ``raw`` reads the
  pain as it is). In the shipped worlds (cap 1, threshold 0.2) every divisor is 1.
- Reward: :func:`cogarch.rl.scaled_reward`, the signal DQN and PPO learn from (``level``:
  r = 1 - P_p / b after the step, unclipped, b the mean of the divisors: 1 in the shipped
  worlds and always under ``raw``, where the undiscounted return over any span of steps is its
  length minus the summed pain cogarch scores; ``clipped`` and ``change`` as in
  :mod:`cogarch.rl.rewards`).
- ``info`` (after ``reset`` and every ``step``): ``step`` (the world's step count), ``pain``
  (P_p, the sum of the primitive pains after the step: what cogarch scores), ``stage`` (the
  graded stage, 0 in normal mode) and ``action_mask`` (a copy of :meth:`CogarchEnv.action_masks`).
- Episodes: ``terminated`` is always False (the world never ends); ``truncated`` is True every
  ``episode_steps`` steps since the last reset (default: the scenario's ``steps``). ``reset()``
  without a seed continues the same life (so vector-env autoreset keeps one life);
  ``reset(seed=S)`` starts a new life seeded exactly as ``cogarch run --seed S`` seeds the world.
  The first reset without a seed uses the scenario's seed, as ``cogarch run`` does without
  ``--seed``.
- Scenario: a :class:`~cogarch.scenario.model.Scenario`, a built-in name (``paper-N``) or a
  scenario file's path. The env runs no agent, so a file's ``agents`` blocks are not checked
  unless the caller passes ``agent_models`` (e.g. ``cogarch.agents.parameter_models``, as
  ``cogarch run`` checks them); the env imports no agent.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from cogarch.rl import (
    DeepPainScale,
    RewardMode,
    deep_reading,
    scaled_reward,
)
from cogarch.scenario.builtin import MAX_CHAIN_LEVELS, builtin_levels, resolve_scenario
from cogarch.scenario.checks import AgentModels
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import Observation, open_world
from cogarch.world.actions import action_problem
from cogarch.world.seeding import world_and_agent_rngs


class CogarchEnv(gym.Env[np.ndarray, np.int64]):
    """One cogarch world as a ``gymnasium.Env`` (see the module docstring for the contract)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: Scenario | str = "paper-6",
        *,
        mode: Mode | None = None,
        episode_steps: int | None = None,
        reward: RewardMode = "level",
        pain_scale: DeepPainScale = "reach",
        agent_models: AgentModels | None = None,
    ) -> None:
        self.scenario = (
            resolve_scenario(scenario, agent_models=agent_models)
            if isinstance(scenario, str)
            else scenario
        )
        self.world = open_world(self.scenario, mode=mode)
        self.mode: Mode = self.world.mode
        self.knowledge = self.world.knowledge()
        if pain_scale not in ("reach", "raw"):
            raise ValueError(f"pain_scale must be 'reach' or 'raw', got {pain_scale!r}")
        self.pain_scale: DeepPainScale = pain_scale
        self.layout, self._bound = deep_reading(self.knowledge, pain_scale)
        if episode_steps is not None and episode_steps < 1:
            raise ValueError(f"episode_steps must be at least 1, got {episode_steps}")
        self.episode_steps = self.scenario.steps if episode_steps is None else episode_steps
        self.reward_mode: RewardMode = reward
        pain_max = [self.scenario.pains[p].max for p in self.knowledge.pains]
        low, high = self.layout.bounds(pain_max)
        self.observation_space = gym.spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = gym.spaces.Discrete(self.knowledge.n_actions)
        self._obs: Observation | None = None
        self._since_reset = 0

    @property
    def observation(self) -> Observation:
        """The world's current observation (the cogarch object, not the vector)."""
        if self._obs is None:
            raise gym.error.ResetNeeded("call reset() before reading the observation")
        return self._obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new life when seeded (or on the first reset); otherwise the same life goes on."""
        super().reset(seed=seed)
        if seed is not None or self._obs is None:
            world_rng, _ = world_and_agent_rngs(self.scenario.seed if seed is None else seed)
            self._obs = self.world.reset(rng=world_rng)
        self._since_reset = 0
        return self.layout.encode(self._obs), self._info(self._obs)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One (sensor, motor) pair; truncated every ``episode_steps`` steps, never terminated."""
        before = self.observation
        if isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu":
            action = action[()]  # a 0-d integer array, as Discrete.sample() callers may pass
        problem = action_problem(action, self.knowledge.n_actions)
        if problem is not None:
            value, why = problem
            raise ValueError(f"action {value}: {why}")
        after = self.world.step(int(action))
        self._obs = after
        self._since_reset += 1
        r = scaled_reward(before, after, self.reward_mode, bound=self._bound)
        truncated = self._since_reset % self.episode_steps == 0
        return self.layout.encode(after), r, False, truncated, self._info(after)

    def action_masks(self) -> np.ndarray:
        """True for each visible (sensor, motor) pair (the sb3-contrib ``MaskablePPO`` hook)."""
        return self.observation.visible.mask.copy()

    def _info(self, obs: Observation) -> dict[str, Any]:
        return {
            "step": obs.step,
            "pain": obs.pain,
            "stage": obs.visible.stage,
            "action_mask": obs.visible.mask.copy(),
        }


def paper_env(levels: int = 6, mode: Mode | None = None, **kwargs: Any) -> CogarchEnv:
    """The built-in chain of ``levels`` levels (``paper-N``, 1 to 200) as an env.

    The entry point of ``gymnasium.make("cogarch/paper-v0", levels=N, mode=M)``; ``mode`` None
    is the chain's own mode, as ``cogarch run paper-N`` without ``--mode``; other keywords go to
    :class:`CogarchEnv`.
    """
    if isinstance(levels, bool) or not isinstance(levels, int) or builtin_levels(
        f"paper-{levels}"
    ) is None:
        raise ValueError(f"levels must be an int from 1 to {MAX_CHAIN_LEVELS}, got {levels!r}")
    return CogarchEnv(f"paper-{levels}", mode=mode, **kwargs)
