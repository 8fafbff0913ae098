"""Inputs that passed validation and then failed late or meant something else (issue 14,
items 5 and 14): size bounds in the schema, alias bombs, blame of --set, empty lists."""

from __future__ import annotations

import time

import pytest

from conftest import STUDIES
from krit_cli.schema import StudyError, load_study
from krit_cli.schema.loader import parse_yaml

PITCHFORK = STUDIES / "pitchfork.yaml"


@pytest.mark.parametrize("override, fragment", [
    ("continuation.max_points=1e12", "less than or equal to 1000000"),
    ("continuation.max_points=12345678901234567890", "less than or equal to 1000000"),
    ("output.dpi=100000", "less than or equal to 1200"),
    ("continuation.max_newton_iter=1000000000000", "less than or equal to 100"),
    ("branch_switching.max_branches=99999999", "less than or equal to 1000"),
])
def test_sizes_bounded_in_schema(override, fragment):
    with pytest.raises(StudyError) as info:
        load_study(PITCHFORK, [override])
    msg = info.value.messages[0]
    assert msg.startswith(f"--set {override}: ") and fragment in msg, msg


def test_size_bound_cli_exit_2_before_work(cli, tmp_path):
    out = tmp_path / "o"
    r = cli("run", PITCHFORK, "--out", out, "--quiet", "--set", "output.dpi=100000")
    assert r.exit_code == 2 and "output.dpi" in r.stderr and "1200" in r.stderr
    assert not out.exists()


def test_integrator_step_budget_bounded(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text((STUDIES / "vdp_time_history.yaml").read_text())
    with pytest.raises(StudyError) as info:
        load_study(p, ["integrator.max_steps=100000000000000000000"])
    assert "integrator.max_steps" in info.value.messages[0] and "1000000000" in info.value.messages[0]


def test_billion_laughs_rejected_fast():
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 9) + "]")
    t0 = time.perf_counter()
    with pytest.raises(StudyError) as info:
        parse_yaml("\n".join(lines) + "\n", "bomb.yaml")
    assert time.perf_counter() - t0 < 2.0
    assert "more than 200000 values" in info.value.messages[0] and info.value.messages[0].startswith("bomb.yaml:")


def test_small_aliases_still_work():
    data, _ = parse_yaml("a: &x [1, 2]\nb: *x\nc: {<<: {k: 1}, j: 2}\n", "f.yaml")
    assert data == {"a": [1, 2], "b": [1, 2], "c": {"k": 1, "j": 2}}


@pytest.mark.parametrize("override", ["contination.range=[0,1]", "continuation.rnage=[0,1]", "plott.states=[x]"])
def test_set_error_on_bad_path_blames_the_option(override):
    with pytest.raises(StudyError) as info:
        load_study(PITCHFORK, [override])
    msg = info.value.messages[0]
    assert msg.startswith(f"--set {override}: ") and "unknown key" in msg, msg
    assert "pitchfork.yaml:1:1" not in msg


def test_empty_plot_states_is_an_error_not_all_states(tmp_path):
    with pytest.raises(StudyError) as info:
        load_study(PITCHFORK, ["plot.states=[]"])
    assert "plot.states" in info.value.messages[0] and "at least 1 item" in info.value.messages[0]


def test_folder_as_model_file(tmp_path):
    (tmp_path / "m.py").mkdir()
    p = tmp_path / "s.yaml"
    p.write_text("kind: continuation\nmodel: {file: m.py}\ncontinuation: {parameter: mu, range: [0, 1]}\n"
                 "start: {state: {x: 0}}\n")
    with pytest.raises(StudyError) as info:
        load_study(p)
    assert "is a directory, not a model file" in info.value.messages[0]
    assert info.value.messages[0].startswith(f"{p}:2:")
