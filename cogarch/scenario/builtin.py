"""The built-in scenarios: the paper's resource chain at any number of levels.

Levels 0-5 are Table I of the paper (Food/Eat ... Sandbox/Play). Levels 6-17 are our own names
in the same spirit (an everyday chain, each level restoring what the level below consumes); the
paper does not name them. Past 18 levels, names are generic (``Object19``/``Act19``). The last
level of an N-level chain consumes nothing, so every chain can be sustained.

The world parameters (``CHAIN_DEFAULTS``) are shared by every size and were fixed once by the
calibration criterion in ``docs/calibration.md`` (oracle at or below the pain threshold, random
far above), never tuned toward any learner's result.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.scenario.checks import AgentModels
from cogarch.scenario.model import MAX_LEVELS, Scenario

if TYPE_CHECKING:  # the loader (PyYAML) is imported only to read a file
    from cogarch.scenario.loader import LoadedScenario

#: (sensor, motor, resource this level consumes); level i restores what level i-1 consumes.
CHAIN_LEVELS: tuple[tuple[str, str, str], ...] = (
    ("Food", "Eat", "food"),
    ("Grocery", "Buy", "money"),
    ("Bank", "Withdraw", "limit"),
    ("Office", "Work", "job"),
    ("School", "Study", "mood"),
    ("Sandbox", "Play", "energy"),
    ("Bed", "Sleep", "comfort"),
    ("Home", "Clean", "time"),
    ("Calendar", "Plan", "focus"),
    ("Library", "Read", "curiosity"),
    ("Museum", "Visit", "ticket"),
    ("Kiosk", "Order", "coins"),
    ("Jar", "Save", "patience"),
    ("Garden", "Tend", "seeds"),
    ("Shed", "Sort", "tools"),
    ("Workshop", "Build", "wood"),
    ("Forest", "Chop", "strength"),
    ("Meadow", "Rest", "calm"),
)

#: Shared world parameters of the built-in chains (see docs/calibration.md).
CHAIN_DEFAULTS: dict[str, Any] = {
    "rate": 0.02,  # hunger growth per step
    "threshold": 0.2,  # pain threshold (curiosity below it; converged_at uses it)
    "tau": 4.0,  # availability scale of every resource
    "amount": 2.0,  # units a restoring action gives back
    "every": 500,  # steps between graded stages
}

#: Steps of the shipped paper scenarios, by level count.
PAPER_STEPS = {6: 20_000, 10: 30_000, 14: 40_000, 18: 50_000}
PAPER_LEVELS = tuple(PAPER_STEPS)


def level_names(levels: int) -> list[tuple[str, str, str]]:
    """(sensor, motor, resource) of each level of an ``levels``-level chain."""
    names = list(CHAIN_LEVELS[:levels])
    names += [(f"Object{i + 1}", f"Act{i + 1}", f"stock{i + 1}") for i in range(18, levels)]
    return names


def chain_scenario(
    levels: int,
    *,
    steps: int | None = None,
    mode: str = "graded",
    name: str | None = None,
    rate: float = CHAIN_DEFAULTS["rate"],
    threshold: float = CHAIN_DEFAULTS["threshold"],
    tau: float = CHAIN_DEFAULTS["tau"],
    amount: float = CHAIN_DEFAULTS["amount"],
    every: int = CHAIN_DEFAULTS["every"],
    seed: int = 1,
) -> Scenario:
    """An N-level resource chain like Table I of the paper."""
    if levels < 1:
        raise ValueError("a chain needs at least one level")
    names = level_names(levels)
    rules: list[dict[str, object]] = []
    for i, (sensor, motor, resource) in enumerate(names):
        rule: dict[str, object] = {"sensor": sensor, "motor": motor}
        if i == 0:
            rule["relieves"] = "hunger"
        else:
            rule["restores"] = names[i - 1][2]
            rule["amount"] = amount
        if i < levels - 1:
            rule["consumes"] = resource
        rules.append(rule)
    steps = steps if steps is not None else PAPER_STEPS.get(levels, 2_000 * levels + 10_000)
    data = {
        "format": 1,
        "name": name or f"paper-{levels}",
        "description": _description(levels),
        "seed": seed,
        "steps": steps,
        "sensors": [n[0] for n in names],
        "motors": [n[1] for n in names],
        "pains": {"hunger": {"rate": rate, "threshold": threshold}},
        "resources": {n[2]: {"tau": tau} for n in names[: levels - 1]},
        "rules": rules,
        "environment": {"mode": mode, "every": every},
    }
    return Scenario.model_validate(data)


def _description(levels: int) -> str:
    own = "" if levels <= 6 else " Levels 7 and up are named by cogarch, not by the paper."
    return (
        f"The paper's resource chain (Table I) at {levels} levels: eating relieves hunger and "
        f"uses food, each level restores what the level below uses, the last uses nothing."
        f"{own} Graded: two levels visible at step 0, one more every `every` steps."
    )


BUILTIN = {f"paper-{n}": n for n in PAPER_LEVELS}
#: Chain sizes a built-in name ``paper-N`` may have (the same as a sweep's ``levels``).
MAX_CHAIN_LEVELS = MAX_LEVELS
_CHAIN_NAME = re.compile(r"paper-([1-9][0-9]{0,2})")
#: How the built-in names read in messages and help.
BUILTIN_NAMES = (
    f"paper-N, the N-level chain, N from 1 to {MAX_CHAIN_LEVELS}; the paper's sizes are "
    f"{', '.join(BUILTIN)}; crafter (the crafter extra; options as "
    "crafter:length=N,area=N,actions=macro|primitive)"
)


def builtin_levels(name: str) -> int | None:
    """N for a built-in name ``paper-N`` (1 <= N <= MAX_CHAIN_LEVELS), else None."""
    m = _CHAIN_NAME.fullmatch(name)
    if m is None or not 1 <= int(m[1]) <= MAX_CHAIN_LEVELS:
        return None
    return int(m[1])


def builtin_scenario(name: str) -> Scenario:
    """A built-in scenario by name: ``paper-N``, the N-level chain (``paper-6`` ... ``paper-18``
    are the paper's sizes, with their own step counts)."""
    levels = builtin_levels(name)
    if levels is None:
        raise KeyError(name)
    return chain_scenario(levels)


def resolve_scenario(
    arg: str | os.PathLike[str] | None, *, agent_models: AgentModels | None = None
) -> Scenario:
    """A scenario file path, or a built-in name; ``None`` is ``paper-6``.

    An existing file wins over a built-in name, a built-in name over a folder (``paper-6``
    means the chain even where a folder ``paper-6`` exists); raises ScenarioError for a bad
    file, and for a name that is neither a file nor built in (listing the built-in names).
    """
    from cogarch import scenario as package  # its load_scenario, the one public entry

    if arg is None:
        return builtin_scenario("paper-6")
    text = os.fsdecode(arg)
    if _is_builtin(text):
        return builtin_scenario(text)
    if (crafter := _crafter(text)) is not None:
        return crafter
    _check_exists(text)
    return package.load_scenario(text, agent_models=agent_models)


def resolve_loaded(
    arg: str | os.PathLike[str] | None, *, agent_models: AgentModels | None = None
) -> LoadedScenario:
    """:func:`resolve_scenario` with the scenario's warnings, placed in its file (read once)."""
    from cogarch import scenario as package  # its load_located, the one public entry
    from cogarch.scenario.loader import LoadedScenario

    text = "paper-6" if arg is None else os.fsdecode(arg)
    if _is_builtin(text):
        return LoadedScenario.placed(builtin_scenario(text), text)
    if (crafter := _crafter(text)) is not None:
        return LoadedScenario.placed(crafter, text)
    _check_exists(text)
    return package.load_located(text, agent_models=agent_models)


def _crafter(text: str) -> Scenario | None:
    """The Crafter world a name ``crafter[:OPTIONS]`` names (not a file), or None; a
    ScenarioError for bad options."""
    if Path(text).is_file() or text.partition(":")[0] != "crafter":
        return None
    from cogarch.errors import FieldError, Problem, ScenarioError
    from cogarch.scenario.crafter import crafter_name, crafter_scenario

    try:
        options = crafter_name(text)
    except FieldError as exc:
        raise ScenarioError([Problem(text, None, None, "", exc.reason)]) from None
    return None if options is None else crafter_scenario(options=options)


def _is_builtin(text: str) -> bool:
    return not Path(text).is_file() and builtin_levels(text) is not None


def _check_exists(text: str) -> None:
    """A ScenarioError for a name that is neither a file nor built in and does not look like a
    file name (listing the built-in names); a missing ``.yaml`` is the loader's to say."""
    from cogarch.errors import Problem, ScenarioError
    from cogarch.scenario.checks import did_you_mean

    path = Path(text)
    if not path.exists():
        if path.suffix.lower() not in (".yaml", ".yml") and os.sep not in text:
            raise ScenarioError([Problem(
                text, None, None, "",
                f"no such file, and not a built-in scenario ({did_you_mean(text, BUILTIN)}"
                f"built-in: {BUILTIN_NAMES})",
            )])
