"""One registry of the study kinds per layer (schema classes, runners, reports): ``kind`` -> object,
filled by decorators in the modules of a package, imported on first use (pkgutil), so that adding a
kind edits no list."""

from __future__ import annotations

import importlib
import pkgutil


class KindRegistry:
    """``kind`` -> object for the modules of ``package`` (those in ``skip`` and ``_private`` ones are
    not kind modules). ``duplicate`` and ``missing`` are the error messages, with ``{kind}`` and
    (``missing``) ``{known}`` fields."""

    def __init__(self, package: str, duplicate: str, missing: str, skip=()):
        self.package, self.duplicate, self.missing, self.skip = package, duplicate, missing, set(skip)
        self.items: dict = {}
        self._discovered = False

    def add(self, kind: str, obj):
        """Register ``obj`` under ``kind`` (ValueError if another object has it) and return it."""
        if kind in self.items and self.items[kind] is not obj:
            raise ValueError(self.duplicate.format(kind=kind))
        self.items[kind] = obj
        return obj

    def register(self, kind: str):
        """Decorator: register the decorated object under ``kind``."""
        return lambda obj: self.add(kind, obj)

    def discover(self) -> None:
        """Import every kind module of the package once (their decorators register them)."""
        if self._discovered:
            return
        package = importlib.import_module(self.package)
        for info in pkgutil.iter_modules(package.__path__):
            if info.name not in self.skip and not info.name.startswith("_"):
                importlib.import_module(f"{self.package}.{info.name}")
        self._discovered = True

    def get(self, kind: str):
        """The object of ``kind`` (KeyError naming the known kinds otherwise)."""
        self.discover()
        if kind not in self.items:
            raise KeyError(self.missing.format(kind=kind, known=", ".join(sorted(self.items))))
        return self.items[kind]

    def kinds(self) -> list[str]:
        """Registered kinds, sorted."""
        self.discover()
        return sorted(self.items)
