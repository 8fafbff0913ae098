"""The remainder-certified Lyapunov ellipsoid (krit_cli/numerics/basins/remainder.py) against
closed forms: x' = -x + x^2 (domain of attraction x < 1; A = -1, P = 1/2, q = 2, B(z) = 2 d, so
the theorem's level is |x| < 1/2 exactly and the certificate accepts |x| < safety / 2), and a
planar system whose every start on the certified ellipsoid converges (simulation)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numba import njit

from krit_cli.numerics.basins.remainder import best_certificate, certified_level
from krit_cli.numerics.core.derivatives import missing_jacobian
from krit_cli.numerics.core.signatures import RHS_SIG, ModelFunctions


@njit(RHS_SIG, cache=True)
def _quad1(x, p, out):
    out[0] = -x[0] + x[0] * x[0]


@njit(RHS_SIG, cache=True)
def _planar(x, p, out):  # origin stable (eigenvalues -1, -2), saddle at (1, 1)... and beyond: divergence
    out[0] = -x[0] + x[1] * x[1]
    out[1] = -2.0 * x[1] + x[0] * x[0]


@pytest.mark.parametrize("safety", [1.0, 0.5])
def test_scalar_closed_form_level(safety):
    f = ModelFunctions(_quad1, missing_jacobian, False)
    A = np.array([[-1.0]])
    P = np.array([[0.5]])
    c = certified_level(f, np.zeros(1), np.zeros(1), A, P, 2.0 * P, r_max=5.0, safety=safety, n_radii=600)
    radius = np.sqrt(c.level / 0.5)  # |x| < radius
    assert c.q == pytest.approx(2.0, rel=1e-12)
    # inside the exact domain (x < 1) and within 3 % of the theorem's bound safety / 2 (radii 2.3 % apart)
    assert safety / 2 * 0.97 <= radius < safety / 2 < 1.0
    assert c.rate > 0 and c.limited_by == "remainder"


def test_planar_certified_set_converges():
    from krit_cli.numerics.trajectories.integrate import integrate_ensemble

    f = ModelFunctions(_planar, missing_jacobian, False)
    A = np.array([[-1.0, 0.0], [0.0, -2.0]])
    P, c = best_certificate(f, np.zeros(2), np.zeros(2), A, r_max=3.0, safety=0.5, n_radii=200)
    assert c is not None and c.level > 0
    # every start on the boundary of the certified ellipsoid converges to the origin
    th = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    U = np.stack([np.cos(th), np.sin(th)], axis=1)
    s = np.sqrt(c.level / np.einsum("ki,ij,kj->k", U, P, U))
    X0 = np.ascontiguousarray(U * s[:, None] * (1 - 1e-9))
    ens = integrate_ensemble(f, X0, np.zeros(2), 30.0, rtol=1e-10, atol=1e-12)
    assert np.all(np.abs(ens.x).max(axis=1) < 1e-10)
    # V decays at least at the certified rate along one of them (V(t) <= V(0) exp(-rate t))
    V0 = np.einsum("ki,ij,kj->k", X0, P, X0)
    e5 = integrate_ensemble(f, X0, np.zeros(2), 5.0, rtol=1e-11, atol=1e-14)
    V5 = np.einsum("ki,ij,kj->k", e5.x, P, e5.x)
    assert np.all(V5 <= V0 * np.exp(-c.rate * 5.0) * (1 + 1e-6))
    # the certified set lies inside the true domain: the saddle (1, 1) is outside it
    x_s = np.array([1.0, 1.0])
    assert x_s @ P @ x_s > c.level


def test_certified_neighbourhoods_give_the_same_lorenz_labels(cli, tmp_path):
    """neighbourhoods.equilibrium_level: certified (smaller, certified ellipsoids of C+ and C-)
    labels every node of a 12 x 12 Lorenz map as the sampled ellipsoids do."""
    import csv

    from conftest import STUDIES

    labels = {}
    for mode in ("sampled", "certified"):
        out = tmp_path / mode
        r = cli("run", STUDIES / "basin_lorenz.yaml", "--out", out, "--quiet", "--set", "section.resolution=[12, 12]",
                "--set", f"neighbourhoods.equilibrium_level={mode}")
        assert r.exit_code == 0, r.output
        labels[mode] = [row["attractor"] for row in csv.DictReader(open(out / "basin.csv"))]
        if mode == "certified":  # the attractor notes are in the manifest's warnings_detail
            man = json.loads((out / "manifest.json").read_text())
            assert any("remainder-certified level" in d for w in man["warnings_detail"] for d in w["detail"])
    assert labels["certified"] == labels["sampled"] and len(labels["sampled"]) == 144
