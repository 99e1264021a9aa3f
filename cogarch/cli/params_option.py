"""``--params FILE`` of ``run``, ``compare`` and ``sweep``: a parameter file's values as the
agents' overrides (merged with ``--set`` by :func:`cogarch.run.overrides.agent_overrides`;
``cogarch tune`` writes one as ``best.yaml``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

PARAMS_HELP = (
    "Parameter file (cogarch tune's best.yaml) whose agents.NAME values become that agent's "
    "parameters; repeatable (later files win); --set wins per key."
)


def params_option() -> Any:
    """``--params FILE``, repeatable."""
    return typer.Option("--params", help=PARAMS_HELP)


#: ``--params FILE`` as a parameter type.
ParamsFiles = Annotated[list[Path] | None, params_option()]
