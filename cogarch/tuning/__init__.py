"""Tuning agents' parameters: Optuna studies (:mod:`cogarch.tuning.study`) and the parameter
files they write (:mod:`cogarch.run.params`), which ``run``, ``compare`` and ``sweep``
read with ``--params``.

This package imports nothing heavy: Optuna is imported by :mod:`cogarch.tuning.study` only.
"""
