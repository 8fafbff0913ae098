"""Study schemas (one module per kind, auto-discovered) and the located YAML loader."""

from .loader import LoadedStudy, StudyError, load_study
from .registry import get_study_class, register_study, study_kinds


JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
#: fields the loader fills in before validation (``name``: the file's stem), so not required in a file
LOADER_DEFAULTS = ("name",)


def _study_schema(schema: dict, kind: str) -> dict:
    """A study class's schema as a file sees it: a title naming the kind, loader-filled fields optional."""
    schema["title"] = f"krit {kind} study"
    req = [r for r in schema.get("required", []) if r not in LOADER_DEFAULTS]
    schema["required"] = ["kind"] + [r for r in req if r != "kind"]  # the loader selects the class by kind
    if "name" in schema.get("properties", {}):
        schema["properties"]["name"]["description"] = "study name (default: the study file's name without .yaml)"
    return schema


def json_schema(kind: str | None = None) -> dict:
    """JSON Schema (draft 2020-12) of one study kind, or of all kinds (a ``oneOf`` keyed on ``kind``)."""
    kinds = [kind] if kind is not None else study_kinds()
    if len(kinds) == 1:
        out = _study_schema(get_study_class(kinds[0]).model_json_schema(), kinds[0])
        return {"$schema": JSON_SCHEMA_DIALECT, **out}
    from typing import Annotated, Union

    from pydantic import Field, TypeAdapter

    classes = {k: get_study_class(k) for k in kinds}
    union = Union[tuple(classes.values())]  # type: ignore[valid-type]
    out = TypeAdapter(Annotated[union, Field(discriminator="kind")]).json_schema()
    for k, cls in classes.items():
        if cls.__name__ in out.get("$defs", {}):
            _study_schema(out["$defs"][cls.__name__], k)
    return {"$schema": JSON_SCHEMA_DIALECT, "title": "krit study (any kind)",
            "description": "A krit study file; 'kind' selects the schema: " + ", ".join(kinds), **out}


__all__ = ["LoadedStudy", "StudyError", "load_study", "get_study_class", "register_study", "study_kinds", "json_schema"]
