"""``--help`` as a user reads it: ``--steps STEPS``, ``FILE...``, ``[SCENARIO]``.

typer tags every option with its Python type (``--quiet -q <bool>``, ``--steps <int>``) and
writes arguments as ``{FILE...}...`` or ``[[SWEEP.yaml]]``. :func:`tidy_help` walks the built
click command once, before it runs, and gives every option taking a value a metavar named after
the option and every argument the usual click spelling, and every subcommand its whole first
sentence as its one-line help (click's own cuts it with "..." to fit 80 columns).
"""

from __future__ import annotations

from typing import Any

# typer may build its commands on its own copy of click: test by duck type, not by class.

#: The metavar of an option is the last word of its long name, upper-cased (``--trace-file``
#: -> FILE), except where that word says nothing.
METAVAR = {
    "--out": "PATH",
    "--seeds": "K",
    "--steps": "N",
    "--workers": "N",
    "--seed": "S",
    "--mode": "normal|graded",
    "--backend": "local|dask",
    "--trace-level": "all|events",
    "--trace-steps": "A:B",
    "--set": "KEY=VALUE",
    "--plot": "PNG",
    "--checkpoint": "FILE",
    "--resume": "FILE",
    "--load-graph": "FILE",
    "--save-graph": "FILE",
    "--work": "DIR",
    "--docs": "DIR",
    "--connect-timeout": "SECONDS",
    "--scheduler": "ADDRESS",
}


def _metavar(option: Any) -> str:
    long = max(option.opts, key=len)
    return METAVAR.get(long, long.lstrip("-").rsplit("-", 1)[-1].upper())


def _argument_usage(argument: Any) -> str:
    name = (argument.metavar or argument.name or "ARG").strip("[]{}.")
    name = name if name.endswith((".yaml", ".jsonl", ".json")) else name.upper()
    text = f"{name}..." if argument.nargs != 1 else name
    return text if argument.required else f"[{text}]"


def tidy_help(command: Any) -> None:
    """Set metavars on ``command`` and all its subcommands (in place)."""
    for param in command.params:
        kind = getattr(param, "param_type_name", "")
        if kind == "option":
            if not param.is_flag and not param.count and param.metavar is None:
                param.metavar = _metavar(param)
        elif kind == "argument":
            usage = _argument_usage(param)
            shown = usage.strip("[]")
            # Instance attributes shadow typer's methods: one name, no type tag, click's form.
            _set(param, "_usage_display_name", lambda usage=usage: usage)
            _set(param, "_rich_display_name", lambda shown=shown: shown)
            _set(param, "display_type_rich", lambda ctx: None)
            _set(param, "make_metavar", lambda *args, usage=usage: usage)
    subs = getattr(command, "commands", None)
    if subs is None:
        return
    # A lazy mapping (the root's) walks only what it has built: the rest is tidied on load.
    for sub in subs.loaded() if hasattr(subs, "loaded") else subs.values():
        if not sub.short_help and sub.help:
            # click cuts a derived one-line help with "..." at 80 columns: give it whole.
            sub.short_help = summary(sub.help)
        tidy_help(sub)


def summary(text: str) -> str:
    """The one-line help of a command: the first sentence of its help, on one line."""
    first = " ".join(text.split("\n\n", 1)[0].split())
    end = first.find(". ")
    return first if end < 0 else first[: end + 1]


def _set(obj: Any, name: str, value: Any) -> None:
    if hasattr(obj, name):
        setattr(obj, name, value)
