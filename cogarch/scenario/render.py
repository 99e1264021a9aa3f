"""Write a scenario back as readable YAML (format 1): one line per rule, stage and resource."""

from __future__ import annotations

import json

from cogarch.scenario.model import Scenario


def _flow(d: dict) -> str:
    """A one-line YAML flow mapping; JSON scalars are valid YAML."""
    items = []
    for k, v in d.items():
        items.append(
            f"{k}: {v}" if isinstance(v, str) and v.isidentifier() else f"{k}: {json.dumps(v)}"
        )
    return "{" + ", ".join(items) + "}"


def render_scenario(sc: Scenario, *, header: str = "") -> str:
    """YAML text that loads back to ``sc`` (defaults left out where they add nothing)."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += [
        "format: 1",
        f"name: {sc.name}",
        f"description: {json.dumps(sc.description)}",
        f"seed: {sc.seed}",
        f"steps: {sc.steps}",
        f"sensors: [{', '.join(sc.sensors)}]",
        f"motors: [{', '.join(sc.motors)}]",
        "pains:",
        *(
            f"  {n}: {_flow(p.model_dump(exclude_defaults=True) | {'threshold': p.threshold})}"
            for n, p in sc.pains.items()
        ),
    ]
    if sc.resources:
        lines.append("resources:")
        lines += [
            f"  {n}: {_flow(r.model_dump(exclude_defaults=True) | {'tau': r.tau})}"
            for n, r in sc.resources.items()
        ]
    lines.append("rules:")
    lines += [f"  - {_flow(r.model_dump(exclude_none=True))}" for r in sc.rules]
    env = sc.environment
    lines += ["environment:", f"  mode: {env.mode}", f"  every: {env.every}"]
    if env.stages is not None:
        lines.append("  stages:")
        lines += [f"    - {{at: {st.at}, add: [{', '.join(st.add)}]}}" for st in env.stages]
    if sc.agents:
        lines.append("agents:")
        lines += [f"  {n}: {_flow(dict(block))}" for n, block in sc.agents.items()]
    return "\n".join(lines) + "\n"
