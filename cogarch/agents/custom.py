"""Agents of one's own, named on the command line as ``package.module:Class``.

The module is imported (the current folder is searched too, as ``python -m`` does), the class
checked for the agent protocol (``reset``, ``act``, ``learn``, a ``name``), and its parameters
taken from its ``Params`` attribute (a :class:`~cogarch.agents.base.AgentParams` subclass) when
it has one. docs/agents.md describes the protocol.
"""

from __future__ import annotations

import functools
import importlib
import os
import re
import sys

from cogarch.agents.base import AgentParams, NoParams
from cogarch.errors import FieldError

_PATH = re.compile(r"[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_]\w*")
#: What an agent class must have (docs/agents.md).
PROTOCOL = ("reset", "act", "learn")


def is_path(name: str) -> bool:
    """Whether an agent name is a ``package.module:Class`` path (built-in names have no ``:``)."""
    return ":" in name


@functools.cache
def load(path: str) -> tuple[type, type[AgentParams], bool]:
    """(class, parameter class, whether the class takes the parameters) of agent ``path``."""
    if not _PATH.fullmatch(path):
        raise FieldError("agent", f"{path!r}: expected a built-in name or package.module:Class")
    module_name, _, class_name = path.partition(":")
    module = _import(path, module_name)
    cls = getattr(module, class_name, None)
    if not isinstance(cls, type):
        raise FieldError("agent", f"{path!r}: module {module_name} has no class {class_name}")
    missing = [m for m in PROTOCOL if not callable(getattr(cls, m, None))]
    if missing or not isinstance(getattr(cls, "name", None), str):
        what = ", ".join([*missing, *([] if isinstance(getattr(cls, "name", None), str)
                                      else ["a str attribute name"])])
        raise FieldError(
            "agent", f"{path!r}: {class_name} is not an agent (missing {what}; see docs/agents.md)"
        )
    params = getattr(cls, "Params", None)
    if params is None:
        return cls, NoParams, False
    if not (isinstance(params, type) and issubclass(params, AgentParams)):
        raise FieldError(
            "agent", f"{path!r}: {class_name}.Params must subclass cogarch.agents.base.AgentParams"
        )
    return cls, params, True


def _import(path: str, module_name: str) -> object:
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        top = module_name.split(".")[0]
        here = os.getcwd()
        if exc.name is None or exc.name.split(".")[0] != top or here in sys.path:
            raise FieldError("agent", f"{path!r}: cannot import {module_name}: {exc}") from None
        sys.path.insert(0, here)  # like python -m: the current folder's packages
        return _import(path, module_name)
    except Exception as exc:  # noqa: BLE001 - the user's module failed while importing
        raise FieldError(
            "agent", f"{path!r}: importing {module_name} failed: {type(exc).__name__}: {exc}"
        ) from None
