"""Derived flight quantities of an aircraft state at a steady point (trim or equilibrium):
flight-path angle, load factors, thrust and thrust power, for the tables of trims and branches.

For a model with the states alpha, beta, V, p, q, r, theta, phi (flat Earth, body axes, Stevens &
Lewis, *Aircraft Control and Simulation*, 2nd ed., sec. 2.5 and 3.6):

* flight-path angle: sin(gamma) = a sin(theta) - b cos(theta), a = cos(alpha) cos(beta),
  b = sin(phi) sin(beta) + cos(phi) sin(alpha) cos(beta);
* load factor from the kinematics of a steady point (d/dt of the body velocity is zero there):
  the specific force f = omega x v_B - g_B, with v_B = V (cos a cos b, sin b, sin a cos b),
  g_B = g (-sin theta, sin phi cos theta, cos phi cos theta); the normal load factor is
  n_z = -f_z / g (cos theta in level flight: the body-axis normal force per unit weight) and the
  total load factor |f| / g (1 in level flight; 1 + V q / g at the bottom of a pull-up); NaN when
  g = 0. At a steady point this
  equals the aerodynamic and thrust force per unit weight (checked in tests/test_trim_outputs.py);
* thrust: the model's ``thrust`` parameter, or a tabulated aircraft's engine tables; thrust power
  T V (the thrust along body x times the speed; thrust acts along body x in every model here).

Quantities are returned in internal units with their unit names; nothing is written here.
"""

from __future__ import annotations

import math

import numpy as np

KINEMATIC_STATES = ("alpha", "beta", "V", "p", "q", "r", "theta", "phi")


def gravity(model) -> float | None:
    """g [model length unit / s^2]: the parameter ``g``, or a tabulated description's ``g``."""
    if "g" in [q.name for q in model.parameters]:
        return None  # per point: read from p
    tab = (model.extras or {}).get("tabulated")
    return float(tab.description.g) if tab is not None else None


def has_flight_outputs(model) -> bool:
    names = set(model.state_names)
    return all(s in names for s in KINEMATIC_STATES)


def output_units(model) -> list[tuple[str, str]]:
    """(name, interface unit) of the derived columns of ``model`` (empty for a non-aircraft model)."""
    if not has_flight_outputs(model):
        return []
    v_unit = model.states[model.state_index("V")].display_unit
    force = _force_unit(model)
    out = [("flight_path", "deg"), ("load_factor", "-"), ("load_factor_total", "-")]
    if force is not None:
        power = "W" if force == "N" else f"{force} {v_unit.replace('/s', '')}/s"
        out += [("thrust", force), ("thrust_power", power)]
    return out


def _force_unit(model) -> str | None:
    pnames = [q.name for q in model.parameters]
    if "thrust" in pnames:
        return model.parameters[pnames.index("thrust")].display_unit
    tab = (model.extras or {}).get("tabulated")
    return tab.units.get("force") if tab is not None else None


def flight_outputs(model, x, p) -> list[float]:
    """Values of :func:`output_units` at (x, p) (internal units in; degrees for the angle out)."""
    if not has_flight_outputs(model):
        return []
    s = {n: float(x[model.state_index(n)]) for n in KINEMATIC_STATES}
    a, b, th, ph, V = s["alpha"], s["beta"], s["theta"], s["phi"], s["V"]
    sg = (math.cos(a) * math.cos(b) * math.sin(th)
          - (math.sin(ph) * math.sin(b) + math.cos(ph) * math.sin(a) * math.cos(b)) * math.cos(th))
    gamma = math.degrees(math.asin(max(-1.0, min(1.0, sg))))
    g = gravity(model)
    if g is None:
        g = float(p[model.param_index("g")])
    vb = V * np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
    om = np.array([s["p"], s["q"], s["r"]])
    gb = g * np.array([-math.sin(th), math.sin(ph) * math.cos(th), math.cos(ph) * math.cos(th)])
    f = np.cross(om, vb) - gb
    out = [gamma, -f[2] / g, float(np.linalg.norm(f)) / g] if g != 0.0 else [gamma, math.nan, math.nan]
    if _force_unit(model) is not None:
        pnames = [q.name for q in model.parameters]
        if "thrust" in pnames:
            thrust = float(p[pnames.index("thrust")])
        else:
            thrust = float(model.extras["tabulated"].aux(x, p)["thrust"])
        out += [thrust, thrust * V]
    return out
