"""One step of one agent as rich text: pains as bars, the plan as a chain, the action and why,
the outcome, and what was learned, highlighted.

The same renderables print in colour on a terminal and as plain text anywhere else (rich drops
the styles when the console is not a terminal), so a saved trace reads the same.
"""

from __future__ import annotations

from rich.text import Text

from cogarch.events import Learned, PainReading, StepEvent
from cogarch.trace.explain import compare_text, motive, short, why

BAR_WIDTH = 20
#: Q values shown for a TD-FALCON or Q-learning step.
TOP_Q = 3

REASON_STYLE = {
    "planned": "bold green",
    "exploring": "yellow",
    "curious": "magenta",
    "exploit": "bold green",
    "explore": "yellow",
    "random": "dim",
    "oracle": "cyan",
    "bored": "dim magenta",
}
LEARNED_STYLE = {
    "node": ("+", "bold green"),
    "edge": ("+", "bold green"),
    "abstract_pain": ("+", "bold magenta"),
    "weight": ("~", "yellow"),
    "bias": ("~", "yellow"),
    "category": ("*", "cyan"),
}


def plan_chain(plan: tuple[str, ...]) -> str:
    """``hunger <- Eat@Food <- Buy@Grocery``: what is served, then the goals serving it."""
    return " <- ".join(short(n) for n in plan)


def bar(value: float, scale: float, width: int = BAR_WIDTH) -> str:
    filled = 0 if scale <= 0 else round(width * min(max(value, 0.0), scale) / scale)
    return "█" * filled + "░" * (width - filled)


LABEL_WIDTH = 9  # "learned" plus two spaces: the column of the field names
VALUE_PREFIX = {"edge": "w=", "weight": "w=", "bias": "b=", "category": "#"}


def _field(text: Text, label: str, first: bool) -> None:
    """Start a line of field ``label`` (blank label on continuation lines)."""
    text.append("\n")
    text.append(f"  {label if first else '':<{LABEL_WIDTH}}", style="dim")


def pains_lines(text: Text, pains: tuple[PainReading, ...], winner: str | None) -> None:
    """Labelled bars, one line per pain, each against its threshold, the winner marked."""
    scale = max(1.0, *(p.value for p in pains))
    names = [short(p.name) for p in pains]
    width = max(len(n) for n in names)
    for i, (p, name) in enumerate(zip(pains, names, strict=True)):
        won = p.name == winner
        colour = "red" if p.primitive else "magenta"
        _field(text, "pains", i == 0)
        text.append(f"{name:<{width}} ", style="bold" if won else "")
        text.append(bar(p.value, scale), style=f"bold {colour}" if won else colour)
        text.append(f" {compare_text(p)}", style="bold" if won else "")
        if won:
            text.append(" ◀ winner", style="bold")


def learned_text(item: Learned) -> Text:
    mark, style = LEARNED_STYLE.get(item.kind, ("+", "bold"))
    kind = item.kind.replace("_", " ")
    # Subjects like "category 2" already name their kind (and number).
    named = item.subject.startswith(kind)
    text = Text(f"{mark} {item.subject}" if named else f"{mark} {kind} {item.subject}", style=style)
    if item.value is not None and not (named and item.kind == "category"):
        value = f"{item.value:g}" if item.kind == "category" else f"{item.value:.3g}"
        text.append(f" {VALUE_PREFIX.get(item.kind, '=')}{value}", style=style)
    # A detail that only repeats the subject ("goal", "relieves") is noise.
    if item.detail and item.detail.lower() not in item.subject.lower():
        text.append(f" ({item.detail})", style="dim")
    return text


def q_text(q_values: tuple[tuple[str, float], ...], chosen: str) -> Text:
    text = Text()
    for i, (action, q) in enumerate(q_values[:TOP_Q]):
        if i:
            text.append(" | ", style="dim")
        text.append(f"{action} {q:.3f}", style="bold" if action == chosen else "")
    return text


def render_step(event: StepEvent) -> Text:
    """Everything one step shows, as one rich Text (a head line, then indented fields)."""
    text = Text(f"step {event.step}", style="bold")
    text.append(f"  {event.agent}  ", style="dim")
    text.append(event.action, style="bold")
    kind = motive(event)
    text.append(f"  {kind}", style=REASON_STYLE.get(kind, ""))
    if event.pains:
        pains_lines(text, event.pains, event.winner)
    elif event.winner is not None:
        _field(text, "winner", True)
        text.append(short(event.winner))
    reason = why(event)
    if reason:
        _field(text, "why", True)
        text.append(reason, style="italic")
    if event.plan:
        _field(text, "plan", True)
        text.append(plan_chain(event.plan), style="green")
    if event.q_values:
        _field(text, "Q", True)
        text.append_text(q_text(event.q_values, event.action))
    _field(text, "did", True)
    text.append(event.action, style="bold")
    text.append(f" ({kind})", style=REASON_STYLE.get(kind, ""))
    text.append(f" -> {event.outcome or 'nothing'}")
    if event.td_error is not None or event.categories is not None:
        parts = []
        if event.td_error is not None:
            parts.append(f"error {event.td_error:+.4f}")
        if event.categories is not None:
            parts.append(f"{event.categories} categories")
        _field(text, "TD", True)
        text.append(", ".join(parts))
    for i, item in enumerate(event.learned):
        _field(text, "learned", i == 0)
        text.append_text(learned_text(item))
    return text
