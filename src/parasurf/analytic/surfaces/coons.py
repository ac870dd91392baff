"""Linear and bicubic Coons surfaces (Sec. 6-9 and 6-10 of the text).

* :class:`LinearCoons`: the bilinearly blended patch through four boundary curves, the two
  ruled surfaces of Eq. 6-43 / 6-44 minus the bilinear surface of the corners,
  Q = P(0,w)(1-u) + P(1,w) u + P(u,0)(1-w) + P(u,1) w - [corner bilinear term].
* :class:`BicubicCoons`: the Hermite tensor-product patch Q(u, w) = [F(u)] [B] [F(w)]^T with the
  cubic Hermite blending functions of Eq. 5-27 and the 4x4 geometry matrix [B] of corners,
  u and w tangents and twists.

Both have ``param_names = ("u", "w")``, domain ((0, 1), (0, 1)), exact derivatives and
tensor-product grids. The formulas in full: ``docs/analytic.md`` ("Coons patches").
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...tolerances import DEFAULT_TOLERANCES
from .. import _validate as V
from .._types import FloatArray
from ..base import Curve, Derivatives, Surface
from ..quadrature import interior_breaks

Jet3 = tuple[FloatArray, FloatArray, FloatArray]

__all__ = ["LinearCoons", "BicubicCoons"]


class LinearCoons(Surface):
    """Linear (bilinearly blended) Coons surface through four boundary curves (Sec. 6-9).

    Parameters
    ----------
    c_u0, c_u1 : Curve
        The boundaries P(u, 0) and P(u, 1); u in [0, 1] maps linearly onto each curve's domain.
    c_0w, c_1w : Curve
        The boundaries P(0, w) and P(1, w); w in [0, 1] maps onto each curve's domain.
    tol : float, keyword-only
        Corner agreement tolerance relative to the size of the boundary curves' end points
        (default ``DEFAULT_TOLERANCES.distance``). Corners that differ by more raise
        ``ValueError`` naming the corner and the distance; within it, the two curve ends are
        averaged, so each boundary is reproduced to within the tolerance.

    Attributes
    ----------
    c_u0, c_u1, c_0w, c_1w : Curve
    corners : (2, 2, 3) ndarray, ``corners[i, j] = P(i, j)``
    """

    param_names = ("u", "w")

    def __init__(self, c_u0: Curve, c_u1: Curve, c_0w: Curve, c_1w: Curve, *, tol: float | None = None) -> None:
        curves = {"c_u0": c_u0, "c_u1": c_u1, "c_0w": c_0w, "c_1w": c_1w}
        for name, c in curves.items():
            if not isinstance(c, Curve):
                raise ValueError(f"{name}: expected a parasurf Curve, got {type(c).__name__}")
        tol = DEFAULT_TOLERANCES.distance if tol is None else V.scalar("tol", tol, positive=True)
        self.c_u0, self.c_u1, self.c_0w, self.c_1w = c_u0, c_u1, c_0w, c_1w

        def ends(c: Curve) -> FloatArray:
            return c._evaluate(np.asarray(c.domain, dtype=np.float64))

        eu0, eu1, e0w, e1w = (ends(c) for c in (c_u0, c_u1, c_0w, c_1w))
        pairs = {
            (0, 0): (eu0[0], e0w[0], "c_u0 start", "c_0w start"),
            (1, 0): (eu0[1], e1w[0], "c_u0 end", "c_1w start"),
            (0, 1): (eu1[0], e0w[1], "c_u1 start", "c_0w end"),
            (1, 1): (eu1[1], e1w[1], "c_u1 end", "c_1w end"),
        }
        allp = np.concatenate([eu0, eu1, e0w, e1w])
        size = max(float(np.ptp(allp, axis=0).max()), float(np.abs(allp).max()), 1e-300)
        corners = np.empty((2, 2, 3))
        for (i, j), (a, b, na, nb) in pairs.items():
            dist = float(np.linalg.norm(a - b))
            if dist > tol * size:
                raise ValueError(f"corner P({i}, {j}): expected the boundaries to meet, got {na} = {a.tolist()} and "
                                 f"{nb} = {b.tolist()}, {dist:.6g} apart (tolerance {tol * size:.3g})")
            corners[i, j] = 0.5 * (a + b)
        corners.setflags(write=False)
        self.corners = corners
        self._map = [(float(c.domain[0]), float(c.domain[1] - c.domain[0])) for c in (c_u0, c_u1, c_0w, c_1w)]

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """In u the breakpoints of c_u0 and c_u1, in w those of c_0w and c_1w, mapped onto [0, 1]."""
        curves = (self.c_u0, self.c_u1, self.c_0w, self.c_1w)
        mapped = [(c.breakpoints() - a) / length for c, (a, length) in zip(curves, self._map)]
        return (interior_breaks(np.concatenate(mapped[:2]), 0.0, 1.0),
                interior_breaks(np.concatenate(mapped[2:]), 0.0, 1.0))

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, 1.0), (0.0, 1.0))

    def _jet(self, k: int, x: FloatArray) -> Jet3:
        c = (self.c_u0, self.c_u1, self.c_0w, self.c_1w)[k]
        a, L = self._map[k]
        t = np.clip(a + L * x, *c.domain)
        return c._evaluate(t), L * c._derivative(t, 1), L * L * c._derivative(t, 2)

    def _value(self, u: FloatArray, w: FloatArray, jets: Sequence[Jet3]) -> FloatArray:
        """Coons formula with u, w shaped (..., 1) and the curve jets (c_u0, c_u1, c_0w, c_1w) broadcasting."""
        cu0, cu1, c0w, c1w = jets
        P = self.corners
        f0u, f1u, f0w, f1w = 1.0 - u, u, 1.0 - w, w
        bil = (f0u * f0w) * P[0, 0] + (f0u * f1w) * P[0, 1] + (f1u * f0w) * P[1, 0] + (f1u * f1w) * P[1, 1]
        q: FloatArray = f0u * c0w[0] + f1u * c1w[0] + f0w * cu0[0] + f1w * cu1[0] - bil
        return q

    def _partials(self, u: FloatArray, w: FloatArray, jets: Sequence[Jet3]) -> Derivatives:
        """The derivatives of :meth:`_value`, each of its shape."""
        cu0, cu1, c0w, c1w = jets
        P = self.corners
        f0u, f1u, f0w, f1w = 1.0 - u, u, 1.0 - w, w
        shape = np.broadcast_shapes(u.shape, w.shape, *(c[0].shape for c in jets))
        # d/du and d/dw of the bilinear corner term
        bil_u = f0w * (P[1, 0] - P[0, 0]) + f1w * (P[1, 1] - P[0, 1])
        bil_w = f0u * (P[0, 1] - P[0, 0]) + f1u * (P[1, 1] - P[1, 0])
        qu = -c0w[0] + c1w[0] + f0w * cu0[1] + f1w * cu1[1] - bil_u
        qw = f0u * c0w[1] + f1u * c1w[1] - cu0[0] + cu1[0] - bil_w
        quu = f0w * cu0[2] + f1w * cu1[2]
        quw = -c0w[1] + c1w[1] - cu0[1] + cu1[1] - (P[0, 0] - P[0, 1] - P[1, 0] + P[1, 1])
        qww = f0u * c0w[2] + f1u * c1w[2]
        return Derivatives(*(np.broadcast_to(x, shape).copy() for x in (qu, qw, quu, quw, qww)))

    def _jets(self, u: FloatArray, w: FloatArray) -> list[Jet3]:
        return [self._jet(0, u), self._jet(1, u), self._jet(2, w), self._jet(3, w)]

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        return self._value(u[..., None], w[..., None], self._jets(u, w))

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        return self._partials(u[..., None], w[..., None], self._jets(u, w))

    def _grid_jets(self, us: FloatArray, ws: FloatArray) -> list[Jet3]:
        ju = [self._jet(k, us) for k in (0, 1)]
        jw = [self._jet(k, ws) for k in (2, 3)]
        return ([(a[:, None, :], b[:, None, :], c[:, None, :]) for a, b, c in ju]
                + [(a[None, :, :], b[None, :, :], c[None, :, :]) for a, b, c in jw])

    def _grid(self, us: FloatArray, ws: FloatArray) -> FloatArray:
        return self._value(us[:, None, None], ws[None, :, None], self._grid_jets(us, ws))

    def _grid_derivatives(self, us: FloatArray, ws: FloatArray) -> Derivatives:
        return self._partials(us[:, None, None], ws[None, :, None], self._grid_jets(us, ws))

    def __repr__(self) -> str:
        return f"LinearCoons({self.c_u0!r}, {self.c_u1!r}, {self.c_0w!r}, {self.c_1w!r})"


# cubic Hermite blending functions as coefficient rows of [x^3 x^2 x 1] (Eq. 5-27)
_HERMITE = np.array([[2.0, -3.0, 0.0, 1.0],
                     [-2.0, 3.0, 0.0, 0.0],
                     [1.0, -2.0, 1.0, 0.0],
                     [1.0, -1.0, 0.0, 0.0]])

# Hermite coefficients [P0, P1, P0', P1'] -> cubic Bezier points [b0, b1, b2, b3]
_HERMITE_TO_BEZIER = np.array([[1.0, 0.0, 0.0, 0.0],
                               [1.0, 0.0, 1.0 / 3.0, 0.0],
                               [0.0, 1.0, 0.0, -1.0 / 3.0],
                               [0.0, 1.0, 0.0, 0.0]])


def _hermite_basis(x: FloatArray, n: int) -> FloatArray:
    """n-th derivative of [F1 F2 F3 F4](x), shape x.shape + (4,)."""
    if n == 0:
        mono = np.stack([x ** 3, x ** 2, x, np.ones_like(x)], axis=-1)
    elif n == 1:
        mono = np.stack([3 * x ** 2, 2 * x, np.ones_like(x), np.zeros_like(x)], axis=-1)
    else:
        mono = np.stack([6 * x, 2 * np.ones_like(x), np.zeros_like(x), np.zeros_like(x)], axis=-1)
    out: FloatArray = mono @ _HERMITE.T
    return out


class BicubicCoons(Surface):
    """Bicubic Coons (Hermite tensor-product) patch with explicit corner twist vectors (Sec. 6-10).

    Implements Q(u, w) = [F(u)] [B] [F(w)]^T with the cubic Hermite blending functions
    F = [F1 F2 F3 F4] and

        [B] = [[P00,   P01,   Pw00,   Pw01 ],
               [P10,   P11,   Pw10,   Pw11 ],
               [Pu00,  Pu01,  Puw00,  Puw01],
               [Pu10,  Pu11,  Puw10,  Puw11]]

    Parameters
    ----------
    corners : (2, 2, 3) array_like
        ``corners[i, j] = Q(i, j)``.
    tangents_u : (2, 2, 3) array_like
        ``tangents_u[i, j] = Q_u(i, j)``.
    tangents_w : (2, 2, 3) array_like
        ``tangents_w[i, j] = Q_w(i, j)``.
    twists : (2, 2, 3) array_like
        ``twists[i, j] = Q_uw(i, j)`` (zero twists give the Ferguson / F-patch).

    Attributes
    ----------
    corners, tangents_u, tangents_w, twists : (2, 2, 3) ndarray, read-only
    geometry : (4, 4, 3) ndarray, the matrix [B]
    """

    param_names = ("u", "w")

    def __init__(self, corners: Any, tangents_u: Any, tangents_w: Any, twists: Any) -> None:
        arrs = {}
        for name, val in (("corners", corners), ("tangents_u", tangents_u), ("tangents_w", tangents_w),
                          ("twists", twists)):
            a = V.finite_array(name, val)
            if a.shape == (2, 2, 2):
                a = np.concatenate([a, np.zeros((2, 2, 1))], axis=-1)
                a.setflags(write=False)
            if a.shape != (2, 2, 3):
                raise ValueError(f"{name}: expected shape (2, 2, 3) indexed [i, j] for the corner (u = i, w = j), "
                                 f"got {a.shape}")
            arrs[name] = a
        self.corners, self.tangents_u = arrs["corners"], arrs["tangents_u"]
        self.tangents_w, self.twists = arrs["tangents_w"], arrs["twists"]
        b = np.empty((4, 4, 3))
        b[:2, :2] = self.corners
        b[:2, 2:] = self.tangents_w
        b[2:, :2] = self.tangents_u
        b[2:, 2:] = self.twists
        b.setflags(write=False)
        self.geometry = b

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, 1.0), (0.0, 1.0))

    def bezier_net(self) -> FloatArray:
        """The exact bicubic Bezier control net of this patch, shape (4, 4, 3).

        Each direction maps Hermite data to Bezier points by b0 = P0, b1 = P0 + P0'/3,
        b2 = P1 - P1'/3, b3 = P1; the inner points carry the twists (b11 = P00 + Pu00/3 + Pw00/3 + Puw00/9).
        """
        a = _HERMITE_TO_BEZIER
        out: FloatArray = np.einsum("ik,klc,jl->ijc", a, self.geometry, a)
        return out

    def _combine(self, fu: FloatArray, fw: FloatArray, expr: str) -> FloatArray:
        if expr == "grid":
            # (nu, 4) x (4, 4, 3) -> (nu, 4, 3), then (nw, 4) @ -> (nu, nw, 3): two BLAS-friendly steps
            tmp = np.tensordot(fu, self.geometry, axes=(1, 0))
            out: FloatArray = np.matmul(fw, tmp)
            return out
        return np.asarray(np.einsum(expr, fu, self.geometry, fw), dtype=np.float64)

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        return self._combine(_hermite_basis(u, 0), _hermite_basis(w, 0), "...i,ijc,...j->...c")

    def _all_derivatives(self, u: FloatArray, w: FloatArray, expr: str) -> Derivatives:
        fu = [_hermite_basis(u, n) for n in range(3)]
        fw = [_hermite_basis(w, n) for n in range(3)]
        c = self._combine
        return Derivatives(c(fu[1], fw[0], expr), c(fu[0], fw[1], expr), c(fu[2], fw[0], expr),
                           c(fu[1], fw[1], expr), c(fu[0], fw[2], expr))

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        return self._all_derivatives(u, w, "...i,ijc,...j->...c")

    def _grid(self, us: FloatArray, ws: FloatArray) -> FloatArray:
        return self._combine(_hermite_basis(us, 0), _hermite_basis(ws, 0), "grid")

    def _grid_derivatives(self, us: FloatArray, ws: FloatArray) -> Derivatives:
        return self._all_derivatives(us, ws, "grid")

    def __repr__(self) -> str:
        return f"BicubicCoons(corners={self.corners.tolist()}, ...)"
