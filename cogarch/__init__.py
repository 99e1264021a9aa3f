"""cogarch: motivated-learning cognitive agents on a symbolic rule-and-graph architecture.

The package is laid out by architecture layer, from the bottom up (imports point down only):

- :mod:`cogarch.text`, :mod:`cogarch.errors`, :mod:`cogarch.events`, :mod:`cogarch.metrics` and
  :mod:`cogarch.files` - leaves: safe text for messages, domain errors, typed step events, pain
  metrics, and the file helpers (atomic writes, capped reads, strict JSON, path checks);
- :mod:`cogarch.scenario` - the YAML scenario format (models and run limits, safe loader, checks,
  built-ins);
- :mod:`cogarch.world` - the simulator of the paper's resource world;
- :mod:`cogarch.concepts` - the concept-graph schema, the true graph of a rule table and a
  learned graph's coverage;
- :mod:`cogarch.deliberation` - backward planning through a concept graph;
- :mod:`cogarch.graphio` - concept-graph files and the one schema validator;
- :mod:`cogarch.agents` - the agent interface, the registry and every learner;
- :mod:`cogarch.run` - one run: its spec, the loop, callbacks, checkpoints, the record, warm
  starts, ``--params`` files and the agent contract as named checks;
- :mod:`cogarch.trace` - the reasoning trace: terminal, live dashboard, JSON lines;
- :mod:`cogarch.experiments` - seeds, backends, sweeps, comparisons, plots;
- :mod:`cogarch.tuning` - Optuna studies of one agent on one scenario;
- :mod:`cogarch.paper` - the paper's reproduction;
- :mod:`cogarch.cli` - the ``cogarch`` command.
"""

__version__ = "0.1.0"
