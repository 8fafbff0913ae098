"""High-fidelity F-16 (NASA TP-1538 tables, UMN build-up) from examples/f16/f16_hifi.yaml.

Reference: an independent numpy evaluation of the UMN build-up written from the reference
folder's README (scipy RegularGridInterpolator on the raw .dat files), inside the table grids.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from krit_cli.models.aircraft.tabulated import load_tabulated_model
from krit_cli.models.aircraft.trim import TrimStatus, trim_flight

ROOT = Path(__file__).resolve().parents[1]
HIFI = ROOT.parent / "shared" / "reference" / "f16-nasa-tp1538-hifi"
LOFI = ROOT.parent / "shared" / "reference" / "f16-stevens-lewis"
D2R = math.pi / 180

pytestmark = pytest.mark.skipif(not (HIFI / "README.md").exists() or not (LOFI / "engine").exists(),
                                reason=f"F-16 reference data not found at {HIFI} / {LOFI}")


def _dat(name):
    return np.array([float(t) for t in (HIFI / name).read_text().split()])


@pytest.fixture(scope="module")
def model():
    return load_tabulated_model(ROOT / "examples" / "f16" / "f16_hifi.yaml")


@pytest.fixture(scope="module")
def ref():
    """Independent evaluation of the README's build-up."""
    A1, A2, B1, DH1, DH2 = (_dat(f) for f in ("ALPHA1.dat", "ALPHA2.dat", "BETA1.dat", "DH1.dat", "DH2.dat"))

    def g3(f, dh):
        return RegularGridInterpolator((dh, B1, A1), _dat(f).reshape(dh.size, B1.size, A1.size))

    def g2(f, a):
        return RegularGridInterpolator((B1, a), _dat(f).reshape(B1.size, a.size))

    def g1(f, a):
        y = _dat(f)
        return lambda al: np.interp(al, a, y)

    T = {
        "Cx": g3("CX0120_ALPHA1_BETA1_DH1_201.dat", DH1), "Cz": g3("CZ0120_ALPHA1_BETA1_DH1_301.dat", DH1),
        "Cm": g3("CM0120_ALPHA1_BETA1_DH1_101.dat", DH1), "Cn": g3("CN0120_ALPHA1_BETA1_DH2_501.dat", DH2),
        "Cl": g3("CL0120_ALPHA1_BETA1_DH2_601.dat", DH2), "Cy": g2("CY0320_ALPHA1_BETA1_401.dat", A1),
        "Cx_lef": g2("CX0820_ALPHA2_BETA1_202.dat", A2), "Cz_lef": g2("CZ0820_ALPHA2_BETA1_302.dat", A2),
        "Cm_lef": g2("CM0820_ALPHA2_BETA1_102.dat", A2), "Cy_lef": g2("CY0820_ALPHA2_BETA1_402.dat", A2),
        "Cn_lef": g2("CN0820_ALPHA2_BETA1_502.dat", A2), "Cl_lef": g2("CL0820_ALPHA2_BETA1_602.dat", A2),
        "Cy_a20": g2("CY0620_ALPHA1_BETA1_403.dat", A1), "Cn_a20": g2("CN0620_ALPHA1_BETA1_504.dat", A1),
        "Cl_a20": g2("CL0620_ALPHA1_BETA1_604.dat", A1), "Cy_a20_lef": g2("CY0920_ALPHA2_BETA1_404.dat", A2),
        "Cn_a20_lef": g2("CN0920_ALPHA2_BETA1_505.dat", A2), "Cl_a20_lef": g2("CL0920_ALPHA2_BETA1_605.dat", A2),
        "Cy_r30": g2("CY0720_ALPHA1_BETA1_405.dat", A1), "Cn_r30": g2("CN0720_ALPHA1_BETA1_503.dat", A1),
        "Cl_r30": g2("CL0720_ALPHA1_BETA1_603.dat", A1),
    }
    one = {"CXq": "CX1120_ALPHA1_204", "CZq": "CZ1120_ALPHA1_304", "CMq": "CM1120_ALPHA1_104",
           "CYp": "CY1220_ALPHA1_408", "CNp": "CN1220_ALPHA1_508", "CLp": "CL1220_ALPHA1_608",
           "CYr": "CY1320_ALPHA1_406", "CNr": "CN1320_ALPHA1_506", "CLr": "CL1320_ALPHA1_606",
           "dCnb": "CN9999_ALPHA1_brett", "dClb": "CL9999_ALPHA1_brett", "dCm": "CM9999_ALPHA1_brett"}
    lef = {"dCXq": "CX1420_ALPHA2_205", "dCZq": "CZ1420_ALPHA2_305", "dCMq": "CM1420_ALPHA2_105",
           "dCYp": "CY1520_ALPHA2_409", "dCNp": "CN1520_ALPHA2_509", "dCLp": "CL1520_ALPHA2_609",
           "dCYr": "CY1620_ALPHA2_407", "dCNr": "CN1620_ALPHA2_507", "dCLr": "CL1620_ALPHA2_607"}
    T.update({k: g1(v + ".dat", A1) for k, v in one.items()})
    T.update({k: g1(v + ".dat", A2) for k, v in lef.items()})
    T["eta"] = g1("ETA_DH1_brett.dat", DH1)

    def coeffs(a, b, el, ail, rud, p, q, r, V, mach, xcg, xcgr=0.35, bspan=30.0, cbar=11.32):
        lef_deg = min(max(1.38 * a - 9.05 * 0.7 * mach**2 + 1.45, 0.0), 25.0)
        dlef = 1 - lef_deg / 25
        dail, drud = ail / 21.5, rud / 30
        cq, b2v = cbar / (2 * V), bspan / (2 * V)
        t3 = lambda n, dh: T[n]([dh, b, a])[0]  # noqa: E731
        t2 = lambda n: T[n]([b, a])[0]  # noqa: E731
        cx = t3("Cx", el) + (t2("Cx_lef") - t3("Cx", 0)) * dlef + cq * (T["CXq"](a) + T["dCXq"](a) * dlef) * q
        cz = t3("Cz", el) + (t2("Cz_lef") - t3("Cz", 0)) * dlef + cq * (T["CZq"](a) + T["dCZq"](a) * dlef) * q
        cm = (t3("Cm", el) * T["eta"](el) + cz * (xcgr - xcg) + (t2("Cm_lef") - t3("Cm", 0)) * dlef
              + cq * (T["CMq"](a) + T["dCMq"](a) * dlef) * q + T["dCm"](a))
        out = {"CX": cx, "CZ": cz, "Cm": cm}
        cy0 = t2("Cy")
        d_a20 = t2("Cy_a20") - cy0
        cy = (cy0 + (t2("Cy_lef") - cy0) * dlef + (d_a20 + (t2("Cy_a20_lef") - t2("Cy_lef") - d_a20) * dlef) * dail
              + (t2("Cy_r30") - cy0) * drud + b2v * ((T["CYr"](a) + T["dCYr"](a) * dlef) * r
                                                      + (T["CYp"](a) + T["dCYp"](a) * dlef) * p))
        out["CY"] = cy
        for C, P in (("Cn", "N"), ("Cl", "L")):
            c0 = t3(C, 0)
            d_a20 = t2(f"{C}_a20") - c0
            v = (t3(C, el) + (t2(f"{C}_lef") - c0) * dlef
                 + (d_a20 + (t2(f"{C}_a20_lef") - t2(f"{C}_lef") - d_a20) * dlef) * dail + (t2(f"{C}_r30") - c0) * drud
                 + b2v * ((T[f"C{P}r"](a) + T[f"dC{P}r"](a) * dlef) * r + (T[f"C{P}p"](a) + T[f"dC{P}p"](a) * dlef) * p)
                 + T[f"d{C}b"](a) * b)
            if C == "Cn":
                v -= cy * (xcgr - xcg) * cbar / bspan
            out[C] = v
        return out

    return coeffs


def test_coefficients_match_an_independent_build_up(model, ref):
    td = model.extras["tabulated"]
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(150):
        a, b = rng.uniform(-20, 45), rng.uniform(-30, 30)
        el, ail, rud = rng.uniform(-25, 25), rng.uniform(-21.5, 21.5), rng.uniform(-30, 30)
        p, q, r, V, xcg = rng.uniform(-1, 1), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(150, 900), 0.3
        x = np.array([a * D2R, b * D2R, p, q, r, V, 0.0, 0.0])
        pv = model.param_vector({"elevator": el, "aileron": ail, "rudder": rud, "altitude": 10000.0, "xcg": xcg})
        got = td.aux(x, pv)
        want = ref(a, b, el, ail, rud, p, q, r, V, got["mach"], xcg)
        for k, v in want.items():
            worst = max(worst, abs(got[k] - float(v)))
    assert worst < 1e-12


def test_level_trim_and_high_alpha_evaluation(model):
    r = trim_flight(model, speed=502.0, altitude=0.0, gamma=0.0, fixed={"phi": 0.0},
                    bounds={"alpha": (-20 * D2R, 90 * D2R)})
    assert r.status == TrimStatus.CONVERGED, r.message
    assert np.max(np.abs(r.derivative)) < 1e-10
    # near the low-fidelity model's trim at the same xcg = 0.30 (S&L Table 3.6-3: alpha 2.255 deg, throttle 0.1485)
    assert r.x[0] / D2R == pytest.approx(2.26, abs=0.3) and r.p[3] == pytest.approx(0.1485, abs=0.01)
    for a in (50.0, 70.0, 89.0):  # the model covers the post-stall range
        f = model.evaluate(model.state_vector({"alpha": a, "V": 300.0, "beta": 5.0, "p": 10.0}), model.param_vector())
        assert np.all(np.isfinite(f))
