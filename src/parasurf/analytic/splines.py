"""Bézier and (rational) B-spline curves.

Bézier curve (the text, chapter 5): P(t) = sum_i B_i J_{n,i}(t), 0 <= t <= 1, with the
Bernstein basis J_{n,i}(t) = C(n, i) t^i (1 - t)^(n - i) and n = degree = number of points - 1.

B-spline curve (Eq. 5-83): P(t) = sum_i B_i N_{i,k}(t) with the Cox-de Boor basis of order
k (Eq. 5-84); parasurf says ``degree`` = k - 1. The default knot vector is the text's open
uniform integer vector (Eq. 5-84), so the curve starts at B_1 and ends at B_{n+1}.
With weights h_i > 0 the curve is rational: P(t) = sum h_i B_i N_i / sum h_i N_i, evaluated
in homogeneous coordinates [h B, h] and divided.

Evaluation gathers only the ``degree + 1`` non-zero basis functions of each parameter's knot
span; derivatives are exact (basis derivatives, and for rational curves the quotient rule on
the homogeneous coordinates).
"""
from __future__ import annotations

from math import comb
from typing import Any

import numpy as np

from . import _validate as V
from ._types import FloatArray
from .base import Curve
from .basis import bezier_knots, check_degree, check_knots, find_span, local_basis, local_values, open_uniform_knots
from .quadrature import interior_breaks
from .transforms import apply_points

__all__ = ["BezierCurve", "BSplineCurve"]

_BLOCK = 4096


def check_weights(name: str, weights: Any, shape: tuple[int, ...]) -> FloatArray:
    """Finite, strictly positive weights of exactly ``shape``; read-only float64 copy."""
    w = V.finite_array(name, weights)
    if w.shape != shape:
        raise ValueError(f"{name}: expected weights of shape {shape} (one per control point), got shape {w.shape}")
    if np.any(w <= 0):
        idx = tuple(int(i) for i in np.argwhere(w <= 0)[0])
        raise ValueError(f"{name}: expected weights > 0, got {w[idx]!r} at index {idx}")
    return w


def rational_derivatives(h: FloatArray, order: int) -> list[FloatArray]:
    """Derivatives of P = A / w from those of the homogeneous point [A, w].

    Implements the quotient rule in Leibniz form,
    P^(k) = (A^(k) - sum_{i=1..k} C(k, i) w^(i) P^(k - i)) / w.

    Parameters
    ----------
    h : ndarray, (order + 1, ..., 4)
        ``h[k]`` is the k-th derivative of [A, w].
    order : int

    Returns
    -------
    list of ndarray, each (..., 3)
        P, P', ..., P^(order).
    """
    w = h[..., 3:]
    out = [h[0, ..., :3] / w[0]]
    for k in range(1, order + 1):
        acc = h[k, ..., :3].copy()
        for i in range(1, k + 1):
            acc -= comb(k, i) * w[i] * out[k - i]
        out.append(acc / w[0])
    return out


class _SplineCurve(Curve):
    """Shared machinery: a (rational) B-spline curve on validated data."""

    def _setup(self, points: FloatArray, degree: int, knots: FloatArray, weights: FloatArray | None) -> None:
        self._p = degree
        self._n = points.shape[0]
        self._knots = knots
        self._weights = weights
        if weights is None:
            ctrl = np.ascontiguousarray(points)
        else:
            ctrl = np.concatenate([points * weights[:, None], weights[:, None]], axis=1)
        ctrl.setflags(write=False)
        self._ctrl = ctrl
        self._domain = (float(knots[degree]), float(knots[self._n]))
        self.max_derivative = max(2, degree)

    @property
    def domain(self) -> tuple[float, float]:
        return self._domain

    def breakpoints(self) -> FloatArray:
        """The distinct interior knots (the curve is C^(degree - multiplicity) there)."""
        return interior_breaks(self._knots, *self._domain)

    def _homogeneous(self, t: FloatArray, order: int) -> FloatArray:
        """Derivatives 0..order of the (homogeneous) curve, (order + 1, *t.shape, dim)."""
        flat = t.ravel()
        total = flat.shape[0]
        dim = self._ctrl.shape[1]
        out = np.empty((order + 1, total, dim))
        offsets = np.arange(self._p + 1) - self._p
        # blocks keep the temporaries in cache (and out of fresh pages): several times faster
        for start in range(0, total, _BLOCK):
            sl = slice(start, min(start + _BLOCK, total))
            tb = flat[sl]
            span = find_span(self._knots, self._p, self._n, tb)
            gathered = np.take(self._ctrl, span[:, None] + offsets, axis=0)  # (B, p+1, dim): active points
            if order == 0:
                vals = local_values(self._knots, self._p, tb, span)  # (p+1, B)
                np.einsum("an,nac->nc", vals, gathered, out=out[0, sl])
            else:
                loc = local_basis(self._knots, self._p, tb, span, order)  # (order+1, B, p+1)
                np.einsum("kna,nac->knc", loc, gathered, out=out[:, sl])
        return out.reshape((order + 1,) + t.shape + (dim,))

    def _evaluate(self, t: FloatArray) -> FloatArray:
        h: FloatArray = self._homogeneous(t, 0)[0]
        return h if self._weights is None else h[..., :3] / h[..., 3:]

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        h = self._homogeneous(t, n)
        if self._weights is None:
            out: FloatArray = h[n]
            return out
        return rational_derivatives(h, n)[n]


class BezierCurve(_SplineCurve):
    """Bézier curve P(t) = sum_i B_i J_{n,i}(t), t in [0, 1] (the text, chapter 5).

    Parameters
    ----------
    points : array_like, (n + 1, 3) or (n + 1, 2)
        The defining polygon B_1 ... B_{n+1}, at least 2 points; 2-D points get z = 0.

    Attributes
    ----------
    points : ndarray, (n + 1, 3)
        Read-only copy of the control points.
    degree : int
        n = number of points - 1 (the text's order k = n + 1).

    Notes
    -----
    Evaluated as the B-spline with knots ``[0]*(n+1) + [1]*(n+1)``, which equals the
    Bernstein form exactly and is the stable (de Casteljau-equivalent) recursion.
    """

    def __init__(self, points: Any) -> None:
        pts = V.points("points", points, min_len=2)
        self.points = pts
        self.degree = pts.shape[0] - 1
        self._setup(pts, self.degree, bezier_knots(self.degree), None)

    @property
    def is_rational(self) -> bool:
        return False

    def transform(self, m: Any) -> BezierCurve:
        """The same Bézier curve with its control points moved by ``m`` (exact: affine invariance)."""
        return BezierCurve(apply_points(self.points, V.matrix4("m", m)))

    def __repr__(self) -> str:
        return f"BezierCurve(degree={self.degree}, points={self.points.tolist()!r})"


class BSplineCurve(_SplineCurve):
    """(Rational) B-spline curve P(t) = sum_i B_i N_{i,k}(t) (Eq. 5-83, basis Eq. 5-84).

    Parameters
    ----------
    points : array_like, (n, 3) or (n, 2)
        Control polygon, at least ``degree + 1`` points; 2-D points get z = 0.
    degree : int, optional
        Polynomial degree, 1 <= degree < n (the text's order k = degree + 1). Default 3 (cubic, k = 4).
    knots : array_like, (n + degree + 1,), optional
        Full non-decreasing knot vector. Default: the text's open uniform integer vector
        (Eq. 5-84), domain (0, n - degree).
    weights : array_like, (n,), optional
        Positive homogeneous weights; when given the curve is rational (NURBS).

    Attributes
    ----------
    points, degree, knots, weights
        Read-only validated copies (``weights`` is None for a polynomial curve).
    is_rational : bool
    domain : (float, float)
        ``(knots[degree], knots[n])``.
    """

    def __init__(self, points: Any, degree: int = 3, knots: Any = None, weights: Any = None) -> None:
        pts = V.points("points", points, min_len=2)
        n = pts.shape[0]
        p = check_degree("degree", degree, n, points_name="points")
        if knots is None:
            kn = open_uniform_knots(n, p)
            kn.setflags(write=False)
        else:
            kn = check_knots("knots", knots, p, n)
        w = None if weights is None else check_weights("weights", weights, (n,))
        self.points = pts
        self.degree = p
        self.knots = kn
        self.weights = w
        self._setup(pts, p, kn, w)

    @property
    def is_rational(self) -> bool:
        return self.weights is not None

    def transform(self, m: Any) -> BSplineCurve:
        """The same B-spline with its control points moved by the affine ``m``.

        Exact for rational curves too: an affine map commutes with the weighted average.
        """
        return BSplineCurve(apply_points(self.points, V.matrix4("m", m)), self.degree, self.knots, self.weights)

    def __repr__(self) -> str:
        return (f"BSplineCurve(n_points={self._n}, degree={self.degree}, "
                f"rational={self.is_rational}, domain={self.domain})")
