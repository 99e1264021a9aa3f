"""The YAML scenario format: pydantic models, the safe loader and the semantic checks.

Importing this package stays light (pydantic and PyYAML only, no numpy), so ``cogarch
validate`` starts fast. Use :func:`load_scenario` for files (:func:`load_located` with the
scenario's warnings placed in the file) and :func:`parse_scenario` for text;
both raise :class:`cogarch.errors.ScenarioError` listing every problem found.
"""

from cogarch.scenario.loader import load_located, load_scenario, parse_scenario
from cogarch.scenario.model import Scenario

__all__ = ["Scenario", "load_located", "load_scenario", "parse_scenario"]
