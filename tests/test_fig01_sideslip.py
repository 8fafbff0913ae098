"""Figure 1: "The dependence of roll- and yaw-moment coefficients on sideslip in the region with
C_l_beta > 0 is nonlinear" (docs/aircraft.md, row "figure 1"). The built-in fighter's C_l_beta(alpha, 0)
is positive above alpha = 57.1 deg (inside the 0..90 deg of studies/fig01_derivatives.yaml); there
C_l(beta) and C_n(beta) bend over beyond |beta| = 4 deg (spin-region terms clb_swn, cnb_swn, bet_sw0, bet_sw). Checked by
central differences of the model's own coefficients (aero_coefficients_entry) and through the
study studies/fig01_sideslip.yaml (sweep in beta at alpha = 65 deg)."""

import csv
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import STUDIES
from krit_cli.models import get_model
from krit_cli.models.aircraft.fighter import aero_coefficients_entry

DEG = math.pi / 180.0


def _clcn(alpha_deg, beta_deg):
    m = get_model("fighter_open")
    p = m.param_vector({"asym_at_beta0": 0.0})
    out = np.empty(6)
    aero_coefficients_entry(np.array([alpha_deg * DEG, beta_deg * DEG, 0.0, 0.0, 0.0, 0.0, 1.0]),
                            np.array([-25 * DEG, 0.0, 0.0, 0.0]), p, m.extras["aero_offset"], out)
    return out[3], out[5]


def _slope(alpha_deg, beta_deg, h=1e-3):
    a = np.array(_clcn(alpha_deg, beta_deg + h / DEG))
    b = np.array(_clcn(alpha_deg, beta_deg - h / DEG))
    return (a - b) / (2 * h)  # per rad


@pytest.mark.parametrize("alpha_deg", [65.0, 75.0, 85.0])
def test_roll_and_yaw_moments_are_nonlinear_in_sideslip_where_c_l_beta_is_positive(alpha_deg):
    clb0, cnb0 = _slope(alpha_deg, 0.0)
    assert clb0 > 0  # the region C_l_beta > 0 (measured +0.010 per rad on the spin plateau)
    assert np.allclose(_slope(alpha_deg, 3.5), (clb0, cnb0), atol=1e-9)  # linear (dead zone) up to 4 deg
    for beta in (15.0, 20.0, -20.0):
        clb, cnb = _slope(alpha_deg, beta)
        # the local slopes at 15..20 deg differ from those at beta = 0 by more than 0.15 per rad
        # (measured: C_l_beta -0.19, C_n_beta -0.10 per rad beyond 14 deg, +0.01 / +0.2 up to 4 deg): far from linear
        assert clb < clb0 - 0.15 and cnb < cnb0 - 0.15
    # the secant C_n(20 deg)/20 deg has the opposite sign to C_n_beta(0): C_n(beta) turns over
    cl20, cn20 = _clcn(alpha_deg, 20.0)
    assert cn20 * cnb0 < 0 and abs(cl20) > 0.05


def test_fig01_sideslip_study_matches_the_model(tmp_path):
    out = tmp_path / "fig01b"
    r = CliRunner().invoke(__import__("krit_cli.cli", fromlist=["app"]).app,
                           ["run", str(STUDIES / "fig01_sideslip.yaml"), "--out", str(out)])
    assert r.exit_code == 0, r.stdout
    with open(out / "sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    beta = np.array([float(x["beta [deg]"]) for x in rows])
    assert len(beta) == 241 and beta[0] == -30 and beta[-1] == 30
    for i in (0, 60, 120, 150, 240):
        cl, cn = _clcn(65.0, beta[i])
        assert float(rows[i]["C_l"]) == pytest.approx(cl, rel=1e-12, abs=1e-15)
        assert float(rows[i]["C_n"]) == pytest.approx(cn, rel=1e-12, abs=1e-15)
    slope_cl = np.array([float(x["C_l_beta [1/rad]"]) for x in rows])
    assert slope_cl[120] == pytest.approx(0.01, abs=1e-6) and slope_cl.min() < -0.25
