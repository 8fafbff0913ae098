"""The ``sweep`` study kind (model inspection), end to end through the CLI (in-process).

Independent references (closed forms):
* Lorenz rhs f = (sigma (y - x), x (r - z) - y, x y - b z) swept over x and over r, with the
  derivatives df_x/dy = sigma, df_y/dr = x, df_z/dz = -b, df_y/dx = r - z, df_z/dx = y.
* The ``Model.extras["outputs"]`` contract on a hand-made model y = (u0^2 p0, sin u1) [rad input]:
  dy0/du0 = 2 u0 p0, dy1/du1 = cos u1 (per rad), dy0/dp0 = u0^2.
* Sign regions: the zero crossings of a closed-form output, by linear interpolation.
"""

from __future__ import annotations

import csv
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from numba import njit

from krit_cli.models.base import Model, Quantity
from krit_cli.numerics.core.signatures import RHS_SIG


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _col(rows, key):
    return np.array([float(r[key]) for r in rows])


LORENZ = """
kind: sweep
name: lorenz_sweep
model: lorenz
parameters: {r: 28, sigma: 10}
sweep: {variable: x, range: [-5, 5], points: 41}
point: {y: 2.0, z: 3.0}
derivatives:
  - {of: [f_x, f_y, f_z], wrt: y}
  - {of: [f_y, f_z], wrt: x}
  - {of: [f_y], wrt: r, step: 0.01}
  - {of: [f_z], wrt: z}
plot:
  shade: {column: f_y, where: positive}
"""


def test_lorenz_rhs_sweep_matches_closed_form(cli, tmp_path, write_study):
    p = write_study(LORENZ)
    out = tmp_path / "out"
    r = cli("run", p, "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    assert sorted(f.name for f in out.iterdir()) == ["manifest.json", "sweep.csv", "sweep.png"]
    rows = _rows(out / "sweep.csv")
    assert len(rows) == 41
    x = _col(rows, "x")
    np.testing.assert_allclose(x, np.linspace(-5, 5, 41), rtol=0, atol=1e-14)
    y, z, rr, sigma, b = 2.0, 3.0, 28.0, 10.0, 8.0 / 3.0
    np.testing.assert_allclose(_col(rows, "f_x [1/time]"), sigma * (y - x), rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(_col(rows, "f_y [1/time]"), x * (rr - z) - y, rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(_col(rows, "f_z [1/time]"), x * y - b * z, rtol=1e-14, atol=1e-13)
    # derivatives (central differences are exact for these polynomials up to rounding)
    np.testing.assert_allclose(_col(rows, "f_x_y [1/time]"), sigma, rtol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_y_y [1/time]"), -1.0, rtol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_z_y [1/time]"), x, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_y_x [1/time]"), rr - z, rtol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_z_x [1/time]"), y, rtol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_y_r [1/time]"), x, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(_col(rows, "f_z_z [1/time]"), -b, rtol=1e-8)
    # shaded region: f_y > 0 for x > y / (r - z) = 0.08 (interpolated crossing is exact for a linear f_y)
    man = json.loads((out / "manifest.json").read_text())
    assert man["ok"] and man["outputs_source"] == "rhs" and man["variable"]["kind"] == "input"
    (lo, hi), = man["shaded"]["intervals"]
    assert lo == pytest.approx(y / (rr - z), abs=1e-12) and hi == 5.0


def test_parameter_sweep_and_default_step(cli, tmp_path, write_study):
    p = write_study("""
        kind: sweep
        name: lorenz_r
        model: lorenz
        sweep: {variable: r, range: [30, 0], points: 7}
        point: {x: 1.5, y: -0.5, z: 4.0}
        outputs: [f_y]
        derivatives: [{of: [f_y], wrt: x, names: [dfy_dx]}]
        """)
    out = tmp_path / "out"
    r = cli("run", p, "--out", out, "--quiet")
    assert r.exit_code == 0, r.stderr
    rows = _rows(out / "sweep.csv")
    assert list(rows[0]) == ["r", "f_y [1/time]", "dfy_dx [1/time]"]
    rr = _col(rows, "r")
    np.testing.assert_allclose(rr, np.linspace(30, 0, 7), atol=1e-14)
    np.testing.assert_allclose(_col(rows, "f_y [1/time]"), 1.5 * (rr - 4.0) + 0.5, rtol=1e-14, atol=1e-13)
    np.testing.assert_allclose(_col(rows, "dfy_dx [1/time]"), rr - 4.0, rtol=1e-8, atol=1e-8)


@njit(RHS_SIG, cache=True)
def _toy_outputs(u, p, out):
    out[0] = u[0] * u[0] * p[0]
    out[1] = math.sin(u[1])


def _toy_model():
    return Model(
        name="toy", description="outputs contract test", states=(Quantity("s"),),
        parameters=(Quantity("k", default=3.0),), rhs=None,
        extras={"outputs": {"names": ("y0", "y1"), "units": ("m", "-"), "function": _toy_outputs,
                            "inputs": (Quantity("u0", "m", default=1.0), Quantity("u1", "rad"))}},
    )


def test_outputs_contract_of_a_model():
    from krit_cli.runners.sweep import model_outputs, run
    from krit_cli.schema.sweep import SweepStudy

    model = _toy_model()
    outs = model_outputs(model)
    assert outs.names == ("y0", "y1") and outs.source == "model" and [q.name for q in outs.inputs] == ["u0", "u1"]
    study = SweepStudy(kind="sweep", name="toy", model="toy", parameters={"k": 2.0},
                       sweep={"variable": "u1", "range": [-90, 180], "points": 19}, point={"u0": 1.5},
                       derivatives=[{"of": ["y0", "y1"], "wrt": "u0"}, {"of": ["y1"], "wrt": "u1"},
                                    {"of": ["y0"], "wrt": "k"}],
                       plot={"shade": {"column": "y1", "where": "negative"}})
    assert study.check(model) == []
    res = run(SimpleNamespace(study=study, model=model))
    assert res.ok, res.failures
    u1 = np.radians(np.linspace(-90, 180, 19))
    np.testing.assert_allclose(res.grid, u1, rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.column("y0").values, 1.5**2 * 2.0, rtol=1e-15)
    np.testing.assert_allclose(res.column("y1").values, np.sin(u1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.column("y0_u0").values, 2 * 1.5 * 2.0, rtol=1e-9)
    assert res.column("y0_u0").unit == "m/m"
    np.testing.assert_allclose(res.column("y1_u0").values, 0.0, atol=1e-12)
    np.testing.assert_allclose(res.column("y1_u1").values, np.cos(u1), rtol=0, atol=1e-9)
    assert res.column("y1_u1").unit == "1/rad"
    np.testing.assert_allclose(res.column("y0_k").values, 1.5**2, rtol=1e-9)
    # sin u1 < 0 for u1 in [-90, 0) deg: the crossing at 0 interpolated exactly (grid point)
    assert len(res.regions) == 1
    lo, hi = res.regions[0]
    assert lo == -90.0 and hi == pytest.approx(0.0, abs=1e-12)


def test_sign_regions_interpolate_crossings():
    from krit_cli.runners.sweep import sign_regions

    x = np.linspace(0.0, 10.0, 11)
    y = (x - 2.5) * (x - 7.25)  # > 0 outside (2.5, 7.25)
    reg = sign_regions(x, y)
    assert len(reg) == 2
    # linear interpolation between grid points: the chord of the parabola
    lo_hi = reg[0][1]
    y2, y3 = y[2], y[3]
    assert reg[0][0] == 0.0 and lo_hi == pytest.approx(2 + y2 / (y2 - y3), abs=1e-14)
    assert reg[1][1] == 10.0
    assert sign_regions(x, -np.abs(y) - 1) == []
    neg = sign_regions(x, y, positive=False)
    assert len(neg) == 1 and 2 < neg[0][0] < 3 and 7 < neg[0][1] < 8


def test_sweep_validation_errors_are_located(cli, tmp_path, write_study):
    p = write_study("""
        kind: sweep
        name: bad
        model: lorenz
        parameters: {x: 1}
        sweep: {variable: q, range: [1, 1], points: 5}
        point: {w: 0, r: 2}
        outputs: [f_x, g]
        derivatives:
          - {of: [f_q], wrt: zz}
          - {of: [f_x, f_y], wrt: y, names: [a]}
        plot: {groups: [[f_x, nope]], shade: {column: zip}}
        """)
    r = cli("validate", p)
    assert r.exit_code == 2
    err = r.stderr
    expected = [
        ":4:14: parameters.x: unknown parameter 'x'",
        ":5:19: sweep.variable: unknown input or parameter 'q'",
        ":5:29: sweep.range: expected two different ends",
        ":6:9: point.w: unknown input 'w'",
        ":6:15: point.r: unknown input 'r' of model 'lorenz' (known: x, y, z) (a parameter: give it in `parameters`)",
        ":7:16: outputs[1]: unknown output 'g'",
        ":9:11: derivatives[0].of[0]: unknown output 'f_q'",
        ":9:22: derivatives[0].wrt: unknown input or parameter 'zz'",
        ":10:37: derivatives[1].names: expected 2 names (one per `of` entry), found 1",
        ":11:23: plot.groups[0][1]: unknown column 'nope' (known: f_x, a)",
        ":11:47: plot.shade.column: unknown column 'zip'",
    ]
    for e in expected:
        assert f"{p}{e}" in err, (e, err)
    p2 = write_study("kind: sweep\nname: b2\nmodel: lorenz\nsweep: {variable: x, range: [0, 1], points: 1}\n",
                     "b2.yaml")
    r = cli("validate", p2)
    assert r.exit_code == 2 and f"{p2}:4:45: sweep.points: " in r.stderr, r.stderr
    p3 = write_study("kind: sweep\nname: b3\nmodel: lorenz\nsweep: {variable: x, range: [0, 1]}\npoint: {x: 1}\n",
                     "b3.yaml")
    r = cli("validate", p3)
    assert r.exit_code == 2 and f"{p3}:5:9: point.x: 'x' is the swept variable" in r.stderr, r.stderr


def test_kernel_is_cached_in_a_second_process(tmp_path):
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from krit_cli.models import get_model\n"
        "from krit_cli.runners.sweep import sweep_kernel, model_outputs\n"
        "m = get_model('lorenz'); o = model_outputs(m)\n"
        "v = np.empty((3, 3)); d = np.empty((3, 3))\n"
        "sweep_kernel(o.function, np.zeros(3), m.param_vector(), 0, 0, np.linspace(0, 1, 3),\n"
        "             np.zeros(1, np.int64), np.ones(1, np.int64), -np.ones(1), v, d)\n"
        "print(sum(sweep_kernel.stats.cache_hits.values()), sum(sweep_kernel.stats.cache_misses.values()))\n"
    )
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    hits, misses = map(int, r.stdout.split())
    assert hits >= 1 and misses == 0
