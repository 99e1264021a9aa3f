"""The motivated-learning agent (reference section 4): ``--agent ml``. See docs/ml-agent.md."""

from cogarch.agents.ml.agent import MLAgent, WarmStart
from cogarch.agents.ml.params import MLParams

__all__ = ["MLAgent", "MLParams", "WarmStart"]
