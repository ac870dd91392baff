"""Exact conversion of the analytic curves into OpenCascade curves and edges.

Every curve of ``parasurf.analytic.curves`` / ``splines`` has an exact kernel
counterpart; nothing here samples or fits:

========================  ===============================================  =====================
analytic                  kernel                                           kernel parameter U
========================  ===============================================  =====================
Line(p1, p2)              Geom_Line trimmed (GC_MakeSegment)               U = |P2 - P1| t
Polyline                  one Geom_Line segment per span                   U = |span| (t - i)
Ellipse(a, b) (a = b)     Geom_Circle                                      U = t
Ellipse(a, b) (a > b)     Geom_Ellipse, major along x                      U = t
Ellipse(a, b) (a < b)     Geom_Ellipse, major along y                      U = t - pi/2
Parabola(a)               Geom_Parabola, focal length a                    U = 2 a t
Hyperbola(a, b)           Geom_Hyperbola                                   U = asinh(tan t)
HermiteCubic, Parabolic-  Geom_BezierCurve of ``bezier_points()``          U = t
Blend, BezierCurve
BSplineCurve              Geom_BSplineCurve (its poles, knots with         U = t
                          multiplicities, weights)
TransformedCurve          rigid: the base curve moved (U unchanged);       see left
                          affine: the exact NURBS of the base with its
                          poles mapped (U = t for splines, lines and
                          parabolas; not tracked for the other conics)
========================  ===============================================  =====================

The conversions are registries on the analytic curve class (``functools.singledispatch``):
:func:`polynomial_spline` for the curves with a polynomial B-spline form in their own
parameter, ``_pieces`` for the kernel curves.
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from OCP.GC import GC_MakeSegment
from OCP.Geom import (
    Geom_BezierCurve,
    Geom_BSplineCurve,
    Geom_Circle,
    Geom_Curve,
    Geom_Ellipse,
    Geom_Hyperbola,
    Geom_Parabola,
    Geom_TrimmedCurve,
)
from OCP.GeomConvert import GeomConvert

from ..analytic import curves, splines
from ..analytic.base import Curve, TransformedCurve
from ..analytic.transforms import apply_points, is_rigid
from ..errors import KernelError
from ..kernel import convert, guard
from . import make

__all__: list[str] = []

_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])


def _own(t):
    """The kernel parameter of a curve whose kernel parameter is its own."""
    return np.asarray(t, dtype=np.float64)


@dataclass
class Piece:
    """One exact kernel curve covering the analytic sub-domain [t0, t1] of a curve.

    ``to_kernel`` maps analytic t (array) to the kernel parameter U when the map is
    known, else None; ``u0, u1`` is the kernel range of the edge.
    """

    geom: Geom_Curve
    t0: float
    t1: float
    u0: float
    u1: float
    # called with t only (the lambdas bind their constants as default arguments, hence ``...``)
    to_kernel: Callable[..., np.ndarray] | None
    kind: str

    def edge(self):
        return make.edge(self.geom, self.u0, self.u1)


@dataclass(frozen=True)
class Spline:
    """A curve in B-spline form over its own analytic parameter: poles (n, 3), weights (n,) or None,
    full knot vector, degree."""

    poles: np.ndarray
    weights: np.ndarray | None
    knots: np.ndarray
    degree: int

    @property
    def domain(self):
        n = len(self.poles)
        return float(self.knots[self.degree]), float(self.knots[n])

    @property
    def is_bezier(self) -> bool:
        """One polynomial span: no weights, no interior knots."""
        t0, t1 = self.domain
        d = self.degree
        return (self.weights is None and bool(np.all(self.knots[: d + 1] == t0))
                and bool(np.all(self.knots[-d - 1:] == t1)) and len(self.knots) == 2 * (d + 1))

    def geom(self):
        knots, mults = convert.knots_and_mults(self.knots)
        with guard.kernel("Geom_BSplineCurve"):
            if self.weights is None:
                return Geom_BSplineCurve(convert.array1_pnt(self.poles), convert.array1_real(knots),
                                         convert.array1_int(mults), self.degree)
            return Geom_BSplineCurve(convert.array1_pnt(self.poles), convert.array1_real(self.weights),
                                     convert.array1_real(knots), convert.array1_int(mults), self.degree)

    def transformed(self, m) -> Spline:
        # An affine map acts on the (Euclidean) control points and keeps weights and knots: exact.
        return Spline(apply_points(self.poles, m), self.weights, self.knots, self.degree)

    def reparametrized(self, lo: float, hi: float) -> Spline:
        """The same curve with its domain mapped affinely onto [lo, hi]."""
        a, b = self.domain
        k = lo + (self.knots - a) * (hi - lo) / (b - a)
        return Spline(self.poles, self.weights, k, self.degree)


def _bezier_spline(points, lo=0.0, hi=1.0) -> Spline:
    pts = np.asarray(points, dtype=np.float64)
    d = len(pts) - 1
    return Spline(pts, None, np.r_[[lo] * (d + 1), [hi] * (d + 1)], d)


def _parabola_points(c: curves.Parabola) -> np.ndarray:
    """Quadratic Bézier poles of [a t^2, 2 a t, 0] on [t_min, t_max] (Eq. 4-9), exact."""
    t0, t1 = c.t_min, c.t_max
    p0 = np.array([c.a * t0 * t0, 2 * c.a * t0, 0.0])
    d0 = np.array([2 * c.a * t0, 2 * c.a, 0.0])
    return np.stack([p0, p0 + 0.5 * (t1 - t0) * d0, np.array([c.a * t1 * t1, 2 * c.a * t1, 0.0])])


def _polyline_vertices(c: curves.Polyline) -> np.ndarray:
    return np.concatenate([c.points, c.points[:1]]) if c.closed else np.asarray(c.points)


@functools.singledispatch
def polynomial_spline(curve: Curve) -> Spline | None:
    """The exact B-spline form of ``curve`` in its own parameter, or None when there is none.

    Lines, polylines, parabolas, Hermite / parabolically blended / Bézier segments and
    (rational) B-splines have one; ellipses and hyperbolas are rational only in another
    parameter, so they return None.
    """
    return None


@polynomial_spline.register
def _(curve: curves.Line) -> Spline:
    return _bezier_spline([curve.p1, curve.p2])


@polynomial_spline.register
def _(curve: curves.Polyline) -> Spline:
    verts = _polyline_vertices(curve)
    n = len(verts) - 1
    return Spline(verts, None, np.r_[0.0, np.arange(n + 1, dtype=np.float64), float(n)], 1)


@polynomial_spline.register
def _(curve: curves.Parabola) -> Spline:
    return _bezier_spline(_parabola_points(curve), curve.t_min, curve.t_max)


@polynomial_spline.register(curves.HermiteCubic)
@polynomial_spline.register(curves.ParabolicBlend)
def _(curve) -> Spline:
    return _bezier_spline(curve.bezier_points())


@polynomial_spline.register
def _(curve: splines.BezierCurve) -> Spline:
    return _bezier_spline(curve.points)


@polynomial_spline.register
def _(curve: splines.BSplineCurve) -> Spline:
    w = None if curve.weights is None else np.asarray(curve.weights, dtype=np.float64)
    return Spline(np.asarray(curve.points, dtype=np.float64), w, np.asarray(curve.knots, dtype=np.float64),
                  int(curve.degree))


@polynomial_spline.register
def _(curve: TransformedCurve) -> Spline | None:
    base = polynomial_spline(curve.base)
    return None if base is None else base.transformed(curve.matrix)


def _ellipse_spline(curve: curves.Ellipse) -> Spline:
    """An ellipse arc over t_range as rational quadratic arcs of equal angular span, each the
    affine image of the exact rational circle arc with middle pole at 1 / cos(delta / 2) and
    weight cos(delta / 2)."""
    t0, t1 = curve.t_range
    n = max(1, int(np.ceil((t1 - t0) / (np.pi / 2) - 1e-12)))
    delta = (t1 - t0) / n
    th = t0 + delta * np.arange(n + 1)
    mid = th[:-1] + 0.5 * delta
    cen = np.asarray(curve.center, dtype=np.float64)
    ab = np.array([curve.a, curve.b, 0.0])
    ends = cen + ab * np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], axis=1)
    mids = cen + ab * np.stack([np.cos(mid), np.sin(mid), np.zeros_like(mid)], axis=1) / np.cos(delta / 2)
    poles = np.empty((2 * n + 1, 3))
    poles[0::2], poles[1::2] = ends, mids
    w = np.ones(2 * n + 1)
    w[1::2] = np.cos(delta / 2)
    knots = np.r_[0.0, np.repeat(np.arange(n + 1, dtype=np.float64), 2), float(n)]
    return Spline(poles, w, knots, 2)


def rational_spline(curve: Curve) -> tuple[Spline, tuple] | None:
    """An exact (rational) B-spline form and a tag naming its parametrisation.

    Two curves with equal tags have the same map from their kernel parameter to their own
    parameter, so blending their poles row by row (with equal weights) joins points of equal
    analytic parameter. Polynomial forms are tagged ``("own",)`` (kernel parameter = own
    parameter); an ellipse arc over t_range becomes rational quadratic arcs of equal angular
    span, tagged ``("ellipse", t0, t1)``.
    """
    spl = polynomial_spline(curve)
    if spl is not None:
        return spl, ("own",)
    if isinstance(curve, curves.Ellipse):
        return _ellipse_spline(curve), ("ellipse", *curve.t_range)
    if isinstance(curve, TransformedCurve):
        base = rational_spline(curve.base)
        return None if base is None else (base[0].transformed(curve.matrix), base[1])
    return None


def _ellipse(c: curves.Ellipse) -> Piece:
    t0, t1 = c.t_range
    cen = np.asarray(c.center, dtype=np.float64)
    with guard.kernel("Geom_Ellipse"):
        if abs(c.a - c.b) <= 1e-15 * max(c.a, c.b):
            g = Geom_Circle(convert.ax2(cen, _Z, _X), c.a)
            shift = 0.0
        elif c.a > c.b:
            g = Geom_Ellipse(convert.ax2(cen, _Z, _X), c.a, c.b)
            shift = 0.0
        else:
            # Geom_Ellipse needs major >= minor: put the major axis along y and shift the
            # parameter by -pi/2, since cen + b cos(t - pi/2) y + a sin(t - pi/2) (-x) = cen + a cos t x + b sin t y.
            g = Geom_Ellipse(convert.ax2(cen, _Z, _Y), c.b, c.a)
            shift = -np.pi / 2
    return Piece(g, t0, t1, t0 + shift, t1 + shift, lambda t, s=shift: np.asarray(t) + s,
                 "circle" if isinstance(g, Geom_Circle) else "ellipse")


def line_piece(p1, p2, t0, t1) -> Piece:
    """The segment p1 -> p2 (each (3,)) as the analytic range [t0, t1] (kernel U = arc length)."""
    p1 = np.asarray(p1, dtype=np.float64)
    p2 = np.asarray(p2, dtype=np.float64)
    length = float(np.linalg.norm(p2 - p1))
    with guard.kernel("GC_MakeSegment"):
        mk = GC_MakeSegment(convert.pnt(p1), convert.pnt(p2))
        if not mk.IsDone():
            raise KernelError("GC_MakeSegment", f"IsDone() returned false for {p1.tolist()} -> {p2.tolist()}")
        g = mk.Value()
    return Piece(g, t0, t1, 0.0, length, lambda t, a=t0, L=length, d=t1 - t0: (np.asarray(t) - a) * (L / d), "line")


def _spline_piece(spl: Spline) -> Piece:
    """A polynomial spline as one kernel curve: a Bézier curve when it is one span over [0, 1]."""
    t0, t1 = spl.domain
    if not spl.is_bezier:
        return Piece(spl.geom(), t0, t1, t0, t1, _own, "bspline")
    if (t0, t1) == (0.0, 1.0):
        with guard.kernel("Geom_BezierCurve"):
            g = Geom_BezierCurve(convert.array1_pnt(spl.poles))
    else:
        g = spl.geom()
    return Piece(g, t0, t1, t0, t1, _own, "bezier")


@functools.singledispatch
def _pieces(curve: Curve) -> list[Piece]:
    spl = polynomial_spline(curve)
    if spl is None:
        raise TypeError(f"no exact kernel curve for {type(curve).__name__}")
    return [_spline_piece(spl)]


@_pieces.register
def _(curve: curves.Line) -> list[Piece]:
    return [line_piece(curve.p1, curve.p2, 0.0, 1.0)]


@_pieces.register
def _(curve: curves.Polyline) -> list[Piece]:
    verts = _polyline_vertices(curve)
    return [line_piece(verts[i], verts[i + 1], float(i), float(i + 1)) for i in range(len(verts) - 1)]


@_pieces.register
def _(curve: curves.Ellipse) -> list[Piece]:
    return [_ellipse(curve)]


@_pieces.register
def _(curve: curves.Parabola) -> list[Piece]:
    with guard.kernel("Geom_Parabola"):
        # Geom_Parabola: O + U^2/(4 f) X + U Y; with f = a and U = 2 a t this is [a t^2, 2 a t, 0].
        g = Geom_Parabola(convert.ax2(np.zeros(3), _Z, _X), curve.a)
    a = curve.a
    return [Piece(g, curve.t_min, curve.t_max, 2 * a * curve.t_min, 2 * a * curve.t_max,
                  lambda t, a=a: 2 * a * np.asarray(t), "parabola")]


@_pieces.register
def _(curve: curves.Hyperbola) -> list[Piece]:
    with guard.kernel("Geom_Hyperbola"):
        # Geom_Hyperbola: O + A cosh U X + B sinh U Y; sec t = cosh U, tan t = sinh U for U = asinh(tan t).
        g = Geom_Hyperbola(convert.ax2(np.zeros(3), _Z, _X), curve.a, curve.b)

    def f(t):
        return np.arcsinh(np.tan(np.asarray(t)))
    return [Piece(g, curve.t_min, curve.t_max, float(f(curve.t_min)), float(f(curve.t_max)), f, "hyperbola")]


def _affine_image(p: Piece, m) -> Piece:
    """The piece's curve as a B-spline with its poles mapped by the affine matrix ``m`` (exact)."""
    with guard.kernel("GeomConvert.CurveToBSplineCurve"):
        b = GeomConvert.CurveToBSplineCurve_s(Geom_TrimmedCurve(p.geom, p.u0, p.u1))
    poles = apply_points(np.array([convert.xyz(b.Pole(i)) for i in range(1, b.NbPoles() + 1)]), m)
    with guard.kernel("Geom_BSplineCurve.SetPole"):
        for i, q in enumerate(poles, start=1):
            b.SetPole(i, convert.pnt(q))
    return Piece(b, p.t0, p.t1, b.FirstParameter(), b.LastParameter(), None, "bspline")


@_pieces.register
def _(curve: TransformedCurve) -> list[Piece]:
    base = _pieces(curve.base)
    m = curve.matrix
    if is_rigid(m):
        trsf = convert.rigid_trsf(m)
        out = []
        for p in base:
            with guard.kernel("Geom_Curve.Transformed"):
                g = p.geom.Transformed(trsf)
            out.append(Piece(g, p.t0, p.t1, p.u0, p.u1, p.to_kernel, p.kind))
        return out
    bspl = polynomial_spline(curve)
    if bspl is not None:
        t0, t1 = bspl.domain
        return [Piece(bspl.geom(), t0, t1, t0, t1, _own, "bspline")]
    return [_affine_image(p, m) for p in base]


def is_supported(curve) -> bool:
    """Whether ``curve`` has an exact kernel form (decided without any kernel call)."""
    if isinstance(curve, TransformedCurve):
        return is_supported(curve.base)
    return _pieces.dispatch(type(curve)) is not _pieces.dispatch(object) or polynomial_spline(curve) is not None


def pieces(curve: Curve) -> list[Piece]:
    """Exact kernel pieces of ``curve`` in parameter order; ``ValueError`` for an unknown curve type."""
    try:
        return _pieces(curve)
    except TypeError:
        raise ValueError(f"profile: expected a parasurf curve with an exact kernel form (Line, Polyline, Ellipse, "
                         f"Parabola, Hyperbola, HermiteCubic, ParabolicBlend, BezierCurve, BSplineCurve or a "
                         f"transformed one), got {type(curve).__name__}") from None


def split(pcs: list[Piece], cuts) -> list[Piece]:
    """The pieces cut at the analytic parameters ``cuts`` inside them (one kernel curve each, trimmed).

    A cut inside a piece whose parameter map is unknown is left out (that piece stays whole)."""
    out = []
    for p in pcs:
        inside = [float(c) for c in np.asarray(cuts, dtype=np.float64) if p.t0 < c < p.t1]
        if not inside or p.to_kernel is None:
            out.append(p)
            continue
        ts = [p.t0, *inside, p.t1]
        us = [p.u0, *(float(p.to_kernel(np.asarray(c))) for c in inside), p.u1]
        out += [Piece(p.geom, ts[i], ts[i + 1], us[i], us[i + 1], p.to_kernel, p.kind) for i in range(len(ts) - 1)]
    return out


def edges(curve: Curve):
    return [p.edge() for p in pieces(curve)]


def is_closed(curve: Curve, tol: float) -> bool:
    lo, hi = curve.domain
    ends = curve.evaluate(np.array([lo, hi]))
    return bool(np.linalg.norm(ends[1] - ends[0]) <= tol)
