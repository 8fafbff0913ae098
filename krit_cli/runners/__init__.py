"""Runners: one module per study kind, registered with :func:`register_runner`.

``run(loaded, progress) -> result``: ``loaded`` is a :class:`krit_cli.schema.LoadedStudy`
(study + model), ``progress(stage, done, total)`` a callback; runners never write files.
Modules of this package are discovered automatically.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from typing import Callable

Progress = Callable[[str, int, int], None]


@dataclass(kw_only=True)
class StudyResult:
    """What every runner's result carries besides its own data: ``failures`` (numerical
    failures: the CLI exits 1 after writing the report), ``warnings`` and ``timings`` [s]."""

    warnings: list[str] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.failures

_RUNNERS: dict[str, Callable] = {}
_discovered = False


def register_runner(kind: str):
    def decorate(fn):
        if kind in _RUNNERS and _RUNNERS[kind] is not fn:
            raise ValueError(f"runner for kind '{kind}' registered twice")
        _RUNNERS[kind] = fn
        return fn

    return decorate


def _discover() -> None:
    global _discovered
    if not _discovered:
        for info in pkgutil.iter_modules(__path__):
            if not info.name.startswith("_"):
                importlib.import_module(f"{__name__}.{info.name}")
        _discovered = True


def get_runner(kind: str) -> Callable:
    _discover()
    if kind not in _RUNNERS:
        raise KeyError(f"no runner for study kind '{kind}' (known: {', '.join(sorted(_RUNNERS))})")
    return _RUNNERS[kind]


def no_progress(stage: str, done: int, total: int) -> None:
    """Progress callback that does nothing."""
