"""Registry of study kinds: ``kind`` -> pydantic study class.

A study module decorates its class with :func:`register_study`; the modules of
:mod:`krit_cli.schema` are discovered with pkgutil, so adding a kind edits no list.
"""

from __future__ import annotations

from ..kinds import KindRegistry

_STUDIES = KindRegistry("krit_cli.schema", "study kind '{kind}' registered twice",
                        "unknown study kind '{kind}'; known kinds: {known}", skip={"registry", "loader", "common"})


def register_study(cls):
    """Class decorator: register a study class under its ``kind`` literal default."""
    kind = cls.model_fields["kind"].default
    if not isinstance(kind, str):
        raise TypeError(f"{cls.__name__}.kind needs a string default (the kind literal)")
    return _STUDIES.add(kind, cls)


def study_kinds() -> list[str]:
    """Registered study kinds, sorted."""
    return _STUDIES.kinds()


def get_study_class(kind: str):
    """The study class of ``kind`` (KeyError naming the known kinds otherwise)."""
    return _STUDIES.get(kind)
