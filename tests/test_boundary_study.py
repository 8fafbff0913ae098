"""The ``boundary`` study kind end to end through the CLI (in-process), against closed forms.

A->B reaction (ab_reaction), equilibria u1 = (1 + p3) u2 / p2, p1 = u1 e^{-u2} / (1 - u1); with
E = p1 e^{u2} (derivation in tests/test_curves.py):
  fold:  u1 = 1 - 1/u2, p1 = (u2 - 1) e^{-u2}, p2 = (1 + p3) u2^2 / (u2 - 1); cusp at u2 = 2,
         i.e. (p1, p2) = (e^-2, 4 (1 + p3)) = (e^-2, 16) at p3 = 3;
  Hopf:  E = (1 + p3)(u2 - 1) - 1, u1 = E / (1 + E), p1 = E e^{-u2}, p2 = (1 + p3) u2 (1 + E) / E,
         omega^2 = (1 + p3)(p3 (u2 - 1) - 1);
  BT:    u2 = 1 + 1/p3: (e^(-4/3)/3, 64/3) at p3 = 3, (e^-1.5 / 2, 13.5) at p3 = 2.
Tolerances: 1e-8 absolute on parameters and states (the curves are corrected to 1e-10).
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from conftest import STUDIES


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _f(r, key):
    return float(r[key]) if r[key] != "" else math.nan


def ab_fold_residual(r, p3):
    u2 = _f(r, "u2")
    return max(abs(_f(r, "u1") - (1 - 1 / u2)), abs(_f(r, "p1") - (u2 - 1) * math.exp(-u2)),
               abs(_f(r, "p2") - (1 + p3) * u2 ** 2 / (u2 - 1)) / 10)


def ab_hopf_residual(r, p3):
    u2 = _f(r, "u2")
    E = (1 + p3) * (u2 - 1) - 1
    om2 = (1 + p3) * (p3 * (u2 - 1) - 1)
    return max(abs(_f(r, "u1") - E / (1 + E)), abs(_f(r, "p1") - E * math.exp(-u2)),
               abs(_f(r, "p2") - (1 + p3) * u2 * (1 + E) / E) / 10, abs(_f(r, "kappa [1/time^2]") - om2))


def max_residual(rows, fn, p3):
    res = np.array([fn(x, p3) for x in rows])
    assert np.all(np.isfinite(res))
    return res.max()


def bt_point(p3):
    u2 = 1 + 1 / p3
    return (u2 - 1) * math.exp(-u2), (1 + p3) * u2 ** 2 / (u2 - 1)


@pytest.fixture(scope="module")
def ab_run(tmp_path_factory):
    from typer.testing import CliRunner

    from krit_cli.cli import app

    out = tmp_path_factory.mktemp("ab") / "out"
    r = CliRunner().invoke(app, ["run", str(STUDIES / "ab_boundary.yaml"), "--out", str(out), "--quiet"])
    return r, out


def test_ab_boundary_cusp_and_bt_against_closed_forms(ab_run):
    r, out = ab_run
    assert r.exit_code == 0, r.output
    assert sorted(f.name for f in out.iterdir()) == ["boundary.png", "codim2_points.csv", "curves.csv",
                                                     "manifest.json", "turning_points.csv"]
    cps = _rows(out / "codim2_points.csv")
    cp = [c for c in cps if c["type"] == "CP"]
    assert len(cp) == 1 and cp[0]["located"] == "true"
    assert abs(_f(cp[0], "p1") - math.exp(-2)) < 1e-8 and abs(_f(cp[0], "p2") - 16) < 1e-8
    assert abs(_f(cp[0], "u2") - 2) < 1e-8
    bt = [c for c in cps if c["type"] == "BT"]
    assert sorted(c["curve"] for c in bt) == ["fold", "hopf"]  # found on both curves ...
    assert {c["label"] for c in bt} == {"BT1"}  # ... and named once
    b1, b2 = bt_point(3.0)
    assert abs(b1 - math.exp(-4 / 3) / 3) < 1e-15 and abs(b2 - 64 / 3) < 1e-12
    for c in bt:
        assert c["located"] == "true"
        assert abs(_f(c, "p1") - b1) < 1e-8 and abs(_f(c, "p2") - b2) < 1e-8
    assert [c["curve"] for c in cps if c["type"] == "GH"] == ["hopf"]


def test_ab_boundary_every_curve_point_on_the_closed_form(ab_run):
    r, out = ab_run
    rows = _rows(out / "curves.csv")
    fold = [x for x in rows if x["curve"] == "fold"]
    hopf = [x for x in rows if x["curve"] == "hopf"]
    assert len(fold) > 50 and len(hopf) > 50
    assert max_residual(fold, ab_fold_residual, 3.0) < 1e-8
    assert max_residual(hopf, ab_hopf_residual, 3.0) < 1e-8
    # period of the orbit born on the Hopf curve, and l1 changes sign at the GH point
    # the neutral saddle (kappa < 0) past the BT point ends the -1 half, with no frequency
    ns = [x for x in hopf if _f(x, "kappa [1/time^2]") < 0]
    assert len(ns) == 1 and ns[0]["end"] == "codim2" and ns[0]["omega [rad/time]"] == ""
    hopf = [x for x in hopf if x not in ns]
    assert all(abs(_f(x, "period [time]") * _f(x, "omega [rad/time]") - 2 * math.pi) < 1e-12 for x in hopf)
    assert all(abs(_f(x, "omega [rad/time]") ** 2 - _f(x, "kappa [1/time^2]")) < 1e-12 for x in hopf)
    l1 = np.array([_f(x, "l1") for x in hopf if x["direction"] == "1"])
    assert np.nanmin(l1) < 0 < np.nanmax(l1)


def test_ab_boundary_ends_and_reasons(ab_run):
    r, out = ab_run
    man = json.loads((out / "manifest.json").read_text())
    assert man["kind"] == "boundary" and man["ok"] and man["failures"] == []
    ends = {(c["id"], h["direction"]): (h["end"], h["reason"]) for c in man["curves"] for h in c["halves"]}
    assert ends[("fold", 1)] == ("left_plane", "left the plane at p2 = max (30)")
    assert ends[("fold", -1)] == ("left_plane", "left the plane at p2 = max (30)")
    assert ends[("hopf", 1)] == ("left_plane", "left the plane at p1 = max (0.3)")
    assert ends[("hopf", -1)][0] == "codim2" and "Bogdanov-Takens" in ends[("hopf", -1)][1]
    rows = _rows(out / "curves.csv")
    last = [x for x in rows if x["curve"] == "hopf" and x["direction"] == "-1"][-1]
    assert last["end"] == "codim2" and "Bogdanov-Takens" in last["reason"]
    starts = {c["id"]: c["start"] for c in man["curves"]}
    assert starts["fold"].startswith("LP1 of the line p1 at p2 = 20") and starts["hopf"].startswith("H1 ")


VARIANTS = """
kind: boundary
name: ab_variants
model: ab_reaction
parameters: {p2: 20}
plane:
  x: {parameter: p1, range: [0.0, 0.3]}
  y: {parameter: p2, range: [5.0, 30.0]}
curves:
  - type: hopf
    start:
      line: {parameter: p1, range: [0.0, 0.25], state: {u1: 0, u2: 0}}
      pick: {type: hopf, order: 1}
  - type: hopf
    start:
      point: {values: {p1: PA, p2: PB}, state: {u1: U1, u2: U2}}
variants:
  - {name: "p3 = 3", parameters: {p3: 3}}
  - {name: "p3 = 2", parameters: {p3: 2}, style: ":"}
"""


def test_variants_and_explicit_start_against_closed_forms(cli, tmp_path, write_study):
    # explicit start: the closed-form Hopf point at u2 = 1.6 for p3 = 3, state guess 1 % off
    u2 = 1.6
    E = 4 * (u2 - 1) - 1
    text = VARIANTS.replace("PA", repr(E * math.exp(-u2))).replace("PB", repr(4 * u2 * (1 + E) / E))
    text = text.replace("U1", repr(1.01 * E / (1 + E))).replace("U2", repr(1.01 * u2))
    out = tmp_path / "out"
    r = cli("run", write_study(text), "--out", out, "--quiet")
    man = json.loads((out / "manifest.json").read_text())
    assert [v["style"] for v in man["variants"]] == ["-", ":"]
    rows = _rows(out / "curves.csv")
    for name, p3 in (("p3 = 3", 3.0), ("p3 = 2", 2.0)):
        line = [x for x in rows if x["variant"] == name and x["curve"] == "hopf1"]
        assert len(line) > 20 and max_residual(line, ab_hopf_residual, p3) < 1e-8
        bt = [c for c in _rows(out / "codim2_points.csv") if c["variant"] == name and c["type"] == "BT"
              and c["curve"] == "hopf1"]
        assert len(bt) == 1
        b1, b2 = bt_point(p3)
        assert abs(_f(bt[0], "p1") - b1) < 1e-8 and abs(_f(bt[0], "p2") - b2) < 1e-8
    # the explicit start is on the p3 = 3 curve; for p3 = 2 the same (p1, p2) is no Hopf point, and
    # the curve corrector reaches the p3 = 2 Hopf curve from there (its residual is checked)
    exp3 = [x for x in rows if x["variant"] == "p3 = 3" and x["curve"] == "hopf2"]
    assert len(exp3) > 20 and max_residual(exp3, ab_hopf_residual, 3.0) < 1e-8
    assert abs(_f(exp3[0], "u2") - u2) < 1e-8  # started where the closed form says
    exp2 = [x for x in rows if x["variant"] == "p3 = 2" and x["curve"] == "hopf2"]
    assert len(exp2) > 20 and max_residual(exp2, ab_hopf_residual, 2.0) < 1e-8
    assert r.exit_code == 0, r.output


BAD = """
kind: boundary
name: bad
model: ab_reaction
parameters: {p2: 20, p3: 3}
plane:
  x: {parameter: p1, range: [0.0, 0.3]}
  y: {parameter: PY, range: [5.0, 30.0]}
curves:
  - type: TYPE
    start:
      line: {parameter: p1, range: [0.0, 0.25], state: {u1: 0, u2: 0}}
      pick: PICK
"""


@pytest.mark.parametrize("py,typ,pick,line,needle", [
    ("p2", "hopf", "LP1", 12, "a hopf curve starts from a Hopf point (H); the pick 'LP1' is not one"),
    ("p2", "fold", "{type: hopf, order: 1}", 12, "a fold curve starts from a fold point (LP)"),
    ("p2", "fold", "Q7", 12, "expected a label LP<k>, H<k>, LPC<k>, PD<k> or NS<k>"),
    ("p2", "hopf", "LPC1", 12, "a hopf curve starts from a Hopf point (H); the pick 'LPC1' is not one"),
    ("p2", "lpc", "LPC1", 11, "an lpc curve starts from an LPC point of an orbit family: give start.line, "
                              "start.family"),
    ("p9", "fold", "LP1", 7, "unknown parameter 'p9'"),
    ("p2", "pd", "LP1", 11, "a pd curve starts from a PD point of an orbit family: give start.line, start.family"),
])
def test_bad_input_exits_2_located(cli, write_study, tmp_path, py, typ, pick, line, needle):
    path = write_study(BAD.replace("PY", py).replace("TYPE", typ).replace("PICK", pick))
    out = tmp_path / "out"
    r = cli("run", path, "--out", out, "--quiet")
    assert r.exit_code == 2, r.output
    assert f"study.yaml:{line}:" in r.output and needle in r.output, r.output
    assert not out.exists()


def test_variant_cannot_fix_a_plane_parameter(cli, write_study, tmp_path):
    text = BAD.replace("PY", "p2").replace("TYPE", "fold").replace("PICK", "LP1")
    text += "variants:\n  - {name: v, parameters: {p2: 3}}\n"
    r = cli("run", write_study(text), "--out", tmp_path / "out", "--quiet")
    assert r.exit_code == 2 and "study.yaml:14:" in r.output and "parameter of the plane" in r.output, r.output


def test_start_not_on_the_line_exits_1_with_everything_written(cli, write_study, tmp_path):
    text = BAD.replace("PY", "p2").replace("TYPE", "hopf").replace("PICK", "H5")
    text += """\
  - type: fold
    start:
      line: {parameter: p1, range: [0.0, 0.25], state: {u1: 0, u2: 0}}
      pick: LP1
"""
    out = tmp_path / "out"
    r = cli("run", write_study(text), "--out", out, "--quiet")
    assert r.exit_code == 1, r.output
    assert sorted(f.name for f in out.iterdir()) == ["boundary.png", "codim2_points.csv", "curves.csv",
                                                     "manifest.json", "turning_points.csv"]
    man = json.loads((out / "manifest.json").read_text())
    assert not man["ok"] and len(man["failures"]) == 1
    msg = man["failures"][0]
    assert "study.yaml:12:" in msg and "no point H5 on the line p1 at p2 = 20" in msg and "found there: H1, LP1, LP2, H2" in msg, msg
    rows = _rows(out / "curves.csv")
    bad = [x for x in rows if x["curve"] == "hopf1"]
    assert len(bad) == 1 and bad[0]["end"] == "start_failed" and bad[0]["reason"] == msg
    assert len([x for x in rows if x["curve"] == "fold2"]) > 50  # the other curve is still computed


def test_lpc_curve_through_the_study_ends_at_the_gh_point_of_the_hopf_curve(cli, tmp_path):
    # two independent computations of the Bautin point: the zero of l1 on the Hopf curve of the
    # equilibria, and the zero-amplitude end of the fold-of-cycles curve of the closed orbits
    out = tmp_path / "out"
    r = cli("run", STUDIES / "ab_bautin_boundary.yaml", "--out", out, "--quiet")
    assert r.exit_code == 0, r.output
    gh = {c["curve"]: c for c in _rows(out / "codim2_points.csv") if c["type"] == "GH"}
    assert set(gh) == {"hopf", "lpc"}
    for key in ("p1", "p2"):
        assert abs(_f(gh["hopf"], key) - _f(gh["lpc"], key)) < 1e-5 * max(1.0, abs(_f(gh["hopf"], key)))
    man = json.loads((out / "manifest.json").read_text())
    lpc = [c for c in man["curves"] if c["id"] == "lpc"][0]
    assert lpc["start"].startswith("LPC1 of the orbit family from H1 of the line p1 at p2 = 11.5")
    ends = sorted(h["end"] for h in lpc["halves"])
    assert ends == ["codim2", "left_plane"]
    rows = [x for x in _rows(out / "curves.csv") if x["curve"] == "lpc"]
    assert len(rows) > 20
    assert max(abs(_f(x, "test_lpc")) for x in rows) < 1e-8
    assert all(_f(x, "period [time]") > 0 and _f(x, "cycle_amplitude [internal units]") > 0 for x in rows)


def test_turning_points_against_closed_forms(ab_run, cli, tmp_path):
    # the fold curve turns in p1 at its cusp (p1 = (u2 - 1) e^-u2 is largest at u2 = 2): (e^-2, 16);
    # the Hopf curve of the Bautin study turns in p2 where p2(u2) = 4 u2 (1 + E) / E, E = 4 (u2 - 1) - 1,
    # is smallest: dp2/du2 = 0 at u2 = (5 + sqrt 5) / 4. Turning points are interpolated by a parabola
    # through three curve points (O(step^3)); measured errors: fold 6e-6 in p1, 4e-4 in p2 (the curve
    # is a cusp there); Hopf 2e-8 in p2, 2e-5 in p1.
    r, out = ab_run
    tps = _rows(out / "turning_points.csv")
    fold_p1 = [t for t in tps if t["curve"] == "fold" and t["turns_in"] == "p1"]
    assert len(fold_p1) == 1
    assert abs(_f(fold_p1[0], "p1") - math.exp(-2)) < 2e-5 and abs(_f(fold_p1[0], "p2") - 16) < 2e-3
    out2 = tmp_path / "bautin"
    assert cli("run", STUDIES / "ab_bautin_boundary.yaml", "--out", out2, "--quiet").exit_code == 0
    hopf_p2 = [t for t in _rows(out2 / "turning_points.csv") if t["curve"] == "hopf" and t["turns_in"] == "p2"]
    assert len(hopf_p2) == 1
    u2 = (5 + math.sqrt(5)) / 4
    E = 4 * (u2 - 1) - 1
    assert abs(_f(hopf_p2[0], "p2") - 4 * u2 * (1 + E) / E) < 2e-7
    assert abs(_f(hopf_p2[0], "p1") - E * math.exp(-u2)) < 1e-4
