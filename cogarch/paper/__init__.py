"""The paper's reproduction, built on the sweep engine (:mod:`cogarch.experiments`).

``reproduce`` (what runs, resumable), ``floors`` (the floors of the tables: exact, searched,
the hard bound) on ``optimum`` (the exact average-pain optimum of a small world by relative
value iteration), ``surface`` (Fig. 2 over levels x stage interval), ``claims`` (the tables),
``conclusions`` (sentences from their numbers), ``figures`` (Figs. 2-4 and the surface),
``report`` (``docs/results.md``'s generated part) and ``published`` (the numbers the paper
reports). Nothing here imports matplotlib until a figure is drawn.
"""
