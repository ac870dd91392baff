"""Flat patterns: a surface with K = 0 developed into the plane (Sec. 6-8, Eq. 6-43, 6-48, Ex. 6-11).

A developable surface "can be unfolded or developed onto a plane without stretching or tearing"
(Sec. 6-8). :func:`develop` does that and proves it: closed forms for the revolved line (cylinder:
a rectangle; cone, frustum, disc: an annular sector; any axis, full or partial turn) and for the
elliptic cone of Ex. 6-11 (distance to the apex kept, the angle by the arc length of the rulings'
spherical image), and for every other ruled surface with K = 0 (Eq. 6-43: Bilinear, Ruled,
extrusions, ruled B-spline patches, composites of planar and conical pieces) the isometric
development along a directrix, integrated to a stated bound. The sheet's neutral surface (k t from
the inside) is developed when a thickness is given. Numpy only; DXF and SVG live in
:mod:`parasurf.io.dxf`. Derivations: docs/flat_patterns.md.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from . import _validate as V
from ._types import FloatArray
from .base import Derivatives, Surface, TransformedSurface
from .curves import Line
from .differential import grid_curvature
from .surfaces.quadrics import EllipticCone
from .surfaces.revolution import Revolution
from .transforms import is_rigid

__all__ = ["DEFAULT_KFACTOR", "FlatTolerances", "DEFAULT_FLAT_TOLERANCES", "LineSegment", "ArcSegment",
           "CurveSegment", "ChordFit", "Piece", "EdgeLength", "FlatProof", "FlatPattern", "Developability",
           "developability", "develop", "develop_faces"]

#: Default K-factor: the neutral surface lies at k t from the inside of the bend. 0.44 is a common
#: shop value for air bending and plate rolling of mild steel when the bend radius is a few sheet
#: thicknesses or more (k tends to 0.5 for large radii and drops towards 0.33 for tight bends).
DEFAULT_KFACTOR = 0.44


@dataclass(frozen=True)
class FlatTolerances:
    """Every bound of the flat-pattern code (dimensionless unless stated).

    Attributes
    ----------
    developable : float
        A surface is developable when max |K| size^2 <= this (size: bounding-box diagonal).
    closed_form : float
        Relative bound the proof of a closed-form pattern must meet (lengths, area, E F G).
    integrated : float
        The same for a pattern integrated along a directrix.
    integration : float
        Target of the integration's refinement: successive estimates of the pattern agree to
        this times the size.
    chord : float
        Chord tolerance of polylines in model units (0.01 mm: well under a laser kerf).
    straight : float
        Relative to the size: a developed edge this close to a line (a circle) is written as an
        exact LINE (ARC).
    ruled : float
        The u-lines are straight (rulings) when |Q_uu| (u1 - u0)^2 <= this times the size.
    """

    developable: float = 1e-8
    closed_form: float = 1e-9
    integrated: float = 1e-8
    integration: float = 1e-13
    chord: float = 0.01
    straight: float = 1e-10
    ruled: float = 1e-10


DEFAULT_FLAT_TOLERANCES = FlatTolerances()

_GL16 = np.polynomial.legendre.leggauss(16)
_GL10 = np.polynomial.legendre.leggauss(10)
_RECOGNITION_SAMPLES = 33
#: Legendre coefficients (degree 9) from values at the 10 Gauss nodes: the interpolant of a panel
_LEGENDRE_FROM_NODES = np.linalg.inv(np.polynomial.legendre.legvander(_GL10[0], 9))


def _cross2(a: FloatArray, b: FloatArray) -> FloatArray:
    out: FloatArray = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _pt(p: FloatArray) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))


def _as_xy(z: Any) -> FloatArray:
    out: FloatArray = np.stack([np.real(z), np.imag(z)], axis=-1)
    return out


def _gauss_panels(lo: float, hi: float, panels: int,
                  rule: tuple[FloatArray, FloatArray] = _GL16) -> tuple[FloatArray, FloatArray]:
    """Nodes and weights of the composite Gauss-Legendre rule on [lo, hi] (either order)."""
    x, w = rule
    edges = np.linspace(lo, hi, panels + 1)
    half = 0.5 * np.diff(edges)
    nodes = edges[:-1, None] + half[:, None] * (1.0 + x)
    return nodes.ravel(), (half[:, None] * w).ravel()


# ---------------------------------------------------------------------------
# outline segments
# ---------------------------------------------------------------------------
class ChordFit(NamedTuple):
    """A polyline standing for a curve: ``points`` (n, 2) with the largest chord-to-curve
    distance measured, and rigorous-in-practice bounds of its area and length error."""

    points: FloatArray
    max_sagitta: float
    area_bound: float
    length_bound: float


@dataclass(frozen=True)
class LineSegment:
    """A straight segment of the pattern from ``start`` to ``end`` (model units)."""

    start: tuple[float, float]
    end: tuple[float, float]
    edge: str = ""

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def green(self) -> float:
        """(1/2) of the integral of x dy - y dx along the segment (its share of the enclosed area)."""
        (x0, y0), (x1, y1) = self.start, self.end
        return 0.5 * (x0 * y1 - x1 * y0)

    def points(self, chord: float) -> ChordFit:
        return ChordFit(np.array([self.start, self.end], dtype=float), 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ArcSegment:
    """A circular arc traversed from ``start_angle`` to ``end_angle`` (radians; decreasing = clockwise)."""

    center: tuple[float, float]
    radius: float
    start_angle: float
    end_angle: float
    edge: str = ""

    def _at(self, a: float) -> tuple[float, float]:
        return (self.center[0] + self.radius * math.cos(a), self.center[1] + self.radius * math.sin(a))

    @property
    def start(self) -> tuple[float, float]:
        return self._at(self.start_angle)

    @property
    def end(self) -> tuple[float, float]:
        return self._at(self.end_angle)

    @property
    def length(self) -> float:
        return self.radius * abs(self.end_angle - self.start_angle)

    @property
    def green(self) -> float:
        r, (cx, cy), a0, a1 = self.radius, self.center, self.start_angle, self.end_angle
        return 0.5 * (r * r * (a1 - a0) + cx * r * (math.sin(a1) - math.sin(a0))
                      - cy * r * (math.cos(a1) - math.cos(a0)))

    def points(self, chord: float) -> ChordFit:
        """Vertices on the arc with sagitta r (1 - cos(da/2)) <= ``chord``."""
        sweep = abs(self.end_angle - self.start_angle)
        c = max(-1.0, 1.0 - chord / self.radius) if chord < self.radius else -1.0
        n = max(1, math.ceil(sweep / (2.0 * math.acos(c)))) if c > -1.0 else 1
        a = np.linspace(self.start_angle, self.end_angle, n + 1)
        pts = np.stack([self.center[0] + self.radius * np.cos(a), self.center[1] + self.radius * np.sin(a)], axis=-1)
        sag = self.radius * (1.0 - math.cos(0.5 * sweep / n))
        return _chord_fit(pts, np.full(n, sag))


@dataclass(frozen=True)
class CurveSegment:
    """A developed curve that is neither straight nor circular, P(t) = ``evaluate(t)`` (n, 2) for t
    from ``t0`` to ``t1``.

    ``length`` and ``green`` are integrated from the exact map (Gauss-Legendre), not from a polyline.
    """

    t0: float
    t1: float
    length: float
    green: float
    evaluate: Callable[[FloatArray], FloatArray] = field(repr=False, compare=False)
    edge: str = ""

    @property
    def start(self) -> tuple[float, float]:
        p = self.evaluate(np.array([self.t0]))[0]
        return (float(p[0]), float(p[1]))

    @property
    def end(self) -> tuple[float, float]:
        p = self.evaluate(np.array([self.t1]))[0]
        return (float(p[0]), float(p[1]))

    def points(self, chord: float) -> ChordFit:
        """Polyline vertices on the curve with every chord within ``chord`` of it.

        Chords whose parameter midpoint lies farther than chord / 2 from them are halved until
        none does (the factor 2 leaves room for the true maximum being off the midpoint).
        """
        chord = V.scalar("chord", chord, positive=True)
        t = np.linspace(self.t0, self.t1, 9)
        for _ in range(40):
            p = self.evaluate(t)
            tm = 0.5 * (t[:-1] + t[1:])
            sag = _distance_to_chords(self.evaluate(tm), p[:-1], p[1:])
            bad = sag > 0.5 * chord
            if not bad.any():
                return _chord_fit(p, 2.0 * sag)
            t = np.sort(np.concatenate([t, tm[bad]]))
        raise ValueError(f"chord: the curve of edge {self.edge} needs more than 2^40 chords for a tolerance of {chord}")


Segment = LineSegment | ArcSegment | CurveSegment


def _distance_to_chords(q: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    d = b - a
    L = np.linalg.norm(d, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.abs(_cross2(d, q - a)) / L
    out: FloatArray = np.where(L > 0, off, np.linalg.norm(q - a, axis=-1))
    return out


def _chord_fit(p: FloatArray, sag: FloatArray) -> ChordFit:
    """Bounds of a polyline against the curve: area between chord c and an arc of sagitta s is at
    most c s; the arc is at most sqrt(c^2 + 16 s^2) long (a convex arc within the chord's lens)."""
    c = np.linalg.norm(np.diff(p, axis=0), axis=-1)
    area = float(np.sum(c * sag))
    length = float(np.sum(np.sqrt(c * c + 16.0 * sag * sag) - c))
    return ChordFit(p, float(sag.max(initial=0.0)), area, length)


def _fit_arc(p: FloatArray, tol: float) -> tuple[tuple[float, float], float, float, float] | None:
    """(center, radius, start angle, end angle) when the points ``p`` (n, 2) lie on one circle arc."""
    # three points a third apart: a closed circle has p[0] = p[-1]
    a, b, c = p[0], p[len(p) // 3], p[(2 * len(p)) // 3]
    d = 2.0 * _cross2(b - a, c - a)
    if abs(d) <= 1e-300:
        return None
    ab, ac = b - a, c - a
    center = a + np.array([ac[1] * (ab @ ab) - ab[1] * (ac @ ac), ab[0] * (ac @ ac) - ac[0] * (ab @ ab)]) / d
    r = np.linalg.norm(p - center, axis=-1)
    if np.ptp(r) > tol or r[0] > 1e6 * np.linalg.norm(c - a):
        return None
    ang = np.unwrap(np.arctan2(p[:, 1] - center[1], p[:, 0] - center[0]))
    steps = np.diff(ang)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        return None
    return (float(center[0]), float(center[1])), float(r.mean()), float(ang[0]), float(ang[-1])


# ---------------------------------------------------------------------------
# records
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Piece:
    """A smooth span of the pattern between breakpoints: w range (surface parameter) and its kind."""

    w_range: tuple[float, float]
    kind: str   # "planar", "cylindrical", "conical" or "tangent developable"


@dataclass(frozen=True)
class EdgeLength:
    """One boundary edge: its length on the (neutral) surface and in the pattern."""

    edge: str
    surface: float
    pattern: float
    rel_error: float


@dataclass(frozen=True)
class FlatProof:
    """What the development preserves, measured.

    Every error is relative: lengths and areas to their value, E F G to max(E, G) at the sample.

    Attributes
    ----------
    developable : bool
        max |K| size^2 <= the tolerance (else the pattern exists only because strain_ok was given).
    max_abs_K, max_K_at, K_size2 : float, (float, float), float
        The largest |K| over the scan, where (surface parameters), and |K| size^2.
    edges : tuple of EdgeLength
        Boundary edges (zero-length ones, an apex, left out).
    perimeter_surface, perimeter_pattern, perimeter_error : float
    ruling_error : float
        Largest relative error of the ruling lengths at the samples.
    area_surface, area_pattern, area_error : float
        Surface area by quadrature of |Q_u x Q_w| on the (neutral) surface; pattern area by
        Green's theorem over the outline (exact arcs and lines, quadrature on curves).
    metric_error : float
        max over samples of max(|dE|, |dF|, |dG|) / max(E, G): the map's first fundamental form
        against the surface's.
    strain : float
        Largest principal strain |sqrt(lambda) - 1| of the map (lambda the eigenvalues of I^-1 I~).
    integration_error : float
        Estimated error of the integrated pattern relative to its size (0 for pure closed forms).
    bound : float
        The bound the errors are held to.
    samples : (int, int)
    passed : bool
        Every error within the bound (for a non-developable surface: the ruling lengths only).
    """

    developable: bool
    max_abs_K: float
    max_K_at: tuple[float, float]
    K_size2: float
    edges: tuple[EdgeLength, ...]
    perimeter_surface: float
    perimeter_pattern: float
    perimeter_error: float
    ruling_error: float
    area_surface: float
    area_pattern: float
    area_error: float
    metric_error: float
    strain: float
    integration_error: float
    bound: float
    samples: tuple[int, int]
    passed: bool

    @property
    def max_length_error(self) -> float:
        """Largest relative error of any boundary edge, the perimeter and the rulings."""
        return max([self.perimeter_error, self.ruling_error] + [e.rel_error for e in self.edges])


# ---------------------------------------------------------------------------
# parameter of the development across a seam
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Param:
    """The w range and the developed parameter tau: tau runs from the seam once round a closed surface."""

    w0: float
    w1: float
    seam: float
    closed: bool

    @property
    def period(self) -> float:
        return self.w1 - self.w0

    @property
    def tau_range(self) -> tuple[float, float]:
        return (self.seam, self.seam + self.period) if self.closed else (self.w0, self.w1)

    def to_w(self, tau: Any) -> FloatArray:
        t: FloatArray = np.asarray(tau, dtype=float)
        out: FloatArray = np.where(t > self.w1, t - self.period, t) if self.closed else t
        return out

    def to_tau(self, w: Any) -> FloatArray:
        x: FloatArray = np.asarray(w, dtype=float)
        out: FloatArray = np.where(x < self.seam, x + self.period, x) if self.closed else x
        return out

    def tau_breaks(self, w_breaks: Any) -> FloatArray:
        """Sorted tau breakpoints, ends included: the surface's w breaks and the wrap at w1."""
        inner = list(self.to_tau(np.asarray(w_breaks, dtype=float)))
        if self.closed and self.seam > self.w0:
            inner.append(self.w1)
        lo, hi = self.tau_range
        eps = 1e-13 * max(1.0, abs(lo), abs(hi))
        inner = [float(t) for t in inner if lo + eps < t < hi - eps]
        return np.array(sorted({lo, hi, *inner}))


# ---------------------------------------------------------------------------
# surface views: the rulings along u, one face across the rulings
# ---------------------------------------------------------------------------
class _Transposed(Surface):
    """``base`` with its parameters swapped, so that its rulings (the v-lines) are u-lines."""

    def __init__(self, base: Surface):
        self.base = base
        self.param_names = (base.param_names[1], base.param_names[0])

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        du, dv = self.base.domain
        return (dv, du)

    def _evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        return self.base._evaluate(v, u)

    def _derivatives(self, u: FloatArray, v: FloatArray) -> Derivatives:
        d = self.base._derivatives(v, u)
        return Derivatives(d.Qv, d.Qu, d.Qvv, d.Quv, d.Quu)

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        bu, bv = self.base.breakpoints()
        return bv, bu


class _Restricted(Surface):
    """``base`` over a sub-range of one parameter (``axis`` 0: u, 1: w): one face between creases."""

    def __init__(self, base: Surface, sub_range: tuple[float, float], axis: int = 0):
        self.base = base
        self.sub_range = (float(sub_range[0]), float(sub_range[1]))
        self.axis = axis
        self.param_names = base.param_names

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        du, dv = self.base.domain
        return (self.sub_range, dv) if self.axis == 0 else (du, self.sub_range)

    def _evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        return self.base._evaluate(u, v)

    def _derivatives(self, u: FloatArray, v: FloatArray) -> Derivatives:
        return self.base._derivatives(u, v)

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        both = list(self.base.breakpoints())
        lo, hi = self.sub_range
        inner = np.asarray(both[self.axis], dtype=float)
        both[self.axis] = inner[(inner > lo) & (inner < hi)]
        return both[0], both[1]

    def __repr__(self) -> str:
        return f"face of {self.base!r} over {self.param_names[self.axis]} in {self.sub_range}"


# ---------------------------------------------------------------------------
# the surface side: curvature scan, normals, neutral surface
# ---------------------------------------------------------------------------
class _Scan(NamedTuple):
    max_abs_K: float
    at: tuple[float, float]
    K_size2: float
    size: float
    bend_sign: float   # sign of the mean curvature H over the surface (0: planar)


def _grid(surface: Surface, samples: tuple[int, int]) -> tuple[FloatArray, FloatArray]:
    (u0, u1), (w0, w1) = surface.domain
    return np.linspace(u0, u1, samples[0]), np.linspace(w0, w1, samples[1])


def _scan(surface: Surface, samples: tuple[int, int]) -> _Scan:
    """max |K| (Eq. 6-48) over a grid, where it occurs, the size and the side the surface bends to."""
    us, ws = _grid(surface, samples)
    pts = surface.grid(us, ws).reshape(-1, 3)
    size = float(np.linalg.norm(np.ptp(pts, axis=0)))
    c = grid_curvature(surface, us, ws)
    K = np.where(np.isnan(c.K), 0.0, c.K)
    i, j = np.unravel_index(int(np.argmax(np.abs(K))), K.shape)
    H = c.H[~np.isnan(c.H)]
    mean_h = float(H.mean()) if H.size else 0.0
    bend = 0.0 if (H.size == 0 or np.max(np.abs(H)) * size <= 1e-9) else math.copysign(1.0, mean_h)
    kmax = float(abs(K[i, j]))
    return _Scan(kmax, (float(us[i]), float(ws[j])), kmax * size * size, size, bend)


def _unit(v: FloatArray) -> FloatArray:
    out: FloatArray = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return out


def _normal_derivatives(d: Derivatives, nh: FloatArray) -> tuple[FloatArray, FloatArray]:
    """n_u, n_w of the unit normal by Weingarten's equations (from the first and second forms)."""
    E = np.sum(d.Qu * d.Qu, axis=-1)[..., None]
    F = np.sum(d.Qu * d.Qv, axis=-1)[..., None]
    G = np.sum(d.Qv * d.Qv, axis=-1)[..., None]
    L = np.sum(nh * d.Quu, axis=-1)[..., None]
    M = np.sum(nh * d.Quv, axis=-1)[..., None]
    N = np.sum(nh * d.Qvv, axis=-1)[..., None]
    det = E * G - F * F
    n_u = ((M * F - L * G) * d.Qu + (L * F - M * E) * d.Qv) / det
    n_w = ((N * F - M * G) * d.Qu + (M * F - N * E) * d.Qv) / det
    return n_u, n_w


class _Neutral(NamedTuple):
    point: FloatArray
    Qu: FloatArray
    Qw: FloatArray


def _neutral(surface: Surface, u: Any, w: Any, offset: float) -> _Neutral:
    """Point and first derivatives of the surface moved by ``offset`` along its unit normal.

    Where the normal is undefined (an apex, a collapsed edge) it is taken, with n_w, at the middle
    of the same ruling: on a developable surface both are constant along the rulings (n_u = 0).
    """
    u, w = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(w, dtype=float))
    d = surface.derivatives(u, w)
    p = surface.evaluate(u, w)
    if offset == 0.0:
        return _Neutral(p, d.Qu, d.Qv)
    nh, n_u, n_w = _normal_jets(d)
    bad = ~np.all(np.isfinite(nh), axis=-1)
    if bad.any():
        mid = np.full(int(bad.sum()), float(np.mean(surface.domain[0])))
        nh[bad], _, n_w[bad] = _normal_jets(surface.derivatives(mid, w[bad]))
        n_u[bad] = 0.0
    return _Neutral(p + offset * nh, d.Qu + offset * n_u, d.Qv + offset * n_w)


def _unit_normal(d: Derivatives) -> FloatArray:
    """n / |n|, n = Q_u x Q_w (Eq. 6-13); NaN where |n| <= 1e-10 (|Q_u|^2 + |Q_w|^2) (an apex, a
    collapsed edge: there the cross product is rounding noise and its direction meaningless)."""
    n = np.cross(d.Qu, d.Qv)
    size = np.linalg.norm(n, axis=-1, keepdims=True)
    scale = np.sum(d.Qu * d.Qu, axis=-1, keepdims=True) + np.sum(d.Qv * d.Qv, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(size > 1e-10 * scale, n / size, np.nan)


def _normal_jets(d: Derivatives) -> tuple[FloatArray, FloatArray, FloatArray]:
    nh = _unit_normal(d)
    with np.errstate(invalid="ignore", divide="ignore"):
        n_u, n_w = _normal_derivatives(d, nh)
    return nh, n_u, n_w


def _ruled_along_u(surface: Surface, tol: float, size: float) -> bool:
    us, ws = _grid(surface, (9, 17))
    quu = surface.grid_derivatives(us, ws).Quu
    (u0, u1), _ = surface.domain
    return bool(np.max(np.linalg.norm(quu, axis=-1)) * (u1 - u0) ** 2 <= tol * size)


def _closed_in_w(surface: Surface, size: float) -> bool:
    (u0, u1), (w0, w1) = surface.domain
    us = np.linspace(u0, u1, 9)
    a, b = surface.grid(us, [w0])[:, 0], surface.grid(us, [w1])[:, 0]
    return bool(np.max(np.linalg.norm(a - b, axis=-1)) <= 1e-9 * size)


# ---------------------------------------------------------------------------
# developments: the map (u, tau) -> (x, y), its Jacobian, its inverse, its edges
# ---------------------------------------------------------------------------
class _Development:
    """A development of one face. Subclasses give the map, its Jacobian and its inverse.

    ``u_range`` and ``param`` (tau across the seam) are the face's; ``breaks`` the tau values
    between smooth pieces, ends included. ``bound`` is the relative bound its proof is held to,
    ``error`` the estimated integration error (relative to ``extent``), ``kind`` and ``method``
    say what it is for the report.
    """

    kind = "pattern"
    method = ""
    bound = DEFAULT_FLAT_TOLERANCES.closed_form
    error = 0.0

    def __init__(self, u_range: tuple[float, float], param: _Param, breaks: FloatArray, extent: float,
                 tol: FlatTolerances):
        self.u_range = u_range
        self.param = param
        self.breaks = breaks
        self.extent = extent
        self.tol = tol
        #: the u-line the pattern is laid out from (closed forms: the middle)
        self.u_d = 0.5 * (u_range[0] + u_range[1])

    def points(self, u: Any, tau: Any) -> FloatArray:
        """Pattern points (..., 2) at broadcast (u, tau)."""
        raise NotImplementedError

    def jacobian(self, u: Any, tau: Any) -> tuple[FloatArray, FloatArray]:
        """(P_u, P_tau), each (..., 2)."""
        raise NotImplementedError

    def inverse(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(u, tau) of pattern points ``xy`` (n, 2); NaN outside the pattern."""
        raise NotImplementedError

    def edge(self, u: float, ta: float, tb: float, name: str) -> list[Segment]:
        """The developed edge u = const from tau = ta to tb: a LINE, an ARC or a curve (or nothing: an apex)."""
        t = np.linspace(ta, tb, _RECOGNITION_SAMPLES)
        p = self.points(np.full_like(t, u), t)
        tiny = self.tol.straight * self.extent
        if np.max(np.linalg.norm(p - p[0], axis=-1)) <= tiny:
            return []
        if np.max(_distance_to_chords(p, p[:1], p[-1:])) <= tiny:
            return [LineSegment(_pt(p[0]), _pt(p[-1]), name)]
        arc = _fit_arc(p, tiny)
        if arc is not None:
            return [ArcSegment(arc[0], arc[1], arc[2], arc[3], name)]
        return [self.curve(u, ta, tb, name)]

    def curve(self, u: float, ta: float, tb: float, name: str) -> CurveSegment:
        """The edge as a :class:`CurveSegment`, its length and area share integrated exactly."""
        t, wt = _gauss_panels(ta, tb, 16)
        uu = np.full_like(t, u)
        p = self.points(uu, t)
        _, pt = self.jacobian(uu, t)
        length = float(np.sum(wt * np.linalg.norm(pt, axis=-1)))
        green = 0.5 * float(np.sum(wt * _cross2(p, pt)))
        return CurveSegment(float(ta), float(tb), abs(length), green, functools.partial(self._edge_points, u), name)

    def _edge_points(self, u: float, t: FloatArray) -> FloatArray:
        t = np.asarray(t, dtype=float)
        return self.points(np.full_like(t, u), t)

    def ruling(self, tau: float, ua: float, ub: float, name: str) -> list[LineSegment]:
        p = self.points(np.array([ua, ub]), np.array([tau, tau]))
        if np.linalg.norm(p[1] - p[0]) <= self.tol.straight * self.extent:
            return []
        return [LineSegment(_pt(p[0]), _pt(p[1]), name)]


class _LineRevolution(_Development):
    """Closed form for a line revolved about a coplanar axis (Eq. 6-1, 6-9): cylinder, cone, disc.

    With s = |P2 - P1| the slant and rho(t) = rho1 + (rho2 - rho1) t the radius, the cylinder
    (rho2 = rho1) develops into the rectangle x = s t, y = rho (tau - seam), 2 pi rho by s for a
    full turn; any other line into the annular sector x + i y = R(t) exp(i psi) with slant radius
    R = s rho / |rho'| (distance to the apex) and psi = rho' (tau - seam) / s (sector angle
    2 pi |rho2 - rho1| / s, i.e. 2 pi r / R).
    """

    method = "closed form: revolved line (Eq. 6-1, 6-9)"

    def __init__(self, p1: FloatArray, p2: FloatArray, axis_point: FloatArray, axis: FloatArray,
                 param: _Param, extent: float, tol: FlatTolerances):
        super().__init__((0.0, 1.0), param, param.tau_breaks([]), extent, tol)
        h1, h2 = (p1 - axis_point) @ axis, (p2 - axis_point) @ axis
        self.rho1 = float(np.linalg.norm(p1 - axis_point - h1 * axis))
        self.drho = float(np.linalg.norm(p2 - axis_point - h2 * axis)) - self.rho1
        self.s = float(np.linalg.norm(p2 - p1))
        self.cylinder = abs(self.drho) <= 1e-14 * self.s
        self.kind = "rectangle" if self.cylinder else "annular sector"
        self.bound = tol.closed_form

    def _R(self, t: Any) -> FloatArray:
        return self.s * (self.rho1 + self.drho * np.asarray(t, dtype=float)) / abs(self.drho)

    def _psi(self, tau: Any) -> FloatArray:
        return (np.asarray(tau, dtype=float) - self.param.tau_range[0]) * self.drho / self.s

    def points(self, u: Any, tau: Any) -> FloatArray:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        if self.cylinder:
            return np.stack([self.s * u, self.rho1 * (tau - self.param.tau_range[0])], axis=-1)
        return _as_xy(self._R(u) * np.exp(1j * self._psi(tau)))

    def jacobian(self, u: Any, tau: Any) -> tuple[FloatArray, FloatArray]:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        if self.cylinder:
            one = np.ones_like(u)
            return (np.stack([self.s * one, 0 * one], -1), np.stack([0 * one, self.rho1 * one], -1))
        e = np.exp(1j * self._psi(tau))
        return (_as_xy(math.copysign(self.s, self.drho) * e), _as_xy(1j * self._R(u) * self.drho / self.s * e))

    def inverse(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        xy = np.asarray(xy, dtype=float)
        ts = self.param.tau_range[0]
        if self.cylinder:
            return xy[..., 0] / self.s, ts + xy[..., 1] / self.rho1
        z = xy[..., 0] + 1j * xy[..., 1]
        mid = self._psi(np.mean(self.param.tau_range))
        psi = mid + np.angle(z * np.exp(-1j * mid))
        t_apex = -self.rho1 / self.drho
        return t_apex + np.abs(z) * math.copysign(1.0, self.drho) / self.s, ts + psi * self.s / self.drho

    def edge(self, u: float, ta: float, tb: float, name: str) -> list[Segment]:
        if self.cylinder:
            x = self.s * u
            return [LineSegment((x, self.rho1 * (ta - self.param.tau_range[0])),
                                (x, self.rho1 * (tb - self.param.tau_range[0])), name)]
        R = float(self._R(u))
        if R <= self.tol.straight * self.extent:
            return []
        return [ArcSegment((0.0, 0.0), R, float(self._psi(ta)), float(self._psi(tb)), name)]


class _AngleTable:
    """phi(tau) = integral of rate(tau) from tau0: composite 16-point Gauss-Legendre, tabulated at
    panel edges and completed by one partial panel for any tau (rate smooth on each piece)."""

    def __init__(self, rate: Callable[[FloatArray], FloatArray], breaks: FloatArray, panels: int):
        self.rate = rate
        self.edges = np.concatenate([np.linspace(a, b, panels + 1)[:-1] for a, b in zip(breaks[:-1], breaks[1:])]
                                    + [breaks[-1:]])
        x, w = _GL16
        half = 0.5 * np.diff(self.edges)
        nodes = self.edges[:-1, None] + half[:, None] * (1.0 + x)
        inc = half * (rate(nodes.ravel()).reshape(nodes.shape) @ w)
        self.values = np.concatenate([[0.0], np.cumsum(inc)])

    def __call__(self, tau: Any) -> FloatArray:
        tau = np.asarray(tau, dtype=float)
        k = np.clip(np.searchsorted(self.edges, tau, side="right") - 1, 0, len(self.edges) - 2)
        p = self.edges[k]
        x, w = _GL16
        half = 0.5 * (tau - p)
        nodes = p[..., None] + half[..., None] * (1.0 + x)
        out: FloatArray = self.values[k] + half * (self.rate(nodes.reshape(-1)).reshape(nodes.shape) @ w)
        return out

    def solve(self, target: FloatArray) -> FloatArray:
        """tau with phi(tau) = target (rate > 0): Newton from the tabulated values."""
        target = np.asarray(target, dtype=float)
        tau = np.interp(target, self.values, self.edges)
        for _ in range(60):
            step = (self(tau) - target) / self.rate(tau)
            tau = np.clip(tau - step, self.edges[0], self.edges[-1])
            if np.all(np.abs(step) <= 1e-15 * (1.0 + np.abs(tau))):
                break
        out: FloatArray = tau
        return out


class _EllipticConeDev(_Development):
    """Closed form for the elliptic cone Q(u, w) = u v(w), v = [a cos w, b sin w, c] (Eq. 6-32, Ex. 6-11).

    The distance to the apex |Q| = u l(w), l = |v|, is kept; the pattern angle phi(w) is the arc
    length of the rulings' spherical image v / l, phi' = |v x v'| / l^2
    = sqrt(b^2 c^2 cos^2 w + a^2 c^2 sin^2 w + a^2 b^2) / (a^2 cos^2 w + b^2 sin^2 w + c^2),
    integrated by Gauss-Legendre quadrature (error estimated by halving the panels).
    """

    kind = "elliptic cone sector"
    method = "closed form: elliptic cone, apex distance and spherical-image angle (Eq. 6-32, Ex. 6-11)"

    def __init__(self, cone: EllipticCone, param: _Param, extent: float, tol: FlatTolerances):
        super().__init__(cone.u_range, param, param.tau_breaks([]), extent, tol)
        self.a, self.b, self.c = cone.a, cone.b, cone.c
        self.table = _AngleTable(self._rate, self.breaks, 32)
        coarse = _AngleTable(self._rate, self.breaks, 16)
        self.error = float(abs(self.table.values[-1] - coarse.values[-1]))
        self.bound = tol.closed_form

    def _v(self, w: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        return self.a * np.cos(w), self.b * np.sin(w), self.c

    def _l(self, w: FloatArray) -> FloatArray:
        x, y, z = self._v(w)
        return np.sqrt(x * x + y * y + z * z)

    def _rate(self, tau: FloatArray) -> FloatArray:
        w = self.param.to_w(tau)
        a, b, c = self.a, self.b, self.c
        cw, sw = np.cos(w), np.sin(w)
        return np.sqrt((b * c * cw) ** 2 + (a * c * sw) ** 2 + (a * b) ** 2) / ((a * cw) ** 2 + (b * sw) ** 2 + c * c)

    def points(self, u: Any, tau: Any) -> FloatArray:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        return _as_xy(u * self._l(self.param.to_w(tau)) * np.exp(1j * self.table(tau)))

    def jacobian(self, u: Any, tau: Any) -> tuple[FloatArray, FloatArray]:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        w = self.param.to_w(tau)
        l = self._l(w)
        dl = (self.b ** 2 - self.a ** 2) * np.sin(w) * np.cos(w) / l
        e = np.exp(1j * self.table(tau))
        return _as_xy(l * e), _as_xy(u * (dl + 1j * l * self._rate(tau)) * e)

    def inverse(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        xy = np.asarray(xy, dtype=float)
        z = xy[..., 0] + 1j * xy[..., 1]
        mid = 0.5 * self.table.values[-1]
        tau = self.table.solve(mid + np.angle(z * np.exp(-1j * mid)))
        return np.abs(z) / self._l(self.param.to_w(tau)), tau


class _Jets(NamedTuple):
    """Along the directrix u = u_d at tau: |r|, d|r|/dtau, the ruling's turning rate Phi' in the
    tangent plane, and the directrix tangent D' split along the ruling (a) and across it (b)."""

    rlen: FloatArray
    drlen: FloatArray
    dphi: FloatArray
    a: FloatArray
    b: FloatArray


class _RuledDev(_Development):
    """Isometric development of a ruled surface Q(u, w) = D(w) + (u - u_d) r(w) with K = 0 (Eq. 6-43).

    On a developable surface the tangent plane is constant along each ruling, so the frame
    (r^, m = n^ x r^) turns in it with the intrinsic rate Phi' = r^' . m and the plane image is
    fixed by the same rate: R(tau) = |r| exp(i Phi), Z' = (D' . r^ + i D' . m) exp(i Phi), and
    P(u, tau) = Z(tau) + (u - u_d) R(tau). Only first derivatives and Q_uw enter. On the neutral
    surface D' becomes D' + d n_w (Weingarten), the rulings are unchanged (n_u = 0 when K = 0).

    Phi and Z are integrated by nested 10-point Gauss-Legendre rules on panels aligned with the
    breakpoints, panels doubled until two successive tables agree to ``tol.integration`` times
    the size; the last difference is the reported error estimate.
    """

    kind = "ruled"

    def __init__(self, view: Surface, param: _Param, breaks: FloatArray, offset: float, extent: float,
                 tol: FlatTolerances):
        super().__init__(view.domain[0], param, breaks, extent, tol)
        self.view = view
        self.offset = offset
        self.u_d = self._choose_directrix()
        self.method = (f"isometric development along the directrix {view.param_names[0]} = {self.u_d:.6g} "
                       "(Eq. 6-43, K = 0 by Eq. 6-48)")
        self.bound = tol.integrated
        self._tabulate()

    def _choose_directrix(self) -> float:
        """A u-line crossing every ruling at a clear angle (the rulings' midpoints unless degenerate)."""
        u0, u1 = self.u_range
        t = np.linspace(*self.param.tau_range, 257)
        for f in (0.5, 0.25, 0.75, 0.1, 0.9):
            u = u0 + f * (u1 - u0)
            d = self.view.derivatives(np.full_like(t, u), self.param.to_w(t))
            sin = np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1)
            if np.min(sin / (np.linalg.norm(d.Qu, axis=-1) * np.linalg.norm(d.Qv, axis=-1) + 1e-300)) > 1e-3:
                return u
        raise ValueError("surface: no u-line crosses every ruling (Q_w parallel to Q_u or zero along each); "
                         "cannot choose a directrix")

    def jets(self, tau: FloatArray) -> _Jets:
        tau = np.asarray(tau, dtype=float)
        w = self.param.to_w(tau)
        d = self.view.derivatives(np.full_like(w, self.u_d), w)
        r, dw = d.Qu, d.Qv
        nh = _unit(np.cross(r, dw))
        if self.offset:
            dw = dw + self.offset * _normal_derivatives(d, nh)[1]
        rlen = np.linalg.norm(r, axis=-1)
        rh = r / rlen[..., None]
        m = np.cross(nh, rh)
        return _Jets(rlen, np.sum(d.Quv * rh, -1), np.sum(d.Quv * m, -1) / rlen,
                     np.sum(dw * rh, -1), np.sum(dw * m, -1))

    def _local(self, p: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Phi(q) - Phi(p) and Z(q) - Z(p) with Phi(p) = 0, for arrays of intervals [p, q], and Phi at
        the interval's Gauss nodes (k, 10)."""
        x, wt = _GL10
        half = 0.5 * (q - p)
        t = p[:, None] + half[:, None] * (1.0 + x)
        hs = 0.5 * (t - p[:, None])
        s = p[:, None, None] + hs[..., None] * (1.0 + x)
        k, m = t.shape
        j = self.jets(np.concatenate([t.ravel(), s.ravel()]))
        dphi_t, dphi_s = j.dphi[:k * m].reshape(k, m), j.dphi[k * m:].reshape(k, m, m)
        phi_t = hs * (dphi_s @ wt)
        rate = (j.a[:k * m] + 1j * j.b[:k * m]).reshape(k, m) * np.exp(1j * phi_t)
        return half * (dphi_t @ wt), half * (rate @ wt), phi_t

    def _table(self, panels: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Panel edges, Phi and Z there, and per panel the Legendre coefficients of Phi - Phi(edge)."""
        br = self.breaks
        edges = np.concatenate([np.linspace(a, b, panels + 1)[:-1] for a, b in zip(br[:-1], br[1:])] + [br[-1:]])
        dphi, dz, phi_nodes = self._local(edges[:-1], edges[1:])
        phi = np.concatenate([[0.0], np.cumsum(dphi)])
        z = np.concatenate([[0.0], np.cumsum(np.exp(1j * phi[:-1]) * dz)])
        return edges, phi, z, phi_nodes @ _LEGENDRE_FROM_NODES.T

    def _tabulate(self) -> None:
        """Double the panels until two tables agree and Phi's interpolant matches the nested rule at
        the panels' midpoints, both to ``tol.integration`` times the size (or 1024 panels a piece)."""
        panels, prev = 4, self._table(4)
        while True:
            cur = self._table(2 * panels)
            scale = max(self.extent, float(np.max(np.abs(cur[2]))))
            err = max(float(np.max(np.abs(cur[2][::2] - prev[2]))),
                      float(np.max(np.abs(cur[1][::2] - prev[1]))) * scale, self._interpolation_error(cur) * scale)
            panels *= 2
            prev = cur
            if err <= self.tol.integration * scale or panels >= 1024:
                break
        self.edges, self.phi, self.z, self.phi_coef = prev
        self.error = err / scale

    def _interpolation_error(self, table: tuple[FloatArray, FloatArray, FloatArray, FloatArray]) -> float:
        edges, _, _, coef = table
        mid = 0.5 * (edges[:-1] + edges[1:])
        exact = self._local(edges[:-1], mid)[0]
        # the interpolant at the middle of its panel: Legendre P_n(0)
        p0 = np.polynomial.legendre.legvander(np.zeros(1), 9)[0]
        return float(np.max(np.abs(coef @ p0 - exact)))

    def state(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Phi and Z (complex) at tau (any shape).

        From the panel's edge: Phi by its degree-9 interpolant through the panel's Gauss nodes
        (as accurate as the table), Z by 10-point Gauss-Legendre from the edge to tau.
        """
        tau = np.asarray(tau, dtype=float)
        # grids repeat each tau many times: integrate once per distinct value
        flat, back = np.unique(tau.ravel(), return_inverse=True)
        k = np.clip(np.searchsorted(self.edges, flat, side="right") - 1, 0, len(self.edges) - 2)
        p, width = self.edges[k], self.edges[k + 1] - self.edges[k]
        x, wt = _GL10
        frac = (flat - p) / width
        t = p[:, None] + 0.5 * (flat - p)[:, None] * (1.0 + x)
        coef = self.phi_coef[k]
        phi_t = np.einsum("nij,nj->ni", np.polynomial.legendre.legvander(frac[:, None] * (1.0 + x) - 1.0, 9), coef)
        phi_tau = np.einsum("ni,ni->n", np.polynomial.legendre.legvander(2.0 * frac - 1.0, 9), coef)
        j = self.jets(t.ravel())
        rate = (j.a + 1j * j.b).reshape(t.shape) * np.exp(1j * phi_t)
        dz = 0.5 * (flat - p) * (rate @ wt)
        phi = self.phi[k] + phi_tau
        z = self.z[k] + np.exp(1j * self.phi[k]) * dz
        return phi[back].reshape(tau.shape), z[back].reshape(tau.shape)

    def points(self, u: Any, tau: Any) -> FloatArray:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        phi, z = self.state(tau)
        rlen = self.jets(tau.ravel()).rlen.reshape(tau.shape)
        return _as_xy(z + (u - self.u_d) * rlen * np.exp(1j * phi))

    def jacobian(self, u: Any, tau: Any) -> tuple[FloatArray, FloatArray]:
        u, tau = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(tau, dtype=float))
        phi, _ = self.state(tau)
        j = _Jets(*(x.reshape(tau.shape) for x in self.jets(tau.ravel())))
        e = np.exp(1j * phi)
        p_tau = (j.a + 1j * j.b) * e + (u - self.u_d) * (j.drlen + 1j * j.rlen * j.dphi) * e
        return _as_xy(j.rlen * e), _as_xy(p_tau)

    def inverse(self, xy: FloatArray) -> tuple[FloatArray, FloatArray]:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        z = xy[:, 0] + 1j * xy[:, 1]
        grid = np.unique(np.concatenate([self.edges, 0.5 * (self.edges[:-1] + self.edges[1:])]))
        phi_g, z_g = self.state(grid)
        r_g = self.jets(grid).rlen
        rel = (z[:, None] - z_g[None, :]) * np.exp(-1j * phi_g)[None, :]
        g, u_g = rel.imag, self.u_d + rel.real / r_g[None, :]
        return self._refine_inverse(z, grid, g, u_g)

    def _across(self, z: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        phi, zz = self.state(tau)
        rel = (z - zz) * np.exp(-1j * phi)
        return rel.imag, self.u_d + rel.real / self.jets(tau).rlen

    def _refine_inverse(self, z: Any, grid: FloatArray, g: FloatArray,
                        u_g: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Bracket the ruling through each point on the grid, then Illinois false position."""
        u0, u1 = self.u_range
        slack = 1e-9 * (u1 - u0)
        change = (np.sign(g[:, :-1]) != np.sign(g[:, 1:])) | (g[:, :-1] == 0)
        lo, hi = np.minimum(u_g[:, :-1], u_g[:, 1:]), np.maximum(u_g[:, :-1], u_g[:, 1:])
        inside = (lo <= u1 + slack) & (hi >= u0 - slack)
        ok = change & inside
        found = ok.any(axis=1)
        k = np.argmax(ok, axis=1)
        rows = np.arange(len(z))
        a, b, fa, fb = grid[k], grid[k + 1], g[rows, k], g[rows, k + 1]
        for _ in range(100):
            den = np.where(fb != fa, fb - fa, 1.0)
            c = np.clip(b - fb * (b - a) / den, np.minimum(a, b), np.maximum(a, b))
            fc, _ = self._across(z, c)
            opposite = np.sign(fc) != np.sign(fb)
            a, fa = np.where(opposite, b, a), np.where(opposite, fb, 0.5 * fa)
            b, fb = c, fc
            if np.all((np.abs(b - a) <= 1e-15 * (1.0 + np.abs(b))) | (fb == 0)):
                break
        tau = np.where(np.abs(fa) < np.abs(fb), a, b)
        _, u = self._across(z, tau)
        bad = ~found | (u < u0 - slack) | (u > u1 + slack)
        return np.where(bad, np.nan, u), np.where(bad, np.nan, tau)


# ---------------------------------------------------------------------------
# closed forms: a registry on the surface type (and on the profile type of a revolution)
# ---------------------------------------------------------------------------
@functools.singledispatch
def _closed_form(surface: Surface, offset: float, param: _Param, extent: float,
                 tol: FlatTolerances) -> _Development | None:
    """The closed-form development of ``surface`` (with its neutral surface at ``offset``), or None."""
    return None


@_closed_form.register
def _(surface: Revolution, offset: float, param: _Param, extent: float,
      tol: FlatTolerances) -> _Development | None:
    return _revolved_line(surface.profile, surface, offset, param, extent, tol)


@_closed_form.register
def _(surface: EllipticCone, offset: float, param: _Param, extent: float,
      tol: FlatTolerances) -> _Development | None:
    # the offset of an elliptic cone is not a cone: its rulings no longer meet in one point
    return _EllipticConeDev(surface, param, extent, tol) if offset == 0.0 else None


@_closed_form.register
def _(surface: TransformedSurface, offset: float, param: _Param, extent: float,
      tol: FlatTolerances) -> _Development | None:
    # a rigid motion keeps lengths and the parameters: the base's pattern is this one's
    return _closed_form(surface.base, offset, param, extent, tol) if is_rigid(surface.matrix) else None


@functools.singledispatch
def _revolved_line(profile: Any, surface: Revolution, offset: float, param: _Param, extent: float,
                   tol: FlatTolerances) -> _Development | None:
    return None


@_revolved_line.register
def _(profile: Line, surface: Revolution, offset: float, param: _Param, extent: float,
      tol: FlatTolerances) -> _Development | None:
    a0, c = surface.axis_point, surface.axis_direction
    p1, p2 = profile.p1, profile.p2
    if offset:
        # the normal of a revolved line lies in the meridian plane and is constant along it, so the
        # neutral surface is the revolution of the line moved by the offset along that normal
        nh = surface.normal(0.5, 0.0)
        q1, q2 = p1 + offset * nh, p2 + offset * nh
        for p, q in ((p1, q1), (p2, q2)):
            rp, rq = _radial(p, a0, c), _radial(q, a0, c)
            if rp @ rq < 0.0:
                raise ValueError(f"thickness: the neutral surface at {abs(offset):g} from the given one "
                                 "crosses the axis of revolution (the sheet is thicker than the part allows)")
        p1, p2 = q1, q2
    r1, r2 = _radial(p1, a0, c), _radial(p2, a0, c)
    n1, n2 = np.linalg.norm(r1), np.linalg.norm(r2)
    if n1 > 1e-12 * extent and n2 > 1e-12 * extent and r1 @ r2 < (1.0 - 1e-12) * n1 * n2:
        return None   # skew to the axis (a hyperboloid) or crossing it (two nappes)
    return _LineRevolution(p1, p2, a0, c, param, extent, tol)


def _radial(p: FloatArray, a0: FloatArray, c: FloatArray) -> FloatArray:
    w = p - a0
    return w - (w @ c) * c


# ---------------------------------------------------------------------------
# assembling the pattern: outline, bend lines, pieces
# ---------------------------------------------------------------------------
class _EdgeNames(NamedTuple):
    u_start: str
    u_end: str
    w_start: str
    w_end: str


def _edge_names(view: Surface, dev: _Development) -> _EdgeNames:
    nu, nw = view.param_names
    (u0, u1), (ts, te) = dev.u_range, dev.param.tau_range
    w_s, w_e = float(dev.param.to_w(ts)), float(dev.param.to_w(te))
    tail = (" (seam, start)", " (seam, end)") if dev.param.closed else ("", "")
    return _EdgeNames(f"{nu}={u0:.6g}", f"{nu}={u1:.6g}", f"{nw}={w_s:.6g}{tail[0]}", f"{nw}={w_e:.6g}{tail[1]}")


def _closes_up(dev: _Development) -> bool:
    """True when the pattern of a closed surface meets itself at the seam (a flat disc or annulus
    turned through 2 pi): then nothing is cut there and the outline is one loop per edge."""
    if not dev.param.closed:
        return False
    u = np.linspace(*dev.u_range, 5)
    ts, te = dev.param.tau_range
    gap = dev.points(u, np.full_like(u, te)) - dev.points(u, np.full_like(u, ts))
    return bool(np.max(np.linalg.norm(gap, axis=-1)) <= dev.tol.straight * dev.extent)


def _outline(dev: _Development, names: _EdgeNames, closed_up: bool) -> tuple[Segment, ...]:
    """The outline, counter-clockwise: ruling at the start, edge u1, ruling at the end, edge u0 (the
    rulings left out when the pattern closes up: then edge u1 and edge u0 are loops of their own)."""
    (u0, u1), br = dev.u_range, dev.breaks
    segs: list[Segment] = [] if closed_up else list(dev.ruling(br[0], u0, u1, names.w_start))
    for a, b in zip(br[:-1], br[1:]):
        segs += dev.edge(u1, a, b, names.u_end)
    segs += [] if closed_up else dev.ruling(br[-1], u1, u0, names.w_end)
    for a, b in reversed(list(zip(br[:-1], br[1:]))):
        segs += dev.edge(u0, b, a, names.u_start)
    return tuple(segs)


def _piece_kind(view: Surface, u_d: float, w: FloatArray, size: float) -> str:
    """planar / cylindrical / conical (the rulings meet in one point) / tangent developable."""
    (u0, u1), _ = view.domain
    us = np.linspace(u0, u1, 5)
    d = view.derivatives(np.full_like(w, u_d), w)
    nh = _unit(np.cross(d.Qu, d.Qv))
    n_all = _unit_normal(view.derivatives(us[:, None], w[None, :]))
    if np.nanmax(np.linalg.norm(n_all - nh[None, :1], axis=-1)) <= 1e-9:
        return "planar"
    rh = _unit(d.Qu)
    if np.max(np.linalg.norm(rh - rh[:1], axis=-1)) <= 1e-9:
        return "cylindrical"
    m = np.cross(nh, rh)
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = -np.sum(d.Qv * m, -1) / np.sum(d.Quv * m, -1)
    apex = view.evaluate(np.full_like(w, u_d), w) + lam[:, None] * d.Qu
    if np.all(np.isfinite(apex)) and np.max(np.ptp(apex, axis=0)) <= 1e-9 * size:
        return "conical"
    return "tangent developable"


def _pieces(view: Surface, dev: _Development, size: float) -> tuple[Piece, ...]:
    out = []
    for a, b in zip(dev.breaks[:-1], dev.breaks[1:]):
        shift = dev.param.period if (dev.param.closed and 0.5 * (a + b) > dev.param.w1) else 0.0
        w = np.linspace(a, b, 11)[1:-1] - shift
        out.append(Piece((float(a - shift), float(b - shift)), _piece_kind(view, dev.u_d, w, size)))
    return tuple(out)


def _bend_lines(dev: _Development, pieces: tuple[Piece, ...], count: int) -> tuple[LineSegment, ...]:
    """Rulings to mark as roll or bend lines: ``count`` over the whole pattern, spread over the
    curved pieces (their ends included: where a flat piece starts to bend), none on planar pieces."""
    ts, te = dev.param.tau_range
    taus: set[float] = set()
    for (a, b), piece in zip(zip(dev.breaks[:-1], dev.breaks[1:]), pieces):
        if piece.kind == "planar":
            continue
        k = max(1, round(count * (b - a) / (te - ts)))
        taus.update(float(t) for t in np.linspace(a, b, k + 1))
    eps = 1e-12 * max(1.0, abs(ts), abs(te))
    inner = sorted(t for t in taus if ts + eps < t < te - eps)
    u0, u1 = dev.u_range
    out = []
    for t in inner:
        out += dev.ruling(t, u0, u1, "bend")
    return tuple(out)


# ---------------------------------------------------------------------------
# the proof: lengths, area and the first fundamental form, surface against pattern
# ---------------------------------------------------------------------------
def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def _edge_lengths(view: Surface, dev: _Development, offset: float, names: _EdgeNames,
                  outline: tuple[Segment, ...], size: float, closed_up: bool) -> tuple[EdgeLength, ...]:
    """Every boundary edge's length on the neutral surface (quadrature) and in the pattern."""
    (u0, u1), br = dev.u_range, dev.breaks
    surface_len = {}
    for name, u in ((names.u_start, u0), (names.u_end, u1)):
        total = 0.0
        for a, b in zip(br[:-1], br[1:]):
            t, wt = _gauss_panels(a, b, 16)
            qw = _neutral(view, np.full_like(t, u), dev.param.to_w(t), offset).Qw
            total += float(np.sum(wt * np.linalg.norm(qw, axis=-1)))
        surface_len[name] = total
    for name, tau in () if closed_up else ((names.w_start, br[0]), (names.w_end, br[-1])):
        surface_len[name] = float(_ruling_lengths(view, dev, offset, np.array([tau]))[0])
    out = []
    for name, length in surface_len.items():
        pattern = sum(s.length for s in outline if s.edge == name)
        if length <= 1e-12 * size and pattern <= 1e-12 * size:
            continue   # an apex, or a pole edge
        out.append(EdgeLength(name, length, pattern, _rel(length, pattern)))
    return tuple(out)


def _ruling_lengths(view: Surface, dev: _Development, offset: float, taus: FloatArray) -> FloatArray:
    u, wt = _gauss_panels(*dev.u_range, 2)
    uu, tt = np.meshgrid(u, taus, indexing="ij")
    qu = _neutral(view, uu, dev.param.to_w(tt), offset).Qu
    out: FloatArray = wt @ np.linalg.norm(qu, axis=-1)
    return out


def _surface_area(view: Surface, dev: _Development, offset: float) -> float:
    """Area of the (neutral) surface: Gauss-Legendre on each smooth piece, 16 nodes along the rulings
    (|Q_u x Q_w| is nearly linear there) and panels of 16 across them, doubled until two estimates
    agree to 1e-15 (or 64 panels per piece)."""
    u, wu = _gauss_panels(*dev.u_range, 1)
    total = 0.0
    for a, b in zip(dev.breaks[:-1], dev.breaks[1:]):
        panels, prev = 4, _piece_area(view, dev, offset, u, wu, a, b, 4)
        while panels < 64:
            panels *= 2
            cur = _piece_area(view, dev, offset, u, wu, a, b, panels)
            done = abs(cur - prev) <= 1e-15 * abs(cur)
            prev = cur
            if done:
                break
        total += prev
    return total


def _piece_area(view: Surface, dev: _Development, offset: float, u: FloatArray, wu: FloatArray,
                a: float, b: float, panels: int) -> float:
    t, wt = _gauss_panels(a, b, panels)
    uu, tt = np.meshgrid(u, t, indexing="ij")
    nb = _neutral(view, uu, dev.param.to_w(tt), offset)
    return float(wu @ np.linalg.norm(np.cross(nb.Qu, nb.Qw), axis=-1) @ wt)


def _metric(view: Surface, dev: _Development, offset: float, samples: tuple[int, int]) -> tuple[float, float]:
    """(max |dE, dF, dG| / max(E, G), max principal strain) on a staggered interior grid."""
    (u0, u1), (ts, te) = dev.u_range, dev.param.tau_range
    fu = (np.arange(samples[0]) + 0.5) / samples[0]
    ft = (np.arange(samples[1]) + 0.5) / samples[1]
    uu, tt = np.meshgrid(u0 + fu * (u1 - u0), ts + ft * (te - ts), indexing="ij")
    nb = _neutral(view, uu, dev.param.to_w(tt), offset)
    E, F, G = (np.sum(a * b, -1) for a, b in ((nb.Qu, nb.Qu), (nb.Qu, nb.Qw), (nb.Qw, nb.Qw)))
    pu, pt = dev.jacobian(uu, tt)
    e, f, g = (np.sum(a * b, -1) for a, b in ((pu, pu), (pu, pt), (pt, pt)))
    ok = E * G - F * F > 1e-10 * (E + G) ** 2
    scale = np.maximum(E, G)[ok]
    err = np.max(np.maximum.reduce([np.abs(E - e), np.abs(F - f), np.abs(G - g)])[ok] / scale, initial=0.0)
    # eigenvalues 1 + mu of I^-1 I~ from the small difference D = I~ - I: the quadratic in mu has
    # coefficients of order D, so nothing cancels (the route through I~ itself loses half the digits)
    dE, dF, dG = (e - E)[ok], (f - F)[ok], (g - G)[ok]
    det = (E * G - F * F)[ok]
    tr = E[ok] * dG + G[ok] * dE - 2.0 * F[ok] * dF
    disc = np.sqrt(np.maximum(tr * tr - 4.0 * det * (dE * dG - dF * dF), 0.0))
    mu = np.concatenate([(tr - disc) / (2.0 * det), (tr + disc) / (2.0 * det)])
    strain = float(np.max(np.abs(mu) / (np.sqrt(np.maximum(1.0 + mu, 0.0)) + 1.0), initial=0.0))
    return float(err), strain


def _prove(view: Surface, dev: _Development, offset: float, scan: _Scan, names: _EdgeNames,
           outline: tuple[Segment, ...],
           closed_up: bool, samples: tuple[int, int], tol: FlatTolerances) -> FlatProof:
    edges = _edge_lengths(view, dev, offset, names, outline, scan.size, closed_up)
    taus = np.linspace(*dev.param.tau_range, samples[1])
    surf_r = _ruling_lengths(view, dev, offset, taus)
    ends = dev.points(np.array(dev.u_range)[:, None], taus[None, :])
    pat_r = np.linalg.norm(ends[1] - ends[0], axis=-1)
    ruling_error = float(np.max(np.abs(surf_r - pat_r) / np.maximum(surf_r, 1e-300)))
    area_s = _surface_area(view, dev, offset)
    area_p = float(sum(s.green for s in outline))
    per_s, per_p = sum(e.surface for e in edges), sum(s.length for s in outline)
    metric_error, strain = _metric(view, dev, offset, samples)
    developable = scan.K_size2 <= tol.developable
    errors = [e.rel_error for e in edges] + [ruling_error, _rel(area_s, area_p), _rel(per_s, per_p), metric_error]
    passed = max(errors) <= dev.bound if developable else ruling_error <= dev.bound
    return FlatProof(developable, scan.max_abs_K, scan.at, scan.K_size2, edges, per_s, per_p, _rel(per_s, per_p),
                     ruling_error, area_s, area_p, _rel(area_s, area_p), metric_error, strain, dev.error, dev.bound,
                     samples, bool(passed))


# ---------------------------------------------------------------------------
# the result and the public functions
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class FlatPattern:
    """A developed face: outline, bend lines, the map and its inverse, and the proof.

    Attributes
    ----------
    kind : str
        "rectangle", "annular sector", "elliptic cone sector" or "ruled".
    method : str
        How it was developed (closed form or integration), with the text's equations.
    outline : tuple of LineSegment, ArcSegment, CurveSegment
        The closed cut contour, counter-clockwise, in model units; each segment names its edge.
        One loop, or two when the pattern closes up (see ``closed_up``).
    rulings : tuple of LineSegment
        Roll or bend lines (rulings on the curved pieces).
    pieces : tuple of Piece
        The smooth spans between breakpoints and what each is.
    proof : FlatProof
    thickness, kfactor : float
        Sheet thickness and K-factor; the neutral surface lies k t from the given (inside) surface.
    offset : float
        Signed distance of the developed (neutral) surface along the unit normal Q_u x Q_w / |...|.
    seam : float or None
        The w of the cut ruling of a closed surface (None: open in w, or the pattern closes up).
    closed_up : bool
        The pattern of a closed surface meets itself along the seam ruling (a flat disc or annulus
        through 2 pi): no seam is cut and each of the two edges is a loop of its own (the hole's
        clockwise).
    overlaps : bool
        The outline crosses itself (a strip wound more than once round, a fan of more than 2 pi):
        the development is right but cannot be cut from one sheet; cut it with more seams.
    bbox : (float, float, float, float)
        (xmin, ymin, xmax, ymax) of the outline (curves and arcs sampled to 1e-3 of the perimeter,
        so within that of the true box).
    param_names : (str, str)
    domain : ((float, float), (float, float))
        The surface's parameters and domain, in which :meth:`map` and :meth:`inverse` work.
    transposed : bool
        The rulings are the surface's second-parameter lines (the development swapped them).
    """

    kind: str
    method: str
    outline: tuple[Segment, ...]
    rulings: tuple[LineSegment, ...]
    pieces: tuple[Piece, ...]
    proof: FlatProof
    thickness: float
    kfactor: float
    offset: float
    seam: float | None
    closed_up: bool
    overlaps: bool
    bbox: tuple[float, float, float, float]
    param_names: tuple[str, str]
    domain: tuple[tuple[float, float], tuple[float, float]]
    transposed: bool
    development: _Development = field(repr=False, compare=False)

    @property
    def area(self) -> float:
        """Enclosed area of the outline (Green's theorem on exact lines, arcs and curves)."""
        return float(sum(s.green for s in self.outline))

    @property
    def perimeter(self) -> float:
        return float(sum(s.length for s in self.outline))

    @property
    def loops(self) -> int:
        """Closed loops of the outline: 1, or 2 for an annulus that closes up (outer edge and hole)."""
        tol = 1e-9 * max(self.perimeter, 1e-300)
        breaks = sum(math.dist(a.end, b.start) > tol for a, b in zip(self.outline, self.outline[1:]))
        return 1 + int(breaks)

    def _view_params(self, u: Any, w: Any) -> tuple[FloatArray, FloatArray]:
        (u0, u1), (w0, w1) = self.domain
        u = V.parameter(self.param_names[0], u, u0, u1)
        w = V.parameter(self.param_names[1], w, w0, w1)
        u, w = np.broadcast_arrays(u, w)
        uv, wv = (w, u) if self.transposed else (u, w)
        return uv, self.development.param.to_tau(wv)

    def map(self, u: Any, w: Any) -> FloatArray:
        """Pattern points (x, y), shape ``broadcast(u, w) + (2,)``, of the surface points Q(u, w)."""
        return self.development.points(*self._view_params(u, w))

    def jacobian(self, u: Any, w: Any) -> tuple[FloatArray, FloatArray]:
        """d(x, y)/du and d(x, y)/dw, each ``broadcast(u, w) + (2,)``."""
        uv, tau = self._view_params(u, w)
        pu, pt = self.development.jacobian(uv, tau)
        return (pt, pu) if self.transposed else (pu, pt)

    def inverse(self, xy: Any) -> tuple[FloatArray, FloatArray]:
        """Surface parameters (u, w) of pattern points ``xy`` (n, 2); NaN where a point is off the pattern."""
        xy = V.finite_array("xy", xy, last=2).reshape(-1, 2)
        uv, tau = self.development.inverse(xy)
        wv = np.where(np.isnan(tau), np.nan, self.development.param.to_w(np.nan_to_num(tau)))
        return (wv, uv) if self.transposed else (uv, wv)


@dataclass(frozen=True)
class Developability:
    """Whether a surface can be developed: the curvature scan behind the decision.

    Attributes
    ----------
    developable : bool
        max |K| size^2 <= ``tolerance``.
    max_abs_K : float
        Largest |K| (Eq. 6-48) over the scan (degenerate points, an apex, skipped).
    at : (float, float)
        The surface parameters where it occurs.
    K_size2 : float
        max |K| times the size squared (dimensionless).
    size : float
        Bounding-box diagonal of the samples.
    tolerance : float
    reason : str
        Empty when developable; else the refusal, with max |K| and where.
    """

    developable: bool
    max_abs_K: float
    at: tuple[float, float]
    K_size2: float
    size: float
    tolerance: float
    reason: str


def developability(surface: Surface, samples: Any = (33, 33),
                   tolerances: FlatTolerances = DEFAULT_FLAT_TOLERANCES) -> Developability:
    """Scan K over a ``samples`` grid and decide whether ``surface`` is developable (Sec. 6-8, Eq. 6-48)."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    scan = _scan(surface, _check_samples(samples))
    ok = scan.K_size2 <= tolerances.developable
    reason = "" if ok else str(_refuse(scan, surface, tolerances))
    return Developability(ok, scan.max_abs_K, scan.at, scan.K_size2, scan.size, tolerances.developable, reason)


def _overlaps_and_box(outline: tuple[Segment, ...]) -> tuple[bool, tuple[float, float, float, float]]:
    """Whether two non-adjacent chords of the outline (sampled to 1e-3 of its perimeter) cross, and
    the bounding box of those samples."""
    perimeter = sum(s.length for s in outline)
    tol = 1e-9 * perimeter
    loops: list[list[FloatArray]] = []
    for s in outline:
        pts = s.points(1e-3 * perimeter).points
        if loops and math.dist(tuple(loops[-1][-1][-1]), s.start) <= tol:
            loops[-1].append(pts[1:])
        else:
            loops.append([pts])
    allpts = np.concatenate([np.concatenate(loop) for loop in loops])
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    return any(_crossing(np.concatenate(loop)) for loop in loops), box


def _crossing(p: FloatArray) -> bool:
    """Proper crossings between chords of the closed polygon ``p`` (n, 2) that share no vertex."""
    a, b = p[:-1], p[1:]
    n = len(a)
    if n < 4:
        return False
    d = b - a
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))   # the first and last chords meet where the loop closes
    i, j = i[keep], j[keep]
    o1 = _cross2(d[i], a[j] - a[i])
    o2 = _cross2(d[i], b[j] - a[i])
    o3 = _cross2(d[j], a[i] - a[j])
    o4 = _cross2(d[j], b[i] - a[j])
    eps = 1e-12 * float(np.max(np.abs(p))) ** 2
    return bool(np.any((o1 * o2 < -eps * eps) & (o3 * o4 < -eps * eps)))


def _check_samples(samples: Any) -> tuple[int, int]:
    try:
        nu, nw = samples
    except (TypeError, ValueError):
        raise ValueError(f"samples: expected a pair of integers (nu, nw), got {samples!r}") from None
    return V.integer("samples[0]", nu, minimum=3), V.integer("samples[1]", nw, minimum=3)


def _refuse(scan: _Scan, surface: Surface, tol: FlatTolerances) -> ValueError:
    nu, nw = surface.param_names
    return ValueError(
        f"surface: not developable: max |K| = {scan.max_abs_K:.6g} at ({nu}, {nw}) = "
        f"({scan.at[0]:.6g}, {scan.at[1]:.6g}) (Eq. 6-48), |K| size^2 = {scan.K_size2:.3g} > {tol.developable:g} "
        f"(size {scan.size:.6g}); pass strain_ok=True to develop a near-developable ruled surface "
        "with its strain reported")


def _ruling_view(surface: Surface, size: float, tol: FlatTolerances) -> tuple[Surface, bool]:
    """The surface with its rulings along u (swapped when they are the w-lines)."""
    if _ruled_along_u(surface, tol.ruled, size):
        return surface, False
    swapped = _Transposed(surface)
    if _ruled_along_u(swapped, tol.ruled, size):
        return swapped, True
    nu, nw = surface.param_names
    raise ValueError(f"surface: neither the {nu}- nor the {nw}-lines are straight, so no ruling family to develop "
                     f"along ({type(surface).__name__})")


def _seam_param(view: Surface, seam: Any, size: float) -> _Param:
    (w0, w1) = view.domain[1]
    closed = _closed_in_w(view, size)
    name = view.param_names[1]
    if seam is None:
        return _Param(w0, w1, w0, closed)
    s = V.scalar("seam", seam)
    if not w0 <= s <= w1:
        raise ValueError(f"seam: expected a {name} in [{w0:g}, {w1:g}], got {s:g}")
    if not closed and s not in (w0, w1):
        raise ValueError(f"seam: the surface is open in {name} (its {name} = {w0:g} and {w1:g} rulings differ), "
                         f"so it needs no seam; got {s:g}")
    return _Param(w0, w1, w0 if s == w1 else s, closed)


def _neutral_offset(bend: float, thickness: Any, kfactor: Any) -> tuple[float, float, float]:
    t = V.scalar("thickness", thickness, nonnegative=True)
    k = V.scalar("kfactor", kfactor, nonnegative=True)
    if k > 1.0:
        raise ValueError(f"kfactor: expected a fraction of the thickness in [0, 1], got {k:g}")
    # the given surface is the inside of the bend: the sheet lies on its convex side, away from the
    # centre of curvature, which is on the side of the normal the surface bends towards (H > 0)
    return t, k, -bend * k * t


def develop(surface: Surface, *, samples: Any = (33, 33), kfactor: Any = DEFAULT_KFACTOR, thickness: Any = 0.0,
            strain_ok: bool = False, seam: Any = None, rulings: int = 24,
            tolerances: FlatTolerances = DEFAULT_FLAT_TOLERANCES) -> FlatPattern:
    """Develop a surface with K = 0 into the plane, and prove the development (Sec. 6-8).

    Parameters
    ----------
    surface : Surface
        A developable surface whose rulings are parameter lines: a revolved line (cylinder, cone,
        disc, any axis, full or partial turn), the elliptic cone of Ex. 6-11, or any ruled
        surface with K = 0 (Eq. 6-43): Ruled, Bilinear, extrusions, ruled B-spline patches, and
        composites of planar and conical pieces joined along rulings (one connected pattern).
    samples : (int, int)
        Grid of the curvature scan and of the proof's samples (each >= 3).
    kfactor : float
        Neutral surface position as a fraction of the thickness from the inside, in [0, 1];
        default :data:`DEFAULT_KFACTOR` = 0.44.
    thickness : float
        Sheet thickness (model units); 0 develops the given surface itself. The given surface is
        taken as the inside of the bends; the neutral surface at k t on its convex side is
        developed, so a cone rolled from the pattern has the right mean diameter.
    strain_ok : bool
        Develop a ruled surface that is not developable (max |K| size^2 above the tolerance)
        approximately, with its strain in ``proof.strain``; otherwise it is refused.
    seam : float, optional
        For a surface closed in w: the w of the ruling cut open (default: the start of the domain).
    rulings : int
        About how many bend lines to mark over the pattern (none on planar pieces).
    tolerances : FlatTolerances

    Returns
    -------
    FlatPattern

    Raises
    ------
    ValueError
        Not developable (the message gives max |K| and the (u, w) where it occurs), no straight
        parameter lines, faces meeting along curves (use :func:`develop_faces`), a seam on an
        open surface, or bad arguments.

    Examples
    --------
    >>> from parasurf.analytic.surfaces.quadrics import Cone
    >>> p = develop(Cone(1.0, 2.0, 3.0))
    >>> p.kind, round(p.proof.area_error, 12)
    ('annular sector', 0.0)
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    samples = _check_samples(samples)
    rulings = V.integer("rulings", rulings, minimum=0)
    tol = tolerances
    scan = _scan(surface, samples)
    if scan.K_size2 > tol.developable and not strain_ok:
        raise _refuse(scan, surface, tol)
    view, transposed = _ruling_view(surface, scan.size, tol)
    across = view.breakpoints()[0]
    if len(across):
        raise ValueError(f"surface: faces meet along curves across the rulings at {view.param_names[0]} = "
                         f"{[round(float(b), 9) for b in across]}; develop each face with develop_faces()")
    param = _seam_param(view, seam, scan.size)
    thickness, kfactor, offset = _neutral_offset(-scan.bend_sign if transposed else scan.bend_sign,
                                                 thickness, kfactor)
    dev = None if transposed else _closed_form(surface, offset, param, scan.size, tol)
    if dev is None:
        dev = _RuledDev(view, param, param.tau_breaks(view.breakpoints()[1]), offset, scan.size, tol)
    names = _edge_names(view, dev)
    closed_up = _closes_up(dev)
    outline = _outline(dev, names, closed_up)
    pieces = _pieces(view, dev, scan.size)
    proof = _prove(view, dev, offset, scan, names, outline, closed_up, samples, tol)
    seam_w = param.seam if (param.closed and not closed_up) else None
    return FlatPattern(dev.kind, dev.method, outline, _bend_lines(dev, pieces, rulings), pieces, proof,
                       thickness, kfactor, -offset if transposed else offset, seam_w, closed_up,
                       *_overlaps_and_box(outline), surface.param_names, surface.domain, transposed, dev)


def develop_faces(surface: Surface, **options: Any) -> list[FlatPattern]:
    """Develop each face of a surface whose faces meet along curves across the rulings.

    A revolved polyline (Fig. 6-4) or a swept polygon (Ex. 6-6) has creases that are not rulings:
    its faces cannot lie flat in one piece, so each face (between the creases) is developed on its
    own. A surface without such creases gives a one-element list. ``options`` as for :func:`develop`.
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    tol = options.get("tolerances", DEFAULT_FLAT_TOLERANCES)
    scan = _scan(surface, _check_samples(options.get("samples", (33, 33))))
    if scan.K_size2 > tol.developable and not options.get("strain_ok", False):
        raise _refuse(scan, surface, tol)
    view, transposed = _ruling_view(surface, scan.size, tol)
    across = view.breakpoints()[0]
    if not len(across):
        return [develop(surface, **options)]
    lo, hi = view.domain[0]
    cuts = [lo, *(float(b) for b in across), hi]
    faces = [_Restricted(surface, (a, b), axis=1 if transposed else 0) for a, b in zip(cuts[:-1], cuts[1:])]
    return [develop(face, **options) for face in faces]
