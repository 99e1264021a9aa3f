"""Gymnasium environments over cogarch worlds (extra ``gym``), and their registered ids.

Importing this module registers, so ``gymnasium.make`` finds them:

- ``cogarch/paper-N-MODE-v0`` for the paper's chains (N = 6, 10, 14, 18) in each mode
  (``normal``, ``graded``);
- ``cogarch/paper-v0``, any built-in chain: ``levels=N`` (1 to 200, default 6) and ``mode=``
  (default: the chain's own) as keyword arguments;
- ``cogarch/scenario-v0``, any scenario: ``scenario=`` a file path or a built-in name, ``mode=``.

::

    import gymnasium as gym
    import cogarch.gym  # noqa: F401  (registers the ids)

    env = gym.make("cogarch/paper-6-graded-v0")
    env = gym.make("cogarch/paper-v0", levels=7, mode="graded")
    env = gym.make("cogarch/scenario-v0", scenario="my-world.yaml", mode="normal")

or without the import, ``gym.make("cogarch.gym:cogarch/paper-6-graded-v0")``. Every keyword of
:class:`CogarchEnv` (``episode_steps``, ``reward``, ``agent_models``) passes through ``make``.

The ids are registered without Gymnasium's default wrappers (``order_enforce=False``,
``disable_env_checker=True``): ``make`` returns the :class:`CogarchEnv` itself, which refuses a
step before its first reset on its own and passes ``check_env`` (the tests run it), so
``check_env(gym.make(ID))`` gives no "different from the unwrapped version" warning.
"""

from __future__ import annotations

from typing import Any

from cogarch.scenario.builtin import BUILTIN
from cogarch.scenario.model import MODES

_NEEDS = "cogarch.gym needs gymnasium: pip install 'cogarch[gym]'"

#: The id of any built-in chain, ``levels=`` and ``mode=`` as keyword arguments.
PAPER_ID = "cogarch/paper-v0"
#: The id of any scenario, ``scenario=`` (a path or a built-in name) and ``mode=`` as keywords.
SCENARIO_ID = "cogarch/scenario-v0"


def env_id(scenario: str, mode: str) -> str:
    """The registered id of a built-in scenario in a mode, e.g. ``cogarch/paper-6-graded-v0``."""
    return f"cogarch/{scenario}-{mode}-v0"


#: Every registered id of a paper chain in a mode.
ENV_IDS: tuple[str, ...] = tuple(env_id(name, mode) for name in BUILTIN for mode in MODES)


def _gymnasium() -> Any:
    """The gymnasium module, or None without the extra (:mod:`cogarch.rl`'s observation
    vector, numpy only, needs no gymnasium)."""
    try:
        import gymnasium
    except ImportError:
        return None
    return gymnasium


gymnasium = _gymnasium()


def _register(env: str, entry_point: str, kwargs: dict[str, Any]) -> None:
    if env not in gymnasium.registry:
        gymnasium.register(
            id=env,
            entry_point=entry_point,
            kwargs=kwargs,
            order_enforce=False,
            disable_env_checker=True,
        )


if gymnasium is not None:
    from cogarch.gym.env import CogarchEnv, paper_env

    for _name in BUILTIN:
        for _mode in MODES:
            _register(
                env_id(_name, _mode),
                "cogarch.gym.env:CogarchEnv",
                {"scenario": _name, "mode": _mode},
            )
    _register(PAPER_ID, "cogarch.gym.env:paper_env", {})
    _register(SCENARIO_ID, "cogarch.gym.env:CogarchEnv", {})
else:

    def __getattr__(name: str) -> Any:
        if name in ("CogarchEnv", "paper_env"):
            raise ImportError(_NEEDS)
        raise AttributeError(f"module 'cogarch.gym' has no attribute {name!r}")


__all__ = ["ENV_IDS", "MODES", "PAPER_ID", "SCENARIO_ID", "CogarchEnv", "env_id", "paper_env"]
