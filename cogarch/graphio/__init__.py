"""Read and write concept graphs in several formats, chosen by the file's suffix.

``.json`` (networkx node-link, canonical), ``.graphml`` and ``.gexf`` are read and written;
``.dot`` (Graphviz) and ``.mmd`` (Mermaid) are written for drawing. Every graph read is checked
against the schema (:mod:`cogarch.graphio.schema`); a bad file raises
:class:`~cogarch.errors.GraphFileError` with a message naming the file.
"""

from __future__ import annotations

import hashlib
import importlib
from types import ModuleType
from dataclasses import dataclass
from pathlib import Path

import networkx as nx

from cogarch.errors import GraphFileError, OutputError
from cogarch.files.regular import read_utf8
from cogarch.files.atomic import write_text_atomic
from cogarch.graphio.schema import validate

#: Largest graph file read (a learned graph of 1,000 rules is well under 1 MB).
MAX_BYTES = 64 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class GraphFormat:
    suffix: str
    module: str
    readable: bool
    summary: str


FORMATS: dict[str, GraphFormat] = {
    f.suffix: f
    for f in (
        GraphFormat(".json", "json_io", True, "networkx node-link JSON (canonical)"),
        GraphFormat(".graphml", "graphml_io", True, "GraphML"),
        GraphFormat(".gexf", "gexf_io", True, "GEXF 1.2 (Gephi)"),
        GraphFormat(".dot", "dot_io", False, "Graphviz DOT (drawing only)"),
        GraphFormat(".mmd", "mermaid_io", False, "Mermaid flowchart (drawing only)"),
    )
}


def graph_format(path: Path | str, *, read: bool = False, suffix: str | None = None) -> GraphFormat:
    """The format of ``path`` from its suffix (or ``suffix``); GraphFileError if unknown."""
    suffix = (Path(path).suffix if suffix is None else suffix).lower()
    fmt = FORMATS.get(suffix)
    if fmt is None:
        # When reading, only the formats that can be read are worth naming.
        known = ", ".join(s for s, f in FORMATS.items() if f.readable or not read)
        what = "readable formats" if read else "known"
        raise GraphFileError(
            f"{path}: unknown graph format {suffix or '(no suffix)'!r} ({what}: {known})"
        )
    if read and not fmt.readable:
        readable = ", ".join(s for s, f in FORMATS.items() if f.readable)
        raise GraphFileError(
            f"{path}: {fmt.summary} files are written, not read; read one of {readable}"
        )
    return fmt


def _module(fmt: GraphFormat) -> ModuleType:  # a format module: dumps(graph), loads(text, source=)
    return importlib.import_module(f"cogarch.graphio.{fmt.module}")


def dumps_graph(graph: nx.DiGraph, suffix: str) -> str:
    """The text of ``graph`` in the format of ``suffix`` (e.g. ``".mmd"``)."""
    return _module(graph_format("graph", suffix=suffix)).dumps(graph)


def loads_graph(text: str, suffix: str, *, source: str) -> nx.DiGraph:
    """Parse and validate a graph from ``text`` in the format of ``suffix`` (e.g. ``".json"``)."""
    reader = _module(graph_format(source, read=True, suffix=suffix))
    return validate(reader.loads(text.removeprefix("\ufeff"), source=source), source=source)


def read_graph(path: Path | str) -> nx.DiGraph:
    """Read, parse and validate the concept graph at ``path`` (format from the suffix)."""
    return read_graph_digest(path)[0]


def read_graph_digest(path: Path | str) -> tuple[nx.DiGraph, str]:
    """:func:`read_graph`, and the SHA-256 (hex) of the file's bytes from the same read: a
    checkpoint binds a warm-started run to the graph file it started from.

    One pass down: the format from the suffix (a drawing-only ``.dot`` is refused before the
    file is opened), the bytes, their digest, then the format's reader and the schema.
    """
    path = Path(path)
    reader = _module(graph_format(path, read=True))
    text = read_utf8(path, GraphFileError, max_bytes=MAX_BYTES)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()  # strict UTF-8: the same bytes
    graph = reader.loads(text.removeprefix("\ufeff"), source=str(path))
    return validate(graph, source=str(path)), digest


def write_graph(graph: nx.DiGraph, path: Path | str) -> None:
    """Write ``graph`` to ``path`` in the format of its suffix, atomically (all or nothing)."""
    path = Path(path)
    fmt = graph_format(path)
    try:  # what a writer writes, the readers read back: a graph they would refuse is not written
        validate(graph, source="the graph to write")
    except GraphFileError as exc:
        raise OutputError(f"cannot write {path}: {exc}") from None
    text = _module(fmt).dumps(graph)
    write_text_atomic(path, text)


__all__ = [
    "FORMATS",
    "GraphFormat",
    "dumps_graph",
    "graph_format",
    "loads_graph",
    "read_graph_digest",
    "read_graph",
    "validate",
    "write_graph",
]
