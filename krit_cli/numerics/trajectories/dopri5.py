"""Dormand-Prince 5(4) (explicit, FSAL): its tableau, one step and the 4th-order continuous extension.

The coefficients are those of HNW I table 5.2 and of the dense output of their code DOPRI5
(Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., sec. II.4-II.6). The step control
(safety 0.9, PI controller with beta = 0.04) is the driver's (:mod:`.kernel`)."""

from numba import njit
from ..core import jitcache  # noqa: F401  (tree-stamped numba cache, before any cached definition)


# ---- Dormand-Prince 5(4) (HNW I, table 5.2 and the DOPRI5 dense output) -----------------
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
A71, A73, A74, A75, A76 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
)
D1 = -12715105075.0 / 11282082432.0
D3 = 87487479700.0 / 32700410799.0
D4 = -10690763975.0 / 1880347072.0
D5 = 701980252875.0 / 199316789632.0
D6 = -1453857185.0 / 822651844.0
D7 = 69997945.0 / 29380423.0


# ---- one step of each method ------------------------------------------------------------
@njit(cache=True)
def _dopri5_step(rhs, x, p, h, k1, k2, k3, k4, k5, k6, k7, y, x1, e):
    """One DOPRI5 step from x with k1 = f(x); writes x1, k2..k7 (k7 = f(x1)) and the error e."""
    n = x.shape[0]
    for i in range(n):
        y[i] = x[i] + h * A21 * k1[i]
    rhs(y, p, k2)
    for i in range(n):
        y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i])
    rhs(y, p, k3)
    for i in range(n):
        y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
    rhs(y, p, k4)
    for i in range(n):
        y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
    rhs(y, p, k5)
    for i in range(n):
        y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
    rhs(y, p, k6)
    for i in range(n):
        x1[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i])
    rhs(x1, p, k7)
    for i in range(n):
        e[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])


@njit(cache=True)
def _dopri5_dense(x, x1, k1, k3, k4, k5, k6, k7, h, rc):
    """Coefficients of the DOPRI5 continuous extension (order 4) on the step x -> x1."""
    n = x.shape[0]
    for i in range(n):
        dy = x1[i] - x[i]
        bspl = h * k1[i] - dy
        rc[0, i] = x[i]
        rc[1, i] = dy
        rc[2, i] = bspl
        rc[3, i] = dy - h * k7[i] - bspl
        rc[4, i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i])
