"""Deep RL peers from Stable-Baselines3: DQN and sb3-contrib's MaskablePPO (extra ``rl``).

They learn online over the run's own steps under the same act/learn protocol as every other
agent. :mod:`cogarch.rl` (numpy only) holds the observation vector and reward they share with the
Gymnasium environment; the learners import torch lazily, so the registry and parameter
validation work without the extra.
"""
