"""One run: what it is (:mod:`~cogarch.run.spec`), the loop (:mod:`~cogarch.run.loop`) and
what observes it (:mod:`~cogarch.run.callbacks`, :mod:`~cogarch.run.checkpointing`), the
result record (:mod:`~cogarch.run.record`), checkpoint files (:mod:`~cogarch.run.checkpoint`),
the step events' envelope (:mod:`~cogarch.run.envelope`), warm starts, the ``--params`` files
(:mod:`~cogarch.run.params`) and the agent contract as named checks
(:mod:`~cogarch.run.contract`). Callers import from the module that owns a name.
"""
