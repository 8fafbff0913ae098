"""Step 8: the end of family two (figure 6) against the closed-loop facts (figures 10-13).

Three hysteresis trackings by simulation (restart from the last state after each parameter step):
1. the large open-loop orbit of family two, from -27 deg up in phi_s (0.25 deg steps, 0.05 deg from
   -23 deg): the last phi_s where it survives is the end of family two (paper: -21.5 deg);
2. the large closed-loop orbit at phi_s = -24 deg, K_omega = 9, from K_beta = 1.0 down (0.05 steps):
   it must vanish above K_beta = 0.2 (figure 10: only the medium orbit there);
3. the medium closed-loop orbit from K_beta = 1.0 up: it must survive at 1.4 and vanish below 1.8;
plus the attractor table of figures 10-13 from a small (1 deg) and a large (15 deg) sideslip start.
usage: python tools/tune_fighter_family_two.py [name=value ...]   (e.g. cld3=0.104 cld3_a=-0.213)
"""
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from tune_fighter_closedloop import *
from tune_fighter_track import measure


def family_two_end(ov, dt=0.01, T=300.0):
    """Last phi_s [deg] where the large orbit (A_beta > 6 deg) tracked up from -27 deg survives."""
    p = params_open(-27.0, ov)
    x, _ = trim_symmetric(p)
    x[1] += 12.0 * DEG
    tr = rk4_open(x, p, dt, int(600 / dt), 10)
    ph, last = -27.0, None
    while ph <= -20.0:
        tr = rk4_open(tr[-1].copy(), params_open(ph, ov), dt, int(T / dt), 10)
        ab = measure(tr)[0]
        if ab < 6.0:
            return last
        last = ph
        ph = round(ph + (0.25 if ph < -23.0 - 1e-9 else 0.05), 6)
    return last


def closed_beta_amplitude(tr):
    tail = tr[len(tr) * 2 // 3:, 1]
    return 0.5 * (tail.max() - tail.min()) / DEG if np.all(np.isfinite(tail)) else np.nan


def track_in_k_beta(ov, dbeta, step, stop, T, kb_end):
    """Follow the closed-loop attractor reached from K_beta = 1.0 and a sideslip start dbeta [deg]
    while K_beta changes by ``step``; returns the last K_beta where A_beta > ``stop`` deg."""
    _, p = closed_params(-24.0, 1.0, 9.0, ov)
    z = equilibrium(-24.0, ov)
    z[1] += dbeta * DEG
    tr = rk4_closed(z, p, 0.005, int(300 / 0.005), 20)
    kb, last = 1.0, None
    while (step < 0 and kb >= kb_end - 1e-9) or (step > 0 and kb <= kb_end + 1e-9):
        _, p = closed_params(-24.0, kb, 9.0, ov)
        tr = rk4_closed(tr[-1].copy(), p, 0.005, int(T / 0.005), 20)
        if not closed_beta_amplitude(tr) > stop:
            return last
        last = kb
        kb = round(kb + step, 6)
    return last


def attractor_table(ov):
    """A_beta [deg] reached at phi_s = -24, K_omega = 9 from (K_beta, start sideslip [deg], T [s])."""
    out = {}
    for kb, db, T in ((0.2, 1.0, 300), (0.2, 15.0, 300), (1.0, 1.0, 300), (1.0, 15.0, 300),
                      (1.4, 1.0, 600), (1.4, 15.0, 300), (1.8, 1.0, 900), (1.8, 15.0, 300)):
        _, p = closed_params(-24.0, kb, 9.0, ov)
        z = equilibrium(-24.0, ov)
        z[1] += db * DEG
        out[(kb, db)] = closed_beta_amplitude(rk4_closed(z, p, 0.005, int(T / 0.005), 20))
    return out


if __name__ == "__main__":
    ov = parse(sys.argv[1:])
    print(f"family two (open loop) tracked up to phi_s = {family_two_end(ov)} deg (paper -21.5)", flush=True)
    print(f"closed loop: large orbit survives down to K_beta = {track_in_k_beta(ov, 15.0, -0.05, 6.0, 300.0, 0.0)}"
          " (must be > 0.2)", flush=True)
    print(f"closed loop: medium orbit survives up to K_beta = {track_in_k_beta(ov, 1.0, 0.05, 0.1, 600.0, 2.0)}"
          " (must be in [1.4, 1.8))", flush=True)
    for (kb, db), a in attractor_table(ov).items():
        print(f"  K_beta = {kb:.1f}, start beta + {db:4.1f} deg -> A_beta = {a:.2f} deg")
