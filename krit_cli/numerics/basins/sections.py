"""The plane P2 of a basin cross-section (Goman & Khramtsovsky 1998, sec. 3, figure 2), its
grid, the basin labels and the integrator settings shared by every basin computation. No I/O."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

UNRESOLVED = -1
DIVERGED = -2
FAILED = -3
LABEL_NAMES = {UNRESOLVED: "unresolved", DIVERGED: "diverged", FAILED: "failed"}

DEFAULT_SAFETY = 0.5
DEFAULT_CONTRACTION = 0.9
DEFAULT_HITS = 2


@dataclass
class SectionPlane:
    """Plane x = origin + u e1 + v e2 (e1, e2 orthonormal). For a plane of two state axes i, j
    (:meth:`axes`) the origin has x_i = x_j = 0, so (u, v) are the values of those states."""

    origin: np.ndarray
    e1: np.ndarray
    e2: np.ndarray

    @classmethod
    def axes(cls, center, i: int, j: int) -> "SectionPlane":
        """The plane of states i and j through ``center`` (the other states fixed there)."""
        c = np.array(center, dtype=np.float64, copy=True)
        if i == j:
            raise ValueError("the two axes of a section must differ")
        n = c.shape[0]
        e1 = np.zeros(n)
        e2 = np.zeros(n)
        e1[i] = 1.0
        e2[j] = 1.0
        c[i] = 0.0
        c[j] = 0.0
        return cls(c, e1, e2)

    @classmethod
    def from_directions(cls, center, d1, d2) -> "SectionPlane":
        """Plane through ``center`` spanned by d1, d2 (Gram-Schmidt; u = v = 0 at the centre)."""
        c = np.array(center, dtype=np.float64, copy=True)
        a = np.asarray(d1, dtype=np.float64)
        b = np.asarray(d2, dtype=np.float64)
        na = np.linalg.norm(a)
        if not na > 0:
            raise ValueError("section direction 1 is zero")
        e1 = a / na
        b = b - (b @ e1) * e1
        nb = np.linalg.norm(b)
        if not nb > 1e-12 * max(1.0, np.linalg.norm(d2)):
            raise ValueError("section directions are parallel")
        return cls(c, e1, b / nb)

    def point(self, u, v) -> np.ndarray:
        """States at plane coordinates (u, v) (broadcast: (..., n))."""
        u = np.asarray(u, dtype=np.float64)[..., None]
        v = np.asarray(v, dtype=np.float64)[..., None]
        return self.origin + u * self.e1 + v * self.e2

    def project(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Plane coordinates of the orthogonal projection of states x (..., n)."""
        d = np.asarray(x, dtype=np.float64) - self.origin
        return d @ self.e1, d @ self.e2

    def grid(self, u_range, v_range, n1: int, n2: int):
        """Nodes u (n1,), v (n2,) and states X0 (n1*n2, n), node k = j*n1 + i at (u_i, v_j)."""
        if n1 < 2 or n2 < 2:
            raise ValueError("a section grid needs at least 2 x 2 nodes")
        u = np.linspace(float(u_range[0]), float(u_range[1]), int(n1))
        v = np.linspace(float(v_range[0]), float(v_range[1]), int(n2))
        U, Vv = np.meshgrid(u, v)  # (n2, n1)
        X0 = np.ascontiguousarray(self.point(U.ravel(), Vv.ravel()))
        return u, v, X0



@dataclass
class IntegrationSettings:
    """Integrator options of every run of the basin computation."""

    method: str = "dopri5"
    rtol: float = 1e-8
    atol: float = 1e-10
    bound: float = 1e8
    max_steps: int = 1_000_000

