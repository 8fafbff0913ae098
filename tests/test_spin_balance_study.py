"""Figure 4a (``spin_balance`` kind): the balance curves and steady spins of the built-in fighter at
phi_s = -25 deg, against the spins documented in docs/aircraft.md (found there by an independent
scipy finder, tools/tune_fighter_spin.py) and against the meaning of a balance curve."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from conftest import STUDIES

DEG = math.pi / 180.0
# (side, colour) -> (alpha [deg], p_w b/2V) of docs/aircraft.md (flat spins)
# (side, colour, alpha [deg], p_w b/2V [-], stable): per direction the lower black spin (oscillatory
# unstable), the white spin (aperiodically unstable) and the flat spin (the black point at the higher
# alpha, stable); values of docs/aircraft.md, found there by continuation in cm0 (tuning module)
DOCUMENTED = [("left", "black", 60.22, -0.0218, False), ("left", "white", 61.06, -0.0317, False),
              ("left", "black", 68.93, -0.0637, True), ("right", "black", 60.21, 0.0131, False),
              ("right", "white", 61.48, 0.0267, False), ("right", "black", 70.00, 0.0727, True)]


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def fig04a(tmp_path_factory):
    from typer.testing import CliRunner

    from krit_cli.cli import app

    out = tmp_path_factory.mktemp("fig04a") / "out"
    r = CliRunner().invoke(app, ["run", str(STUDIES / "fig04a_spin_balance.yaml"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_the_six_documented_spins_black_and_white(fig04a):
    spins = sorted(_rows(fig04a / "spins.csv"), key=lambda s: (s["side"], float(s["alpha [deg]"])))
    assert [(s["side"], s["colour"]) for s in spins] == [(d[0], d[1]) for d in DOCUMENTED]
    for s, (_, colour, a, c, stable) in zip(spins, DOCUMENTED):
        assert abs(float(s["alpha [deg]"]) - a) < 0.01 and abs(float(s["pw_b/2V [-]"]) - c) < 1e-4
        assert float(s["residual"]) < 1e-12
        if colour == "black":  # stable, or unstable in oscillatory mode only
            assert (float(s["max Re(lambda) [1/s]"]) < 0) == stable
            assert float(s["max Re(real lambda) [1/s]"]) < 0
        else:
            assert float(s["max Re(real lambda) [1/s]"]) > 0.3


def test_balance_curves_hold_every_equation_but_their_own(fig04a):
    """Along the roll/yaw curve (cm0 free) only q' is out of balance at the nominal cm0; along the
    pitch curve (cn_as free) only the yaw moment, i.e. p' and r' (coupled by Ixz)."""
    from krit_cli.models import get_model

    m = get_model("fighter_open")
    own = {"roll/yaw": [m.state_index("q")], "pitch": [m.state_index("p"), m.state_index("r")]}
    # the curves' states are not in curves.csv: run the runner directly
    from krit_cli.runners.spin_balance import run
    from krit_cli.schema import load_study

    res = run(load_study(STUDIES / "fig04a_spin_balance.yaml"))
    for c in res.curves:
        k = m.param_index("cm0" if c.kind == "roll/yaw" else "cn_as")
        others = [i for i in range(8) if i not in own[c.kind]]
        for pt in c.points[::20]:
            pp = res.p.copy()
            pp[k] = pt[-1]
            assert np.max(np.abs(m.evaluate(pt[:-1], pp))) < 1e-9  # on the branch
            f = m.evaluate(pt[:-1], res.p)  # at the nominal coefficient
            assert np.max(np.abs(f[others])) < 1e-9
