"""Elementary parametric curves of the text (Chapters 4 and 5) used as profiles and paths.

Every curve returns float64 points of shape ``t.shape + (3,)`` and exact
derivatives. The polynomial curves (:class:`Line`, :class:`Polyline`,
:class:`HermiteCubic`, :class:`ParabolicBlend`) are closed under affine maps:
their :meth:`transform` moves the defining points (tangent vectors move without
the translation, as homogeneous vectors with a zero last coordinate) and returns
the same class. The conics keep the default :class:`~parasurf.analytic.base.TransformedCurve`.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from . import _validate as V
from ._types import FloatArray, IndexArray
from .base import Curve
from .transforms import apply_points, apply_vectors

__all__ = ["Line", "Polyline", "Ellipse", "Parabola", "Hyperbola", "HermiteCubic", "ParabolicBlend",
           "HERMITE_MATRIX", "PARABOLIC_BLEND_MATRIX"]

_TWO_PI = 2.0 * np.pi

#: Eq. 5-27: the normalized cubic spline (Hermite) blending matrix [N], rows for t^3, t^2, t, 1,
#: columns for P1, P2, P1', P2'.
HERMITE_MATRIX = np.array([[2.0, -2.0, 1.0, 1.0],
                           [-3.0, 3.0, -2.0, -1.0],
                           [0.0, 0.0, 1.0, 0.0],
                           [1.0, 0.0, 0.0, 0.0]])
HERMITE_MATRIX.setflags(write=False)

#: Eq. 5-44 / Ex. 6-2: the parabolic blending matrix [A] (without its factor 1/2), rows for
#: t^3, t^2, t, 1, columns for P1..P4.
PARABOLIC_BLEND_MATRIX = np.array([[-1.0, 3.0, -3.0, 1.0],
                                   [2.0, -5.0, 4.0, -1.0],
                                   [-1.0, 0.0, 1.0, 0.0],
                                   [0.0, 2.0, 0.0, 0.0]])
PARABOLIC_BLEND_MATRIX.setflags(write=False)


def _scale_of(*vectors: FloatArray) -> float:
    return max(1.0, *(float(np.max(np.abs(v))) for v in vectors))


def _readonly(a: Any) -> FloatArray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    out: FloatArray = a
    return out


def _constant(vec: FloatArray, t: FloatArray) -> FloatArray:
    out: FloatArray = np.broadcast_to(vec, t.shape + (3,)).copy()
    return out


class Line(Curve):
    """The straight segment P(t) = P1 + (P2 - P1) t, 0 <= t <= 1 (Ex. 6-1).

    Parameters
    ----------
    p1, p2 : (3,) or (2,) array_like
        End points; 2-D points get z = 0. They must differ.
    """

    max_derivative = 3

    def __init__(self, p1: Any, p2: Any) -> None:
        self.p1 = V.point("p1", p1)
        self.p2 = V.point("p2", p2)
        d = self.p2 - self.p1
        if not np.linalg.norm(d) > 1e-14 * _scale_of(self.p1, self.p2):
            raise ValueError(f"p2: expected a point distinct from p1 (zero-length line), "
                             f"got p1 = {self.p1.tolist()}, p2 = {self.p2.tolist()}")
        self._d = _readonly(d)

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, 1.0)

    def _evaluate(self, t: FloatArray) -> FloatArray:
        return self.p1 + t[..., None] * self._d

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        if n == 1:
            return _constant(self._d, t)
        return np.zeros(t.shape + (3,))

    def transform(self, m: Any) -> Line:
        m = V.matrix4("m", m)
        return Line(apply_points(self.p1, m), apply_points(self.p2, m))

    def __repr__(self) -> str:
        return f"Line({self.p1.tolist()}, {self.p2.tolist()})"


class Polyline(Curve):
    """A chain of straight segments; segment i runs over t in [i, i + 1].

    Parameters
    ----------
    points : (n, 3) or (n, 2) array_like
        Vertices, n >= 2 (n >= 3 when ``closed``). Consecutive vertices must differ.
    closed : bool
        When true a last segment returns from ``points[-1]`` to ``points[0]``.

    Notes
    -----
    At an interior vertex the derivative is the right-hand one (the next segment's);
    at the end of the domain it is the left-hand one (the last segment's).
    """

    max_derivative = 3

    def __init__(self, points: Any, closed: bool = False) -> None:
        if not isinstance(closed, bool | np.bool_):
            raise ValueError(f"closed: expected True or False, got {closed!r}")
        self.closed = bool(closed)
        self.points = V.points("points", points, min_len=3 if self.closed else 2)
        verts = np.concatenate([self.points, self.points[:1]]) if self.closed else self.points
        d = np.diff(verts, axis=0)
        lengths = np.linalg.norm(d, axis=1)
        bad = np.flatnonzero(~(lengths > 1e-14 * _scale_of(self.points)))
        if bad.size:
            i = int(bad[0])
            j = (i + 1) % len(self.points)
            raise ValueError(f"points: expected consecutive vertices to differ, got a zero-length segment "
                             f"from vertex {i} to vertex {j} at {verts[i].tolist()}")
        self._verts = _readonly(verts)
        self._d = _readonly(d)

    @property
    def n_segments(self) -> int:
        return len(self._d)

    def breakpoints(self) -> FloatArray:
        """The interior vertices' parameters 1, 2, ..., n_segments - 1 (the curve is only C0 there)."""
        return np.arange(1.0, float(self.n_segments))

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, float(self.n_segments))

    def _segment(self, t: FloatArray) -> tuple[IndexArray, FloatArray]:
        i = np.clip(np.floor(t).astype(np.intp), 0, self.n_segments - 1)
        return i, t - i

    def _evaluate(self, t: FloatArray) -> FloatArray:
        i, s = self._segment(t)
        return self._verts[i] + s[..., None] * self._d[i]

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        if n == 1:
            i, _ = self._segment(t)
            out: FloatArray = self._d[i].copy()
            return out
        return np.zeros(t.shape + (3,))

    def transform(self, m: Any) -> Polyline:
        m = V.matrix4("m", m)
        return Polyline(apply_points(self.points, m), closed=self.closed)

    def __repr__(self) -> str:
        return f"Polyline({len(self.points)} points, closed={self.closed})"


class Ellipse(Curve):
    """The ellipse (arc) [cx + a cos t, cy + b sin t, cz] in a z = const plane (Eq. 4-4, 4-6).

    Parameters
    ----------
    a, b : float
        Semi-axes along x and y, both > 0; a = b is a circle.
    t_range : (2,) array_like
        Parameter interval, increasing, at most 2 pi long.
    center : (3,) or (2,) array_like
        Center; 2-D gets z = 0.
    """

    max_derivative = 3

    def __init__(self, a: float, b: float, t_range: Any = (0.0, _TWO_PI), center: Any = (0.0, 0.0, 0.0)) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        lo, hi = V.interval("t_range", t_range)
        if hi - lo > _TWO_PI * (1.0 + 1e-12):
            raise ValueError(f"t_range: expected an interval at most 2 pi long, got ({lo}, {hi}) "
                             f"(length {hi - lo})")
        self.t_range = (lo, hi)
        self.center = V.point("center", center)

    @property
    def domain(self) -> tuple[float, float]:
        return self.t_range

    def _evaluate(self, t: FloatArray) -> FloatArray:
        out = np.empty(t.shape + (3,))
        out[..., 0] = self.center[0] + self.a * np.cos(t)
        out[..., 1] = self.center[1] + self.b * np.sin(t)
        out[..., 2] = self.center[2]
        return out

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        out = np.zeros(t.shape + (3,))
        c, s = np.cos(t), np.sin(t)
        if n == 1:
            out[..., 0] = -self.a * s
            out[..., 1] = self.b * c
        elif n == 2:
            out[..., 0] = -self.a * c
            out[..., 1] = -self.b * s
        else:
            out[..., 0] = self.a * s
            out[..., 1] = -self.b * c
        return out

    def __repr__(self) -> str:
        return f"Ellipse(a={self.a}, b={self.b}, t_range={self.t_range}, center={self.center.tolist()})"


class Parabola(Curve):
    """The parametric parabola [a t^2, 2 a t, 0], t_min <= t <= t_max (Eq. 4-9).

    Parameters
    ----------
    a : float
        Focal distance, > 0.
    t_max : float
        Upper parameter bound.
    t_min : float
        Lower parameter bound, < t_max.
    """

    max_derivative = 3

    def __init__(self, a: float, t_max: float, t_min: float = 0.0) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.t_max = V.scalar("t_max", t_max)
        self.t_min = V.scalar("t_min", t_min)
        if not self.t_max > self.t_min:
            raise ValueError(f"t_max: expected a value > t_min = {self.t_min}, got {self.t_max}")

    @property
    def domain(self) -> tuple[float, float]:
        return (self.t_min, self.t_max)

    def _evaluate(self, t: FloatArray) -> FloatArray:
        out = np.zeros(t.shape + (3,))
        out[..., 0] = self.a * t * t
        out[..., 1] = 2.0 * self.a * t
        return out

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        out = np.zeros(t.shape + (3,))
        if n == 1:
            out[..., 0] = 2.0 * self.a * t
            out[..., 1] = 2.0 * self.a
        elif n == 2:
            out[..., 0] = 2.0 * self.a
        return out  # the third derivative of a quadratic is zero

    def __repr__(self) -> str:
        return f"Parabola(a={self.a}, t_max={self.t_max}, t_min={self.t_min})"


class Hyperbola(Curve):
    """One branch of the parametric hyperbola [a sec t, b tan t, 0] (Eq. 4-14).

    Parameters
    ----------
    a, b : float
        Semi-axes, both > 0.
    t_max : float
        Upper parameter bound, < pi/2.
    t_min : float
        Lower parameter bound, > -pi/2 and < t_max.
    """

    max_derivative = 3

    def __init__(self, a: float, b: float, t_max: float, t_min: float = 0.0) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        self.t_max = V.scalar("t_max", t_max)
        self.t_min = V.scalar("t_min", t_min)
        half = 0.5 * np.pi
        if not self.t_max < half:
            raise ValueError(f"t_max: expected a value < pi/2 (sec t is infinite at pi/2), got {self.t_max}")
        if not self.t_min > -half:
            raise ValueError(f"t_min: expected a value > -pi/2 (sec t is infinite at -pi/2), got {self.t_min}")
        if not self.t_max > self.t_min:
            raise ValueError(f"t_max: expected a value > t_min = {self.t_min}, got {self.t_max}")

    @property
    def domain(self) -> tuple[float, float]:
        return (self.t_min, self.t_max)

    def _evaluate(self, t: FloatArray) -> FloatArray:
        out = np.zeros(t.shape + (3,))
        out[..., 0] = self.a / np.cos(t)
        out[..., 1] = self.b * np.tan(t)
        return out

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        out = np.zeros(t.shape + (3,))
        sec = 1.0 / np.cos(t)
        tan = np.tan(t)
        if n == 1:
            out[..., 0] = self.a * sec * tan
            out[..., 1] = self.b * sec * sec
        elif n == 2:
            out[..., 0] = self.a * sec * (tan * tan + sec * sec)
            out[..., 1] = 2.0 * self.b * sec * sec * tan
        else:
            out[..., 0] = self.a * sec * tan * (tan * tan + 5.0 * sec * sec)
            out[..., 1] = 2.0 * self.b * sec * sec * (2.0 * tan * tan + sec * sec)
        return out

    def __repr__(self) -> str:
        return f"Hyperbola(a={self.a}, b={self.b}, t_max={self.t_max}, t_min={self.t_min})"


class _CubicSegment(Curve):
    """A cubic in power form P(t) = [t^3 t^2 t 1] [C], 0 <= t <= 1, C of shape (4, 3)."""

    max_derivative = 3
    _coef: FloatArray

    @property
    def domain(self) -> tuple[float, float]:
        return (0.0, 1.0)

    def _evaluate(self, t: FloatArray) -> FloatArray:
        c = self._coef
        t = t[..., None]
        out: FloatArray = ((c[0] * t + c[1]) * t + c[2]) * t + c[3]
        return out

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        c = self._coef
        t = t[..., None]
        out: FloatArray
        if n == 1:
            out = (3.0 * c[0] * t + 2.0 * c[1]) * t + c[2]
        elif n == 2:
            out = 6.0 * c[0] * t + 2.0 * c[1]
        else:
            out = np.broadcast_to(6.0 * c[0], t.shape[:-1] + (3,)).copy()
        return out

    @property
    def coefficients(self) -> FloatArray:
        """(4, 3) power-basis coefficients, rows for t^3, t^2, t, 1."""
        return self._coef


class HermiteCubic(_CubicSegment):
    """The normalized cubic spline segment (Eq. 5-27): P(t) = [t^3 t^2 t 1] [N] [P1 P2 P1' P2']^T.

    Parameters
    ----------
    p1, p2 : (3,) or (2,) array_like
        End points P(0), P(1).
    t1, t2 : (3,) or (2,) array_like
        End tangent vectors P'(0), P'(1) (homogeneous coordinate 0: they do not translate).
    """

    def __init__(self, p1: Any, p2: Any, t1: Any, t2: Any) -> None:
        self.p1 = V.point("p1", p1)
        self.p2 = V.point("p2", p2)
        self.t1 = V.point("t1", t1)
        self.t2 = V.point("t2", t2)
        scale = _scale_of(self.p1, self.p2)
        if (np.linalg.norm(self.p2 - self.p1) <= 1e-14 * scale and not np.any(self.t1) and not np.any(self.t2)):
            raise ValueError(f"p2: expected a segment, got p1 = p2 = {self.p1.tolist()} with zero tangents t1, t2")
        g = np.stack([self.p1, self.p2, self.t1, self.t2])
        self._coef = _readonly(HERMITE_MATRIX @ g)

    def bezier_points(self) -> FloatArray:
        """(4, 3) exact cubic Bézier control points [P1, P1 + P1'/3, P2 - P2'/3, P2]."""
        return np.stack([self.p1, self.p1 + self.t1 / 3.0, self.p2 - self.t2 / 3.0, self.p2])

    def transform(self, m: Any) -> HermiteCubic:
        m = V.matrix4("m", m)
        return HermiteCubic(apply_points(self.p1, m), apply_points(self.p2, m),
                            apply_vectors(self.t1, m), apply_vectors(self.t2, m))

    def __repr__(self) -> str:
        return f"HermiteCubic({self.p1.tolist()}, {self.p2.tolist()}, {self.t1.tolist()}, {self.t2.tolist()})"


class ParabolicBlend(_CubicSegment):
    """The parabolically blended span P2 -> P3 of four points (Eq. 5-44, [A] as printed in Ex. 6-2).

    P(t) = (1/2) [t^3 t^2 t 1] [A] [P1 P2 P3 P4]^T, 0 <= t <= 1, so that P(0) = P2,
    P(1) = P3, P'(0) = (P3 - P1)/2 and P'(1) = (P4 - P2)/2.

    Parameters
    ----------
    p1, p2, p3, p4 : (3,) or (2,) array_like
        The four defining points; P2 and P3 must differ.
    """

    def __init__(self, p1: Any, p2: Any, p3: Any, p4: Any) -> None:
        self.p1 = V.point("p1", p1)
        self.p2 = V.point("p2", p2)
        self.p3 = V.point("p3", p3)
        self.p4 = V.point("p4", p4)
        if not np.linalg.norm(self.p3 - self.p2) > 1e-14 * _scale_of(self.p2, self.p3):
            raise ValueError(f"p3: expected a point distinct from p2 (the blended span P2 -> P3 would have "
                             f"zero length), got p2 = p3 = {self.p2.tolist()}")
        g = np.stack([self.p1, self.p2, self.p3, self.p4])
        self._coef = _readonly(0.5 * (PARABOLIC_BLEND_MATRIX @ g))

    def bezier_points(self) -> FloatArray:
        """(4, 3) exact cubic Bézier control points of the span P2 -> P3."""
        return np.stack([self.p2, self.p2 + (self.p3 - self.p1) / 6.0,
                         self.p3 - (self.p4 - self.p2) / 6.0, self.p3])

    def transform(self, m: Any) -> ParabolicBlend:
        m = V.matrix4("m", m)
        return ParabolicBlend(*(apply_points(p, m) for p in (self.p1, self.p2, self.p3, self.p4)))

    def __repr__(self) -> str:
        return (f"ParabolicBlend({self.p1.tolist()}, {self.p2.tolist()}, {self.p3.tolist()}, "
                f"{self.p4.tolist()})")
