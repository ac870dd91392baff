"""The quadric surfaces of Sec. 6-2 and 6-4 (Eq. 6-2 to 6-6, Eq. 6-32).

Where a quadric is a surface of revolution it is a :class:`~parasurf.analytic.revolution.Revolution`
subclass built from the text's generating curve about the x axis, so its parameters are
the text's (theta, phi) and the B-rep layer can dispatch on the subclass (an elementary
surface) before falling back to the general revolution. Each keeps its defining numbers
as attributes named as in its signature.

The triaxial ellipsoid and the elliptic cone are not revolutions and are plain
:class:`~parasurf.analytic.base.Surface` subclasses with closed-form derivatives.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .. import _validate as V
from .._types import FloatArray
from ..base import Derivatives, Surface
from ..curves import Ellipse, Hyperbola, Line, Parabola
from .revolution import Revolution

__all__ = ["Sphere", "Ellipsoid", "TriaxialEllipsoid", "Torus", "Paraboloid", "Hyperboloid",
           "HyperboloidOneSheet", "Cylinder", "Cone", "EllipticCone"]

_PI = np.pi
_TWO_PI = 2.0 * np.pi
_X = (1.0, 0.0, 0.0)


class Sphere(Revolution):
    """Sphere Q(theta, phi) = c + [r cos theta, r sin theta cos phi, r sin theta sin phi] (Eq. 6-2).

    The semicircle of Eq. 4-4 (0 <= theta <= pi) turned about the x axis through ``center``.

    Parameters
    ----------
    r : float
        Radius, > 0.
    center : (3,) array_like
        Center.
    """

    param_names = ("theta", "phi")

    def __init__(self, r: float, center: Any = (0.0, 0.0, 0.0)) -> None:
        self.r = V.scalar("r", r, positive=True)
        self.center = V.point("center", center)
        super().__init__(Ellipse(self.r, self.r, t_range=(0.0, _PI), center=self.center),
                         axis_point=self.center, axis_direction=_X)

    def __repr__(self) -> str:
        return f"Sphere(r={self.r}, center={self.center.tolist()})"


class TriaxialEllipsoid(Surface):
    """Ellipsoid Q(theta, phi) = [a cos theta, b sin theta cos phi, c sin theta sin phi].

    Eq. 6-3 with the two transverse semi-axes made independent; not a surface of revolution
    unless b = c. Normally obtained as ``Ellipsoid(a, b, c)``.

    Parameters
    ----------
    a, b, c : float
        Semi-axes along x, y, z, all > 0.
    """

    param_names = ("theta", "phi")

    def __init__(self, a: float, b: float, c: float) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        self.c = V.scalar("c", c, positive=True)

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, _PI), (0.0, _TWO_PI))

    def _evaluate(self, theta: FloatArray, phi: FloatArray) -> FloatArray:
        st = np.sin(theta)
        return np.stack([self.a * np.cos(theta), self.b * st * np.cos(phi), self.c * st * np.sin(phi)], axis=-1)

    def _derivatives(self, theta: FloatArray, phi: FloatArray) -> Derivatives:
        a, b, c = self.a, self.b, self.c
        ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
        zero = np.zeros_like(ct)
        return Derivatives(
            Qu=np.stack([-a * st, b * ct * cp, c * ct * sp], axis=-1),
            Qv=np.stack([zero, -b * st * sp, c * st * cp], axis=-1),
            Quu=np.stack([-a * ct, -b * st * cp, -c * st * sp], axis=-1),
            Quv=np.stack([zero, -b * ct * sp, c * ct * cp], axis=-1),
            Qvv=np.stack([zero, -b * st * cp, -c * st * sp], axis=-1),
        )

    def __repr__(self) -> str:
        return f"TriaxialEllipsoid(a={self.a}, b={self.b}, c={self.c})"


class Ellipsoid(Revolution):
    """Ellipsoid of revolution Q(theta, phi) = [a cos theta, b sin theta cos phi, b sin theta sin phi] (Eq. 6-3).

    The semi-ellipse of Eq. 4-6 turned about the x axis. Given ``c``, the constructor returns a
    :class:`TriaxialEllipsoid` (semi-axes a, b, c along x, y, z) instead, which is not a
    revolution.

    Parameters
    ----------
    a : float
        Semi-axis along x (the axis of revolution), > 0.
    b : float
        Transverse semi-axis, > 0.
    c : float, optional
        Semi-axis along z for a triaxial ellipsoid.

    Attributes
    ----------
    a, b : float
    c : None
        As given (None): the z semi-axis of the ellipsoid of revolution is ``b``.
    """

    param_names = ("theta", "phi")

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        # c given: the triaxial ellipsoid is not a revolution, so hand back that class instead
        c = args[2] if len(args) > 2 else kwargs.get("c")
        if c is not None:
            return TriaxialEllipsoid(*args, **kwargs)
        return super().__new__(cls)

    def __init__(self, a: float, b: float, c: float | None = None) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        self.c = None
        super().__init__(Ellipse(self.a, self.b, t_range=(0.0, _PI)), axis_direction=_X)

    def __repr__(self) -> str:
        return f"Ellipsoid(a={self.a}, b={self.b})"


class Torus(Revolution):
    """Torus Q(theta, phi) = [h + a cos theta, (k + b sin theta) cos phi, (k + b sin theta) sin phi] (Eq. 6-4).

    The ellipse centered at (h, k) turned about the x axis; a = b gives a circular section.

    Parameters
    ----------
    h : float
        x of the section's center.
    k : float
        Distance of the section's center from the axis; k > b so the section stays off the
        axis (otherwise the surface passes through itself).
    a, b : float
        Semi-axes of the section along x and radially, > 0.
    """

    param_names = ("theta", "phi")

    def __init__(self, h: float, k: float, a: float, b: float) -> None:
        self.h = V.scalar("h", h)
        self.k = V.scalar("k", k, positive=True)
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        if not self.k > self.b:
            raise ValueError(f"k: expected a section center farther from the axis than the radial "
                             f"semi-axis b = {self.b} (k > b, else the torus intersects itself), got {self.k}")
        super().__init__(Ellipse(self.a, self.b, center=(self.h, self.k, 0.0)), axis_direction=_X)

    def __repr__(self) -> str:
        return f"Torus(h={self.h}, k={self.k}, a={self.a}, b={self.b})"


class Paraboloid(Revolution):
    """Paraboloid Q(theta, phi) = [a theta^2, 2 a theta cos phi, 2 a theta sin phi], 0 <= theta <= theta_max (Eq. 6-5).

    Parameters
    ----------
    a : float
        Focal distance of the parabola of Eq. 4-9, > 0.
    theta_max : float
        Upper parameter bound, > 0.
    """

    param_names = ("theta", "phi")

    def __init__(self, a: float, theta_max: float) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.theta_max = V.scalar("theta_max", theta_max, positive=True)
        super().__init__(Parabola(self.a, self.theta_max), axis_direction=_X)

    def __repr__(self) -> str:
        return f"Paraboloid(a={self.a}, theta_max={self.theta_max})"


class Hyperboloid(Revolution):
    """One sheet of the hyperboloid of two sheets (Eq. 6-6).

    Q(theta, phi) = [a sec theta, b tan theta cos phi, b tan theta sin phi], 0 <= theta <= theta_max.

    Parameters
    ----------
    a, b : float
        Semi-axes of the hyperbola of Eq. 4-14, > 0.
    theta_max : float
        Upper parameter bound in (0, pi/2).
    """

    param_names = ("theta", "phi")

    def __init__(self, a: float, b: float, theta_max: float) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        self.theta_max = V.scalar("theta_max", theta_max, positive=True)
        if not self.theta_max < 0.5 * _PI:
            raise ValueError(f"theta_max: expected a value in (0, pi/2) (sec theta is infinite at pi/2), "
                             f"got {self.theta_max}")
        super().__init__(Hyperbola(self.a, self.b, self.theta_max), axis_direction=_X)

    def __repr__(self) -> str:
        return f"Hyperboloid(a={self.a}, b={self.b}, theta_max={self.theta_max})"


class HyperboloidOneSheet(Revolution):
    """Hyperboloid of one sheet: the line P1 P2, skew to the x axis, turned about it (Sec. 6-2).

    Parameters
    ----------
    p1, p2 : (3,) array_like
        End points of the generating segment; the line through them must not be coplanar
        with the x axis (else the result is a cone, cylinder or disc, not a hyperboloid).
    """

    param_names = ("t", "phi")

    def __init__(self, p1: Any, p2: Any) -> None:
        self.p1 = V.point("p1", p1)
        self.p2 = V.point("p2", p2)
        line = Line(self.p1, self.p2)
        # the line and the x axis are coplanar iff x . (p1 x p2) = 0
        triple = self.p1[1] * self.p2[2] - self.p1[2] * self.p2[1]
        scale = max(1.0, float(np.linalg.norm(self.p1)), float(np.linalg.norm(self.p2)))
        if abs(triple) <= 1e-12 * scale * scale:
            raise ValueError(f"p2: expected a line skew to the x axis (not coplanar with it), got "
                             f"p1 = {self.p1.tolist()}, p2 = {self.p2.tolist()} (coplanar with the axis)")
        super().__init__(line, axis_direction=_X)

    @property
    def waist_radius(self) -> float:
        """Distance from the x axis to the line: the radius of the throat circle."""
        # distance between skew lines: |p1 . (x x d)| / |x x d|, d = p2 - p1
        d = self.p2 - self.p1
        return float(abs(self.p1[1] * self.p2[2] - self.p1[2] * self.p2[1]) / np.hypot(d[1], d[2]))

    def __repr__(self) -> str:
        return f"HyperboloidOneSheet({self.p1.tolist()}, {self.p2.tolist()})"


class Cylinder(Revolution):
    """Circular cylinder: the line [0, r, 0] -> [length, r, 0] (parallel to x) turned about x (Fig. 6-1).

    Q(t, phi) = [length t, r cos phi, r sin phi].

    Parameters
    ----------
    r : float
        Radius, > 0.
    length : float
        Length along x, > 0.
    """

    param_names = ("t", "phi")

    def __init__(self, r: float, length: float) -> None:
        self.r = V.scalar("r", r, positive=True)
        self.length = V.scalar("length", length, positive=True)
        super().__init__(Line((0.0, self.r, 0.0), (self.length, self.r, 0.0)), axis_direction=_X)

    def __repr__(self) -> str:
        return f"Cylinder(r={self.r}, length={self.length})"


class Cone(Revolution):
    """Truncated right circular cone: the line [0, r1, 0] -> [length, r2, 0] turned about x (Fig. 6-2).

    Q(t, phi) = [length t, rho cos phi, rho sin phi], rho = r1 + (r2 - r1) t.

    Parameters
    ----------
    r1, r2 : float
        End radii, >= 0, different (equal radii is a :class:`Cylinder`); one may be 0 (apex).
    length : float
        Length along x, > 0.
    """

    param_names = ("t", "phi")

    def __init__(self, r1: float, r2: float, length: float) -> None:
        self.r1 = V.scalar("r1", r1, nonnegative=True)
        self.r2 = V.scalar("r2", r2, nonnegative=True)
        self.length = V.scalar("length", length, positive=True)
        if self.r1 == self.r2:
            raise ValueError(f"r2: expected a radius different from r1 = {self.r1} (equal radii make a "
                             f"Cylinder), got {self.r2}")
        super().__init__(Line((0.0, self.r1, 0.0), (self.length, self.r2, 0.0)), axis_direction=_X)

    @property
    def semi_angle(self) -> float:
        """Signed half-angle of the cone, atan((r2 - r1) / length)."""
        return float(np.arctan2(self.r2 - self.r1, self.length))

    def __repr__(self) -> str:
        return f"Cone(r1={self.r1}, r2={self.r2}, length={self.length})"


class EllipticCone(Surface):
    """Elliptic cone Q(u, w) = [a u cos w, b u sin w, c u], w in [0, 2 pi] (Eq. 6-32, Ex. 6-11).

    Apex at the origin, axis along z; not a surface of revolution unless a = b.

    Parameters
    ----------
    a, b, c : float
        Semi-axes of the section at u = 1 (a, b) and its height (c), all > 0.
    u_range : (2,) array_like
        Interval of u, 0 <= lo < hi (one nappe; u = 0 is the apex).
    """

    param_names = ("u", "w")

    def __init__(self, a: float, b: float, c: float, u_range: Any = (0.0, 1.0)) -> None:
        self.a = V.scalar("a", a, positive=True)
        self.b = V.scalar("b", b, positive=True)
        self.c = V.scalar("c", c, positive=True)
        lo, hi = V.interval("u_range", u_range)
        if lo < 0.0:
            raise ValueError(f"u_range: expected 0 <= lo < hi (one nappe of the cone), got ({lo}, {hi})")
        self.u_range = (lo, hi)

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return (self.u_range, (0.0, _TWO_PI))

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        return np.stack([self.a * u * np.cos(w), self.b * u * np.sin(w), self.c * u], axis=-1)

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        # Ex. 6-11 lists exactly these partial derivatives
        a, b, c = self.a, self.b, self.c
        cw, sw = np.cos(w), np.sin(w)
        zero = np.zeros_like(cw)
        return Derivatives(
            Qu=np.stack([a * cw, b * sw, np.full_like(cw, c)], axis=-1),
            Qv=np.stack([-a * u * sw, b * u * cw, zero], axis=-1),
            Quu=np.zeros(cw.shape + (3,)),
            Quv=np.stack([-a * sw, b * cw, zero], axis=-1),
            Qvv=np.stack([-a * u * cw, -b * u * sw, zero], axis=-1),
        )

    def __repr__(self) -> str:
        return f"EllipticCone(a={self.a}, b={self.b}, c={self.c}, u_range={self.u_range})"
