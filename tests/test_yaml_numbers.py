"""Scalars are read as a YAML 1.2 reader reads them (issue 14, item 11).

PyYAML implements YAML 1.1: ``-010`` is octal -8, ``1:30`` is sexagesimal 90, ``yes`` is
true, and ``1.0e6`` (no exponent sign) is a string. A JSON-Schema-aware editor and any
YAML 1.2 reader see -10, the string "1:30", the string "yes" and the number 1e6. krit reads
1.2 and refuses the forms the two versions read differently, with the location.
"""

from __future__ import annotations

import math

import pytest

from krit_cli.schema import StudyError, load_study
from krit_cli.schema.loader import parse_override, parse_yaml


def _value(text):
    data, _ = parse_yaml(f"v: {text}\n", "f.yaml")
    return data["v"]


@pytest.mark.parametrize("text, value", [
    ("1.0e6", 1.0e6), ("1e6", 1.0e6), ("1E-3", 1e-3), ("-2.5e+3", -2500.0), (".5", 0.5), ("5.", 5.0),
    ("-10", -10), ("+7", 7), ("0", 0), ("-0", 0), ("0o17", 15), ("0x1F", 31), ("0.25", 0.25),
    ("true", True), ("False", False), ("TRUE", True), ("null", None), ("~", None),
])
def test_yaml_12_numbers_and_booleans(text, value):
    got = _value(text)
    assert got == value and type(got) is type(value), (text, got)


@pytest.mark.parametrize("text", [".inf", "+.inf", "-.Inf", ".nan"])
def test_yaml_12_special_floats(text):
    got = _value(text)
    assert isinstance(got, float) and (math.isnan(got) if "nan" in text else math.isinf(got))


@pytest.mark.parametrize("text", ["2001-12-14", "0b101x", "1_0x", "=", "y", "n", "NULL_", "0o19"])
def test_yaml_12_strings(text):
    assert _value(text) == text


@pytest.mark.parametrize("text, fragment", [
    ("-010", "YAML 1.1 reads it as the octal number -8"),
    ("010", "YAML 1.1 reads it as the octal number 8"),
    ("1:30", None),  # handled below: a string in 1.2, 90 in 1.1 -> refused
    ("yes", "YAML 1.1 reads it as true"),
    ("No", "YAML 1.1 reads it as false"),
    ("on", "YAML 1.1 reads it as true"),
    ("OFF", "YAML 1.1 reads it as false"),
    ("0b101", "YAML 1.1 reads it as the number 5"),
    ("1_000", "YAML 1.1 reads it as the number 1000"),
    ("1_000.5", "YAML 1.1 reads it as the number 1000.5"),
    ("190:20:30", "YAML 1.1 reads it as the sexagesimal number 685230"),
])
def test_yaml_11_only_forms_refused_with_location(text, fragment):
    with pytest.raises(StudyError) as info:
        parse_yaml(f"a: 1\nv: {text}\n", "f.yaml")
    msg = info.value.messages[0]
    assert msg.startswith("f.yaml:2:4: v: "), msg
    assert "YAML 1.1" in msg and "YAML 1.2" in msg
    if fragment:
        assert fragment in msg, msg
    assert parse_yaml(f"v: '{text}'\n", "f.yaml")[0]["v"] == text  # quoted: a string for every reader


def test_yaml_11_key_refused():
    with pytest.raises(StudyError) as info:
        parse_yaml("a:\n  on: 1\n", "f.yaml")
    assert info.value.messages[0].startswith("f.yaml:2:3: a: ")


def test_set_override_read_as_yaml_12():
    assert parse_override("continuation.newton_tol=1.0e-9")[1] == 1e-9
    assert parse_override("parameters.k=1e3")[1] == 1000.0
    with pytest.raises(StudyError) as info:
        parse_override("detect.hopf=yes")
    assert info.value.messages[0].startswith("--set detect.hopf=yes: ") and "YAML 1.1" in info.value.messages[0]
    with pytest.raises(StudyError):
        parse_override("parameters.k=-010")


def test_study_with_exponent_without_sign_is_a_number(tmp_path):
    # the JSON Schema says number, a 1.2 editor reads a number; PyYAML 1.1 read a string
    p = tmp_path / "s.yaml"
    p.write_text("kind: continuation\nmodel: pitchfork\ncontinuation: {parameter: mu, range: [-1, 1], "
                 "newton_tol: 1.0e-9, state_bound: 1e6}\nstart: {state: {x: 0}}\n")
    s = load_study(p).study
    assert s.continuation.newton_tol == 1e-9 and s.continuation.state_bound == 1e6


def test_study_with_octal_looking_parameter_refused(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("kind: continuation\nmodel: pitchfork\ncontinuation: {parameter: mu, range: [-1, 1], "
                 "start_value: -010}\nstart: {state: {x: 0}}\n")
    with pytest.raises(StudyError) as info:
        load_study(p)
    assert info.value.messages[0].startswith(f"{p}:3:")
    assert "continuation.start_value" in info.value.messages[0]
