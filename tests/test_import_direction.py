"""Dependencies point one way: the CLI on top, the scenario format at the bottom.

Every ``import`` of a ``cogarch`` module anywhere in the package (lazy imports inside functions
included, ``if TYPE_CHECKING:`` blocks excluded) must go to a lower layer or stay in its own
unit; ``tools/`` never import the CLI. A strict order of layers also rules out package cycles.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "cogarch"

#: Units from the bottom up; a unit may import only units of lower layers. Units in one layer
#: do not import each other. ``agents.reinforcement`` (what RL learners share) sits below the
#: Gymnasium environment ``gym``, which sits below the deep agents ``agents.deep*``.
LAYERS: list[tuple[str, ...]] = [
    ("text",),
    ("errors",),
    ("events", "files", "metrics"),
    ("callbacks",),
    ("checkpoint",),
    ("scenario",),
    ("record",),
    ("world",),
    ("concepts",),
    ("deliberation", "evaluation", "graphio"),
    ("agents.reinforcement",),
    ("agents",),
    ("gym",),
    ("agents.deep",),
    ("runspec", "warmstart"),
    ("runner",),
    ("contract", "trace"),
    ("experiments",),
    ("paper", "report"),
    ("cli",),
    ("__main__",),
]
RANK = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}
#: Known upward imports, each with its reason. Keep it empty: do not add to it lightly.
ALLOWED: set[tuple[str, str]] = set()


def unit_of(module: str) -> str:
    """The layered unit of a dotted module name under ``cogarch``."""
    parts = module.split(".")[1:]
    if not parts:
        return "cogarch"
    if parts[0] == "agents" and len(parts) > 1:
        if parts[1] == "reinforcement":
            return "agents.reinforcement"
        if parts[1].startswith("deep"):
            return "agents.deep"
    return parts[0]


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for inner in node.body:
                lines.update(range(inner.lineno, (inner.end_lineno or inner.lineno) + 1))
    return lines


def imports_of(path: Path) -> list[tuple[int, str]]:
    """``(line, module)`` of every import in ``path`` outside ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_lines(tree)
    this = module_name(path)
    package = this if path.name == "__init__.py" else this.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if node.lineno in skip if hasattr(node, "lineno") else False:
            continue
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append((node.lineno, mod))
            # ``from cogarch import runner`` imports the module runner
            out += [
                (node.lineno, f"{mod}.{a.name}")
                for a in node.names
                if mod == "cogarch"
                and ((PACKAGE / a.name).is_dir() or (PACKAGE / f"{a.name}.py").exists())
            ]
    return out


def violations() -> list[str]:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        src = unit_of(module_name(path))
        if src == "cogarch":
            continue
        if src not in RANK:
            found.append(f"{path.relative_to(ROOT)}: package {src!r} is in no layer of LAYERS")
            continue
        for line, mod in imports_of(path):
            if mod != "cogarch" and not mod.startswith("cogarch."):
                continue
            dst = unit_of(mod)
            if dst in (src, "cogarch") or (str(path.relative_to(ROOT)), mod) in ALLOWED:
                continue
            if dst not in RANK or RANK[dst] >= RANK[src]:
                found.append(f"{path.relative_to(ROOT)}:{line}: {src} imports {mod} ({dst})")
    return found


def test_library_imports_point_down_the_layers():
    assert violations() == []


def test_tools_never_import_the_cli():
    bad = [
        f"{path.relative_to(ROOT)}:{line}: imports {mod}"
        for path in sorted((ROOT / "tools").glob("*.py"))
        for line, mod in imports_of(path)
        if mod == "cogarch.cli" or mod.startswith("cogarch.cli.")
    ]
    assert bad == []


@pytest.mark.parametrize(
    ("src", "line", "expected"),
    [
        ("cogarch/world/core.py", "from cogarch.cli.common import console\n", "world imports"),
        ("cogarch/agents/ml/agent.py", "from cogarch.runner import run\n", "agents imports"),
        ("cogarch/concepts/graph.py", "from cogarch.agents import AGENTS\n", "concepts imports"),
    ],
)
def test_the_check_catches_an_upward_import(tmp_path, monkeypatch, src, line, expected):
    path = ROOT / src
    text = path.read_text(encoding="utf-8")
    original = Path.read_text

    def patched(self: Path, *args: object, **kwargs: object) -> str:
        if self == path:
            return line + text
        return original(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Path, "read_text", patched)
    assert any(expected in v for v in violations())
