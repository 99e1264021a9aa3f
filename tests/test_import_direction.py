"""Dependencies point one way: the CLI on top, the scenario format at the bottom.

Every ``import`` of a ``cogarch`` module anywhere in the package (lazy imports inside functions
included, ``if TYPE_CHECKING:`` blocks excluded) must go to a lower layer or stay in its own
top-level package; a strict order of layers rules out cycles between packages, and no package
has a cycle among its own modules either. ``tools/`` never import the CLI or ``tests/``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "cogarch"

#: Top-level packages (units) from the bottom up; a unit may import only units of lower layers.
#: Units in one layer do not import each other. ``rl`` (what every RL learner shares: reward,
#: readings, observation vector, exploration, events) sits below both the agents and the
#: Gymnasium environment ``gym``, which do not import each other.
LAYERS: list[tuple[str, ...]] = [
    ("text",),
    ("errors",),
    ("events", "files", "metrics"),
    ("scenario",),
    ("world",),
    ("concepts",),
    ("deliberation", "graphio"),
    ("rl",),
    ("agents", "gym"),
    ("run",),
    ("trace",),
    ("experiments", "tuning"),
    ("paper", "report"),
    ("cli",),
    ("__main__",),
]
RANK = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}
#: Known upward imports, each with its reason. Keep it empty: do not add to it lightly.
ALLOWED: set[tuple[str, str]] = set()


def unit_of(module: str) -> str:
    """The layered unit of a dotted module name under ``cogarch``: its top-level package."""
    parts = module.split(".")[1:]
    return parts[0] if parts else "cogarch"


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
        for path in sorted((ROOT / "tools").rglob("*.py"))
        for line, mod in imports_of(path)
        if mod == "cogarch.cli" or mod.startswith("cogarch.cli.")
    ]
    assert bad == []


#: An import of the test suite, also inside code a tool runs in a child process (a string).
_TESTS_IMPORT = re.compile(r"^\s*(?:from\s+tests(?:\.|\s)|import\s+tests\b)", re.MULTILINE)


def tools_importing_tests(texts: dict[str, str] | None = None) -> list[str]:
    """``tools/X.py:LINE`` of every import of ``tests`` in ``tools/`` (the product must not
    depend on the test suite: a tool that needs a test's helper gets it from the library)."""
    if texts is None:
        texts = {
            str(path.relative_to(ROOT)): path.read_text(encoding="utf-8")
            for path in sorted((ROOT / "tools").rglob("*.py"))
        }
    return [
        f"{name}:{text.count(chr(10), 0, m.start()) + 1}: imports the test suite"
        for name, text in texts.items()
        for m in _TESTS_IMPORT.finditer(text)
    ]


def test_tools_never_import_the_tests():
    assert tools_importing_tests() == []


def test_the_check_catches_a_tool_importing_the_tests():
    code = 'import os\nSHOW = """\nfrom tests.samples import g\n"""\nimport tests.x\n'
    assert tools_importing_tests({"tools/t.py": code}) == [
        "tools/t.py:3: imports the test suite",
        "tools/t.py:5: imports the test suite",
    ]
    assert tools_importing_tests({"tools/t.py": "import testsuite\nfrom testing import x\n"}) == []


def module_edges(path: Path, modules: set[str]) -> set[str]:
    """The modules of ``modules`` that ``path`` imports (``from pkg import mod`` names ``mod``;
    ``from pkg import name`` names ``pkg``), outside ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_lines(tree)
    this = module_name(path)
    package = this if path.name == "__init__.py" else this.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in modules)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            subs = [f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in modules]
            out.update(subs)
            if len(subs) < len(node.names) and mod in modules:
                out.add(mod)
    out.discard(this)
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module, each sorted (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        found.append(sorted(comp))
    return sorted(found)


def package_cycles() -> list[list[str]]:
    """Cycles among the modules of one top-level package (the layers rule out the others)."""
    paths = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(paths)
    graph = {
        m: {d for d in module_edges(p, modules) if unit_of(d) == unit_of(m)}
        for m, p in paths.items()
    }
    return cycles(graph)




def test_no_package_has_a_cycle_among_its_modules():
    assert package_cycles() == []


def test_the_cycle_check_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize(
    ("src", "line", "expected"),
    [
        ("cogarch/world/core.py", "from cogarch.cli.common import console\n", "world imports"),
        ("cogarch/agents/ml/agent.py", "from cogarch.run.loop import run\n", "agents imports"),
        ("cogarch/concepts/graph.py", "from cogarch.agents import AGENTS\n", "concepts imports"),
        ("cogarch/gym/env.py", "from cogarch.agents import parameter_models\n", "gym imports"),
        ("cogarch/agents/deep/dqn.py", "from cogarch.gym import env_id\n", "agents imports"),
        ("cogarch/rl/rewards.py", "from cogarch.agents.reinforcement import q_row\n", "rl imports"),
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


def test_the_check_catches_a_cycle_inside_a_package(monkeypatch):
    path = ROOT / "cogarch/rl/state.py"
    text = path.read_text(encoding="utf-8")
    original = Path.read_text

    def patched(self: Path, *args: object, **kwargs: object) -> str:
        if self == path:  # the package's __init__ imports rl.state: a circle
            return "from cogarch.rl import reward\n" + text
        return original(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Path, "read_text", patched)
    # the circle may pass through other modules the package's __init__ imports first
    assert any({"cogarch.rl", "cogarch.rl.state"} <= set(c) for c in package_cycles())
