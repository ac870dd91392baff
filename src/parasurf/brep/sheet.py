"""Sheets as patches: kernel surfaces over rectangles of the analytic domain, and what is built from them.

A :class:`Patch` is a ``Geom_Surface`` whose (U, V) are the analytic (u, v) on a rectangle of the
domain (``identity``) or some other parameters of the same rectangle. Builders that know their
faces this way (B-spline patches, lofts, ruled pieces, fitted patches) hand them on, so a
thickening can reuse the surface itself as one side of the wall and read the edge curves its
rims are ruled between; a solid's planar caps are bounded by the same iso-curves.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.Geom import Geom_BSplineCurve, Geom_BSplineSurface
from OCP.GeomConvert import GeomConvert

from ..errors import KernelError
from ..kernel import convert, guard
from . import make

__all__ = ["Patch", "cap", "ruled_between", "read_curve", "compatible", "c0_breaks", "DifferentWeights"]


@dataclass
class Patch:
    """One face of a sheet.

    Attributes
    ----------
    u, v : (float, float)
        The analytic rectangle.
    geom : Geom_Surface
    identity : bool
        The kernel (U, V) are the analytic (u, v) (else ``bounds`` gives the kernel rectangle).
    exact : bool
        The geometry is the analytic surface itself.
    deviation : float
        Measured parametric deviation from the analytic surface (0 when exact).
    bounds : (float, float, float, float) or None
        Kernel (U0, U1, V0, V1) of the face when not ``identity``.
    angle : float
        Measured (or bounded) angle between its normal and the analytic one (radians; 0 when exact).
    """

    u: tuple[float, float]
    v: tuple[float, float]
    geom: Any
    identity: bool = True
    exact: bool = True
    deviation: float = 0.0
    bounds: tuple | None = field(default=None)
    angle: float = 0.0

    @property
    def kernel_bounds(self) -> tuple[float, float, float, float]:
        if self.bounds is not None:
            return self.bounds
        return (float(self.u[0]), float(self.u[1]), float(self.v[0]), float(self.v[1]))

    def face(self):
        """The face of the patch (its kernel rectangle).

        On part of a (non-periodic) B-spline surface the face gets the segment of the surface over
        its rectangle, with its natural bounds: ``Segment`` keeps the parametrisation, so the face
        is the same geometry, but it no longer shares one surface with its neighbours. A STEP
        reader rebuilds the pcurves of a shared surface by projection, and on the spans that
        collapse to a point (a rectangle-to-round transition's triangles and cones) it trimmed
        the faces wrongly (7.9e-6 of the area lost, edges merged); on its own segment the face is
        the whole surface and reads back exactly.
        """
        u0, u1, v0, v1 = self.kernel_bounds
        with guard.kernel("BRepBuilderAPI_MakeFace (patch)"):
            geom = _segment(self.geom, u0, u1, v0, v1)
            if geom is not None:
                return guard.done(BRepBuilderAPI_MakeFace(geom, 1e-7), "BRepBuilderAPI_MakeFace (patch)")
            return guard.done(BRepBuilderAPI_MakeFace(self.geom, u0, u1, v0, v1, 1e-7),
                              "BRepBuilderAPI_MakeFace (patch)")

    def iso(self, fixed: int, at_end: int) -> Geom_BSplineCurve:
        """The B-spline edge curve of the side ``fixed`` = 0 (u = u0 / u1, along V) or 1 (v = v0 / v1,
        along U), at its lower (``at_end`` = 0) or upper end, trimmed to the patch."""
        b = self.kernel_bounds
        value = b[2 * fixed + at_end]
        lo, hi = (b[2], b[3]) if fixed == 0 else (b[0], b[1])
        with guard.kernel("Geom_Surface iso-curve"):
            curve = self.geom.UIso(value) if fixed == 0 else self.geom.VIso(value)
            return GeomConvert.SplitBSplineCurve_s(_bspline(curve), lo, hi, 1e-12)

    def edge(self, fixed: int, at_end: int):
        return make.edge(self.iso(fixed, at_end))


def _segment(geom, u0: float, u1: float, v0: float, v1: float):
    """A copy of the B-spline surface ``geom`` cut to [u0, u1] x [v0, v1], or None where there is
    nothing to cut (the whole surface), the surface is periodic or not a B-spline."""
    if not isinstance(geom, Geom_BSplineSurface) or geom.IsUPeriodic() or geom.IsVPeriodic():
        return None
    a0, a1, b0, b1 = geom.Bounds()
    eps_u, eps_v = 1e-12 * max(1.0, abs(a1 - a0)), 1e-12 * max(1.0, abs(b1 - b0))
    if u0 <= a0 + eps_u and u1 >= a1 - eps_u and v0 <= b0 + eps_v and v1 >= b1 - eps_v:
        return None
    seg = geom.Copy()
    seg.Segment(u0, u1, v0, v1)
    return seg


def _bspline(curve) -> Geom_BSplineCurve:
    if isinstance(curve, Geom_BSplineCurve):
        return curve
    return GeomConvert.CurveToBSplineCurve_s(curve)


def cap(patches: list, fixed: int, at_end: int):
    """The planar face bounded by the edges of ``patches`` on one side of the domain (a closed planar curve)."""
    return make.planar_face(make.wire([p.edge(fixed, at_end) for p in patches]))


def read_curve(c: Geom_BSplineCurve):
    """Poles (n, 3), weights (n,), full knot vector and degree of a B-spline curve."""
    n = c.NbPoles()
    poles = np.array([convert.xyz(c.Pole(i)) for i in range(1, n + 1)])
    w = np.array([c.Weight(i) for i in range(1, n + 1)])
    knots = np.repeat([c.Knot(i) for i in range(1, c.NbKnots() + 1)],
                      [c.Multiplicity(i) for i in range(1, c.NbKnots() + 1)])
    return poles, w, knots, c.Degree()


def compatible(splines: list) -> list:
    """Bring B-spline curves on [0, 1] to one degree and one knot vector (exact: degree
    elevation and knot insertion do not change a curve)."""
    with guard.kernel("Geom_BSplineCurve compatibility"):
        deg = max(c.Degree() for c in splines)
        for c in splines:
            if c.Degree() < deg:
                c.IncreaseDegree(deg)
        union: dict[float, int] = {}
        for c in splines:
            for i in range(1, c.NbKnots() + 1):
                k = round(c.Knot(i), 14)
                union[k] = max(union.get(k, 0), c.Multiplicity(i))
        for c in splines:
            for k, m in union.items():
                c.InsertKnot(k, m, 1e-12, False)
    return splines


def c0_breaks(g, closed: bool) -> np.ndarray:
    """V-parameters at which to split a B-spline surface into faces: its C0 knots (polygon vertices)
    and, for a smooth closed section, the middle -- a single face closing on itself has two
    coincident boundary edges, which the Boolean checks read as self-interference."""
    v0, v1 = g.Bounds()[2], g.Bounds()[3]
    deg = g.VDegree()
    inner = [g.VKnot(i) for i in range(2, g.NbVKnots()) if g.VMultiplicity(i) >= deg]
    if not inner and closed:
        inner = [0.5 * (v0 + v1)]
    return np.r_[v0, inner, v1]


class DifferentWeights(KernelError):
    """Two curves whose weight functions differ: (1 - s) c0 + s c1 is no NURBS with their poles as rows."""


def ruled_between(c0: Geom_BSplineCurve, c1: Geom_BSplineCurve):
    """The ruled B-spline surface (1 - s) c0(x) + s c1(x), degree 1 in U = s, exact: the curves share
    their parameter range and are brought to one degree and knot vector (degree elevation and knot
    insertion do not change a curve). Their weights must agree (KernelError otherwise)."""
    a, b = compatible([_copy(c0), _copy(c1)])
    p0, w0, knots, degree = read_curve(a)
    p1, w1, _, _ = read_curve(b)
    if not np.allclose(w0, w1, rtol=1e-12, atol=0.0):
        raise DifferentWeights("ruled_between", "the two curves have different weights; no exact ruled NURBS "
                                                "joins them")
    uk, um = convert.knots_and_mults(knots)
    args = (convert.array1_real([0.0, 1.0]), convert.array1_real(uk), convert.array1_int([2, 2]),
            convert.array1_int(um), 1, int(degree))
    with guard.kernel("Geom_BSplineSurface (ruled)"):
        if np.allclose(w0, 1.0, rtol=0.0, atol=1e-15):
            return Geom_BSplineSurface(convert.array2_pnt(np.stack([p0, p1])), *args)
        return Geom_BSplineSurface(convert.array2_pnt(np.stack([p0, p1])), convert.array2_real(np.stack([w0, w0])),
                                   *args)


def _copy(c: Geom_BSplineCurve) -> Geom_BSplineCurve:
    with guard.kernel("Geom_BSplineCurve.Copy"):
        copy = c.Copy()  # OCP hands back the most derived type
    if not isinstance(copy, Geom_BSplineCurve):
        raise KernelError("Geom_BSplineCurve.Copy", f"the copy is a {type(copy).__name__}")
    return copy
