"""Lazy re-exports for the ``__init__`` of a numerics package (PEP 562).

A package names its public functions without importing their modules: the numba code of a
module is loaded from the cache only when one of its names is first used, so importing
``krit_cli.numerics.core`` for a signature does not load the collocation kernels.
"""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, str]):
    """``__getattr__`` and ``__dir__`` for ``package`` resolving ``name -> .module`` on first use."""

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(module, package), name)

    def __dir__():
        return sorted(exports)

    return __getattr__, __dir__
