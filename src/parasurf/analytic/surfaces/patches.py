"""Bézier and (rational) B-spline tensor-product surfaces Q(u, w).

Bézier: Q(u, w) = sum_i sum_j B_{i,j} J_{n,i}(u) K_{m,j}(w); B-spline: Q(u, w) = sum_i sum_j
B_{i,j} N_{i,k}(u) M_{j,l}(w), the tensor product of the basis of Eq. 5-83 / 5-84; with weights
h_{i,j} > 0 rational, evaluated in homogeneous coordinates [h B, h] and divided (the standard
tensor products of the chapter-5 curves; those sections are beyond the seed text).

On a tensor grid: one dense basis matrix and one matrix product per direction. At scattered
points: each point's knot span, its (degree + 1) non-zero basis values per direction and the
active control points gathered and contracted. Derivatives are exact (quotient rule for rational
surfaces). Details: ``docs/analytic.md`` ("Tensor-product patches").
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .. import _validate as V
from .._types import FloatArray, IndexArray
from ..base import Derivatives, Surface
from ..basis import (
    bezier_knots,
    check_degree,
    check_knots,
    dense_basis,
    find_span,
    local_basis,
    local_values,
    open_uniform_knots,
)
from ..quadrature import interior_breaks
from ..transforms import apply_points

__all__ = ["BezierSurface", "BSplineSurface"]

# Scattered evaluation gathers (degree_u + 1)(degree_w + 1) points per parameter pair; doing it
# in blocks keeps the gathered array in cache instead of streaming tens of MB through memory.
_BLOCK = 4096
# Above this many float64 entries the per-span-pair table of active control points (which
# holds every net point (degree_u + 1)(degree_w + 1) times) is not built and scattered
# evaluation gathers the points one by one from the net instead.
_TABLE_LIMIT = 1 << 22


def _check_net(net: Any) -> FloatArray:
    return V.net("net", net, min_u=2, min_v=2)


def _check_net_weights(weights: Any, shape: tuple[int, int]) -> FloatArray:
    w = V.finite_array("weights", weights)
    if w.shape != shape:
        raise ValueError(f"weights: expected shape {shape} (one weight per net point), got shape {w.shape}")
    if np.any(w <= 0):
        idx = tuple(int(i) for i in np.argwhere(w <= 0)[0])
        raise ValueError(f"weights: expected weights > 0, got {w[idx]!r} at index {idx}")
    return w


def _rational_surface_derivatives(s00: FloatArray, s10: FloatArray, s01: FloatArray, s20: FloatArray,
                                  s11: FloatArray, s02: FloatArray) -> tuple[FloatArray, Derivatives]:
    """Q and its derivatives from the homogeneous surface [A, h] and its partials.

    Quotient rule: with Q = A / h,
    Q_u = (A_u - h_u Q) / h,  Q_uu = (A_uu - 2 h_u Q_u - h_uu Q) / h,
    Q_uw = (A_uw - h_u Q_w - h_w Q_u - h_uw Q) / h  (and the same with u, w swapped).
    Every argument is (..., 4).
    """
    h = s00[..., 3:]
    q = s00[..., :3] / h
    hu, hw = s10[..., 3:], s01[..., 3:]
    qu = (s10[..., :3] - hu * q) / h
    qw = (s01[..., :3] - hw * q) / h
    quu = (s20[..., :3] - 2.0 * hu * qu - s20[..., 3:] * q) / h
    quw = (s11[..., :3] - hu * qw - hw * qu - s11[..., 3:] * q) / h
    qww = (s02[..., :3] - 2.0 * hw * qw - s02[..., 3:] * q) / h
    return q, Derivatives(qu, qw, quu, quw, qww)


class _TensorPatch(Surface):
    """Shared machinery of Bézier and B-spline surfaces on validated data."""

    param_names = ("u", "w")

    def _setup(self, net: FloatArray, pu: int, pv: int, ku: FloatArray, kv: FloatArray,
               weights: FloatArray | None) -> None:
        self._pu, self._pv = pu, pv
        self._n, self._m = net.shape[0], net.shape[1]
        self._ku, self._kv = ku, kv
        self._rational = weights is not None
        if weights is None:
            ctrl = np.ascontiguousarray(net)
        else:
            ctrl = np.concatenate([net * weights[..., None], weights[..., None]], axis=2)
        self._dim = ctrl.shape[2]
        ctrl.setflags(write=False)
        self._ctrl = ctrl
        # flat (n * m, dim) for the scattered gather; (m, n * dim) so that the grid path's
        # first product contracts w with the net already in the layout the second one needs
        self._ctrl_flat = ctrl.reshape(self._n * self._m, self._dim)
        self._ctrl_wt = np.ascontiguousarray(ctrl.transpose(1, 0, 2)).reshape(self._m, self._n * self._dim)
        # offsets of the active (pu + 1) x (pv + 1) block in the flat net
        self._block = (np.arange(pu + 1)[:, None] * self._m + np.arange(pv + 1)[None, :]).ravel()
        # the active block of every span pair as one contiguous row: the scattered gather
        # then moves one row per point instead of (pu + 1)(pv + 1) separate points
        nsu, nsv = self._n - pu, self._m - pv
        if nsu * nsv * (pu + 1) * (pv + 1) * self._dim <= _TABLE_LIMIT:
            first = (np.arange(nsu)[:, None] * self._m + np.arange(nsv)[None, :]).reshape(-1, 1)
            table = self._ctrl_flat[first + self._block]  # (nsu * nsv, (pu+1)(pv+1), dim)
            self._table = table.reshape(nsu * nsv, -1)
            self._table.setflags(write=False)
        else:
            self._table = None
        self._domain = ((float(ku[pu]), float(ku[self._n])), (float(kv[pv]), float(kv[self._m])))

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return self._domain

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """The distinct interior knots in u and in w (C^(degree - multiplicity) there)."""
        (u0, u1), (v0, v1) = self._domain
        return interior_breaks(self._ku, u0, u1), interior_breaks(self._kv, v0, v1)

    @property
    def is_rational(self) -> bool:
        return self._rational

    # -- tensor grid -------------------------------------------------------
    def _contract_w(self, bv: FloatArray) -> FloatArray:
        """(len(ws), m) basis -> the net contracted along w, as (n, len(ws) * dim)."""
        y = bv @ self._ctrl_wt  # (Nw, n * dim)
        nw = bv.shape[0]
        by_u = np.ascontiguousarray(y.reshape(nw, self._n, self._dim).transpose(1, 0, 2))
        return by_u.reshape(self._n, nw * self._dim)

    def _grid(self, us: FloatArray, vs: FloatArray) -> FloatArray:
        bu = dense_basis(self._ku, self._pu, self._n, us)[0]
        bv = dense_basis(self._kv, self._pv, self._m, vs)[0]
        out: FloatArray = (bu @ self._contract_w(bv)).reshape(us.shape[0], vs.shape[0], self._dim)
        return out if not self._rational else out[..., :3] / out[..., 3:]

    def _grid_derivatives(self, us: FloatArray, vs: FloatArray) -> Derivatives:
        nu, nw, d = us.shape[0], vs.shape[0], self._dim
        bu = dense_basis(self._ku, self._pu, self._n, us, 2)  # (3, Nu, n)
        bv = dense_basis(self._kv, self._pv, self._m, vs, 2)  # (3, Nw, m)
        # only the products needed (S00 only when rational), written straight into one
        # block: the outputs dominate the cost (memory bound), and one allocation instead of
        # several large ones avoids fresh page faults per array
        y = [self._contract_w(bv[k]) for k in range(3)]
        pairs: tuple[tuple[int, int], ...] = ((1, 0), (0, 1), (2, 0), (1, 1), (0, 2))  # Qu Qw Quu Quw Qww
        if self._rational:
            pairs = ((0, 0),) + pairs
        out = np.empty((len(pairs), nu, nw * d))
        for i, (k, l) in enumerate(pairs):
            np.matmul(bu[k], y[l], out=out[i])
        out = out.reshape(len(pairs), nu, nw, d)
        if not self._rational:
            return Derivatives(*out)
        return _rational_surface_derivatives(out[0], out[1], out[2], out[3], out[4], out[5])[1]

    # -- scattered points --------------------------------------------------
    def _gather(self, su: IndexArray, sv: IndexArray) -> FloatArray:
        """Active control points of each point's span pair, ``(N, (pu+1)(pv+1), dim)``."""
        if self._table is not None:
            rows = (su - self._pu) * (self._m - self._pv) + (sv - self._pv)
            out: FloatArray = np.take(self._table, rows, axis=0).reshape(su.shape[0], -1, self._dim)
            return out
        base = (su - self._pu) * self._m + (sv - self._pv)
        out = np.take(self._ctrl_flat, base[:, None] + self._block, axis=0)
        return out

    def _evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        shape = u.shape
        uf, vf = u.ravel(), v.ravel()
        total = uf.shape[0]
        out = np.empty((total, self._dim))
        for start in range(0, total, _BLOCK):
            sl = slice(start, min(start + _BLOCK, total))
            ub, vb = uf[sl], vf[sl]
            su = find_span(self._ku, self._pu, self._n, ub)
            sv = find_span(self._kv, self._pv, self._m, vb)
            nu = local_values(self._ku, self._pu, ub, su)  # (pu+1, B)
            nv = local_values(self._kv, self._pv, vb, sv)  # (pv+1, B)
            wts = (nu.T[:, None, :, None] * nv.T[:, None, None, :]).reshape(ub.shape[0], 1, -1)
            np.matmul(wts, self._gather(su, sv), out=out[sl, None])
        if self._rational:
            out = out[:, :3] / out[:, 3:]
        return out.reshape(shape + (3,))

    def _derivatives(self, u: FloatArray, v: FloatArray) -> Derivatives:
        shape = u.shape
        uf, vf = u.ravel(), v.ravel()
        total = uf.shape[0]
        pairs: tuple[tuple[int, int], ...] = ((1, 0), (0, 1), (2, 0), (1, 1), (0, 2))  # Qu Qw Quu Quw Qww
        if self._rational:
            pairs = ((0, 0),) + pairs
        ku_idx = np.array([k for k, _ in pairs])
        kv_idx = np.array([l for _, l in pairs])
        s = np.empty((len(pairs), total, self._dim))
        for start in range(0, total, _BLOCK):
            sl = slice(start, min(start + _BLOCK, total))
            ub, vb = uf[sl], vf[sl]
            su = find_span(self._ku, self._pu, self._n, ub)
            sv = find_span(self._kv, self._pv, self._m, vb)
            du = local_basis(self._ku, self._pu, ub, su, 2).transpose(1, 0, 2)  # (B, 3, pu+1)
            dv = local_basis(self._kv, self._pv, vb, sv, 2).transpose(1, 0, 2)  # (B, 3, pv+1)
            # tensor-product weights of every wanted derivative pair, (B, pairs, (pu+1)(pv+1)):
            # then one small matrix product per point (batched matmul beats einsum here)
            wts = (du[:, ku_idx, :, None] * dv[:, kv_idx, None, :]).reshape(ub.shape[0], len(pairs), -1)
            s[:, sl] = np.matmul(wts, self._gather(su, sv)).transpose(1, 0, 2)
        if self._rational:
            d = _rational_surface_derivatives(*s)[1]
        else:
            d = Derivatives(*s)
        return Derivatives(*(x.reshape(shape + (3,)) for x in d))


class BezierSurface(_TensorPatch):
    """Bézier surface Q(u, w) = sum_i sum_j B_{i,j} J_{n,i}(u) K_{m,j}(w), u, w in [0, 1].

    Parameters
    ----------
    net : array_like, (n + 1, m + 1, 3) or (n + 1, m + 1, 2)
        The defining polygon net B_{i,j}, at least 2 x 2; 2-D points get z = 0.

    Attributes
    ----------
    net : ndarray, (n + 1, m + 1, 3)
        Read-only copy.
    degree_u, degree_v : int
        n and m (the text's orders are n + 1 and m + 1).
    """

    def __init__(self, net: Any) -> None:
        arr = _check_net(net)
        self.net = arr
        self.degree_u = arr.shape[0] - 1
        self.degree_v = arr.shape[1] - 1
        self._setup(arr, self.degree_u, self.degree_v, bezier_knots(self.degree_u), bezier_knots(self.degree_v), None)

    def transform(self, m: Any) -> BezierSurface:
        """The same Bézier surface with its net moved by the affine ``m`` (exact)."""
        return BezierSurface(apply_points(self.net, V.matrix4("m", m)))

    def __repr__(self) -> str:
        return f"BezierSurface(degree_u={self.degree_u}, degree_v={self.degree_v})"


class BSplineSurface(_TensorPatch):
    """(Rational) B-spline surface Q(u, w) = sum_i sum_j B_{i,j} N_{i,k}(u) M_{j,l}(w).

    The tensor product of the B-spline basis of Eq. 5-83 / 5-84 in each direction; the text's
    orders are k = degree_u + 1 and l = degree_v + 1.

    Parameters
    ----------
    net : array_like, (n, m, 3) or (n, m, 2)
        Control net, at least (degree_u + 1) x (degree_v + 1); 2-D points get z = 0.
    degree_u, degree_v : int, optional
        Degrees in u and w, each at least 1 and below the net size in that direction. Default 3 (bicubic).
    knots_u, knots_v : array_like, optional
        Full non-decreasing knot vectors of n + degree_u + 1 and m + degree_v + 1 entries.
        Default: the text's open uniform integer vectors (Eq. 5-84).
    weights : array_like, (n, m), optional
        Positive weights; when given the surface is rational (NURBS).

    Attributes
    ----------
    net, degree_u, degree_v, knots_u, knots_v, weights
        Read-only validated copies (``weights`` is None for a polynomial surface).
    is_rational : bool
    domain : ((float, float), (float, float))
        ``((knots_u[degree_u], knots_u[n]), (knots_v[degree_v], knots_v[m]))``.
    """

    def __init__(self, net: Any, degree_u: int = 3, degree_v: int = 3, knots_u: Any = None, knots_v: Any = None,
                 weights: Any = None) -> None:
        arr = _check_net(net)
        n, m = arr.shape[0], arr.shape[1]
        pu = check_degree("degree_u", degree_u, n, points_name="net")
        pv = check_degree("degree_v", degree_v, m, points_name="net")
        if knots_u is None:
            ku = open_uniform_knots(n, pu)
            ku.setflags(write=False)
        else:
            ku = check_knots("knots_u", knots_u, pu, n)
        if knots_v is None:
            kv = open_uniform_knots(m, pv)
            kv.setflags(write=False)
        else:
            kv = check_knots("knots_v", knots_v, pv, m)
        w = None if weights is None else _check_net_weights(weights, (n, m))
        self.net = arr
        self.degree_u, self.degree_v = pu, pv
        self.knots_u, self.knots_v = ku, kv
        self.weights = w
        self._setup(arr, pu, pv, ku, kv, w)

    def transform(self, m: Any) -> BSplineSurface:
        """The same B-spline surface with its net moved by the affine ``m``.

        Exact for rational surfaces too (affine maps commute with the weighted average).
        """
        return BSplineSurface(apply_points(self.net, V.matrix4("m", m)), self.degree_u, self.degree_v,
                              self.knots_u, self.knots_v, self.weights)

    def __repr__(self) -> str:
        return (f"BSplineSurface(net={self.net.shape[0]}x{self.net.shape[1]}, degree_u={self.degree_u}, "
                f"degree_v={self.degree_v}, rational={self.is_rational}, domain={self.domain})")
