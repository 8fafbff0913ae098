"""No trim that is not physical (issue 15 item 6): angle unknowns are wrapped and bounded
(theta, beta in [-90, 90] deg; alpha, phi reported in (-180, 180] deg), and a chained row that
sticks is solved again from the study's guess.

Reference: level flight of the built-in fighter at 150 m/s, 3000 m, wings level, beta = 0:
gamma = 0 means theta = alpha; the trim from a guess of theta = 8 deg is the reference for the
same trim from guesses one or two turns away (-550, 728 deg) or inverted (170 deg).
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

DEG = math.pi / 180
FREE = ["alpha", "theta", "beta", "phi_s", "da", "dr", "thrust"]


def _trim(theta_guess_deg):
    from krit_cli.models import get_model
    from krit_cli.models.aircraft.trim import trim_flight

    m = get_model("fighter_open")
    return m, trim_flight(m, speed=150.0, altitude=3000.0, gamma=0.0, fixed={"eta": 0.0, "phi": 0.0}, free=FREE,
                          guess={"alpha": 8 * DEG, "theta": theta_guess_deg * DEG, "phi_s": -2 * DEG,
                                 "thrust": 10000.0})


def test_wrap_angle():
    from krit_cli.models.aircraft.trim import wrap_angle

    assert wrap_angle(-544 * DEG) == pytest.approx(176 * DEG, abs=1e-14)
    assert wrap_angle(math.pi) == math.pi and wrap_angle(-math.pi) == math.pi
    assert wrap_angle(728 * DEG) == pytest.approx(8 * DEG, abs=1e-14)


@pytest.mark.parametrize("theta_guess", [-550.0, 728.0, 170.0])
def test_far_guesses_give_the_upright_trim(theta_guess):
    m, ref = _trim(8.0)
    assert ref.ok
    th = ref.x[m.state_index("theta")]
    assert th == pytest.approx(ref.x[m.state_index("alpha")], abs=1e-12)  # gamma = 0, beta = 0, phi = 0
    _, r = _trim(theta_guess)
    assert r.ok, r.message
    for name in ("alpha", "theta", "phi"):
        v = r.x[m.state_index(name)]
        assert -math.pi / 2 <= v <= math.pi / 2 if name == "theta" else -math.pi < v <= math.pi
    np.testing.assert_allclose(r.x, ref.x, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.p, ref.p, rtol=1e-9, atol=1e-12)


def test_chained_row_that_sticks_retries_from_the_study_guess(cli, tmp_path, write_study, monkeypatch):
    """The chained start of row 2 is made to fail (a wrapper around trim_flight refuses any guess
    that is not the study's); the row is then solved from the study's guess and converges."""
    import krit_cli.models.aircraft.trim as trim_mod

    real = trim_mod.trim_flight
    study_guess_theta = 8.0 * DEG

    def sticky(model, **kw):
        r = real(model, **kw)
        if abs(kw["guess"]["theta"] - study_guess_theta) > 1e-12:  # a chained start
            r.status = trim_mod.TrimStatus.NO_TRIM
            r.message = "forced failure"
            r.residual = 1.0
        return r

    monkeypatch.setattr(trim_mod, "trim_flight", sticky)
    text = """
kind: trim
name: t
model: fighter_open
parameters: {altitude: 3000.0}
demand: {speed: [150.0, 160.0], gamma: 0.0}
trim:
  fixed: {eta: 0.0, phi: 0.0}
  guess: {alpha: 8.0, theta: 8.0, phi_s: -2.0, thrust: 10000.0}
  chain: true
"""
    out = tmp_path / "out"
    r = cli("run", str(write_study(text)), "--out", str(out), "--quiet")
    assert r.exit_code == 0, r.output
    with open(out / "trims.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [x["status"] for x in rows] == ["CONVERGED", "CONVERGED"]
    assert "from the study's guess" in rows[1]["message"]
