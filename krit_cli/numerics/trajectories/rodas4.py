"""RODAS4, the L-stable stiffly accurate Rosenbrock method of order 4 (embedded order 3): its
coefficients, one step and the dense output.

Hairer & Wanner, *Solving ODEs II*, 2nd ed., sec. IV.7, coefficients of Hairer's code RODAS in the
transformed variables u_i: (I/(h gamma) - J) u_i = f(x + sum_j a_ij u_j) + sum_j c_ij u_j / h,
x1 = x + sum_i m_i u_i, the last stage u_6 being the error estimate. Dense output: cubic Hermite
interpolation (order 3) from (x0, f0, x1, f1), f1 being the next step's first stage anyway."""

import numpy as np
from numba import njit

from ..core.linalg import lu_factor, lu_solve


# ---- RODAS4 (HW II sec. IV.7; gamma = 1/4; u-form: (I/(h gamma) - J) u_i = f(x + sum a_ij u_j)
#      + sum c_ij u_j / h; x1 = x + sum m_i u_i; error estimate u_6) ------------------------
ROS_GAMMA = 0.25
ROS_A = np.zeros((6, 6))
ROS_A[1, 0] = 1.544
ROS_A[2, 0] = 0.9466785280815826
ROS_A[2, 1] = 0.2557011698983284
ROS_A[3, 0] = 3.314825187068521
ROS_A[3, 1] = 2.896124015972201
ROS_A[3, 2] = 0.9986419139977817
ROS_A[4, 0] = 1.221224509226641
ROS_A[4, 1] = 6.019134481288629
ROS_A[4, 2] = 12.53708332932087
ROS_A[4, 3] = -0.6878860361058950
ROS_A[5, :4] = ROS_A[4, :4]
ROS_A[5, 4] = 1.0
ROS_C = np.zeros((6, 6))
ROS_C[1, 0] = -5.6688
ROS_C[2, 0] = -2.430093356833875
ROS_C[2, 1] = -0.2063599157091915
ROS_C[3, 0] = -0.1073529058151375
ROS_C[3, 1] = -9.594562251023355
ROS_C[3, 2] = -20.47028614809616
ROS_C[4, 0] = 7.496443313967647
ROS_C[4, 1] = -10.24680431464352
ROS_C[4, 2] = -33.99990352819905
ROS_C[4, 3] = 11.70890893206160
ROS_C[5, 0] = 8.083246795921522
ROS_C[5, 1] = -7.981132988064893
ROS_C[5, 2] = -31.52159432874371
ROS_C[5, 3] = 16.31930543123136
ROS_C[5, 4] = -6.058818238834054


@njit(cache=True)
def _hermite_dense(x, x1, f0, f1, h, rc):
    """Cubic Hermite interpolant in the same form as the DOPRI5 extension (rc[4] = 0)."""
    n = x.shape[0]
    for i in range(n):
        dy = x1[i] - x[i]
        bspl = h * f0[i] - dy
        rc[0, i] = x[i]
        rc[1, i] = dy
        rc[2, i] = bspl
        rc[3, i] = dy - h * f1[i] - bspl
        rc[4, i] = 0.0


@njit(cache=True)
def _rodas4_step(rhs, x, f0, p, h, J, E, piv, U, y, ftmp, x1):
    """One RODAS4 step with J = df/dx(x) and f0 = f(x); x1 and U[5] (= error estimate).

    Returns False when I/(h gamma) - J is singular.
    """
    n = x.shape[0]
    fac = 1.0 / (h * ROS_GAMMA)
    for i in range(n):
        for j in range(n):
            E[i, j] = -J[i, j]
        E[i, i] += fac
    if lu_factor(E, piv) == 0:
        return False
    for i in range(n):
        U[0, i] = f0[i]
    lu_solve(E, piv, U[0])
    inv_h = 1.0 / h
    for s in range(1, 6):
        for i in range(n):
            acc = x[i]
            for j in range(s):
                acc += ROS_A[s, j] * U[j, i]
            y[i] = acc
        rhs(y, p, ftmp)
        for i in range(n):
            acc = ftmp[i]
            for j in range(s):
                acc += ROS_C[s, j] * inv_h * U[j, i]
            U[s, i] = acc
        lu_solve(E, piv, U[s])
    for i in range(n):
        x1[i] = y[i] + U[5, i]
    return True
