"""Bernstein and B-spline basis functions, vectorized over the parameter.

The text writes the Bézier basis J_{n,i}(t) = C(n, i) t^i (1 - t)^(n - i) and the B-spline
basis N_{i,k}(t) of *order* k by the Cox-de Boor recursion with the open uniform integer knot
vector (Eq. 5-83, 5-84); parasurf says ``degree`` (k = degree + 1). Chapter 5 is not part of
the seed text: its equation numbers are the ones the project contract uses.

Two evaluation forms: dense basis matrices ``(derivatives + 1, *t.shape, n_points)``
(:func:`bspline_basis`, :func:`bernstein`) for tensor grids, and the ``degree + 1`` non-zero
values per point with the knot span index (:func:`local_basis`) for scattered points, by the
triangular Cox-de Boor recursion of Piegl & Tiller (Algorithms A2.1-A2.3) run for all points at
once. Details: ``docs/analytic.md`` ("Basis functions").
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..tolerances import DEFAULT_TOLERANCES
from . import _validate as V
from ._types import FloatArray, IndexArray

__all__ = ["bernstein", "open_uniform_knots", "bspline_basis"]


# ---------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------
def check_degree(name: str, degree: Any, n_points: int, points_name: str = "points") -> int:
    """Validate a B-spline degree against the number of control points.

    Returns the degree as an int; ``ValueError`` naming ``name`` (or ``points_name``
    when there are too few points) otherwise. Requires ``1 <= degree < n_points``
    (the text's ``2 <= k <= n + 1``).
    """
    p = V.integer(name, degree, minimum=1)
    if p >= n_points:
        raise ValueError(
            f"{points_name}: degree {name} = {p} (order k = {p + 1}) needs at least {p + 1} control points, "
            f"got {n_points}")
    return p


def check_knots(name: str, knots: Any, degree: int, n_points: int) -> FloatArray:
    """Validate a full knot vector for ``n_points`` control points of ``degree``.

    Parameters
    ----------
    name : str
        Parameter name for error messages.
    knots : array_like, (n_points + degree + 1,)
        Finite, non-decreasing knots with a non-empty domain ``knots[degree] < knots[n_points]``
        and no knot of multiplicity above ``degree + 1``.
    degree, n_points : int
        Already validated.

    Returns
    -------
    ndarray, (n_points + degree + 1,)
        A read-only float64 copy.
    """
    u = V.finite_array(name, knots, ndim=1)
    expected = n_points + degree + 1
    if u.shape[0] != expected:
        raise ValueError(
            f"{name}: expected n_points + degree + 1 = {n_points} + {degree} + 1 = {expected} knots, got {u.shape[0]}")
    du = np.diff(u)
    if np.any(du < 0):
        i = int(np.argmax(du < 0))
        raise ValueError(f"{name}: expected non-decreasing knots, got {u[i]!r} followed by {u[i + 1]!r} at index {i}")
    if not u[n_points] > u[degree]:
        raise ValueError(
            f"{name}: expected a non-empty domain knots[{degree}] < knots[{n_points}], "
            f"got [{u[degree]!r}, {u[n_points]!r}]")
    # a knot repeated more than degree + 1 times makes a basis function vanish identically
    _, counts = np.unique(u, return_counts=True)
    if counts.max() > degree + 1:
        raise ValueError(
            f"{name}: expected knot multiplicities of at most degree + 1 = {degree + 1}, got {int(counts.max())}")
    return u


def _check_derivatives(derivatives: Any) -> int:
    return V.integer("derivatives", derivatives, minimum=0)


# ---------------------------------------------------------------------------
# knot vectors
# ---------------------------------------------------------------------------
def open_uniform_knots(n_points: int, degree: int) -> FloatArray:
    """The text's open uniform integer knot vector (Eq. 5-84).

    ``[0]*(degree + 1) + [1, 2, ..., n_points - degree - 1] + [n_points - degree]*(degree + 1)``,
    i.e. with the text's order k = degree + 1 and n + 1 = n_points vertices: x_i = 0 for
    i < k, i - k + 1 for k <= i <= n, n - k + 2 for i > n.

    Parameters
    ----------
    n_points : int
        Number of control points (the text's n + 1), at least ``degree + 1``.
    degree : int
        Polynomial degree, at least 1.

    Returns
    -------
    ndarray, (n_points + degree + 1,)
        Float64 knots; the parameter domain is ``(0, n_points - degree)``.
    """
    n = V.integer("n_points", n_points, minimum=2)
    p = check_degree("degree", degree, n, points_name="n_points")
    inner = np.arange(1, n - p, dtype=np.float64)
    return np.concatenate([np.zeros(p + 1), inner, np.full(p + 1, float(n - p))])


# ---------------------------------------------------------------------------
# span finding and local basis values
# ---------------------------------------------------------------------------
def last_nonempty_span(knots: FloatArray, degree: int, n_points: int) -> int:
    """Index s <= n_points - 1 of the last span with knots[s] < knots[s + 1]."""
    nonempty = np.nonzero(knots[degree:n_points] < knots[degree + 1:n_points + 1])[0]
    return int(nonempty[-1]) + degree


def find_span(knots: FloatArray, degree: int, n_points: int, t: FloatArray) -> IndexArray:
    """Knot span index s of every parameter, ``knots[s] <= t < knots[s + 1]``.

    ``t`` must already lie in the domain ``[knots[degree], knots[n_points]]``; the right end
    of the domain belongs to the last non-empty span (so that evaluation there is the limit
    from the left). Implemented with ``np.searchsorted`` (Algorithm A2.1, vectorized).

    Returns
    -------
    ndarray of intp, ``t.shape``
    """
    s = np.searchsorted(knots, t, side="right") - 1
    np.minimum(s, last_nonempty_span(knots, degree, n_points), out=s)
    np.maximum(s, degree, out=s)
    return s


def local_values(knots: FloatArray, degree: int, t: FloatArray, span: IndexArray) -> FloatArray:
    """The ``degree + 1`` non-zero basis values at each parameter, laid out ``(degree + 1, N)``.

    The values-only fast path of :func:`local_basis`: the Cox-de Boor recursion (Eq. 5-84)
    in the form of Algorithm A2.2, with the inner loop over the functions of one degree
    done as whole-array operations. Row r is N_{span - degree + r}.
    """
    p = degree
    npts = t.shape[0]
    k = np.arange(1, p + 1)[:, None]
    right = knots[span + k] - t          # right[k - 1] = U[s + k] - t
    left = t - knots[span + 1 - k]       # left[k - 1] = t - U[s + 1 - k]
    vals = np.ones((1, npts))
    for j in range(1, p + 1):
        r, l_ = right[:j], left[j - 1::-1]
        # r + l_ are knot differences straddling the point's non-empty span: never zero
        temp = vals / (r + l_)
        new = np.empty((j + 1, npts))
        new[:j] = r * temp
        new[j] = 0.0
        new[1:] += l_ * temp
        vals = new
    return vals


def local_basis(knots: FloatArray, degree: int, t: FloatArray, span: IndexArray,
                derivatives: int = 0) -> FloatArray:
    """The ``degree + 1`` non-zero B-spline basis values (and derivatives) at each parameter.

    Implements the Cox-de Boor recursion (Eq. 5-84) in the triangular form of Algorithms
    A2.2 / A2.3 (Piegl & Tiller), for all parameters at once. Divisions are by knot
    differences that straddle the non-empty span of each point, so none is zero.

    Parameters
    ----------
    knots : ndarray, (n_points + degree + 1,)
        Validated knot vector.
    degree : int
    t : ndarray, (N,)
        Parameters inside the domain.
    span : ndarray of int, (N,)
        Their spans from :func:`find_span`.
    derivatives : int
        Highest derivative order wanted; orders above ``degree`` are zero.

    Returns
    -------
    ndarray, (derivatives + 1, N, degree + 1)
        ``out[k, i, r]`` is the k-th derivative of N_{span[i] - degree + r} at ``t[i]``.
    """
    p = degree
    t = np.asarray(t, dtype=np.float64)
    if derivatives == 0:
        return np.ascontiguousarray(local_values(knots, p, t, span).T)[None]
    npts = t.shape[0]
    # ndu[j, r] with r < j holds knot differences, r >= j the basis values (A2.3 layout)
    ndu = np.empty((p + 1, p + 1, npts))
    ndu[0, 0] = 1.0
    left = np.empty((p + 1, npts))
    right = np.empty((p + 1, npts))
    for j in range(1, p + 1):
        left[j] = t - knots[span + 1 - j]
        right[j] = knots[span + j] - t
        saved = np.zeros(npts)
        for r in range(j):
            ndu[j, r] = right[r + 1] + left[j - r]
            temp = ndu[r, j - 1] / ndu[j, r]
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved

    nder = derivatives
    ders = np.zeros((nder + 1, p + 1, npts))
    ders[0] = ndu[:, p]
    kmax = min(nder, p)
    if kmax > 0:
        a = np.zeros((2, p + 1, npts))
        for r in range(p + 1):
            s1, s2 = 0, 1
            a[0, 0] = 1.0
            for k in range(1, kmax + 1):
                d = np.zeros(npts)
                rk, pk = r - k, p - k
                if r >= k:
                    a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                    d += a[s2, 0] * ndu[rk, pk]
                j1 = 1 if rk >= -1 else -rk
                j2 = k - 1 if r - 1 <= pk else p - r
                for j in range(j1, j2 + 1):
                    a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                    d += a[s2, j] * ndu[rk + j, pk]
                if r <= pk:
                    a[s2, k] = -a[s1, k - 1] / ndu[pk + 1, r]
                    d += a[s2, k] * ndu[r, pk]
                ders[k, r] = d
                s1, s2 = s2, s1
        factor = float(p)
        for k in range(1, kmax + 1):
            ders[k] *= factor
            factor *= p - k
    return np.ascontiguousarray(ders.transpose(0, 2, 1))


def dense_basis(knots: FloatArray, degree: int, n_points: int, t: FloatArray,
                derivatives: int = 0) -> FloatArray:
    """Dense basis matrices ``(derivatives + 1, N, n_points)`` for flat validated ``t`` (N,)."""
    t = np.ravel(t)
    span = find_span(knots, degree, n_points, t)
    loc = local_basis(knots, degree, t, span, derivatives)
    out = np.zeros((derivatives + 1, t.shape[0], n_points))
    cols = span[:, None] - degree + np.arange(degree + 1)
    out[:, np.arange(t.shape[0])[:, None], cols] = loc
    return out


# ---------------------------------------------------------------------------
# public basis functions
# ---------------------------------------------------------------------------
def bspline_basis(knots: Any, degree: int, t: Any, derivatives: int = 0) -> FloatArray:
    """All B-spline basis functions N_{i,k}(t) and their derivatives (Eq. 5-84).

    Cox-de Boor recursion, vectorized; the text's order is k = degree + 1.

    Parameters
    ----------
    knots : array_like, (n_points + degree + 1,)
        Non-decreasing knot vector; the domain is ``(knots[degree], knots[n_points])``.
    degree : int
        Polynomial degree, at least 1.
    t : array_like, any shape
        Parameters inside the domain (``ValueError`` otherwise). The right end of the domain
        belongs to the last non-empty span.
    derivatives : int, optional
        Highest derivative order returned (0 = the values only).

    Returns
    -------
    ndarray, (derivatives + 1, *t.shape, n_points)
        ``out[k, ..., i]`` = d^k N_i / dt^k at ``t[...]``.
    """
    knots_arr = V.finite_array("knots", knots, ndim=1)
    p = V.integer("degree", degree, minimum=1)
    n = knots_arr.shape[0] - p - 1
    if n < p + 1:
        raise ValueError(
            f"knots: degree {p} needs at least 2 * (degree + 1) = {2 * (p + 1)} knots, got {knots_arr.shape[0]}")
    knots_arr = check_knots("knots", knots_arr, p, n)
    nder = _check_derivatives(derivatives)
    tt = V.parameter("t", t, float(knots_arr[p]), float(knots_arr[n]), slack=DEFAULT_TOLERANCES.parameter)
    out = dense_basis(knots_arr, p, n, tt, nder)
    return out.reshape((nder + 1,) + tt.shape + (n,))


def bezier_knots(degree: int) -> FloatArray:
    """Knots ``[0]*(degree + 1) + [1]*(degree + 1)``: the B-spline form of the Bernstein basis."""
    return np.concatenate([np.zeros(degree + 1), np.ones(degree + 1)])


def bernstein(degree: int, t: Any, derivatives: int = 0) -> FloatArray:
    """Bernstein basis J_{n,i}(t) = C(n, i) t^i (1 - t)^(n - i) and its derivatives.

    The Bézier basis of the text (chapter 5), with n = ``degree``; computed as the B-spline
    basis on the knots ``[0]*(n + 1) + [1]*(n + 1)``, which is identical and numerically stable
    (no powers, no binomial coefficients).

    Parameters
    ----------
    degree : int
        n >= 0.
    t : array_like, any shape
        Parameters in [0, 1].
    derivatives : int, optional
        Highest derivative order returned.

    Returns
    -------
    ndarray, (derivatives + 1, *t.shape, degree + 1)
    """
    p = V.integer("degree", degree, minimum=0)
    nder = _check_derivatives(derivatives)
    tt = V.parameter("t", t, 0.0, 1.0, slack=DEFAULT_TOLERANCES.parameter)
    flat = tt.ravel()
    span = np.full(flat.shape, p, dtype=np.intp)
    loc = local_basis(bezier_knots(p), p, flat, span, nder)
    return loc.reshape((nder + 1,) + tt.shape + (p + 1,))
