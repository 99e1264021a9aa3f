"""cogarch: motivated-learning cognitive agents on a symbolic rule-and-graph architecture.

The package is laid out by architecture layer, from the bottom up (imports point down only):

- :mod:`cogarch.text`, :mod:`cogarch.errors`, :mod:`cogarch.events`, :mod:`cogarch.files`,
  :mod:`cogarch.metrics` - leaves: safe text for messages, domain errors, typed step events,
  strict JSON and atomic file writes, pain metrics;
- :mod:`cogarch.scenario` - the YAML scenario format (models and run limits, safe loader, checks,
  built-ins);
- :mod:`cogarch.world` - the simulator of the paper's resource world;
- :mod:`cogarch.concepts` - the concept-graph schema shared by agents, export and evaluation;
- :mod:`cogarch.deliberation` - backward planning through a concept graph;
- :mod:`cogarch.evaluation` - the true graph of a rule table and a learned graph's coverage;
- :mod:`cogarch.graphio` - concept-graph files and the one schema validator;
- :mod:`cogarch.agents` - the agent interface, the registry and every learner;
- :mod:`cogarch.runspec` - what one run is (:class:`~cogarch.runspec.RunSpec`);
- :mod:`cogarch.runner` - the loop every command shares, scoring and the event envelope;
- :mod:`cogarch.contract` - the agent contract as named checks over the runner's loop;
- :mod:`cogarch.trace` - the reasoning trace: terminal, live dashboard, JSON lines;
- :mod:`cogarch.experiments` - seeds, backends, sweeps, comparisons, plots, the reproduction;
- :mod:`cogarch.cli` - the ``cogarch`` command.
"""

__version__ = "0.1.0"
