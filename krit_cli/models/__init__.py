"""Model registry.

Built-in models live in the modules of this package; each registers a factory with
:func:`register_model`. Modules are discovered automatically, so adding a model is
adding a module (no list to edit). A study names a built-in model by its registry
name, or a user model file by path (see :mod:`krit_cli.models.user`).
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path
from typing import Callable

from .base import Model, Quantity, interface_unit, to_interface, to_internal

_FACTORIES: dict[str, Callable[[], Model]] = {}
_CACHE: dict[str, Model] = {}
_NOT_MODEL_MODULES = {"base", "user"}
_REGISTER_CALL = re.compile(r"""@register_model\(\s*["']([A-Za-z0-9_.-]+)["']\s*\)""")
_index: dict[str, str] | None = None


def register_model(name: str):
    """Decorator registering a zero-argument factory that builds the model ``name``."""

    def decorate(factory: Callable[[], Model]):
        if name in _FACTORIES and _FACTORIES[name] is not factory:
            raise ValueError(f"model name '{name}' registered twice")
        _FACTORIES[name] = factory
        return factory

    return decorate


def _module_index() -> dict[str, str]:
    """Model name -> module name, read from the ``@register_model("...")`` lines of the sources.

    Reading the source text instead of importing every module keeps start-up fast:
    only the module of the requested model is imported (and its numba code loaded).
    """
    global _index
    if _index is None:
        _index = {}
        here = Path(__file__).parent
        for info in pkgutil.walk_packages(__path__, prefix=f"{__name__}."):
            short = info.name.rsplit(".", 1)[-1]
            if info.ispkg or short in _NOT_MODEL_MODULES or short.startswith("_"):
                continue
            source = here.joinpath(*info.name.split(".")[2:]).with_suffix(".py")
            for name in _REGISTER_CALL.findall(source.read_text(encoding="utf-8")):
                _index[name] = info.name
    return _index


def builtin_names() -> list[str]:
    """Names of all built-in models, sorted."""
    return sorted(_module_index())


def get_model(name: str) -> Model:
    """The built-in model ``name`` (built once per process; imports only its module)."""
    index = _module_index()
    if name not in index:
        raise KeyError(f"unknown model '{name}'; built-in models: {', '.join(sorted(index))}")
    if name not in _CACHE:
        importlib.import_module(index[name])
        if name not in _FACTORIES:
            raise RuntimeError(f"module {index[name]} did not register model '{name}'")
        _CACHE[name] = _FACTORIES[name]()
    return _CACHE[name]


__all__ = [
    "Model",
    "Quantity",
    "register_model",
    "builtin_names",
    "get_model",
    "interface_unit",
    "to_interface",
    "to_internal",
]
