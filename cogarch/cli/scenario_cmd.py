"""``cogarch validate`` and ``cogarch schema``: the scenario format as a public contract."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from cogarch.cli.common import console, err_console
from cogarch.cli.main import app
from cogarch.errors import ScenarioError
from cogarch.text import clip, escape_controls


@app.command()
def validate(
    scenarios: list[Path] = typer.Argument(..., help="Scenario files to check.", metavar="FILE..."),
) -> None:
    """Check scenario files; exit 0 when all are valid, 2 with file:line:column: field: reason."""
    from cogarch.scenario import load_scenario

    problems: list[str] = []
    for path in scenarios:
        try:
            sc = load_scenario(path)
        except ScenarioError as exc:
            problems.extend(str(p) for p in exc.problems)
            continue
        except Exception as exc:  # noqa: BLE001 - one broken file must not stop the others
            problems.append(
                f"{escape_controls(str(path))}: could not be checked (internal error "
                f"{type(exc).__name__}: {escape_controls(clip(str(exc), 200))}); please report it"
            )
            continue
        console.print(
            f"{escape_controls(str(path))}: ok ({sc.name}, {len(sc.rules)} rules)",
            highlight=False, markup=False, soft_wrap=True,
        )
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
