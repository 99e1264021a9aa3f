"""Gymnasium environments over cogarch worlds (extra ``gym``), and the built-in chains' ids.

Importing this module registers ``cogarch/paper-N-MODE-v0`` for every built-in chain
(N = 6, 10, 14, 18) and mode (``normal``, ``graded``), so ``gymnasium.make`` finds them::

    import gymnasium as gym
    import cogarch.gym  # noqa: F401  (registers the ids)

    env = gym.make("cogarch/paper-6-graded-v0")

or without the import, ``gym.make("cogarch.gym:cogarch/paper-6-graded-v0")``.
"""

from __future__ import annotations

from typing import Any

from cogarch.scenario.builtin import BUILTIN
from cogarch.scenario.model import MODES
_NEEDS = "cogarch.gym needs gymnasium: pip install 'cogarch[gym]'"


def env_id(scenario: str, mode: str) -> str:
    """The registered id of a built-in scenario in a mode, e.g. ``cogarch/paper-6-graded-v0``."""
    return f"cogarch/{scenario}-{mode}-v0"


#: Every registered id.
ENV_IDS: tuple[str, ...] = tuple(env_id(name, mode) for name in BUILTIN for mode in MODES)

def _gymnasium() -> Any:
    """The gymnasium module, or None without the extra (the observation module, numpy only,
    still imports, for agents.deep)."""
    try:
        import gymnasium
    except ImportError:
        return None
    return gymnasium


gymnasium = _gymnasium()

if gymnasium is not None:
    from cogarch.gym.env import CogarchEnv

    for _name in BUILTIN:
        for _mode in MODES:
            if env_id(_name, _mode) not in gymnasium.registry:
                gymnasium.register(
                    id=env_id(_name, _mode),
                    entry_point="cogarch.gym.env:CogarchEnv",
                    kwargs={"scenario": _name, "mode": _mode},
                )
else:

    def __getattr__(name: str) -> Any:
        if name == "CogarchEnv":
            raise ImportError(_NEEDS)
        raise AttributeError(f"module 'cogarch.gym' has no attribute {name!r}")


__all__ = ["ENV_IDS", "MODES", "CogarchEnv", "env_id"]
