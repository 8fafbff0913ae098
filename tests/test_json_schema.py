"""The JSON Schema of the study kinds (issue 15 item 13): a standard validator (the ``jsonschema``
package, draft 2020-12) accepts the schema itself and every shipped study file, read by a plain
YAML 1.2 reader (PyYAML with the YAML 1.2 core-schema float rule, as an editor would), and
refuses a study with an unknown key or a wrong type. Fields the loader fills in (``name``) are
not required."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from conftest import EXAMPLES, STUDIES

jsonschema = pytest.importorskip("jsonschema")

_FLOAT_12 = re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$|^[-+]?\.(inf|Inf|INF)$|^\.(nan|NaN|NAN)$")


class _Yaml12Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2's float rule (``1e-3`` and ``1.0e4`` are numbers)."""


_Yaml12Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))


def _shipped_studies() -> list[Path]:
    files = sorted(STUDIES.glob("*.yaml")) + sorted(EXAMPLES.rglob("*.yaml"))
    return [f for f in files if "kind" in (yaml.load(f.read_text(), Loader=_Yaml12Loader) or {})]


@pytest.fixture(scope="module")
def validator():
    from krit_cli.schema import json_schema

    schema = json_schema()
    cls = jsonschema.validators.validator_for(schema)
    assert cls is jsonschema.Draft202012Validator
    cls.check_schema(schema)
    return cls(schema)


def test_schema_has_dialect_and_titles():
    from krit_cli.schema import json_schema, study_kinds

    full = json_schema()
    assert full["$schema"] == "https://json-schema.org/draft/2020-12/schema" and full["title"]
    for kind in study_kinds():
        s = json_schema(kind)
        assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert s["title"] == f"krit {kind} study"
        assert "name" not in s["required"] and "kind" in s["required"]
        assert "name" in s["properties"]


def test_every_shipped_study_validates(validator):
    files = _shipped_studies()
    assert len(files) >= 20
    for f in files:
        data = yaml.load(f.read_text(), Loader=_Yaml12Loader)
        errors = [f"{list(e.absolute_path)}: {e.message[:200]}" for e in validator.iter_errors(data)]
        assert not errors, f"{f}: {errors}"


def test_study_without_name_validates_and_bad_ones_do_not(validator):
    base = {"kind": "continuation", "model": "lorenz",
            "continuation": {"parameter": "r", "range": [0, 30]}, "start": {"state": {"x": 0}}}
    assert validator.is_valid(base)
    assert not validator.is_valid({**base, "continuation": {**base["continuation"], "foo": 1}})
    assert not validator.is_valid({**base, "continuation": {**base["continuation"], "ds": "fast"}})
    assert not validator.is_valid({k: v for k, v in base.items() if k != "kind"})
