"""models/aircraft/tables.py: multilinear and natural-spline table interpolation against scipy and closed forms."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, RegularGridInterpolator

from krit_cli.models.aircraft.tables import HEADER, LINEAR, SPLINE, TablePack, natural_spline_matrix, table_eval_grad_entry


def _grid(rng, n):
    b = np.sort(rng.uniform(-10.0, 45.0, n))
    while np.min(np.diff(b)) < 0.5:
        b = np.sort(rng.uniform(-10.0, 45.0, n))
    return b


def _ev(f, i, t, *q):
    q = list(q) + [0.0] * (3 - len(q))
    return np.array(table_eval_grad_entry(f, i, HEADER * t, *q))


@pytest.fixture(scope="module")
def grids():
    rng = np.random.default_rng(1)
    b0, b1, b2 = _grid(rng, 7), _grid(rng, 5), _grid(rng, 4)
    Y = rng.normal(size=(7, 5, 4))
    return rng, b0, b1, b2, Y


def test_linear_matches_scipy_inside(grids):
    rng, b0, b1, b2, Y = grids
    tp = TablePack()
    t1 = tp.add([b0], Y[:, 0, 0])
    t2 = tp.add([b0, b1], Y[:, :, 0])
    t3 = tp.add([b0, b1, b2], Y)
    f, i = tp.arrays()
    r1 = RegularGridInterpolator((b0,), Y[:, 0, 0])
    r2 = RegularGridInterpolator((b0, b1), Y[:, :, 0])
    r3 = RegularGridInterpolator((b0, b1, b2), Y)
    err = 0.0
    for _ in range(300):
        q = [rng.uniform(b[0], b[-1]) for b in (b0, b1, b2)]
        err = max(err, abs(_ev(f, i, t1, q[0])[0] - r1(q[:1])[0]))
        err = max(err, abs(_ev(f, i, t2, q[0], q[1])[0] - r2(q[:2])[0]))
        err = max(err, abs(_ev(f, i, t3, *q)[0] - r3(q)[0]))
    assert err < 1e-13


def test_linear_exact_for_multilinear_function_with_extrapolation(grids):
    """A multilinear function is reproduced everywhere, also outside the breakpoints (linear extrapolation)."""
    rng, b0, b1, b2, _ = grids

    def g(x, y, z):
        return 0.3 - 1.2 * x + 0.7 * y + 2.0 * z + 0.05 * x * y - 0.4 * y * z + 0.01 * x * y * z

    def grad(x, y, z):
        return (-1.2 + 0.05 * y + 0.01 * y * z, 0.7 + 0.05 * x - 0.4 * z + 0.01 * x * z, 2.0 - 0.4 * y + 0.01 * x * y)

    X, Yg, Z = np.meshgrid(b0, b1, b2, indexing="ij")
    tp = TablePack()
    t = tp.add([b0, b1, b2], g(X, Yg, Z))
    f, i = tp.arrays()
    for _ in range(200):
        q = [rng.uniform(b[0] - 20, b[-1] + 20) for b in (b0, b1, b2)]
        v = _ev(f, i, t, *q)
        assert v[0] == pytest.approx(g(*q), abs=1e-11)
        np.testing.assert_allclose(v[1:], grad(*q), atol=1e-11)


def test_repeated_breakpoint_is_a_right_continuous_jump():
    """Stevens & Lewis TGEAR: 64.94 t for t <= 0.77, 217.38 t - 117.38 above."""
    tp = TablePack()
    t = tp.add([[0.0, 0.77, 0.77, 1.0]], [0.0, 64.94 * 0.77, 217.38 * 0.77 - 117.38, 100.0], LINEAR)
    f, i = tp.arrays()
    for th in np.linspace(0.0, 0.7699, 40):
        assert _ev(f, i, t, th)[0] == pytest.approx(64.94 * th, abs=1e-12)
    for th in np.linspace(0.77, 1.2, 40):
        assert _ev(f, i, t, th)[0] == pytest.approx(217.38 * th - 117.38, abs=1e-11)


def test_spline_1d_matches_natural_cubic_spline_and_continues_linearly(grids):
    rng, b0, _, _, Y = grids
    y = Y[:, 0, 0]
    tp = TablePack()
    t = tp.add([b0], y, SPLINE)
    f, i = tp.arrays()
    cs = CubicSpline(b0, y, bc_type="natural")
    for q in rng.uniform(b0[0], b0[-1], 300):
        v = _ev(f, i, t, q)
        assert v[0] == pytest.approx(cs(q), abs=1e-12)
        assert v[1] == pytest.approx(cs(q, 1), abs=1e-12)
    # outside: value and slope of the end, continued linearly
    for end, sgn in ((b0[0], -1), (b0[-1], 1)):
        for d in (0.1, 3.0, 25.0):
            q = end + sgn * d
            v = _ev(f, i, t, q)
            assert v[0] == pytest.approx(cs(end) + cs(end, 1) * (q - end), abs=1e-11)
            assert v[1] == pytest.approx(cs(end, 1), abs=1e-12)


def test_spline_tensor_product_matches_sequential_splines_and_gradient(grids):
    rng, b0, b1, b2, Y = grids
    tp = TablePack()
    t2 = tp.add([b0, b1], Y[:, :, 0], SPLINE)
    t3 = tp.add([b0, b1, b2], Y, SPLINE)
    f, i = tp.arrays()
    for _ in range(100):
        q = [rng.uniform(b[0], b[-1]) for b in (b0, b1, b2)]
        s1 = CubicSpline(b1, Y[:, :, 0], axis=1, bc_type="natural")(q[1])
        ref2 = CubicSpline(b0, s1, bc_type="natural")(q[0])
        s2 = CubicSpline(b2, Y, axis=2, bc_type="natural")(q[2])
        s1 = CubicSpline(b1, s2, axis=1, bc_type="natural")(q[1])
        ref3 = CubicSpline(b0, s1, bc_type="natural")(q[0])
        assert _ev(f, i, t2, q[0], q[1])[0] == pytest.approx(ref2, abs=1e-12)
        v = _ev(f, i, t3, *q)
        assert v[0] == pytest.approx(ref3, abs=1e-12)
        # gradient against central differences (also in the extrapolated region)
        for qq in (q, [q[0] + 30, q[1] - 40, q[2]]):
            g = _ev(f, i, t3, *qq)[1:]
            for d in range(3):
                h = 1e-6
                up = list(qq)
                dn = list(qq)
                up[d] += h
                dn[d] -= h
                fd = (_ev(f, i, t3, *up)[0] - _ev(f, i, t3, *dn)[0]) / (2 * h)
                assert g[d] == pytest.approx(fd, rel=1e-6, abs=1e-7)


def test_spline_is_c2_across_breakpoints(grids):
    """Second derivative continuous at interior breakpoints (the point of the smooth option)."""
    _, b0, _, _, Y = grids
    tp = TablePack()
    t = tp.add([b0], Y[:, 0, 0], SPLINE)
    f, i = tp.arrays()
    h = 1e-4
    for b in b0[1:-1]:
        left = (_ev(f, i, t, b - h)[1] - _ev(f, i, t, b - 2 * h)[1]) / h
        right = (_ev(f, i, t, b + 2 * h)[1] - _ev(f, i, t, b + h)[1]) / h
        assert left == pytest.approx(right, abs=1e-2 * max(1.0, abs(left)))


def test_natural_spline_matrix_reproduces_zero_curvature_for_lines(grids):
    _, b0, _, _, _ = grids
    M = natural_spline_matrix(b0)
    np.testing.assert_allclose(M @ (2.0 * b0 - 1.0), 0.0, atol=1e-12)
    assert np.all(M[0] == 0) and np.all(M[-1] == 0)


@pytest.mark.parametrize(
    "bps, method, msg",
    [
        ([[0.0]], LINEAR, "at least 2"),
        ([[0.0, 2.0, 1.0]], LINEAR, "increasing"),
        ([[0.0, 1.0, 1.0, 2.0]], SPLINE, "only with linear"),
        ([[0.0, 0.0, 1.0]], LINEAR, "first or last"),
        ([[0.0, 1.0, 1.0, 1.0, 2.0]], LINEAR, "only once"),
    ],
)
def test_bad_breakpoints_are_rejected(bps, method, msg):
    with pytest.raises(ValueError, match=msg):
        TablePack().add([np.array(b) for b in bps], np.zeros(len(bps[0])), method)


def test_values_shape_must_match():
    with pytest.raises(ValueError, match="do not match"):
        TablePack().add([[0.0, 1.0], [0.0, 1.0, 2.0]], np.zeros((3, 2)))


def test_second_process_hits_the_cache():
    code = textwrap.dedent(
        """
        import numpy as np
        from krit_cli.models.aircraft.tables import TablePack, SPLINE, table_eval_grad_entry
        tp = TablePack(); tp.add([[0.0, 1.0, 2.0]], [0.0, 1.0, 0.0], SPLINE)
        f, i = tp.arrays()
        table_eval_grad_entry(f, i, 0, 0.5, 0.0, 0.0)
        print(sum(table_eval_grad_entry.stats.cache_hits.values()), sum(table_eval_grad_entry.stats.cache_misses.values()))
        """
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert int(out[0]) >= 1 and int(out[1]) == 0
