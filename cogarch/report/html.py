"""Self-contained HTML pages: escaping, embedded data, the page shell, the one chart library.

Every page is one file: styles, scripts and data inline, nothing fetched. A Content-Security-
Policy meta tag says so to the browser (``default-src 'none'``: no request of any kind, only the
inline scripts and styles), so a page opened from disk offline works, and a page that tried to
fetch something would fail loudly in the console instead of quietly phoning out.

User strings (scenario, agent, node and action names, file names) reach the page two ways,
both escaped: as text in the markup through :func:`esc`, and as data through :func:`data_script`,
a JSON island whose ``<``, ``>`` and ``&`` are ``\\u`` escapes, so no name can end the script
element or open a tag; the page's scripts put those strings into the document as text nodes
(``textContent``), never as markup.
"""

from __future__ import annotations

import html
import json
import re
from typing import Any

from cogarch.errors import UsageError

_SCRIPT_END = re.compile(r"</(script)", re.IGNORECASE)

#: What to install for the report commands.
INSTALL_HINT = "the report commands need plotly: pip install 'cogarch[report]'"

#: No requests at all: only the page's own inline scripts, styles and data: images.
CSP = (
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
    "img-src data:; font-src data:"
)

STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.2em auto;max-width:1280px;padding:0 1em;
color:#222}
h1{font-size:1.35em;margin:.2em 0}h2{font-size:1.1em;margin:1.2em 0 .4em}
table{border-collapse:collapse;margin:.4em 0}td,th{border:1px solid #ccc;padding:2px 8px;
text-align:left;vertical-align:top}th{background:#f3f3f3}
.num{text-align:right;font-variant-numeric:tabular-nums}
.note{color:#666;font-size:.9em}
.kv td:first-child{color:#555}
code{font-size:.95em}
"""


def esc(value: object) -> str:
    """``value`` as text safe anywhere in HTML markup (quotes too, for attributes)."""
    return html.escape(str(value), quote=True)


def dumps_safe(data: Any) -> str:
    """JSON that cannot end a ``<script>`` element or start markup inside one."""
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return (
        text.replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e")
        .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")
    )


def data_script(element_id: str, data: Any) -> str:
    """A JSON data island, read by the page's script with ``JSON.parse``."""
    return f'<script type="application/json" id="{esc(element_id)}">{dumps_safe(data)}</script>'


def plotly_js() -> str:
    """plotly.js, inline (the package ships it; nothing is downloaded)."""
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise UsageError(INSTALL_HINT) from None
    return str(get_plotlyjs())


def require_report_extra() -> None:
    """Exit 2 with the install hint before any work when plotly is missing."""
    try:
        import plotly  # noqa: F401
    except ImportError:
        raise UsageError(INSTALL_HINT) from None


def script(code: str) -> str:
    """An inline script; a ``</script`` inside it is split so it cannot end the element early
    (``<\\/`` means the same inside the JavaScript strings and regular expressions where it
    can occur)."""
    return "<script>" + _SCRIPT_END.sub(r"<\\/\g<1>", code) + "</script>"


def page(title: str, body: str, *, scripts: list[str], style: str = "") -> str:
    """The whole document: CSP, styles, the body markup, then the scripts (in order)."""
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{esc(title)}</title><style>{STYLE}{style}</style></head>\n<body>\n{body}\n"
        + "\n".join(scripts)
        + "\n</body></html>\n"
    )


def table(header: list[str], rows: list[list[str]], *, numeric: set[int] | None = None) -> str:
    """A table of already-escaped cells; ``numeric`` columns are right-aligned."""
    numeric = numeric or set()
    head = "".join(f"<th>{h}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(
            f'<td class="num">{c}</td>' if i in numeric else f"<td>{c}</td>"
            for i, c in enumerate(row)
        ) + "</tr>"
        for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
