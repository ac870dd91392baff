"""Bulk evaluation of OpenCascade face geometry in numpy.

Why it exists: an OCP call from Python costs 0.5-5 µs (a projection on a B-spline surface
much more), so a per-point loop cannot evaluate 10,000 points in 50 ms. Here the face's own
``Geom_Surface`` is read once (its frame and radii, or its poles, knots and weights) and then
evaluated in numpy for all points at once, with exact first and second derivatives:

* elementary surfaces (plane, cylinder, cone, sphere, torus) with their exact formulas
  (those of ``ElSLib``), and the foot point in closed form;
* B-spline and Bézier surfaces (rational too), surfaces of revolution and of linear extrusion
  whose basis curve is a line, circle, ellipse, parabola, hyperbola, B-spline or Bézier curve
  (trimmed or not).

The readers are a registry by the adaptor's surface (and curve) type. :mod:`.project` finds
foot points with these evaluators, and :mod:`.local` gives point, normal and curvature at the feet
with them, each face's evaluation confirmed by ``GeomLProp_SLProps`` on a spread of its feet and
its farthest ones (the kernel's figures wherever they disagree). Every evaluator is tested against
the kernel's ``D2`` on faces in tilted frames (``tests/test_check.py``). The elementary ones work
column by column (:func:`_comb`), without BLAS.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve2d
from OCP.BRepTools import BRepTools
from OCP.Geom import Geom_RectangularTrimmedSurface
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.GeomAdaptor import GeomAdaptor_Curve, GeomAdaptor_Surface
from OCP.GeomConvert import GeomConvert

from .. import _vec as v3
from ..analytic import basis, quadrature
from . import convert, memo, topo
from .distance import SurfaceProjection
from .project import box_distance, project  # noqa: F401  # moved to kernel/project.py

__all__ = ["FaceGeom", "FaceMoments", "face_geometry", "face_breaks", "face_integrals", "face_moments",
           "grid_blocks", "is_untrimmed", "GRID_BLOCK"]

faces_of = topo.faces  # moved to kernel/topo.py (faces)
_xyz = convert.xyz     # moved to kernel/convert.py (xyz)

#: how many derivative arrays an evaluator returns for nder = 0, 1, 2: S; S, S_U, S_V; and
#: S_UU, S_UV, S_VV after them
_COUNT = (1, 3, 6)


def _first(out: list, nder: int) -> list:
    return out[: _COUNT[min(nder, 2)]]


# ---------------------------------------------------------------------------
# B-spline evaluation (poles, flat knots, weights) with derivatives
# ---------------------------------------------------------------------------
def _local(knots: np.ndarray, degree: int, t: np.ndarray, nder: int):
    n = knots.shape[0] - degree - 1
    t = np.clip(t, knots[degree], knots[n])
    span = basis.find_span(knots, degree, n, t)
    return span, basis.local_basis(knots, degree, t, span, nder)


class _BSplineCurveEval:
    """Exact numpy evaluation of a Geom_BSplineCurve (made non-periodic first)."""

    def __init__(self, curve):
        c = curve.Copy()
        if c.IsPeriodic():
            c.SetNotPeriodic()
        self.degree = c.Degree()
        self.knots = convert.values(c.KnotSequence())
        n = c.NbPoles()
        self.poles = np.array([convert.xyz(c.Pole(i)) for i in range(1, n + 1)])
        self.weights = np.array([c.Weight(i) for i in range(1, n + 1)]) if c.IsRational() else None

    def __call__(self, t: np.ndarray, nder: int = 2) -> list[np.ndarray]:
        span, loc = _local(self.knots, self.degree, np.asarray(t, float), nder)
        idx = span[:, None] - self.degree + np.arange(self.degree + 1)
        if self.weights is None:
            p = self.poles[idx]                      # (N, p+1, 3)
            return [np.matmul(loc[k][:, None, :], p)[:, 0, :] for k in range(nder + 1)]
        w = self.weights[idx]
        hw = np.concatenate([self.poles[idx] * w[..., None], w[..., None]], axis=-1)
        h = [np.matmul(loc[k][:, None, :], hw)[:, 0, :] for k in range(nder + 1)]
        return _rational_curve(h)


def _rational_curve(h: list[np.ndarray]) -> list[np.ndarray]:
    """C, C', C'' from homogeneous A = w C and w (A2.4 / Eq. 4-8 of Piegl & Tiller)."""
    A = [x[:, :3] for x in h]
    w = [x[:, 3:4] for x in h]
    c0 = A[0] / w[0]
    out = [c0]
    if len(h) > 1:
        c1 = (A[1] - w[1] * c0) / w[0]
        out.append(c1)
    if len(h) > 2:
        c2 = (A[2] - 2 * w[1] * c1 - w[2] * c0) / w[0]
        out.append(c2)
    return out


class _BSplineSurfaceEval:
    """Exact numpy evaluation of a Geom_BSplineSurface / Geom_BezierSurface with derivatives."""

    def __init__(self, surf, bezier: bool = False):
        if bezier:
            s = surf
            self.du, self.dv = s.UDegree(), s.VDegree()
            self.ku = np.r_[np.zeros(self.du + 1), np.ones(self.du + 1)]
            self.kv = np.r_[np.zeros(self.dv + 1), np.ones(self.dv + 1)]
        else:
            s = surf.Copy()
            if s.IsUPeriodic():
                s.SetUNotPeriodic()
            if s.IsVPeriodic():
                s.SetVNotPeriodic()
            self.du, self.dv = s.UDegree(), s.VDegree()
            self.ku = convert.values(s.UKnotSequence())
            self.kv = convert.values(s.VKnotSequence())
        rational = s.IsURational() or s.IsVRational()
        nu, nv = s.NbUPoles(), s.NbVPoles()
        self.poles = np.array([[convert.xyz(s.Pole(i, j)) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
        if rational:
            weights = np.array([[s.Weight(i, j) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
            self.weights: np.ndarray | None = weights
            self.hom = np.concatenate([self.poles * weights[..., None], weights[..., None]], axis=-1)
        else:
            self.weights = None
            self.hom = self.poles
        self._table: np.ndarray | bool | None = None   # the span pairs' active points (_active)

    @property
    def breaks(self) -> tuple[list[float], list[float]]:
        """The knots in U and V (panel edges for quadrature)."""
        return list(self.ku), list(self.kv)

    def _active(self, su: np.ndarray, sv: np.ndarray) -> np.ndarray:
        """The (p+1)(q+1) active homogeneous points of each point's span pair, (B, (p+1)(q+1), c):
        rows of a table made once per surface (one row per span pair) when it is small enough."""
        nu, nv, c = self.hom.shape
        rows, cols = nu - self.du, nv - self.dv
        if self._table is None:
            if rows * cols * (self.du + 1) * (self.dv + 1) * c <= _TABLE_LIMIT:
                i = np.arange(rows)[:, None, None, None] + np.arange(self.du + 1)[None, None, :, None]
                j = np.arange(cols)[None, :, None, None] + np.arange(self.dv + 1)[None, None, None, :]
                self._table = self.hom[i, j].reshape(rows * cols, -1, c)
            else:
                self._table = False
        if self._table is not False:
            return np.take(self._table, (su - self.du) * cols + (sv - self.dv), axis=0)
        i = (su - self.du)[:, None, None] + np.arange(self.du + 1)[None, :, None]
        j = (sv - self.dv)[:, None, None] + np.arange(self.dv + 1)[None, None, :]
        return self.hom[i, j].reshape(su.shape[0], -1, c)

    def __call__(self, U: np.ndarray, V: np.ndarray, nder: int = 2):
        orders = _first(_ORDERS, nder)
        ou, ov = np.array([o[0] for o in orders]), np.array([o[1] for o in orders])
        n, c = U.shape[0], self.hom.shape[-1]
        out = np.empty((len(orders), n, c))
        # in blocks that stay in cache: per point, the tensor-product weights of every order wanted
        # (B, orders, (p+1)(q+1)) times its active points, one small matrix product per point
        for start in range(0, n, _EVAL_BLOCK):
            sl = slice(start, min(start + _EVAL_BLOCK, n))
            su, bu = _local(self.ku, self.du, U[sl], nder)
            sv, bv = _local(self.kv, self.dv, V[sl], nder)
            wts = (bu.transpose(1, 0, 2)[:, ou, :, None] * bv.transpose(1, 0, 2)[:, ov, None, :])
            out[:, sl] = np.matmul(wts.reshape(wts.shape[0], len(orders), -1), self._active(su, sv)).transpose(1, 0, 2)
        if self.weights is None:
            return list(out)
        return _rational_surface(dict(zip(orders, out)), orders)


    def grid(self, V: np.ndarray, nder: int = 2) -> Callable[[np.ndarray], list[np.ndarray]]:
        """Evaluation on the grid U x V: the V direction contracted now, once; rows of U by the callable.

        ``grid(V, nder)(U)`` gives what ``self(UU.ravel(), VV.ravel(), nder)`` gives for
        ``UU, VV = meshgrid(U, V, indexing="ij")``, the tensor-product way: the basis is
        evaluated at the len(U) + len(V) parameters only, and each contraction is a sum of
        degree + 1 broadcast products (no per-point basis, no BLAS).
        """
        sv, bv = _local(self.kv, self.dv, np.asarray(V, float), nder)
        iv = sv[:, None] - self.dv + np.arange(self.dv + 1)                   # (nv, q+1)
        orders = _first(_ORDERS, nder)
        tv = {}
        for b in sorted({o[1] for o in orders}):
            acc = np.zeros((self.hom.shape[0], iv.shape[0], self.hom.shape[-1]))
            for r in range(self.dv + 1):
                acc += bv[b][None, :, r, None] * self.hom[:, iv[:, r]]         # (n_u poles, nv, c)
            tv[b] = acc

        def rows(U: np.ndarray) -> list[np.ndarray]:
            su, bu = _local(self.ku, self.du, np.asarray(U, float), nder)
            iu = su[:, None] - self.du + np.arange(self.du + 1)               # (nu, p+1)
            h = {}
            for a, b in orders:
                acc = np.zeros((iu.shape[0],) + tv[b].shape[1:])
                for r in range(self.du + 1):
                    acc += bu[a][:, r, None, None] * tv[b][iu[:, r]]
                h[(a, b)] = acc.reshape(-1, acc.shape[-1])
            if self.weights is None:
                return [h[o] for o in orders]
            return _rational_surface(h, orders)
        return rows


#: derivative orders (U, V) in the evaluators' order: S, S_U, S_V, S_UU, S_UV, S_VV
_ORDERS = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
#: points per block of the pointwise B-spline surface evaluation (its temporaries stay in cache)
_EVAL_BLOCK = 8192
#: the most numbers the table of every span pair's active points may hold (8 MB); beyond, the
#: active points are gathered per point
_TABLE_LIMIT = 1_000_000


def _rational_surface(h: dict, orders) -> list[np.ndarray]:
    """S and its derivatives up to order 2 from homogeneous A = w S and w (Piegl & Tiller Eq. 4.20)."""
    A = {k: v[:, :3] for k, v in h.items()}
    w = {k: v[:, 3:4] for k, v in h.items()}
    S = {}
    S[(0, 0)] = A[(0, 0)] / w[(0, 0)]
    if (1, 0) in A:
        S[(1, 0)] = (A[(1, 0)] - w[(1, 0)] * S[(0, 0)]) / w[(0, 0)]
        S[(0, 1)] = (A[(0, 1)] - w[(0, 1)] * S[(0, 0)]) / w[(0, 0)]
    if (2, 0) in A:
        S[(2, 0)] = (A[(2, 0)] - 2 * w[(1, 0)] * S[(1, 0)] - w[(2, 0)] * S[(0, 0)]) / w[(0, 0)]
        S[(1, 1)] = (A[(1, 1)] - w[(1, 0)] * S[(0, 1)] - w[(0, 1)] * S[(1, 0)] - w[(1, 1)] * S[(0, 0)]) / w[(0, 0)]
        S[(0, 2)] = (A[(0, 2)] - 2 * w[(0, 1)] * S[(0, 1)] - w[(0, 2)] * S[(0, 0)]) / w[(0, 0)]
    return [S[o] for o in orders]


# ---------------------------------------------------------------------------
# curves (basis curves of revolution / extrusion surfaces)
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _CurveEval:
    """A numpy evaluator ``t (N,), nder -> [C, C', C'']`` (each (N, 3)) and the curve's knots."""

    evaluate: Callable
    knots: tuple[float, ...] = ()
    #: the control points (K, 3) of a spline curve (it lies in their convex hull), else None
    poles: np.ndarray | None = None


def _line(ad) -> _CurveEval:
    lin = ad.Line()
    o, d = convert.xyz(lin.Location()), convert.xyz(lin.Direction())
    return _CurveEval(lambda t, nder=2: [o + t[:, None] * d, np.broadcast_to(d, (t.shape[0], 3)),
                                         np.zeros((t.shape[0], 3))])


def _ellipse(radii, pos) -> _CurveEval:
    r1, r2 = radii
    o, x, y = convert.xyz(pos.Location()), convert.xyz(pos.XDirection()), convert.xyz(pos.YDirection())

    def ell(t, nder=2):
        ct, st = np.cos(t)[:, None], np.sin(t)[:, None]
        return [o + r1 * ct * x + r2 * st * y, -r1 * st * x + r2 * ct * y, -r1 * ct * x - r2 * st * y]
    return _CurveEval(ell)


def _circle_curve(ad) -> _CurveEval:
    c = ad.Circle()
    return _ellipse((c.Radius(), c.Radius()), c.Position())


def _ellipse_curve(ad) -> _CurveEval:
    c = ad.Ellipse()
    return _ellipse((c.MajorRadius(), c.MinorRadius()), c.Position())


def _parabola(ad) -> _CurveEval:
    c = ad.Parabola()
    pos, f = c.Position(), c.Focal()
    o, x, y = convert.xyz(pos.Location()), convert.xyz(pos.XDirection()), convert.xyz(pos.YDirection())

    def parab(t, nder=2):
        # ElCLib: P = O + t^2 / (4 f) X + t Y
        tt = t[:, None]
        return [o + tt * tt / (4 * f) * x + tt * y, tt / (2 * f) * x + y,
                np.broadcast_to(x / (2 * f), (t.shape[0], 3))]
    return _CurveEval(parab)


def _hyperbola(ad) -> _CurveEval:
    c = ad.Hyperbola()
    pos, r1, r2 = c.Position(), c.MajorRadius(), c.MinorRadius()
    o, x, y = convert.xyz(pos.Location()), convert.xyz(pos.XDirection()), convert.xyz(pos.YDirection())

    def hyp(t, nder=2):
        # ElCLib: P = O + R1 cosh t X + R2 sinh t Y
        ch, sh = np.cosh(t)[:, None], np.sinh(t)[:, None]
        return [o + r1 * ch * x + r2 * sh * y, r1 * sh * x + r2 * ch * y, r1 * ch * x + r2 * sh * y]
    return _CurveEval(hyp)


def _spline_curve(curve) -> _CurveEval:
    ev = _BSplineCurveEval(curve)
    return _CurveEval(ev, tuple(ev.knots), ev.poles)


_CURVES: dict = {
    GeomAbs_CurveType.GeomAbs_Line: _line,
    GeomAbs_CurveType.GeomAbs_Circle: _circle_curve,
    GeomAbs_CurveType.GeomAbs_Ellipse: _ellipse_curve,
    GeomAbs_CurveType.GeomAbs_Parabola: _parabola,
    GeomAbs_CurveType.GeomAbs_Hyperbola: _hyperbola,
    GeomAbs_CurveType.GeomAbs_BSplineCurve: lambda ad: _spline_curve(ad.BSpline()),
    GeomAbs_CurveType.GeomAbs_BezierCurve: lambda ad: _spline_curve(GeomConvert.CurveToBSplineCurve_s(ad.Bezier())),
}


def _curve_eval(curve) -> _CurveEval | None:
    """The numpy evaluator of a Geom_Curve, or None when its type is not supported."""
    ad = GeomAdaptor_Curve(curve)
    reader = _CURVES.get(ad.GetType())
    return None if reader is None else reader(ad)


# ---------------------------------------------------------------------------
# face geometry
# ---------------------------------------------------------------------------
@dataclass
class FaceGeom:
    """One B-rep face read for bulk evaluation.

    Attributes
    ----------
    face : TopoDS_Face
    surface : Geom_Surface
        ``BRep_Tool.Surface_s(face)``, the location already applied.
    kind : str
        "plane", "cylinder", "cone", "sphere", "torus", "bspline", "bezier", "revolution",
        "extrusion", or the adaptor's type name when unsupported (then ``evaluate`` is None).
    bounds : (4,) float
        umin, umax, vmin, vmax of the face (``BRepTools.UVBounds``).
    periodic : (bool, bool)
        Whether U / V are periodic on the underlying surface (with ``periods``).
    box : (2, 3) float
        An axis-aligned box enclosing the face: its geometry's own where that needs no search (the
        poles of a B-spline or Bezier surface; the cylinder a revolved spline's poles sweep; a
        torus's radii), else ``BRepBndLib.AddOptimal``'s; widened by the face's tolerance. Only
        used to skip faces and to centre and bound sums, so it need not be tight.
    evaluate : callable or None
        (U, V, nder) -> [S, S_U, S_V, S_UU, S_UV, S_VV] (first 1, 3 or 6 entries), each (N, 3).
    foot : callable or None
        Closed-form foot-point parameters P (N, 3) -> (U, V) for elementary surfaces.
    breaks : (list of float, list of float)
        The geometry's knots in U and V (all of them, inside the face or not).
    grid : callable or None
        (V, nder) -> (U -> the ``evaluate`` arrays on the grid U x V, U major), for geometry
        whose evaluation separates (B-spline, Bezier, revolution, extrusion); see
        :func:`grid_blocks`, which falls back to ``evaluate`` on the other faces.
    grid_v_major : bool
        Whether ``grid(V, nder)(U, v_major=True)`` gives the arrays V major (index j n_U + i),
        written in that order: a face whose U is the samples' v (a revolution) is evaluated on
        their grid without a transposition (:func:`parasurf.kernel.project.project`).
    exact : (int, int)
        Per direction, the Gauss-Legendre panels per span that integrate the face's integrands
        (area, flux, moments) to rounding there, so that :func:`face_integrals` does not refine
        that direction (see there why); 0 where it must.
    """

    face: object
    surface: object
    kind: str
    bounds: np.ndarray
    periodic: tuple[bool, bool]
    periods: tuple[float, float]
    box: np.ndarray
    evaluate: Callable | None = None
    foot: Callable | None = None
    breaks: tuple[list, list] = ([], [])
    grid: Callable | None = None
    grid_v_major: bool = False
    exact: tuple[int, int] = (0, 0)
    _grid: tuple | None = field(default=None, repr=False)
    _integrals: tuple | None = field(default=None, repr=False)
    _moments: FaceMoments | None = field(default=None, repr=False)
    _projection: object = field(default=None, repr=False)

    def derivatives(self, u: np.ndarray, v: np.ndarray, nder: int) -> list[np.ndarray]:
        """``evaluate(u, v, nder)``: S and its derivatives at (N,) parameters, each (N, 3).

        Raises ValueError on a face without numpy evaluation (``evaluate`` None): callers
        check ``evaluate`` and take the kernel's projection for those.
        """
        if self.evaluate is None:
            raise ValueError(f"no numpy evaluation of this {self.kind} face")
        return self.evaluate(u, v, nder)

    def ocp_foot(self, point: np.ndarray) -> tuple[float, float, float] | None:
        """OCP's unseeded projection of one point (3,) onto the face's surface within its bounds:
        (distance, U, V) or None (``kernel.distance.SurfaceProjection``, made once per face)."""
        if self._projection is None:
            self._projection = SurfaceProjection(self.surface, self.bounds)
        found: tuple[float, float, float] | None = self._projection(point)  # type: ignore[operator]
        return found

    def foot_params(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``foot(points)``: closed-form foot-point parameters (U, V), each (N,), of (N, 3) points.

        Raises ValueError on a face without a closed form (``foot`` None).
        """
        if self.foot is None:
            raise ValueError(f"no closed-form foot point on this {self.kind} face")
        return self.foot(points)


@dataclass(frozen=True)
class _Reading:
    """What a surface reader gives: the evaluator, the closed-form foot (elementary only), knots."""

    evaluate: Callable | None
    foot: Callable | None = None
    breaks: tuple[list, list] = ([], [])
    grid: Callable | None = None
    #: the face's UV bounds (4,) -> an axis-aligned box (2, 3) enclosing the geometry over them,
    #: found without a search (poles, radii); None: ``BRepBndLib.AddOptimal``'s (70 ms on a
    #: revolved B-spline face)
    box: Callable | None = None
    #: the face's UV bounds (4,) -> its :attr:`FaceGeom.exact` panels per span
    exact: Callable | None = None
    #: the face's UV bounds (4,) -> its closed-form foot (where it depends on them), else ``foot``
    foot_for: Callable | None = None
    #: whether ``grid``'s rows also take ``v_major=True`` (:attr:`FaceGeom.grid_v_major`)
    grid_v_major: bool = False


def _frame(pos):
    return (convert.xyz(pos.Location()), convert.xyz(pos.XDirection()), convert.xyz(pos.YDirection()),
            convert.xyz(pos.Direction()))


def _local_coords(P, o, x, y, z):
    d = P - o
    return v3.dot(d, x), v3.dot(d, y), v3.dot(d, z)


def _comb(n, o: np.ndarray | None, *terms) -> np.ndarray:
    """o + sum of c_i w_i as (*n, 3), for (coefficient broadcasting to n, vector (3,)) terms, column
    by column (``n`` an int or a shape).

    Column-wise scalar arithmetic: no (N, 3) temporaries per term, no BLAS call, and a zero
    component of a frame vector (an axis-aligned frame) costs nothing.
    """
    out = np.empty((*np.atleast_1d(n), 3))
    for k in range(3):
        col = out[..., k]
        started = False
        for c, w in terms:
            if w[k] == 0.0:
                continue
            if started:
                col += c * w[k]
            else:
                np.multiply(c, w[k], out=col)
                started = True
        if not started:
            col.fill(0.0)
        if o is not None and o[k] != 0.0:
            col += o[k]
    return out


def _zeros(n: int) -> np.ndarray:
    return np.zeros((n, 3))


def _plane(ad, surf) -> _Reading:
    """ElSLib: P = O + U X + V Y; the foot is the point's (x, y)."""
    o, x, y, z = _frame(ad.Plane().Position())

    def ev(U, V, nder=2):
        n = U.shape[0]
        out = [_comb(n, o, (U, x), (V, y))]
        if nder >= 1:
            out += [np.broadcast_to(x, (n, 3)), np.broadcast_to(y, (n, 3))]
        if nder >= 2:
            out += [_zeros(n)] * 3
        return out

    def foot(P):
        a, b, _ = _local_coords(P, o, x, y, z)
        return a, b
    return _Reading(ev, foot)


def _cylinder(ad, surf) -> _Reading:
    """ElSLib: P = O + R (cos U X + sin U Y) + V Z."""
    g = ad.Cylinder()
    o, x, y, z = _frame(g.Position())
    R = g.Radius()

    def ev(U, V, nder=2):
        n = U.shape[0]
        a, b = R * np.cos(U), R * np.sin(U)
        out = [_comb(n, o, (a, x), (b, y), (V, z))]
        if nder >= 1:
            out += [_comb(n, None, (-b, x), (a, y)), np.broadcast_to(z, (n, 3))]
        if nder >= 2:
            out += [_comb(n, None, (-a, x), (-b, y)), _zeros(n), _zeros(n)]
        return out

    def foot(P):
        a, b, h = _local_coords(P, o, x, y, z)
        return np.arctan2(b, a), h
    return _Reading(ev, foot, exact=lambda bounds: (_turn_panels(bounds[0], bounds[1]), 1))


def _cone(ad, surf) -> _Reading:
    """ElSLib: P = O + (R + V sin a) (cos U X + sin U Y) + V cos a Z (a the semi-angle)."""
    g = ad.Cone()
    o, x, y, z = _frame(g.Position())
    R, al = g.RefRadius(), g.SemiAngle()
    sa, ca = np.sin(al), np.cos(al)

    def ev(U, V, nder=2):
        n = U.shape[0]
        cu, su = np.cos(U), np.sin(U)
        r = R + V * sa
        a, b = r * cu, r * su
        out = [_comb(n, o, (a, x), (b, y), (V * ca, z))]
        if nder >= 1:
            out += [_comb(n, None, (-b, x), (a, y)), _comb(n, z * ca, (sa * cu, x), (sa * su, y))]
        if nder >= 2:
            out += [_comb(n, None, (-a, x), (-b, y)), _comb(n, None, (-sa * su, x), (sa * cu, y)), _zeros(n)]
        return out

    def foot_for(bounds):
        """The foot on the face's own nappe: OCCT's cone runs through its apex, where the signed
        radius R + V sin a changes sign, and a revolved profile that crosses the axis has a face
        on each side (both on one surface); a face across the apex takes the nearer nappe."""
        signs = [R + bounds[2] * sa, R + bounds[3] * sa]
        tol = 1e-12 * max(abs(R), abs(bounds[2]), abs(bounds[3]), 1.0)
        sides = [side for side in (1.0, -1.0) if max(side * q for q in signs) > -tol] or [1.0]

        def foot(P):
            a, b, h = _local_coords(P, o, x, y, z)
            rho = np.hypot(a, b)
            best = None
            for side in sides:      # the point's signed radius on that nappe: +rho or -rho
                U = np.arctan2(side * b, side * a)
                V = np.clip((side * rho - R) * sa + h * ca, bounds[2], bounds[3]) if len(sides) > 1 else \
                    (side * rho - R) * sa + h * ca
                gap = (side * rho - R - V * sa) ** 2 + (h - V * ca) ** 2
                if best is None:
                    best = (U, V, gap)
                else:
                    nearer = gap < best[2]
                    best = (np.where(nearer, U, best[0]), np.where(nearer, V, best[1]), np.minimum(gap, best[2]))
            assert best is not None
            return best[0], best[1]
        return foot

    def exact(bounds):   # V too unless the face runs over the apex (|N| has a kink there)
        return _turn_panels(bounds[0], bounds[1]), int((R + bounds[2] * sa) * (R + bounds[3] * sa) >= 0.0)
    apex = [] if sa == 0.0 else [-R / sa]      # a panel edge, for a face across it
    return _Reading(ev, foot_for([-np.inf, np.inf, 0.0, 0.0]), breaks=([], apex), exact=exact, foot_for=foot_for)


def _ring(o, x, y, z, R: float, r: float) -> Callable:
    """The evaluator of P = O + (R + r cos V) (cos U X + sin U Y) + r sin V Z: a torus, and with
    R = 0 a sphere of radius r (ElSLib's two parametrisations)."""
    def ev(U, V, nder=2):
        n = U.shape[0]
        cu, su = np.cos(U), np.sin(U)
        rc, rs = r * np.cos(V), r * np.sin(V)
        rr = R + rc
        a, b = rr * cu, rr * su
        out = [_comb(n, o, (a, x), (b, y), (rs, z))]
        if nder >= 1:
            c, d = rs * cu, rs * su
            out += [_comb(n, None, (-b, x), (a, y)), _comb(n, None, (-c, x), (-d, y), (rc, z))]
            if nder >= 2:
                out += [_comb(n, None, (-a, x), (-b, y)), _comb(n, None, (d, x), (-c, y)),
                        _comb(n, None, (-rc * cu, x), (-rc * su, y), (-rs, z))]
        return out
    return ev


def _sphere(ad, surf) -> _Reading:
    """ElSLib: P = O + R cos V (cos U X + sin U Y) + R sin V Z."""
    g = ad.Sphere()
    o, x, y, z = _frame(g.Position())

    def foot(P):
        a, b, h = _local_coords(P, o, x, y, z)
        return np.arctan2(b, a), np.arctan2(h, np.hypot(a, b))

    def exact(bounds):   # |N| = R^2 cos V: trigonometric while V stays within the poles
        within = bounds[2] >= -0.5 * np.pi - 1e-12 and bounds[3] <= 0.5 * np.pi + 1e-12
        return _turn_panels(bounds[0], bounds[1]), _turn_panels(bounds[2], bounds[3]) if within else 0
    return _Reading(_ring(o, x, y, z, 0.0, g.Radius()), foot, exact=exact)


def _torus(ad, surf) -> _Reading:
    """ElSLib: P = O + (R + r cos V) (cos U X + sin U Y) + r sin V Z."""
    g = ad.Torus()
    o, x, y, z = _frame(g.Position())
    R, r = g.MajorRadius(), g.MinorRadius()

    def foot(P):
        a, b, h = _local_coords(P, o, x, y, z)
        return np.arctan2(b, a), np.arctan2(h, np.hypot(a, b) - R)
    # the whole torus: the tube's circle of radius R about the axis z, widened by r
    reach = R * np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0)) + r
    # |N| = r |R + r cos V|: trigonometric in V on a ring torus, with kinks (panel edges) on a
    # spindle one where the tube crosses the axis
    c = math.acos(-R / r) if R < r else None
    kinks = [] if c is None else [k * 2 * math.pi + e for k in range(-2, 3) for e in (c, -c)]
    return _Reading(_ring(o, x, y, z, R, r), foot, box=lambda bounds: np.array([o - reach, o + reach]),
                    breaks=([], sorted(kinks)),
                    exact=lambda bounds: (_turn_panels(bounds[0], bounds[1]),
                                          _turn_panels(bounds[2], bounds[3]) if R >= r else 0))


def _unwrap(surf):
    """The basis surface under any Geom_RectangularTrimmedSurface wrappers."""
    while isinstance(surf, Geom_RectangularTrimmedSurface):
        surf = surf.BasisSurface()
    return surf


def _rotation_frame(d: np.ndarray) -> np.ndarray:
    """An orthonormal frame (3, 3) (d, e1, e2) with d x e1 = e2: rotating by U about d maps
    a d + b1 e1 + b2 e2 to a d + (b1 cos U - b2 sin U) e1 + (b1 sin U + b2 cos U) e2."""
    e1 = v3.cross(d, np.array([1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0]))
    e1 /= np.linalg.norm(e1)
    return np.array([d, e1, v3.cross(d, e1)])


def _turned(a, b1, b2, c, s, k: int, F: np.ndarray) -> np.ndarray:
    """k-th U derivative of the vector a F[0] + b1 F[1] + b2 F[2] rotated by U about F[0]
    (``c``, ``s``: cos U, sin U, broadcasting against the components); the axial part only for k = 0."""
    if k == 0:
        x, y = b1 * c - b2 * s, b1 * s + b2 * c
    elif k == 1:
        x, y = -b1 * s - b2 * c, b1 * c - b2 * s
    else:
        x, y = -b1 * c + b2 * s, -b1 * s - b2 * c
    if k == 0:
        return _comb(x.shape, None, (x, F[1]), (y, F[2]), (a, F[0]))
    return _comb(x.shape, None, (x, F[1]), (y, F[2]))


def _components(F: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Components (3, N) of the vectors v (N, 3) in the frame F, without BLAS."""
    return np.stack([v3.dot(v, F[0]), v3.dot(v, F[1]), v3.dot(v, F[2])])


def _rotated(F: np.ndarray, comps: np.ndarray, c: np.ndarray, s: np.ndarray, k: int = 0) -> np.ndarray:
    """:func:`_turned` of the vectors of components ``comps`` (3, N) by their own U (``c``, ``s``:
    cos U, sin U, (N,)), (N, 3)."""
    return _turned(comps[0], comps[1], comps[2], c, s, k, F)


def _revolution(ad, surf) -> _Reading:
    """S(U, V) = A + rotation by U about the axis of (C(V) - A)."""
    surf = _unwrap(surf)
    axis = surf.Axis()
    A, F = convert.xyz(axis.Location()), _rotation_frame(convert.xyz(axis.Direction()))
    curve = _curve_eval(surf.BasisCurve())
    if curve is None:
        return _Reading(None)
    cev = curve.evaluate

    def ev(U, V, nder=2):
        C = cev(V, min(nder, 2))
        c0 = _components(F, C[0] - A)
        cu, su = np.cos(U), np.sin(U)
        S = _rotated(F, c0, cu, su)
        S += A
        if nder == 0:
            return [S]
        c1 = _components(F, C[1])
        out = [S, _rotated(F, c0, cu, su, 1), _rotated(F, c1, cu, su)]
        if nder == 1:
            return out
        return out + [_rotated(F, c0, cu, su, 2), _rotated(F, c1, cu, su, 1),
                      _rotated(F, _components(F, C[2]), cu, su)]

    def grid(V, nder=2):
        C = cev(np.asarray(V, float), min(nder, 2))
        # axial and in-plane components (a, b1, b2) of C - A, C', C'' in the frame F
        comps = [_components(F, v) for v in (C[0] - A, *C[1:])]

        def rows(U, v_major: bool = False):
            U = np.asarray(U, float)
            cu, su = (np.cos(U)[None, :], np.sin(U)[None, :]) if v_major else (np.cos(U)[:, None], np.sin(U)[:, None])
            out = [A + _rotated_grid(F, comps[0], cu, su, 0, v_major)]
            if nder >= 1:
                out += [_rotated_grid(F, comps[0], cu, su, 1, v_major), _rotated_grid(F, comps[1], cu, su, 0, v_major)]
            if nder >= 2:
                out += [_rotated_grid(F, comps[0], cu, su, 2, v_major), _rotated_grid(F, comps[1], cu, su, 1, v_major),
                        _rotated_grid(F, comps[2], cu, su, 0, v_major)]
            return [x.reshape(-1, 3) for x in out]
        return rows
    poles = curve.poles
    box = None if poles is None else (lambda bounds: _turned_box(A, F, poles, bounds[0], bounds[1]))
    return _Reading(ev, breaks=([], list(curve.knots)), grid=grid, box=box,
                    exact=lambda bounds: (_turn_panels(bounds[0], bounds[1]), 0), grid_v_major=True)


def _rotated_grid(F: np.ndarray, comps: np.ndarray, cu: np.ndarray, su: np.ndarray, k: int = 0,
                  v_major: bool = False) -> np.ndarray:
    """:func:`_turned` on the grid: the vectors of components ``comps`` (3, nv) rotated by each
    U (``cu``, ``su``: (nu, 1)), (nu, nv, 3); ``v_major``: ``cu``, ``su`` (1, nu) and the result
    (nv, nu, 3), written in that order (no transposition afterwards)."""
    if v_major:
        a = np.broadcast_to(comps[0][:, None], (comps.shape[1], cu.shape[1]))
        return _turned(a, comps[1][:, None], comps[2][:, None], cu, su, k, F)
    a = np.broadcast_to(comps[0][None, :], (cu.shape[0], comps.shape[1]))
    return _turned(a, comps[1][None, :], comps[2][None, :], cu, su, k, F)


def _extrusion(ad, surf) -> _Reading:
    """S(U, V) = C(U) + V D."""
    surf = _unwrap(surf)
    D = convert.xyz(surf.Direction())
    curve = _curve_eval(surf.BasisCurve())
    if curve is None:
        return _Reading(None)
    cev = curve.evaluate

    def ev(U, V, nder=2):
        C = cev(U, min(nder, 2))
        C = C + [np.zeros((U.shape[0], 3))] * (3 - len(C))
        n = U.shape[0]
        return _first([C[0] + V[:, None] * D, C[1], np.broadcast_to(D, (n, 3)), C[2], _zeros(n), _zeros(n)], nder)

    def grid(V, nder=2):
        V = np.asarray(V, float)

        def rows(U):
            C = cev(np.asarray(U, float), min(nder, 2))
            C = C + [np.zeros((U.shape[0], 3))] * (3 - len(C))
            shape = (U.shape[0], V.shape[0], 3)
            out = [C[0][:, None, :] + V[None, :, None] * D, np.broadcast_to(C[1][:, None, :], shape),
                   np.broadcast_to(D, shape), np.broadcast_to(C[2][:, None, :], shape), np.zeros(shape),
                   np.zeros(shape)]
            return [x.reshape(-1, 3) for x in _first(out, nder)]
        return rows
    poles = curve.poles

    def box(bounds):   # the poles' box swept along D over the face's V range
        own = _pole_box(poles)
        ends = np.array([own + bounds[2] * D, own + bounds[3] * D])
        return np.array([ends[:, 0].min(axis=0), ends[:, 1].max(axis=0)])
    return _Reading(ev, breaks=(list(curve.knots), []), grid=grid, box=None if poles is None else box,
                    exact=lambda bounds: (0, 1))


def _pole_box(poles: np.ndarray) -> np.ndarray:
    """The box of control points: a (rational, positive-weight) spline lies in their convex hull."""
    flat = poles.reshape(-1, 3)
    return np.array([flat.min(axis=0), flat.max(axis=0)])


def _bspline(ad, surf) -> _Reading:
    ev = _BSplineSurfaceEval(ad.BSpline())
    return _Reading(ev, breaks=ev.breaks, grid=ev.grid, box=lambda bounds: _pole_box(ev.poles))


def _bezier(ad, surf) -> _Reading:
    ev = _BSplineSurfaceEval(ad.Bezier(), bezier=True)
    return _Reading(ev, breaks=ev.breaks, grid=ev.grid, box=lambda bounds: _pole_box(ev.poles))


def _arc_range(c: np.ndarray, s: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Least and largest of c cos t + s sin t (per component) over t in [lo, hi]."""
    if hi - lo >= 2.0 * np.pi - 1e-12:
        m = np.hypot(c, s)
        return -m, m
    phase = np.arctan2(s, c)           # c cos t + s sin t = m cos(t - phase)
    ts = [np.full(c.shape, lo), np.full(c.shape, hi)]
    for shift in (0.0, np.pi):         # the extremes t = phase (+ pi) + 2 pi k inside the range
        t = phase + shift
        t = t + 2.0 * np.pi * np.ceil((lo - t) / (2.0 * np.pi))
        ts.append(np.where(t <= hi, t, lo))
    values = np.array([c * np.cos(t) + s * np.sin(t) for t in ts])
    return values.min(axis=0), values.max(axis=0)


def _turned_box(A: np.ndarray, F: np.ndarray, points: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """A box enclosing the convex hull of ``points`` (K, 3) turned by U in [lo, hi] about the axis
    through A along F[0] (frame F: axis, e1, e2).

    A convex combination is no farther from the axis than the farthest point, and lies in the
    points' axial range. When every point's radial part has one direction (a profile in a half
    plane through the axis, the usual case) so has the combination's, and the box is that of the
    turned sector; otherwise of the whole turn.
    """
    w = points - A
    axial = v3.dot(w, F[0])
    radial = w - axial[:, None] * F[0]
    lengths = v3.norm(radial)
    radius = float(np.max(lengths))
    start = 0.0
    if radius > 0.0:
        unit = radial[int(np.argmax(lengths))] / radius
        if np.all(v3.norm(radial - lengths[:, None] * unit) <= 1e-12 * radius):
            start = float(np.arctan2(unit @ F[2], unit @ F[1]))
        else:
            lo, hi = 0.0, 2.0 * np.pi
    # the radial direction at angle t is cos(start + t) e1 + sin(start + t) e2; per component k,
    # cos t (cos start e1_k + sin start e2_k) + sin t (cos start e2_k - sin start e1_k)
    cs, sn = np.cos(start), np.sin(start)
    least, largest = _arc_range(cs * F[1] + sn * F[2], cs * F[2] - sn * F[1], lo, hi)
    ends = A + np.array([axial.min(), axial.max()])[:, None] * F[0]
    return np.array([ends.min(axis=0) + radius * np.minimum(least, 0.0),
                     ends.max(axis=0) + radius * np.maximum(largest, 0.0)])


#: surface type -> (kind name, reader)
_SURFACES: dict = {
    GeomAbs_SurfaceType.GeomAbs_Plane: ("plane", _plane),
    GeomAbs_SurfaceType.GeomAbs_Cylinder: ("cylinder", _cylinder),
    GeomAbs_SurfaceType.GeomAbs_Cone: ("cone", _cone),
    GeomAbs_SurfaceType.GeomAbs_Sphere: ("sphere", _sphere),
    GeomAbs_SurfaceType.GeomAbs_Torus: ("torus", _torus),
    GeomAbs_SurfaceType.GeomAbs_BSplineSurface: ("bspline", _bspline),
    GeomAbs_SurfaceType.GeomAbs_BezierSurface: ("bezier", _bezier),
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfRevolution: ("revolution", _revolution),
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfExtrusion: ("extrusion", _extrusion),
}


def face_geometry(face) -> FaceGeom:
    """Read ``face`` once for bulk numpy evaluation (see :class:`FaceGeom`).

    Inside a :func:`parasurf.kernel.memo.shared` block the same face gets the same FaceGeom
    (with the integrals and search grid it has cached).
    """
    return memo.remembered("face_geometry", face, lambda: _read_face(face))


def _read_face(face) -> FaceGeom:
    surf = BRep_Tool.Surface_s(face)
    ad = GeomAdaptor_Surface(surf)
    kind, reader = _SURFACES.get(ad.GetType(), (str(ad.GetType()).split(".")[-1], None))
    bounds = np.array(BRepTools.UVBounds_s(face), dtype=float)
    periodic = (bool(surf.IsUPeriodic()), bool(surf.IsVPeriodic()))
    periods = (surf.UPeriod() if periodic[0] else 0.0, surf.VPeriod() if periodic[1] else 0.0)
    reading = None
    if reader is not None:
        try:
            reading = reader(ad, surf)
        except Exception:  # noqa: BLE001 - unsupported geometry falls back to the kernel's projection
            reading = None
    own = None if reading is None or reading.box is None else reading.box(bounds)
    if own is not None and np.all(np.isfinite(own)):
        # the geometry's own enclosing box, widened by the face's tolerance as OCCT's boxes are
        box = own + np.array([[-1.0], [1.0]]) * (BRep_Tool.Tolerance_s(face) + 1e-12 * _diagonal(own))
    else:
        box = topo.bbox(face)
        if box is None:  # no finite box: never skip the face on its box
            box = np.array([[-np.inf] * 3, [np.inf] * 3])
    fg = FaceGeom(face, surf, kind, bounds, periodic, periods, box)
    if reading is not None:
        fg.evaluate, fg.foot, fg.breaks, fg.grid = reading.evaluate, reading.foot, reading.breaks, reading.grid
        fg.grid_v_major = reading.grid_v_major
        if reading.foot_for is not None:
            fg.foot = reading.foot_for(bounds)
        if reading.exact is not None:
            eu, ev = reading.exact(bounds)
            fg.exact = (int(eu), int(ev))
    return fg


def _turn_panels(lo: float, hi: float) -> int:
    """Panels of length <= pi over an angle range: where 16-node Gauss-Legendre integrates a
    trigonometric polynomial of degree <= 4 to rounding (see :func:`face_integrals`)."""
    return max(1, math.ceil((hi - lo) / math.pi - 1e-9))


def _diagonal(box: np.ndarray) -> float:
    return float(np.linalg.norm(box[1] - box[0]))


# ---------------------------------------------------------------------------
# integrals over a face's UV rectangle
# ---------------------------------------------------------------------------
def face_breaks(fg: FaceGeom) -> tuple[list[float], list[float]]:
    """Interior knots of the face's geometry inside its UV rectangle (panel edges for quadrature)."""
    umin, umax, vmin, vmax = fg.bounds
    bu, bv = fg.breaks

    def inside(b, lo, hi):
        eps = 1e-12 * max(1.0, abs(lo), abs(hi))
        return sorted({float(x) for x in b if lo + eps < x < hi - eps})
    return inside(bu, umin, umax), inside(bv, vmin, vmax)


#: the most grid points :func:`grid_blocks` evaluates at once (at nder 2, 6 arrays of 3 MB each)
GRID_BLOCK = 1 << 17


def grid_blocks(fg: FaceGeom, U: np.ndarray, V: np.ndarray, nder: int, max_points: int = GRID_BLOCK):
    """The face's evaluation on the grid U x V in blocks of rows: yields (rows slice, arrays).

    Each block holds at most ``max_points`` points (at least one row of U); its arrays are what
    ``fg.evaluate`` gives for the block's points, U major. Faces with a separable geometry
    (``fg.grid``) are evaluated the tensor-product way, the others point by point.
    """
    U, V = np.asarray(U, float), np.asarray(V, float)
    step = max(1, max_points // max(1, V.size))
    if fg.grid is not None:
        rows = fg.grid(V, nder)
    else:
        def rows(u):
            uu, vv = np.meshgrid(u, V, indexing="ij")
            return fg.derivatives(uu.ravel(), vv.ravel(), nder)
    for i in range(0, U.size, step):
        block = slice(i, min(i + step, U.size))
        yield block, rows(U[block])


@dataclass(frozen=True)
class FaceMoments:
    """Moments of one face over its UV rectangle about ``centre`` (parametric normal N = S_U x S_V).

    ``first`` = ∬ (S - c) |N|, ``linear`` = ∬ (S - c) ⊙ N and ``square`` = ∬ (S - c)² ⊙ N (each
    (3,), component by component), ``vector`` = ∬ N and ``area`` = ∬ |N|, all dU dV. With them
    the centroid of the face's area, and (by the divergence theorem, ∫ x_i dV = ½ ∮ x_i² n_i dA)
    its share of a solid's first moment, come about any point (:meth:`about`).
    """

    centre: np.ndarray
    area: float
    vector: np.ndarray
    first: np.ndarray
    linear: np.ndarray
    square: np.ndarray

    def about(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(∬ (S - o) |N|, ∬ (S - o)² ⊙ N) about the point ``o`` (3,)."""
        shift = self.centre - np.asarray(o, dtype=float)
        return (self.first + shift * self.area,
                self.square + 2.0 * shift * self.linear + shift ** 2 * self.vector)


def face_integrals(fg: FaceGeom, converged: float = 1e-14, max_nodes: int = 8192,
                   max_points: int = 1 << 22) -> tuple[float, float, np.ndarray]:
    """Area, flux ∬ S . (S_U x S_V) dU dV and vector ∬ S_U x S_V dU dV over the UV rectangle.

    The flux about another centre c is ``flux - c . vector``. Composite 16-node Gauss-Legendre
    on panels aligned with the geometry's knots (one panel per span to start where there are
    many spans, else two), refined span by span (:func:`_spanwise`): in each direction in turn
    the panels of every span whose row of span pairs still changes are doubled, until each
    span's change is within its share of ``converged`` times the area and the integral of the
    absolute flux integrand (as :func:`parasurf.analytic.measure.area`), and of the moments of
    :func:`face_moments`, ``converged`` of area x size (x size). Valid as the face's integrals only when
    the face is not trimmed inside its UV rectangle (see :func:`is_untrimmed`). The flux is for
    the parametric normal S_U x S_V; the face orientation is the caller's. Cached on ``fg``.
    Raises RuntimeError when the node caps are reached.

    The directions where ``fg.exact`` is not 0 are not refined: there the face is a curve
    turned about an axis (U of a surface of revolution, cylinder, cone, sphere, torus), slid
    along a line (V of an extrusion, cylinder) or otherwise a trigonometric or polynomial
    function of low degree (V of a cone off its apex, of a sphere, of a ring torus). Every
    integrand is then a trigonometric polynomial of degree <= 4 in that parameter (S and
    N = S_U x S_V of degree 1 and 2, |N| of degree <= 1; the square moment (S - c)^2 N the
    highest), or a polynomial of degree <= 3. The 16-node rule integrates the polynomials
    exactly, and the trigonometric ones on panels no longer than pi (:func:`_turn_panels`) to
    within 1e-18 of the integral of their absolute value: the Gauss-Legendre error for cos(4U)
    on a panel of length L is at most L^33 4^32 (16!)^4 / (33 (32!)^3), 1.5e-19 for L = pi
    (but 1e-9 for 2 pi; measured in tests/test_check.py).
    """
    if fg._integrals is not None:
        return fg._integrals
    umin, umax, vmin, vmax = (float(x) for x in fg.bounds)
    bu, bv = face_breaks(fg)

    def normal_length(us, vs):
        return np.concatenate([v3.norm(v3.cross(su, sv))
                               for _, (_, su, sv) in grid_blocks(fg, us, vs, 1)])

    # A face exact in a direction is a curve turned (U) or slid (V) along it: |N| is the same
    # along that direction, so its zeros are whole iso-lines, never the isolated points grading
    # is for.
    gu, gv = ([], []) if any(fg.exact) else quadrature.graded_breaks(normal_length, (umin, umax), (vmin, vmax))
    eu, ev = 1e-12 * max(1.0, abs(umin), abs(umax)), 1e-12 * max(1.0, abs(vmin), abs(vmax))
    bu = sorted({x for x in bu + gu if umin + eu < x < umax - eu})
    bv = sorted({x for x in bv + gv if vmin + ev < x < vmax - ev})
    centre = 0.5 * (fg.box[0] + fg.box[1])     # for conditioning; shifted back below

    # The flux's scale is its absolute integral, but never below area x size: on a planar face
    # through the centre the flux is 0 and its absolute integral is rounding noise (1e-10 of a
    # 7.6e6 scale on the transition's triangles), which no refinement can beat (_Limits.within).
    diagonal = float(np.linalg.norm(fg.box[1] - fg.box[0]))
    start = (fg.exact[0] or (1 if len(bu) >= 3 else 2), fg.exact[1] or (1 if len(bv) >= 3 else 2))
    # span by span: one hard span (the mug's rim) no longer doubles the easy ones
    cur = _spanwise(fg, ([umin, *bu, umax], [vmin, *bv, vmax]), start, (fg.exact[0] > 0, fg.exact[1] > 0), centre,
                    _Limits(converged, diagonal, max_nodes, max_points))
    vec = cur[3:6].copy()
    out = (float(cur[0]), float(cur[1] + centre @ vec), vec)
    fg._moments = FaceMoments(centre.copy(), float(cur[0]), vec, cur[6:9].copy(), cur[9:12].copy(), cur[12:].copy())
    fg._integrals = out
    return out


@dataclass(frozen=True)
class _Limits:
    """What :func:`_spanwise` converges to and may spend (:func:`face_integrals`' own)."""

    converged: float
    diagonal: float
    max_nodes: int
    max_points: int
    max_evaluations: int = quadrature.DEFAULT_BUDGET.max_evaluations

    def within(self, change: np.ndarray, total: np.ndarray, share: float) -> bool:
        """Whether a part's ``change`` of the 15 sums is within ``share`` of the tolerances on ``total``."""
        c = self.converged * share
        scale = c * max(total[2], abs(total[0]) * self.diagonal, 1e-300)
        return bool(abs(change[0]) <= c * abs(total[0]) and abs(change[1]) <= scale
                    and np.max(np.abs(change[6:12])) <= scale and np.max(np.abs(change[12:])) <= scale * self.diagonal)


def _integrands(S: np.ndarray, Su: np.ndarray, Sv: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """The 15 integrands at each point, (N, 15): [|N|, (S - c) . N, |(S - c) . N|, N (3),
    (S - c) |N| (3), (S - c) ⊙ N (3), (S - c)² ⊙ N (3)] about ``centre`` c, N = S_U x S_V."""
    n = v3.cross(Su, Sv)
    d = S - centre
    out = np.empty((S.shape[0], 15))
    out[:, 0] = np.sqrt(v3.dot(n, n))
    out[:, 1] = v3.dot(d, n)
    np.abs(out[:, 1], out=out[:, 2])
    out[:, 3:6] = n
    np.multiply(d, out[:, :1], out=out[:, 6:9])
    np.multiply(d, n, out=out[:, 9:12])
    np.multiply(out[:, 9:12], d, out=out[:, 12:15])
    return out


def _pair_sums(fg: FaceGeom, u_pieces: list[tuple[float, float, int]], v_pieces: list[tuple[float, float, int]],
               centre: np.ndarray) -> np.ndarray:
    """The 15 sums of :func:`_integrands` over each pair of pieces (lo, hi, panels) in U and V:
    (len(u_pieces), len(v_pieces), 15), from one evaluation on the tensor grid of their nodes."""
    (us, wu, su), (vs, wv, sv) = quadrature.piece_rules(u_pieces), quadrature.piece_rules(v_pieces)
    rows_sums = np.empty((us.size, len(v_pieces), 15))
    for rows, (S, Su, Sv) in grid_blocks(fg, us, vs, 1):
        q = _integrands(S, Su, Sv, centre).reshape(-1, vs.size, 15)
        q *= wv[None, :, None]
        rows_sums[rows] = np.add.reduceat(q, sv, axis=1)
    rows_sums *= wu[:, None, None]
    out: np.ndarray = np.add.reduceat(rows_sums, su, axis=0)
    return out


def _spanwise(fg: FaceGeom, edges: tuple[list[float], list[float]], start: tuple[int, int], fixed: tuple[bool, bool],
              centre: np.ndarray, limits: _Limits) -> np.ndarray:
    """The 15 sums over the face, refined span by span (:func:`parasurf.analytic.quadrature.refine_spans`
    with :func:`_pair_sums` and :meth:`_Limits.within`): the integrals of :func:`face_integrals`.
    A ``fixed`` direction is exact as it starts. Raises RuntimeError when the limits are reached.
    """
    budget = quadrature.Budget(limits.max_nodes, limits.max_points, limits.max_evaluations)
    out, conv = quadrature.refine_spans(lambda up, vp: _pair_sums(fg, up, vp, centre), edges, start, limits.within,
                                        fixed=fixed, budget=budget)
    if not conv:
        raise RuntimeError("face quadrature did not converge")
    return out


def face_moments(fg: FaceGeom, converged: float = 1e-14) -> FaceMoments:
    """The face's :class:`FaceMoments` (computed with :func:`face_integrals`, cached on ``fg``)."""
    face_integrals(fg, converged)
    assert fg._moments is not None
    return fg._moments


def _on_sides(edge, face, bounds) -> bool:
    """True when the edge's p-curve on ``face`` runs on the sides of the UV rectangle ``bounds``
    (iso-lines U = umin/umax, V = vmin/vmax), checked at 7 points."""
    umin, umax, vmin, vmax = bounds
    eu, ev = 1e-9 * max(1.0, umax - umin), 1e-9 * max(1.0, vmax - vmin)
    try:
        c2d = BRepAdaptor_Curve2d(edge, face)
    except Exception:  # noqa: BLE001 - no p-curve: cannot show the face is untrimmed
        return False
    first, last = c2d.FirstParameter(), c2d.LastParameter()
    if not (np.isfinite(first) and np.isfinite(last)):
        return False
    for t in np.linspace(first, last, 7):
        p = c2d.Value(float(t))
        u, v = p.X(), p.Y()
        if not (abs(u - umin) <= eu or abs(u - umax) <= eu or abs(v - vmin) <= ev or abs(v - vmax) <= ev):
            return False
    return True


def is_untrimmed(fg: FaceGeom) -> bool:
    """True when the face is its whole UV rectangle: one wire whose edges' p-curves all run on
    the rectangle's sides (iso-lines U = umin/umax, V = vmin/vmax), checked at 7 points each."""
    if topo.count(fg.face, "wire") != 1:
        return False
    return all(_on_sides(edge, fg.face, fg.bounds) for edge in topo.edges(fg.face))
