"""Floquet multipliers from the condensed collocation system (Fairgrieve & Jepson 1991) against
the monodromy matrix of the RK4 variational equation (shooting), and the test functions."""

import numpy as np
import pytest

from krit_cli.models import get_model
from krit_cli.numerics.orbits import floquet as F
from krit_cli.numerics.orbits import families as O


def _lorenz_branch(ntst=60):
    m = get_model("lorenz")
    sig, b = 10.0, 8.0 / 3.0
    rH = sig * (sig + b + 3) / (sig - b - 1)
    p = np.array([rH, sig, b])
    xe = np.array([np.sqrt(b * (rH - 1)), np.sqrt(b * (rH - 1)), rH - 1])
    ev, V = np.linalg.eig(m.jacobian(xe, p))
    i = int(np.argmax(ev.imag))
    st = O.orbit_from_hopf(m.funcs, xe, rH, ev[i].imag, V[:, i], p, 0, amplitude=1e-2, ntst=ntst)
    s = O.OrbitSettings(ntst=ntst, max_points=300, ds=0.05, ds_max=1.0, param_min=14.5)
    return m, p, O.continue_orbits(m.funcs, st, p, 0, s)


def test_collocation_multipliers_match_shooting_monodromy_lorenz():
    m, p, br = _lorenz_branch()
    assert br.status == O.OrbitStatus.RANGE, br.message
    checked = 0
    for o in br.orbits[5::12]:
        pp = p.copy()
        pp[0] = o.param
        sh = O.shoot_orbit(m.funcs, o.x[0], o.period, pp, n_segments=2, steps_per_period=20000)
        mc = np.sort_complex(o.multipliers)
        ms = np.sort_complex(sh.multipliers)
        # the dominant (unstable) multiplier to 1e-6 relative, the others absolutely
        assert abs(mc[-1] - ms[-1]) < 1e-6 * abs(ms[-1])
        assert np.max(np.abs(mc[:-1] - ms[:-1])) < 1e-6
        assert o.trivial_error < 1e-8 and sh.trivial_error < 1e-8
        assert not o.stable
        checked += 1
    assert checked >= 3
    # the unstable multiplier grows along the family (toward the homoclinic orbit)
    lead = np.array([np.max(np.abs(o.multipliers)) for o in br.orbits])
    assert lead[-1] > 10.0 * lead[1]


def test_hopf_normal_form_multiplier_closed_form_and_trivial():
    m = get_model("hopf_normal_form")
    p = np.array([0.0, 2.0, -0.5, 0.3])
    st = O.orbit_from_hopf(m.funcs, np.zeros(2), 0.0, 2.0, np.array([1.0, -1j]), p, 0, amplitude=0.05, ntst=30)
    br = O.continue_orbits(m.funcs, st, p, 0, O.OrbitSettings(ntst=30, max_points=15, ds=0.05))
    for o in br.orbits:
        mu = np.sort(o.multipliers.real)
        assert abs(mu[0] - np.exp(-2.0 * o.param * o.period)) < 1e-9
        assert abs(mu[1] - 1.0) == pytest.approx(o.trivial_error, abs=1e-15)
        assert o.trivial_error < 1e-9


def test_test_functions_on_known_spectra():
    # PD: a real multiplier crossing -1 flips the sign
    assert F.pd_test(np.array([1.0, -0.9, 0.2], dtype=complex)) > 0
    assert F.pd_test(np.array([1.0, -1.1, 0.2], dtype=complex)) < 0
    # complex pairs do not change the sign of det(M + I)
    assert F.pd_test(np.array([1.0, -0.5 + 2j, -0.5 - 2j], dtype=complex)) > 0
    # NS: a complex pair crossing the unit circle
    inside = np.array([1.0, 0.9 * np.exp(0.7j), 0.9 * np.exp(-0.7j)])
    outside = np.array([1.0, 1.1 * np.exp(0.7j), 1.1 * np.exp(-0.7j)])
    v_in, n_in = F.ns_test(inside)
    v_out, n_out = F.ns_test(outside)
    assert n_in == n_out == 1 and v_in < 0 < v_out
    # multipliers of a rotation-plus-contraction monodromy
    th = 0.4
    M = np.array([[1.0, 0, 0], [0, 0.5 * np.cos(th), -0.5 * np.sin(th)], [0, 0.5 * np.sin(th), 0.5 * np.cos(th)]])
    mu, it, triv = F.floquet_entry(M)
    assert it == 0 and triv < 1e-15
    assert np.allclose(np.abs(mu[1:]), 0.5) and np.allclose(np.sort(np.angle(mu[1:])), [-th, th])


def test_closed_form_2x2_multipliers_match_lapack():
    """The closed-form eigenvalues of 2 x 2 monodromy matrices (real distinct, real of very
    different size, complex pairs, repeated, a cancellation-prone case) against numpy
    (LAPACK geev) to 1e-12 relative, sorted by modulus."""
    rng = np.random.default_rng(5)
    mats = [rng.normal(size=(2, 2)) for _ in range(200)]
    mats += [np.array([[1.0, 1e-9], [0.0, 1.0]]), np.array([[2.0, 0.0], [0.0, 2.0]]),
             np.array([[1e8, 1.0], [1.0, 1e-8]]), np.array([[0.0, -1.0], [1.0, 0.0]]),
             np.array([[1.0 + 1e-12, 3.0], [-1e-30, 1.0]]), np.diag([-3.0, 0.5])]
    for M in mats:
        mu, it, triv = F.floquet_entry(np.ascontiguousarray(M))
        ref = np.linalg.eigvals(M)
        ref = ref[np.argsort(-np.abs(ref), kind="stable")]
        scale = np.max(np.abs(ref))
        assert np.max(np.abs(np.sort_complex(mu) - np.sort_complex(ref))) <= 1e-12 * scale + 1e-300
        assert np.all(np.diff(np.abs(mu)) <= 1e-12 * scale)  # largest modulus first
        if np.iscomplexobj(ref) and abs(ref[0].imag) > 1e-9 * (1 + abs(ref[0])):
            assert mu[0] == np.conj(mu[1])  # an exact conjugate pair
