"""What both deep agents need around torch: the extra check and seeded, global-state-free calls.

Stable-Baselines3 draws from global generators: torch's for network initialisation and action
sampling, numpy's legacy ``np.random`` for replay and minibatch sampling. :func:`seeded` runs a
block with both seeded from the agent's own generator and restores them afterwards, so a run
depends only on its seed and leaves the process's generators as it found them. Torch runs on one
thread: the networks are small, and the result then does not depend on the machine's core count;
and without torch's per-call argument checks on distributions (they change no number).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field

from cogarch.errors import UsageError
from cogarch.events import EventSink
from cogarch.rl import (
    DeepPainScale,
    ObservationLayout,
    RewardMode,
    deep_reading,
    scaled_reward,
)
from cogarch.world import Knowledge, Observation

#: Hidden layer sizes of a deep agent's networks: 1 to 8 layers of 1 to 4,096 units (YAML lists
#: accepted).
NetArch = Annotated[
    tuple[Annotated[int, Field(ge=1, le=4096)], ...],
    Field(min_length=1, max_length=8),
    BeforeValidator(lambda v: tuple(v) if isinstance(v, list) else v),
]

_RL_MODULES = {
    "torch": "torch",
    "stable_baselines3": "stable-baselines3",
    "sb3_contrib": "sb3-contrib",
}


def require_rl(agent: str, modules: tuple[str, ...]) -> None:
    """Raise UsageError (exit 2) naming the extra when a module the agent needs is missing."""
    missing = [_RL_MODULES[m] for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise UsageError(
            f"--agent {agent} needs {', '.join(missing)}: pip install 'cogarch[rl]'"
        )


@contextmanager
def seeded(rng: np.random.Generator) -> Iterator[None]:
    """Run the block with the global torch and numpy generators seeded from ``rng``; restore."""
    import torch

    seed = int(rng.integers(2**63 - 1))
    state = np.random.get_state()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        np.random.seed(seed % 2**32)
        try:
            yield
        finally:
            np.random.set_state(state)


def configure_torch() -> None:
    """One thread (small networks; results independent of the core count), no argument checks.

    torch's distributions re-check their arguments on every construction, which is most of a
    small policy's cost; turning the checks off changes no number.
    """
    import torch

    if torch.get_num_threads() != 1:
        torch.set_num_threads(1)
    torch.distributions.Distribution.set_default_validate_args(False)


def envless_model(
    model_cls: Any,
    *,
    layout: ObservationLayout,
    n_actions: int,
    total_steps: int,
    rng: np.random.Generator,
    net_arch: tuple[int, ...],
    policy: Any = "MlpPolicy",
    policy_kwargs: dict[str, Any] | None = None,
    **kwargs: Any,
) -> Any:
    """An SB3 model with no environment: spaces from ``layout``, seeded networks, no logging.

    Built as SB3's ``load`` builds one (``_init_setup_model=False``, then the spaces, then
    ``_setup_model``), on the CPU, inside :func:`seeded` so its initial weights come from
    ``rng``, after :func:`configure_torch`; ``kwargs`` are the algorithm's own hyperparameters.
    """
    from gymnasium import spaces
    from stable_baselines3.common.logger import Logger

    configure_torch()
    low, high = layout.bounds()
    with seeded(rng):
        model = model_cls(
            policy,
            env=None,  # spaces set below, as SB3's load does
            **kwargs,
            policy_kwargs={"net_arch": list(net_arch), **(policy_kwargs or {})},
            device="cpu",
            _init_setup_model=False,
        )
        model.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        model.action_space = spaces.Discrete(n_actions)
        model.n_envs = 1
        model._setup_model()
    model.set_logger(Logger(folder=None, output_formats=[]))
    model._total_timesteps = total_steps
    return model


class SB3Agent:
    """What both deep agents set up at reset: torch, the observation layout, the run's length,
    and their SB3 model (:func:`envless_model`) seeded from the agent's generator.

    Both read each pain over its divisor under their ``pain_scale`` (``reach``: what a run
    reaches; ``raw``: 1, their inputs before issue 28; :func:`cogarch.rl.pain_divisors`), in the
    observation and in the reward (P_p over the divisors' mean, :func:`cogarch.rl.scaled_reward`:
    the reward is not bounded, so it is scaled, not bounded; a mean of ones is 1 exactly, so a
    world whose divisors are all 1, as the shipped ones are, keeps 1 - P_p bit for bit).

    The agents learn online, one world step at a time, feeding SB3's buffers and calling its
    ``train`` themselves; only the model is built without an environment.
    """

    #: Refuse ``--checkpoint``: the network draws from torch's global generators, which are not
    #: part of the agent's state, so a continued run would not be identical.
    checkpoints = False
    checkpoint_refusal = (
        "its network draws from torch's global generators, which a checkpoint does not hold, "
        "so a continued run would differ from an uninterrupted one"
    )

    _torch: Any
    _k: Knowledge
    _rng: np.random.Generator
    _emit: EventSink | None
    layout: ObservationLayout
    total_steps: int
    _bound: float

    def _setup(
        self,
        knowledge: Knowledge,
        rng: np.random.Generator,
        emit: EventSink | None,
        *,
        pain_scale: DeepPainScale,
    ) -> None:
        import torch

        self._torch = torch
        self._k, self._rng, self._emit = knowledge, rng, emit
        self.layout, self._bound = deep_reading(knowledge, pain_scale)
        self.total_steps = max(1, knowledge.steps)

    def _reward(self, before: Observation, after: Observation, mode: RewardMode) -> float:
        """The shared reward with P_p over the divisors' mean (1 in the shipped worlds)."""
        return scaled_reward(before, after, mode, bound=self._bound)

    def _model(self, model_cls: Any, *, net_arch: tuple[int, ...], **kwargs: Any) -> Any:
        return envless_model(
            model_cls,
            layout=self.layout,
            n_actions=self._k.n_actions,
            total_steps=self.total_steps,
            rng=self._rng,
            net_arch=net_arch,
            **kwargs,
        )
