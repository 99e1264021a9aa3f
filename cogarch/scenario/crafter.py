"""The built-in ``crafter`` world: its names, its options and its true rules, read from the
``data.yaml`` of the installed Crafter package (the ``crafter`` extra).

The names are what the adapter (:mod:`cogarch.world.crafter`) shows every agent: the kinds of
things in the local view as sensors, macro-actions as motors, the four needs as pains, the
inventory and two places as resources. The rules are the truth only the oracle and
``graph check`` read, in ``Motor@Sensor`` form: ``collect`` entries become ``Do@MATERIAL``
(restoring what it receives, requiring what it requires; drink relieves thirst), ``place``
entries ``PlaceX@WHERE`` for each material it may be placed on (consuming what it uses; a table
or furnace restores that place), ``make`` entries ``MakeX@table`` (consuming what it uses,
requiring a furnace when it needs one nearby besides the table). Three rules are Crafter's
code, not its data (objects.py): eating a cow or a ripe plant relieves hunger, sleeping
relieves fatigue.

Options are given after the name, ``crafter:length=1000,area=32,actions=primitive``
(validated; see :data:`OPTIONS` and :data:`CHOICES`), so every command that takes a scenario
takes them.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from cogarch.errors import FieldError
from cogarch.scenario.model import Scenario

#: Materials Crafter draws, in its own order (data.yaml ``materials``).
MATERIALS = ("water", "grass", "stone", "path", "sand", "tree", "lava", "coal", "iron",
             "diamond", "table", "furnace")
#: Creatures and objects Crafter places (its objects.py classes, lower-cased).
CREATURES = ("cow", "zombie", "skeleton", "arrow", "plant")
SENSORS = (*MATERIALS, *CREATURES, "player")
MOTORS = ("Do", "Sleep", "Noop", "Explore", "PlaceStone", "PlaceTable", "PlaceFurnace",
          "PlacePlant", "MakeWoodPickaxe", "MakeStonePickaxe", "MakeIronPickaxe",
          "MakeWoodSword", "MakeStoneSword", "MakeIronSword")
#: Pain name -> the Crafter need it reads.
NEEDS = {"hunger": "food", "thirst": "drink", "fatigue": "energy", "injury": "health"}
ITEMS = ("sapling", "wood", "stone", "coal", "iron", "diamond", "wood_pickaxe",
         "stone_pickaxe", "iron_pickaxe", "wood_sword", "stone_sword", "iron_sword")
PLACES = ("table", "furnace")
RESOURCES = (*ITEMS, *PLACES)
#: Crafter's cap of every item and need (data.yaml ``items``: ``max: 9``).
ITEM_MAX = 9
#: Crafter's 22 achievements (data.yaml ``achievements``).
ACHIEVEMENTS = (
    "collect_coal", "collect_diamond", "collect_drink", "collect_iron", "collect_sapling",
    "collect_stone", "collect_wood", "defeat_skeleton", "defeat_zombie", "eat_cow",
    "eat_plant", "make_iron_pickaxe", "make_iron_sword", "make_stone_pickaxe",
    "make_stone_sword", "make_wood_pickaxe", "make_wood_sword", "place_furnace",
    "place_plant", "place_stone", "place_table", "wake_up",
)
#: The scoreboard's budget: 1M primitive steps.
STEPS = 1_000_000
#: Option -> (default, least, most): ``area`` is the side of Crafter's square world (its
#: default 64), ``length`` the steps after which Crafter ends an episode (its default 10,000).
OPTIONS: dict[str, tuple[int, int, int]] = {
    "area": (64, 16, 256),
    "length": (10_000, 1, 100_000_000),
}
#: Option -> its choices, the first the default: ``actions=primitive`` makes the motors
#: Crafter's own 17 actions (one primitive step each, the sensor ignored), the interface of
#: the published scoreboard's agents, for checking the adapter against its random agent.
CHOICES: dict[str, tuple[str, ...]] = {"actions": ("macro", "primitive")}
#: Crafter's 17 actions (data.yaml ``actions``), the motors of ``actions=primitive``.
PRIMITIVE_MOTORS = ("noop", "move_left", "move_right", "move_up", "move_down", "do", "sleep",
                    "place_stone", "place_table", "place_furnace", "place_plant",
                    "make_wood_pickaxe", "make_stone_pickaxe", "make_iron_pickaxe",
                    "make_wood_sword", "make_stone_sword", "make_iron_sword")
NAME = "crafter"
#: Nominal growth of each need's pain per step, descriptive only (Crafter moves the needs):
#: food falls by 1 of 9 about every 25 steps, drink every 20, energy every 30; health
#: recovers on its own while no need is empty, so its pain is given no rate.
_NOMINAL_RATES = {"hunger": 1 / 225, "thirst": 1 / 180, "fatigue": 1 / 270, "injury": 0.0}


def data_yaml() -> Path:
    """The installed Crafter package's ``data.yaml`` (the extra must be installed)."""
    spec = importlib.util.find_spec("crafter")
    if spec is None or spec.origin is None:
        raise FieldError(
            "scenario", "the crafter world needs the crafter extra: pip install 'cogarch[crafter]'"
        )
    return Path(spec.origin).parent / "data.yaml"


def read_rules(path: Path | None = None) -> dict[str, Any]:
    """Crafter's rule tables (``collect``, ``place``, ``make``) read safely from ``data.yaml``."""
    import yaml

    data = yaml.safe_load((path or data_yaml()).read_text(encoding="utf-8"))
    return {key: data[key] for key in ("collect", "place", "make", "achievements")}


def true_rules(tables: dict[str, Any]) -> list[dict[str, Any]]:
    """Crafter's rules in cogarch's format (see the module docstring)."""
    drinks = {"drink": "thirst", "food": "hunger", "energy": "fatigue"}
    rules: list[dict[str, Any]] = []
    for material, info in tables["collect"].items():
        rule: dict[str, Any] = {"sensor": material, "motor": "Do"}
        for item, amount in info["receive"].items():
            if item in drinks:
                rule["relieves"] = drinks[item]
                rule["amount"] = amount / ITEM_MAX
            else:
                rule["restores"] = item
                rule["amount"] = amount
        if info["require"]:
            rule["requires"] = list(info["require"])
        rules.append(rule)
    rules.append({"sensor": "cow", "motor": "Do", "relieves": "hunger", "amount": 6 / ITEM_MAX})
    rules.append({"sensor": "plant", "motor": "Do", "relieves": "hunger", "amount": 4 / ITEM_MAX})
    rules.append({"sensor": "player", "motor": "Sleep", "relieves": "fatigue"})
    for name, info in tables["place"].items():
        motor = "Place" + name.capitalize()
        for where in info["where"]:
            rule = {"sensor": where, "motor": motor, "consumes": dict(info["uses"])}
            if name in PLACES:
                rule["restores"] = name
            rules.append(rule)
    for name, info in tables["make"].items():
        motor = "Make" + "".join(part.capitalize() for part in name.split("_"))
        rule = {"sensor": "table", "motor": motor, "consumes": dict(info["uses"]),
                "restores": name, "amount": info["gives"]}
        extra = [place for place in info["nearby"] if place != "table"]
        if extra:
            rule["requires"] = extra
        rules.append(rule)
    return rules


def primitive_of(motor: str) -> str:
    """The Crafter action a macro motor ends with: ``MakeWoodPickaxe`` -> ``make_wood_pickaxe``."""
    return "".join("_" + c.lower() if c.isupper() else c for c in motor).lstrip("_")


def parse_options(text: str) -> dict[str, int | str]:
    """``length=1000,area=32`` as validated options (a FieldError of ``scenario`` otherwise)."""
    out: dict[str, int | str] = {}
    for item in text.split(","):
        key, eq, value = item.partition("=")
        key = key.strip()
        if eq and key in CHOICES:
            if value.strip() not in CHOICES[key]:
                raise FieldError("scenario", f"crafter option {key}: expected "
                                 f"{' or '.join(CHOICES[key])}, got {value.strip()!r}")
            if key in out:
                raise FieldError("scenario", f"crafter option {key} given twice")
            out[key] = value.strip()
            continue
        if not eq or key not in OPTIONS:
            known = ", ".join([*(f"{k}=N" for k in OPTIONS),
                               *(f"{k}={'|'.join(v)}" for k, v in CHOICES.items())])
            raise FieldError("scenario", f"crafter option {item!r}: expected one of {known}")
        default, least, most = OPTIONS[key]
        try:
            number = int(value.strip().replace("_", ""))
        except ValueError:
            raise FieldError("scenario", f"crafter option {key}: expected an integer, got "
                             f"{value.strip()!r}") from None
        if not least <= number <= most:
            raise FieldError("scenario", f"crafter option {key}: expected {least:,} to "
                             f"{most:,}, got {number:,}")
        if key in out:
            raise FieldError("scenario", f"crafter option {key} given twice")
        out[key] = number
    return out


def crafter_name(name: str) -> dict[str, int | str] | None:
    """The options of a built-in name ``crafter`` or ``crafter:K=V,...``; None for another."""
    if name == NAME:
        return {}
    head, colon, rest = name.partition(":")
    if head != NAME or not colon:
        return None
    return parse_options(rest)


def options_of_name(name: str) -> dict[str, int | str] | None:
    """The options of a crafter scenario's own name, as :func:`crafter_scenario` writes it
    (``crafter-primitive-area32-length300``), so a record or trace names its world; None for a
    name it does not write."""
    head, _, rest = name.partition("-")
    if head != NAME:
        return None
    out: dict[str, int | str] = {}
    for part in rest.split("-") if rest else ():
        choice = next((k for k, v in CHOICES.items() if part in v), None)
        key = choice or next((k for k in OPTIONS if part.startswith(k)), None)
        if key is None or key in out:
            return None
        value = part if choice else part[len(key):]
        if not choice and not value.isdigit():
            return None
        out[key] = value if choice else int(value)
    try:
        return parse_options(",".join(f"{k}={v}" for k, v in out.items())) if out else {}
    except FieldError:
        return None


def crafter_scenario(
    *, options: dict[str, int | str] | None = None, seed: int = 1
) -> Scenario:
    """The built-in crafter world with ``options`` (defaults: Crafter's own)."""
    opts: dict[str, int | str] = {key: default for key, (default, _, _) in OPTIONS.items()}
    opts |= {key: choices[0] for key, choices in CHOICES.items()} | (options or {})
    tables = read_rules()
    given = {k: v for k, v in sorted((options or {}).items())}
    name = NAME if not given else NAME + "-" + "-".join(
        str(v) if k in CHOICES else f"{k}{v}" for k, v in given.items())
    primitive = opts["actions"] == "primitive"
    motors = PRIMITIVE_MOTORS if primitive else MOTORS
    rules = true_rules(tables)
    if primitive:  # the same truth, each macro motor named by the primitive it ends with
        rules = [{**r, "motor": primitive_of(r["motor"])} for r in rules]
    data = {
        "format": 1,
        "name": name,
        "description": (
            "Crafter (Hafner 2021) through cogarch's adapter: the local 9 x 7 view as sensors, "
            "macro-actions as motors, the four needs as pains, the inventory as resources; "
            "the rules are Crafter's data.yaml, for the oracle and graph check only."
        ),
        "seed": seed,
        "steps": STEPS,
        "sensors": list(SENSORS),
        "motors": list(motors),
        "pains": {p: {"rate": _NOMINAL_RATES[p], "threshold": 0.2} for p in NEEDS},
        "resources": {r: {"tau": 1.0} for r in RESOURCES},
        "rules": rules,
        "world": {"kind": NAME, **opts},
    }
    return Scenario.model_validate(data)
