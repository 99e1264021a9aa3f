"""TD-FALCON: the fusion-ART reinforcement learner the paper compares motivated learning with."""

from cogarch.agents.falcon.agent import TDFalconAgent
from cogarch.agents.falcon.fusion_art import FusionART
from cogarch.agents.falcon.params import FalconParams

__all__ = ["FalconParams", "FusionART", "TDFalconAgent"]
