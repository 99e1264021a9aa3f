"""Which world simulates a scenario: the one place a run, a comparison or the Gymnasium
environment turns a checked scenario into a world meeting :class:`WorldProtocol`."""

from __future__ import annotations

from cogarch.scenario.model import Mode, Scenario
from cogarch.world.core import World
from cogarch.world.protocol import WorldProtocol


def open_world(scenario: Scenario, *, mode: Mode | None = None) -> WorldProtocol:
    """The world of ``scenario`` in ``mode`` (None: the scenario's own mode): Crafter's for a
    scenario with ``world: {kind: crafter}``, cogarch's resource world otherwise."""
    if scenario.world is not None and scenario.world.kind == "crafter":
        from cogarch.world.crafter import CrafterWorld

        return CrafterWorld(scenario, mode=mode)
    return World(scenario, mode=mode)
