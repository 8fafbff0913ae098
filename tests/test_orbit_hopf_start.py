"""Normal-form start of an orbit family at a Hopf point (amplitude from the first Lyapunov
coefficient) against the Hopf normal form z' = (mu + i w) z + (c + i d)|z|^2 z, whose orbits
have radius sqrt(-mu / c) exactly (on the side mu c < 0), and against the Brusselator, where
the normal-form prediction must be first-order accurate in the parameter offset."""

import numpy as np
import pytest

from krit_cli.models import get_model
from krit_cli.numerics.orbits import families as O
from krit_cli.numerics.equilibria.detect import first_lyapunov


@pytest.mark.parametrize("c, d", [(-1.0, 0.7), (1.0, 0.7), (-0.3, -2.0), (2.5, 0.0)])
def test_normal_form_start_side_and_radius(c, d):
    """krit's l1 (eigenvector normalised <q, q> = 1/2) is c / w; the start lands on the side
    where orbits exist (mu > 0 for c < 0, mu < 0 for c > 0) with radius sqrt(-mu / c), and the
    corrected orbit keeps that parameter and radius to 1e-10."""
    m = get_model("hopf_normal_form")
    w = 1.3
    p = np.array([0.0, w, c, d])
    q = np.array([1.0, -1j])  # A q = i w q
    l1 = first_lyapunov(m.funcs, np.zeros(2), p, w, q, q)
    assert l1 == pytest.approx(c / w, rel=1e-8)
    for dmu in (1e-3, 2e-2):
        st, hf = O.orbit_from_hopf_auto(m.funcs, np.zeros(2), 0.0, w, q, l1, p, 0, dmu=dmu)
        assert hf.ok, hf.message
        mu = st.p[0]
        assert np.sign(mu) == -np.sign(c) and abs(abs(mu) - dmu) < 1e-15
        assert hf.dre_dmu == pytest.approx(1.0, abs=1e-8)
        r = np.sqrt(-mu / c)
        assert np.max(np.abs(np.hypot(st.U[:, 0], st.U[:, 1]) - r)) < 1e-12 * max(1.0, r)
        br = O.continue_orbits(m.funcs, st, p, 0, O.OrbitSettings(max_points=1))
        assert br.n_points == 1, br.message
        o = br.orbits[0]
        assert abs(o.param - mu) < 1e-10
        assert np.max(np.abs(np.hypot(o.x[:, 0], o.x[:, 1]) - r)) < 1e-10
        assert abs(o.period - 2 * np.pi / (w + d * r * r)) < 1e-9


def test_target_amplitude_gives_the_offset():
    """Without dmu the offset is chosen for the target amplitude: a = sqrt(2) rho."""
    m = get_model("hopf_normal_form")
    p = np.array([0.0, 1.0, -2.0, 0.0])
    q = np.array([1.0, -1j])
    l1 = first_lyapunov(m.funcs, np.zeros(2), p, 1.0, q, q)
    st, hf = O.orbit_from_hopf_auto(m.funcs, np.zeros(2), 0.0, 1.0, q, l1, p, 0, target_amplitude=0.05)
    assert hf.ok and hf.amplitude == pytest.approx(0.05, rel=1e-12)
    assert hf.dmu == pytest.approx(2.0 * 0.05**2 / 2.0, rel=1e-8)  # rho^2 = mu / 2, rho = a / sqrt(2)
    assert np.hypot(*st.U[0]) == pytest.approx(0.05 / np.sqrt(2.0), rel=1e-12)


def _brusselator_hopf():
    m = get_model("brusselator")
    a = 1.0
    bH = 1.0 + a * a
    p = np.array([a, bH])
    xH = np.array([a, bH / a])
    A = m.jacobian(xH, p)
    ev, V = np.linalg.eig(A)
    i = int(np.argmax(ev.imag))
    w = ev[i].imag
    evl, Vl = np.linalg.eig(A.T)
    padj = Vl[:, int(np.argmin(np.abs(evl + 1j * w)))]
    return m, p, xH, bH, w, V[:, i], first_lyapunov(m.funcs, xH, p, w, V[:, i], padj)


def test_brusselator_prediction_is_first_order_in_the_offset():
    """Brusselator a = 1 (Hopf at b = 2, w = 1, d Re(lambda)/db = 1/2): the corrected orbit
    (same amplitude a along the eigenvector) sits at b_H + dmu (1 + O(dmu)), and its measured
    size max - min = 2 a_pred(b) |q_i| (1 + O(dmu)): relative errors / dmu bounded and
    shrinking 4x when dmu does."""
    m, p, xH, bH, w, q, l1 = _brusselator_hopf()
    assert l1 < 0  # supercritical: the orbits exist for b > b_H
    q1 = np.abs(q) / np.linalg.norm(q)
    errs = []
    for dmu in (4e-3, 1e-3, 2.5e-4):
        st, hf = O.orbit_from_hopf_auto(m.funcs, xH, bH, w, q, l1, p, 1, dmu=dmu)
        assert hf.ok and hf.dmu == pytest.approx(dmu, rel=1e-12)
        assert hf.dre_dmu == pytest.approx(0.5, rel=1e-6)
        br = O.continue_orbits(m.funcs, st, p, 1, O.OrbitSettings(max_points=1))
        o = br.orbits[0]
        e_par = abs((o.param - bH) - dmu) / dmu
        a_pred = np.sqrt(2 * hf.dre_dmu * (o.param - bH) / (-w * l1))
        e_amp = np.max(np.abs(o.amplitude / (2 * q1) - a_pred)) / a_pred
        assert e_par < 0.5 * dmu and e_amp < 0.6 * dmu  # measured 0.31 dmu, 0.45 dmu
        errs.append((e_par, e_amp))
    for (p1, a1), (p2, a2) in zip(errs, errs[1:]):
        assert 3.5 < p1 / p2 < 4.5 and 3.5 < a1 / a2 < 4.5


def test_fallback_when_l1_unusable():
    """l1 NaN or ~0: the fixed amplitude at the Hopf parameter, with the reason."""
    m, p, xH, bH, w, q, l1 = _brusselator_hopf()
    for bad, word in ((np.nan, "not finite"), (0.0, "~0")):
        st, hf = O.orbit_from_hopf_auto(m.funcs, xH, bH, w, q, bad, p, 1, fallback_amplitude=2e-3)
        assert not hf.ok and word in hf.message and "fixed amplitude 0.002" in hf.message
        assert st.p[1] == bH
        ref = O.orbit_from_hopf(m.funcs, xH, bH, w, q, p, 1, 2e-3)
        assert np.array_equal(st.U, ref.U)
    # a given offset with l1 ~ 0 would need an enormous orbit: also refused
    st, hf = O.orbit_from_hopf_auto(m.funcs, xH, bH, w, q, 1e-14, p, 1, dmu=1e-3)
    assert not hf.ok and "~0" in hf.message


def test_study_amplitude_auto_runs_from_the_correct_side():
    """`orbits: {amplitude: auto}` in a study: the Brusselator family (supercritical, orbits for
    b > b_H = 2) starts at b_H + dmu > b_H with the normal-form amplitude 1e-2 and ends as
    with the fixed amplitude; a bad value is a study error."""
    from krit_cli.runners.continuation import run
    from krit_cli.schema.loader import StudyError, load_study

    ends = {}
    for amp in ("1e-3", "auto"):
        ld = load_study("studies/brusselator_orbits.yaml", [f"orbits.amplitude={amp}"])
        res = run(ld)
        assert not res.failures and not any("start amplitude" in w for w in res.warnings)
        assert not any("normal-form" in d for e in res.warnings_detail for d in e["detail"])
        (fam,) = res.orbit_families
        b = fam.branch
        assert b.status == O.OrbitStatus.RANGE, b.message
        ends[amp] = (b.params[-1], b.status)
        if amp == "auto":
            assert 2.0 < b.params[0] < 2.0 + 1e-3
            q1 = np.max(b.orbits[0].amplitude)  # max - min ~ 2 a |q_i| <= 2 a
            assert 0.5e-2 < q1 < 2.0e-2 * 1.01
    assert ends["auto"][1] == ends["1e-3"][1]
    with pytest.raises(StudyError):
        load_study("studies/brusselator_orbits.yaml", ["orbits.amplitude=bogus"])
