"""cogarch: motivated-learning cognitive agents on a symbolic rule-and-graph architecture.

The package is laid out by architecture layer:

- :mod:`cogarch.scenario` - the YAML scenario format (models, safe loader, checks, built-ins);
- :mod:`cogarch.world` - the simulator of the paper's resource world;
- :mod:`cogarch.concepts` - the concept-graph schema shared by agents, export and evaluation;
- :mod:`cogarch.deliberation` - backward planning through a concept graph;
- :mod:`cogarch.agents` - the agent interface and every learner;
- :mod:`cogarch.runner`, :mod:`cogarch.metrics`, :mod:`cogarch.evaluation` - running and scoring;
- :mod:`cogarch.cli` - the ``cogarch`` command.
"""

__version__ = "0.1.0"
