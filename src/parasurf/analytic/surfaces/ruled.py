"""Bilinear and ruled surfaces (Sec. 6-7 and 6-8 of the text).

* :class:`Bilinear` — the bilinear surface through four corner points (Sec. 6-7, Fig. 6-26):
  Q(u, w) = P00 (1-u)(1-w) + P01 (1-u) w + P10 u (1-w) + P11 u w. A hyperbolic paraboloid
  unless the corners are coplanar.
* :class:`Ruled` — the ruled surface blending two curves linearly, Eq. 6-43:
  Q(u, w) = P(0, w)(1 - u) + P(1, w) u; each curve's domain is mapped linearly onto w in [0, 1].

Both have ``param_names = ("u", "w")``, domain ((0, 1), (0, 1)), exact derivatives
(Q_uu = 0 for both: the rulings are the u lines) and tensor-product grids.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .. import _validate as V
from .._types import FloatArray
from ..base import Curve, Derivatives, Surface
from ..quadrature import interior_breaks

Jet3 = tuple[FloatArray, FloatArray, FloatArray]

__all__ = ["Bilinear", "Ruled"]


class Bilinear(Surface):
    """Bilinear surface through four corners (Sec. 6-7).

    Implements Q(u, w) = P00 (1-u)(1-w) + P01 (1-u) w + P10 u (1-w) + P11 u w, u, w in [0, 1].

    Parameters
    ----------
    p00, p01, p10, p11 : (3,) array_like
        The corners Q(0, 0), Q(0, 1), Q(1, 0), Q(1, 1) (2-D points get z = 0).

    Attributes
    ----------
    p00, p01, p10, p11 : (3,) ndarray, read-only
    corners : (2, 2, 3) ndarray, ``corners[i, j] = Q(i, j)``
    """

    param_names = ("u", "w")

    def __init__(self, p00: Any, p01: Any, p10: Any, p11: Any) -> None:
        self.p00 = V.point("p00", p00)
        self.p01 = V.point("p01", p01)
        self.p10 = V.point("p10", p10)
        self.p11 = V.point("p11", p11)
        c = np.array([[self.p00, self.p01], [self.p10, self.p11]])
        c.setflags(write=False)
        self.corners = c
        # Q = a + b u + c w + d u w
        self._a = self.p00
        self._b = self.p10 - self.p00
        self._c = self.p01 - self.p00
        self._d = self.p11 - self.p10 - self.p01 + self.p00

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, 1.0), (0.0, 1.0))

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        u, w = u[..., None], w[..., None]
        return self._a + self._b * u + self._c * w + self._d * (u * w)

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        u, w = u[..., None], w[..., None]
        z = np.zeros(u.shape[:-1] + (3,))
        return Derivatives(self._b + self._d * w, self._c + self._d * u, z, z + self._d, z.copy())

    def _grid(self, us: FloatArray, ws: FloatArray) -> FloatArray:
        return self._evaluate(us[:, None], ws[None, :])

    def _grid_derivatives(self, us: FloatArray, ws: FloatArray) -> Derivatives:
        uu, ww = np.broadcast_arrays(us[:, None], ws[None, :])
        return self._derivatives(uu, ww)

    def __repr__(self) -> str:
        return f"Bilinear({self.p00.tolist()}, {self.p01.tolist()}, {self.p10.tolist()}, {self.p11.tolist()})"


class Ruled(Surface):
    """Ruled surface between two curves, Eq. 6-43: Q(u, w) = P(0, w)(1 - u) + P(1, w) u.

    Parameters
    ----------
    c0, c1 : Curve
        P(0, w) and P(1, w). w in [0, 1] maps linearly onto each curve's own domain, so the
        ruling at w joins c0(a0 + w (b0 - a0)) to c1(a1 + w (b1 - a1)).

    Attributes
    ----------
    c0, c1 : Curve
    """

    param_names = ("u", "w")

    def __init__(self, c0: Curve, c1: Curve) -> None:
        for name, c in (("c0", c0), ("c1", c1)):
            if not isinstance(c, Curve):
                raise ValueError(f"{name}: expected a parasurf Curve, got {type(c).__name__}")
        self.c0, self.c1 = c0, c1
        self._map = [(float(c.domain[0]), float(c.domain[1] - c.domain[0])) for c in (c0, c1)]

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """None in u (the rulings are straight); in w both curves' breakpoints mapped onto [0, 1]."""
        bw = [(c.breakpoints() - a) / length for c, (a, length) in zip((self.c0, self.c1), self._map)]
        return np.empty(0), interior_breaks(np.concatenate(bw), 0.0, 1.0)

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, 1.0), (0.0, 1.0))

    def _curve_jets(self, w: FloatArray) -> list[Jet3]:
        """Values, first and second w-derivatives of both curves at w (chain rule of the domain map)."""
        out = []
        for c, (a, L) in zip((self.c0, self.c1), self._map):
            t = np.clip(a + L * w, *c.domain)
            out.append((c._evaluate(t), L * c._derivative(t, 1), L * L * c._derivative(t, 2)))
        return out

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        t0 = np.clip(self._map[0][0] + self._map[0][1] * w, *self.c0.domain)
        t1 = np.clip(self._map[1][0] + self._map[1][1] * w, *self.c1.domain)
        u = u[..., None]
        return (1.0 - u) * self.c0._evaluate(t0) + u * self.c1._evaluate(t1)

    @staticmethod
    def _combine(u: FloatArray, j0: Jet3, j1: Jet3) -> Derivatives:
        (a0, a1, a2), (b0, b1, b2) = j0, j1
        z = np.zeros(np.broadcast_shapes(u.shape[:-1] + (3,), a0.shape))
        return Derivatives(b0 - a0 + z, (1.0 - u) * a1 + u * b1, z, b1 - a1 + z, (1.0 - u) * a2 + u * b2)

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        j0, j1 = self._curve_jets(w)
        return self._combine(u[..., None], j0, j1)

    def _grid(self, us: FloatArray, ws: FloatArray) -> FloatArray:
        j0, j1 = self._curve_jets(ws)
        u = us[:, None, None]
        return (1.0 - u) * j0[0][None] + u * j1[0][None]

    def _grid_derivatives(self, us: FloatArray, ws: FloatArray) -> Derivatives:
        (a0, a1, a2), (b0, b1, b2) = self._curve_jets(ws)
        return self._combine(us[:, None, None], (a0[None], a1[None], a2[None]), (b0[None], b1[None], b2[None]))

    def __repr__(self) -> str:
        return f"Ruled({self.c0!r}, {self.c1!r})"
