"""Damped Newton for equilibria and the small dense LU (numerics.newton, numerics.linalg)."""

import numpy as np
import pytest

from krit_cli.models import get_model
from krit_cli.numerics.core.linalg import det, lu_factor, lu_logdet, solve
from krit_cli.numerics.core.newton import newton_equilibrium


@pytest.mark.parametrize("n", [1, 3, 13, 40])
def test_lu_solve_and_det_against_numpy(n):
    rng = np.random.default_rng(n)
    A = rng.standard_normal((n, n))
    b = rng.standard_normal(n)
    x, ok = solve(A, b)
    assert ok
    np.testing.assert_allclose(A @ x, b, atol=1e-11 * np.linalg.norm(b) * np.linalg.cond(A))
    np.testing.assert_allclose(det(A), np.linalg.det(A), rtol=1e-10)
    LU = A.copy()
    piv = np.empty(n, dtype=np.int64)
    parity = lu_factor(LU, piv)
    sign, logabs = lu_logdet(LU, parity)
    s_ref, l_ref = np.linalg.slogdet(A)
    assert sign == s_ref
    assert logabs == pytest.approx(l_ref, rel=1e-12, abs=1e-12)


def test_complex_lu_against_numpy():
    rng = np.random.default_rng(7)
    A = rng.standard_normal((6, 6)) + 1j * rng.standard_normal((6, 6))
    b = rng.standard_normal(6) + 1j * rng.standard_normal(6)
    x, ok = solve(A, b)
    assert ok
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-11, atol=1e-12)


def test_singular_matrix_flagged():
    A = np.array([[1.0, 2.0], [2.0, 4.0]])
    LU = A.copy()
    piv = np.empty(2, dtype=np.int64)
    assert lu_factor(LU, piv) == 0


def test_newton_lorenz_closed_form():
    m = get_model("lorenz")
    p = m.param_vector({"r": 28.0})
    r = newton_equilibrium(m.funcs, [7.0, 9.0, 25.0], p)
    b = 8.0 / 3.0
    c = np.sqrt(b * (28.0 - 1.0))
    assert r.converged
    np.testing.assert_allclose(r.x, [c, c, 27.0], rtol=1e-13)
    assert r.residual <= 1e-10


def test_newton_fd_jacobian_path():
    m = get_model("pitchfork")  # no analytic Jacobian
    p = m.param_vector({"mu": 2.0})
    r = newton_equilibrium(m.funcs, [1.0, 0.3], p)
    assert r.converged
    np.testing.assert_allclose(r.x, [np.sqrt(2.0), 0.0], rtol=1e-12, atol=1e-14)


def test_newton_reports_non_convergence():
    m = get_model("saddle_node")  # x' = mu - x^2 has no equilibrium for mu < 0
    p = m.param_vector({"mu": -1.0})
    r = newton_equilibrium(m.funcs, [0.5, 0.0], p, max_iter=30)
    assert not r.converged
    assert r.residual > 0.5


@pytest.mark.parametrize("n", [1, 2, 13, 40])
def test_eigvals_real_against_numpy(n):
    from krit_cli.numerics.core.linalg import eigvals_real

    A = np.random.default_rng(100 + n).standard_normal((n, n))
    A0 = A.copy()
    ev = np.empty(n, dtype=np.complex128)
    assert eigvals_real(A, ev) == 0
    np.testing.assert_array_equal(A, A0)
    ref = np.linalg.eigvals(A)
    # match each eigenvalue to its nearest reference (orderings differ)
    for lam in ev:
        assert np.min(np.abs(ref - lam)) <= 1e-12 * max(1.0, np.abs(ref).max())
    assert np.sum(ev.imag > 0) == np.sum(ref.imag > 0)
