"""``--params FILE`` of ``run``, ``compare`` and ``sweep``: a parameter file's values as the
agents' overrides (:mod:`cogarch.run.params`; ``cogarch tune`` writes one as
``best.yaml``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import typer

PARAMS_HELP = (
    "Parameter file (cogarch tune's best.yaml) whose agents.NAME values become that agent's "
    "parameters; repeatable (later files win); --set wins per key."
)


def params_option() -> Any:
    """``--params FILE``, repeatable."""
    return typer.Option(None, "--params", help=PARAMS_HELP)


def with_params(
    files: Sequence[Path] | None,
    sets: Mapping[str, Mapping[str, Any]],
    agents: Sequence[str],
) -> dict[str, dict[str, Any]]:
    """Per agent of ``agents`` (plain names): the files' values, then ``--set``'s over them.

    A bad file (not YAML, unknown keys, a block for an agent not in the run) raises
    :class:`~cogarch.run.params.ParamsFileError` (exit 2, ``FILE:LINE:COL``).
    """
    from cogarch.run.params import apply_params, load_params_files

    return apply_params(load_params_files(files, agents=agents), sets, agents)
