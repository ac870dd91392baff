"""Analytic curves as a CAD user hands them to build123d or CadQuery, and how far that is from exact.

A user drawing the chapter's constructions passes lines, polylines, circular and elliptic arcs
and Bézier curves exactly (both libraries have them); any other curve (a multi-span B-spline
such as the mug's profile, a hyperbola, the Ex. 6-6 path) goes in as an interpolating spline
through ``n_points`` points of the exact curve, uniformly spaced in its parameter. A
:class:`CurveInput` records which, with the points handed over, so the operation's call can be
written out and its error budget derived; :func:`deviation` measures the library edge against
the exact curve (distance and tangent angle, per point by OpenCascade projection).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve
from OCP.gp import gp_Pnt, gp_Vec

from ..analytic import curves as analytic_curves
from ..analytic import splines as analytic_splines
from ..analytic.base import Curve, TransformedCurve
from ..analytic.transforms import apply_points, apply_vectors, is_rigid
from ..kernel import topo

__all__ = ["Conic", "CurveInput", "curve_input", "deviation", "Deviation", "DEFAULT_POINTS", "KINDS", "trajectory",
           "difference"]

#: points of the exact curve a spline input interpolates, unless the caller says otherwise
DEFAULT_POINTS = 41
#: sample points per interpolation interval (or per edge) when measuring an input's deviation
_SAMPLES_PER_SPAN = 8


@dataclass(frozen=True)
class Conic:
    """A circular (``a == b``) or elliptic arc: centre + a cos t x + b sin t (normal x x), t in [t0, t1]."""

    center: tuple
    x_dir: tuple
    normal: tuple
    a: float
    b: float
    t0: float
    t1: float

    @property
    def is_circle(self) -> bool:
        return abs(self.a - self.b) <= 1e-15 * max(self.a, self.b)

    def moved(self, matrix) -> Conic:
        """The arc moved by a rigid 4x4 matrix (row-vector convention): same radii and angles."""
        c = apply_points(np.asarray(self.center), matrix)
        x = apply_vectors(np.asarray(self.x_dir), matrix)
        n = apply_vectors(np.asarray(self.normal), matrix)
        return Conic(tuple(map(float, c)), tuple(map(float, x)), tuple(map(float, n)), self.a, self.b,
                     self.t0, self.t1)


@dataclass(frozen=True)
class CurveInput:
    """One curve as handed to a CAD library.

    Attributes
    ----------
    kind : {"segment", "polyline", "conic", "bezier", "bspline", "spline"}
        What the user passes: a line, a polyline, an arc (:class:`Conic`), a Bézier curve
        (its control points), a B-spline (its poles, knots, degree and weights; build123d's
        ``BSpline``), or an interpolating spline through points of the exact curve.
    curve : Curve
        The exact analytic curve it stands for.
    points : (n, 3) ndarray
        The two ends, the vertices, the Bézier or B-spline poles, or the interpolation points.
    closed : bool
        A closed polyline, or a periodic spline (the exact curve closes up).
    conic : Conic or None
    n_points : int or None
        N for a spline (the interpolation points, the closing one counted), None when exact.
    knots : (n + degree + 1,) ndarray or None
        The full knot vector of a B-spline input.
    degree : int or None
    weights : (n,) ndarray or None
        A rational B-spline's weights.
    """

    kind: str
    curve: Curve
    points: np.ndarray = field(repr=False)
    closed: bool = False
    conic: Conic | None = None
    n_points: int | None = None
    knots: np.ndarray | None = field(default=None, repr=False)
    degree: int | None = None
    weights: np.ndarray | None = field(default=None, repr=False)

    @property
    def exact(self) -> bool:
        """True when the library curve is the analytic curve itself (no interpolation)."""
        return self.kind != "spline"

    def arc(self) -> Conic:
        """The :class:`Conic` of a ``"conic"`` input (every other kind has none)."""
        if self.conic is None:
            raise ValueError(f"a {self.kind!r} curve input has no conic")
        return self.conic

    def bspline_knots(self) -> np.ndarray:
        """The full knot vector of a ``"bspline"`` input, shape (n + degree + 1,)."""
        if self.knots is None:
            raise ValueError(f"a {self.kind!r} curve input has no knot vector")
        return self.knots

    def describe(self) -> str:
        if self.kind == "spline":
            return f"spline through {self.n_points} points of the exact curve"
        return {"segment": "line", "polyline": "polyline", "bezier": "Bezier curve", "bspline": "B-spline"}.get(
            self.kind, "circular arc" if self.conic is not None and self.conic.is_circle else "elliptic arc") + \
            " (exact)"

    def moved(self, matrix) -> CurveInput | None:
        """This input moved by an affine matrix, when it stays exact (None otherwise)."""
        if self.kind in ("segment", "polyline", "bezier", "bspline"):
            # affine maps act on (Euclidean) control points and keep knots and weights: exact
            return CurveInput(self.kind, self.curve, apply_points(self.points, matrix), self.closed,
                              knots=self.knots, degree=self.degree, weights=self.weights)
        if self.kind == "conic" and is_rigid(matrix):
            return CurveInput("conic", self.curve, apply_points(self.points, matrix), conic=self.arc().moved(matrix))
        return None


def _closes(curve: Curve) -> bool:
    lo, hi = curve.domain
    ends = curve.evaluate(np.array([lo, hi]))
    size = float(np.ptp(curve.evaluate(np.linspace(lo, hi, 33)), axis=0).max())
    return bool(np.linalg.norm(ends[1] - ends[0]) <= 1e-9 * max(size, 1e-300))


def spline_input(curve: Curve, n_points: int = DEFAULT_POINTS) -> CurveInput:
    """``n_points`` points of the exact curve at uniform parameter steps, ends included.

    A curve that closes up is handed over as a periodic spline through the first
    ``n_points - 1`` points (the last one is the first again).
    """
    lo, hi = curve.domain
    pts = curve.evaluate(np.linspace(lo, hi, n_points))
    closed = _closes(curve)
    return CurveInput("spline", curve, pts[:-1] if closed else pts, closed, None, n_points)


@functools.singledispatch
def _exact_input(curve: Curve) -> CurveInput | None:
    """The exact input of a curve type both libraries have, else None (registry by curve type)."""
    return None


@_exact_input.register
def _(curve: analytic_curves.Line) -> CurveInput:
    return CurveInput("segment", curve, np.stack([curve.p1, curve.p2]))


@_exact_input.register
def _(curve: analytic_curves.Polyline) -> CurveInput:
    return CurveInput("polyline", curve, np.asarray(curve.points, dtype=float), bool(curve.closed))


@_exact_input.register
def _(curve: analytic_curves.Ellipse) -> CurveInput:
    c = tuple(map(float, curve.center))
    conic = Conic(c, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), curve.a, curve.b, *map(float, curve.t_range))
    return CurveInput("conic", curve, curve.evaluate(np.array(curve.t_range)), conic=conic)


@_exact_input.register
def _(curve: analytic_curves.Parabola) -> CurveInput:
    # [a t^2, 2 a t, 0] is a quadratic polynomial in t: its exact quadratic Bézier form (Eq. 4-9)
    t0, t1, a = curve.t_min, curve.t_max, curve.a
    p0 = np.array([a * t0 * t0, 2 * a * t0, 0.0])
    d0 = np.array([2 * a * t0, 2 * a, 0.0])
    p2 = np.array([a * t1 * t1, 2 * a * t1, 0.0])
    return CurveInput("bezier", curve, np.stack([p0, p0 + 0.5 * (t1 - t0) * d0, p2]))


def _bezier_points_input(curve) -> CurveInput:
    return CurveInput("bezier", curve, np.asarray(curve.bezier_points(), dtype=float))


_exact_input.register(analytic_curves.HermiteCubic, _bezier_points_input)
_exact_input.register(analytic_curves.ParabolicBlend, _bezier_points_input)


@_exact_input.register
def _(curve: analytic_splines.BezierCurve) -> CurveInput:
    return CurveInput("bezier", curve, np.asarray(curve.points, dtype=float))


@_exact_input.register
def _(curve: analytic_splines.BSplineCurve) -> CurveInput:
    weights = None if curve.weights is None else np.asarray(curve.weights, dtype=float)
    return CurveInput("bspline", curve, np.asarray(curve.points, dtype=float),
                      knots=np.asarray(curve.knots, dtype=float), degree=int(curve.degree), weights=weights)


@_exact_input.register
def _(curve: TransformedCurve) -> CurveInput | None:
    base = _exact_input(curve.base)
    moved = None if base is None else base.moved(curve.matrix)
    return None if moved is None else replace(moved, curve=curve)


#: every input kind; a library lists the exact ones it has
KINDS = frozenset({"segment", "polyline", "conic", "bezier", "bspline", "spline"})


def curve_input(curve: Curve, n_points: int = DEFAULT_POINTS, kinds=KINDS) -> CurveInput:
    """How a user hands ``curve`` to a CAD library: exact where the library has the curve, else a spline.

    Parameters
    ----------
    curve : Curve
    n_points : int
        Interpolation points of a spline input (>= 2).
    kinds : collection of str
        The exact kinds the library offers (CadQuery has no B-spline from poles).

    Returns
    -------
    CurveInput

    Examples
    --------
    >>> import parasurf as ps
    >>> from parasurf.interop.curves import curve_input
    >>> curve_input(ps.Polyline([[0, 0], [1, 0], [1, 1]])).describe()
    'polyline (exact)'
    >>> curve_input(ps.Hyperbola(1.0, 1.0, 1.0), n_points=21).describe()
    'spline through 21 points of the exact curve'
    """
    if not isinstance(curve, Curve):
        raise ValueError(f"curve: expected a parasurf Curve, got {type(curve).__name__}")
    if int(n_points) < 2:
        raise ValueError(f"n_points: expected at least 2 interpolation points, got {n_points}")
    exact = _exact_input(curve)
    if exact is not None and exact.kind in kinds:
        return exact
    return spline_input(curve, int(n_points))


@dataclass(frozen=True)
class Deviation:
    """How far a library edge chain is from the exact curve.

    Attributes
    ----------
    distance : float
        Largest distance from a sample of the exact curve to the nearest library edge.
    angle : float
        Largest angle (radians) between the exact tangent and the edge tangent at that foot.
    samples : int
    """

    distance: float
    angle: float
    samples: int


class _EdgeChain:
    """The library's edges, each densely sampled, for nearest-point queries."""

    _SAMPLES = 257

    def __init__(self, shape):
        from OCP.BRep import BRep_Tool
        self.edges = []
        for edge in topo.edges(topo.to_topods(shape), unique=True):
            adaptor = BRepAdaptor_Curve(edge)
            geom = BRep_Tool.Curve_s(edge, 0.0, 0.0)     # with the edge's location applied
            if geom is None:
                continue
            us = np.linspace(adaptor.FirstParameter(), adaptor.LastParameter(), self._SAMPLES)
            pts = np.array([[q.X(), q.Y(), q.Z()] for q in (adaptor.Value(float(u)) for u in us)])
            self.edges.append((adaptor, geom, us, pts))

    @staticmethod
    def _distance(adaptor, u: float, p: np.ndarray) -> float:
        q = adaptor.Value(float(u))
        return float(np.linalg.norm(np.array([q.X(), q.Y(), q.Z()]) - p))

    @classmethod
    def _bracketed(cls, adaptor, lo: float, hi: float, p: np.ndarray) -> float:
        """The nearest parameter to ``p`` in [lo, hi] by golden-section search (the distance is
        unimodal on a bracket this short), so stationary spans and cusps do not stall it."""
        ratio = (5.0 ** 0.5 - 1.0) / 2.0
        a, b = lo, hi
        c, d = b - ratio * (b - a), a + ratio * (b - a)
        fc, fd = cls._distance(adaptor, c, p), cls._distance(adaptor, d, p)
        for _ in range(64):
            if fc <= fd:
                b, d, fd = d, c, fc
                c = b - ratio * (b - a)
                fc = cls._distance(adaptor, c, p)
            else:
                a, c, fc = c, d, fd
                d = a + ratio * (b - a)
                fd = cls._distance(adaptor, d, p)
        return c if fc <= fd else d

    def foot(self, p: np.ndarray) -> tuple[float, np.ndarray | None]:
        """(distance, unit tangent at the foot) of ``p``: OCCT's projection and a bracketed search
        around the nearest sample (which finds the foot where the projection misses it: near a
        cusp, beside a span where the curve stands still)."""
        best, best_u, best_adaptor = np.inf, 0.0, None
        pnt = gp_Pnt(*map(float, p))
        for adaptor, geom, us, pts in self.edges:
            dist = np.linalg.norm(pts - p, axis=-1)
            ties = np.nonzero(dist <= dist.min() * (1.0 + 1e-9) + 1e-300)[0]   # a stationary span ties
            cands = [us[0], us[-1]] + [self._bracketed(adaptor, us[max(k - 1, 0)], us[min(k + 1, len(us) - 1)], p)
                                       for k in {int(ties[0]), int(ties[-1])}]
            proj = GeomAPI_ProjectPointOnCurve(pnt, geom, us[0], us[-1])
            if proj.NbPoints():
                cands.append(proj.LowerDistanceParameter())
            for u in cands:
                d = pnt.Distance(adaptor.Value(float(u)))
                if d < best:
                    best, best_u, best_adaptor = d, float(u), adaptor
        if best_adaptor is None:
            return float(best), None
        q, vec = gp_Pnt(), gp_Vec()
        best_adaptor.D1(best_u, q, vec)
        v = np.array([vec.X(), vec.Y(), vec.Z()])
        return float(best), (v / np.linalg.norm(v) if np.linalg.norm(v) > 0 else None)


def deviation(spec: CurveInput, shape: Any, spans: int | None = None) -> Deviation:
    """Measure the library edges ``shape`` (an edge, wire or anything holding them) against ``spec.curve``.

    The exact curve is sampled at ``_SAMPLES_PER_SPAN`` points per interpolation interval
    (or per vertex span), off the interpolation nodes (where a spline is exact by
    construction); each sample is projected onto every edge (``GeomAPI_ProjectPointOnCurve``,
    and a bracketed search around the nearest of 257 samples per edge). The tangent angle is
    skipped where the exact curve has no tangent (a cusp).
    """
    curve = spec.curve
    lo, hi = curve.domain
    n = spans if spans is not None else max(len(spec.points), 2)
    m = _SAMPLES_PER_SPAN * n
    t = lo + (hi - lo) * (np.arange(m) + 0.5) / m
    pts, tan = curve.evaluate(t), curve.derivative(t, 1)
    chain = _EdgeChain(shape)
    worst_d, worst_a = 0.0, 0.0
    speed = np.linalg.norm(tan, axis=-1)
    for p, d, norm in zip(pts, tan, speed):
        dist, tk = chain.foot(p)
        worst_d = max(worst_d, dist)
        if tk is not None and norm > 1e-6 * speed.max():     # no tangent at a cusp
            c = abs(float(np.dot(d / norm, tk)))
            worst_a = max(worst_a, float(np.arctan2(np.linalg.norm(np.cross(d / norm, tk)), c)))
    return Deviation(worst_d, worst_a, int(m))


def trajectory(point: np.ndarray, transform: Callable, s_range: tuple[float, float]) -> Curve:
    """The path traced by ``point`` under a sweep's transformations, ``[point 1] @ T(s)`` (Eq. 6-16)."""
    return _Trajectory(np.asarray(point, dtype=float), transform, s_range)


def difference(f, s: np.ndarray, domain: tuple[float, float], k: int) -> np.ndarray:
    """The k-th derivative (k = 1, 2) of f by a 5-point stencil kept inside the domain.

    Near an end the stencil's centre c moves inside and the derivative is carried back from c to
    s by its Taylor series with the stencil's own third and fourth differences (one-sided
    differences without that correction are first order at the ends).
    """
    if k > 2:
        raise ValueError(f"k: expected a first or second difference, got {k}")
    lo, hi = domain
    h = 1e-3 * (hi - lo)
    c = np.clip(s, lo + 2 * h, hi - 2 * h)
    v = [f(c + j * h) for j in (-2, -1, 0, 1, 2)]
    d1 = (v[0] - 8 * v[1] + 8 * v[3] - v[4]) / (12 * h)
    d2 = (-v[0] + 16 * v[1] - 30 * v[2] + 16 * v[3] - v[4]) / (12 * h * h)
    d3 = (-v[0] + 2 * v[1] - 2 * v[3] + v[4]) / (2 * h ** 3)
    d4 = (v[0] - 4 * v[1] + 6 * v[2] - 4 * v[3] + v[4]) / h ** 4
    dx = (s - c)[..., None]
    if k == 1:
        return d1 + d2 * dx + d3 * dx ** 2 / 2 + d4 * dx ** 3 / 6
    return d2 + d3 * dx + d4 * dx ** 2 / 2


class _Trajectory(Curve):
    """C(s) = [c 1] [T(s)]; first and second derivatives by :func:`difference` of the positions."""

    max_derivative = 2

    def __init__(self, point, transform, s_range):
        self._c = point
        self._T = transform
        self._domain = (float(s_range[0]), float(s_range[1]))

    @property
    def domain(self):
        return self._domain

    def _evaluate(self, s):
        m = np.asarray(self._T(np.asarray(s, dtype=float)), dtype=float)
        return np.einsum("i,...ij->...j", self._c, m[..., :3, :3]) + m[..., 3, :3]

    def _derivative(self, s, n):
        return difference(self._evaluate, s, self._domain, n)
