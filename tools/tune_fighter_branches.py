"""Equilibrium branches of fighter_open vs mean stabilator with krit's own continuation
(numerics.equilibria.continue_with_branch_switching): H1, H2 (with l1), P1, P2 and the
autorotational branches (figure 5).  usage: python tools/tune_fighter_branches.py [name=value ...]
"""
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from tune_fighter_explore import *  # noqa: E402,F403
from krit_cli.numerics.equilibria.continuation import continue_with_branch_switching  # noqa: E402
from krit_cli.numerics.core.results import ContinuationSettings  # noqa: E402


def branches(ov, phi_lo=-40.0, phi_hi=-10.0, start=-20.0, max_branches=8, max_points=600):
    m = open_model()
    p = params_open(start, ov)
    x, ok = trim_symmetric(p)
    k = m.param_index("phi_s")
    st = ContinuationSettings(ds=0.005, ds_max=0.02, max_points=max_points, param_min=phi_lo * DEG,
                              param_max=phi_hi * DEG, state_bound=500.0)
    u = np.concatenate([x, [p[k]]])
    return continue_with_branch_switching(m.funcs, [u], p, k, st, max_branches=max_branches, param_name="phi_s")


def show(brs):
    for br in brs:
        pts = br.points
        print(f"branch {br.id} status={br.status.name} n={len(pts)} phi {pts[0, -1]/DEG:.2f}..{pts[-1, -1]/DEG:.2f} "
              f"max|p|={np.max(np.abs(pts[:, 2]))/DEG:.1f} deg/s; {br.message}")
        stabs = br.stability
        print("   stability codes along branch:", "".join(str(int(s)) for s in stabs[:: max(1, len(stabs) // 80)]))
        for sp in br.special:
            print(f"   {sp.kind.name} phi={sp.param/DEG:8.3f} alpha={sp.x[0]/DEG:6.2f} p={sp.x[2]/DEG:7.2f} "
                  f"l1={sp.l1:+.4g} omega={sp.omega:.3f} located={sp.located}")


if __name__ == "__main__":
    show(branches(parse(sys.argv[1:])))
