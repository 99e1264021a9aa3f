"""``cogarch validate`` and ``cogarch schema``: the scenario format as a public contract."""

from __future__ import annotations

import json

import typer

from cogarch.cli.common import console, err_console, warn_scenario
from cogarch.cli.app import command_app
from cogarch.errors import ScenarioError
from cogarch.text import clip, escape_controls

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()


@app.command()
def validate(
    scenarios: list[str] = typer.Argument(
        ...,
        help="Scenario files (.yaml) or built-in chains paper-N (N from 1 to 200) to check.",
        metavar="FILE...",
    ),
) -> None:
    """Check scenarios; exit 0 when all are valid, 2 with FILE:LINE:COL: field: reason.

    Also warns, on stderr as FILE:LINE:COL: field: reason, with exit status 0: about a
    world that cannot be kept free of pain (a pain no rule relieves; a resource consumed but
    never restored, naming every rule that consumes it) and about what does nothing (a
    resource no rule consumes; a sensor or motor in no rule, fine for a distractor).
    run and compare print the first kind too.
    """
    from cogarch.cli.common import agent_models
    from cogarch.scenario.builtin import resolve_loaded

    problems: list[str] = []
    for name in scenarios:
        try:
            loaded = resolve_loaded(name, agent_models=agent_models)
        except ScenarioError as exc:
            problems.extend(str(p) for p in exc.problems)
            continue
        except Exception as exc:  # noqa: BLE001 - one broken file must not stop the others
            problems.append(
                f"{escape_controls(name)}: could not be checked (internal error "
                f"{type(exc).__name__}: {escape_controls(clip(str(exc), 200))}); please report it"
            )
            continue
        sc = loaded.scenario
        rules = f"{len(sc.rules)} rule{'s' if len(sc.rules) != 1 else ''}"
        console.print(
            f"{escape_controls(name)}: ok ({sc.name}, {rules})",
            highlight=False, markup=False, soft_wrap=True,
        )
        warn_scenario(loaded, escape_controls(name), unused=True)
    if problems:
        for line in problems:
            err_console.print(line, markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(2)


@app.command()
def schema() -> None:
    """Print the JSON Schema of scenario format v1 (for editors' YAML validation)."""
    from cogarch.scenario.model import Scenario

    doc = Scenario.model_json_schema()
    doc["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    doc["title"] = "cogarch scenario, format 1"
    typer.echo(json.dumps(doc, indent=2))
