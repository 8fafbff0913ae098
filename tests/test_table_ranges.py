"""Table ranges (issue 15 item 7): a point of a tabulated aircraft outside the breakpoints of a
table is marked in the CSV (column 'extrapolated') and named in a warning.

References are the breakpoints read here from the CSV files themselves (CX: alpha -10..45 deg,
elevator -24..24 deg; thrust tables: Mach 0..1) and the ISA-like speed of sound of Stevens &
Lewis' ADC routine at sea level (1116.4 ft/s; Mach = V / a).
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from conftest import EXAMPLES, warning_problems

DEG = math.pi / 180
DATA = EXAMPLES / "f16" / "data" / "f16-stevens-lewis"


def _csv_axes(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    cols = [float(v) for v in rows[0][1:]]
    rws = [float(r[0]) for r in rows[1:]]
    return (min(rws), max(rws)), (min(cols), max(cols))


@pytest.fixture(scope="module")
def f16():
    from krit_cli.models.aircraft.tabulated import load_tabulated_model

    return load_tabulated_model(EXAMPLES / "f16" / "f16_stevens_lewis.yaml")


def _point(m, alpha_deg, V):
    x = m.state_vector()
    x[m.state_index("alpha")] = alpha_deg * DEG
    x[m.state_index("V")] = V
    p = m.param_vector({"elevator": -0.7588, "throttle": 0.1385, "altitude": 0.0, "xcg": 0.35})
    return x, p


def test_ranges_come_from_the_tables(f16):
    (el_lo, el_hi), (a_lo, a_hi) = _csv_axes(DATA / "tables-daveml" / "CX.csv")
    assert f16.extras["table_ranges"]["CX"] == [("elevator[deg]", el_lo, el_hi), ("alpha[deg]", a_lo, a_hi)]
    (m_lo, m_hi), _ = _csv_axes(DATA / "engine" / "thrust_idle_lbf.csv")
    assert f16.extras["table_ranges"]["T_idle"][0] == ("mach", m_lo, m_hi) and m_hi == 1.0


def test_out_of_range_alpha_and_mach(f16):
    from krit_cli.models.aircraft.table_ranges import out_of_range, range_warnings

    assert out_of_range(f16, *_point(f16, 2.115, 502.0)) == []
    hi_alpha = out_of_range(f16, *_point(f16, 50.0, 502.0))
    assert {h.table for h in hi_alpha} >= {"CX", "CZ0", "Cm0", "Cmq"}
    assert all(h.axis == "alpha[deg]" and h.value == pytest.approx(50.0) and h.hi == 45.0 for h in hi_alpha)
    fast = out_of_range(f16, *_point(f16, 2.0, 1.3 * 1116.4))
    assert {h.table for h in fast} == {"T_idle", "T_mil", "T_max"}
    assert all(h.value == pytest.approx(1.3, rel=2e-3) for h in fast)
    (w,) = range_warnings(f16, [("row 1", fast)])
    assert "mach" in w and "T_idle" in w and "row 1" in w and "0..1" in w and "\n" not in w


def test_branches_csv_marks_extrapolated_points(cli, tmp_path):
    out = tmp_path / "f16"
    r = cli("run", EXAMPLES / "f16" / "f16_elevator_continuation.yaml", "--out", out, "--quiet",
            "--set", "continuation.range=[-20,10]", "--set", "continuation.max_points=400")
    rows = list(csv.DictReader(open(out / "branches.csv", newline="")))
    alpha = np.array([float(x["alpha [deg]"]) for x in rows])
    has_cx = np.array(["CX" in x["extrapolated"].split(";") for x in rows])
    outside = (alpha < -10 - 1e-9) | (alpha > 45 + 1e-9)
    assert outside.any() and np.array_equal(has_cx, outside)
    assert "alpha reaches" in r.stderr and "CX" in r.stderr
    man = json.loads((out / "manifest.json").read_text())
    # each warning one short line naming an action; the long text in the manifest
    assert not warning_problems("\n".join(f"warning: {w}" for w in man["warnings"]))
    assert any("CX" in d and "column 'extrapolated'" in d for e in man["warnings_detail"] for d in e["detail"])
