"""Experiments over many runs: comparisons, parallel sweeps, figures and the paper's reproduction.

``tasks`` (one run as data, and how to execute it), ``sweepfile`` (the sweep spec and its YAML
file), ``backends`` (local processes or Dask), ``sweep`` (plan, resume, write results),
``aggregate`` (curves and tables across seeds), ``compare``, ``plots`` and ``reproduce``.
Nothing here imports matplotlib or dask until a figure or a Dask backend is asked for.
"""
