"""Experiments over many runs, the sweep engine: comparisons, parallel sweeps and figures.

``tasks`` (one run as data, and how to execute it), ``sweepfile`` (the sweep spec and its YAML
file), ``backends`` (local processes or Dask), ``sweep`` (plan, resume, write results),
``records``, ``aggregate`` (curves and tables across seeds), ``compare``, ``plots`` and
``provenance``. The paper's reproduction is built on it in :mod:`cogarch.paper`. Nothing here
imports matplotlib or dask until a figure or a Dask backend is asked for.
"""
