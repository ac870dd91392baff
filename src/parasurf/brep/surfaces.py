"""Exact B-rep of the patch surfaces: Bézier, B-spline, bilinear, Coons, ruled, elliptic cone, triaxial ellipsoid.

Each builder returns a :class:`~.registry.Built` and is registered for its analytic class
right below it (:func:`~.registry.construction`); where the kernel parametrisation is the
analytic one (up to an affine map) ``face_param`` says so.
"""
from __future__ import annotations

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
from OCP.Geom import Geom_BezierSurface, Geom_BSplineCurve, Geom_BSplineSurface, Geom_Circle

from ..analytic.curves import Ellipse
from ..analytic.surfaces import coons, patches, quadrics
from ..analytic.surfaces import ruled as ruled_surfaces
from ..errors import KernelError
from ..kernel import convert, guard, topo
from . import curves, fit, lofts, make, sheet, sweeps
from .registry import Built, Request, closes, construction, identity_param
from .sheet import compatible

__all__: list[str] = []


def _check_net_not_degenerate(name, net):
    net = np.asarray(net, dtype=np.float64)
    if np.ptp(net.reshape(-1, 3), axis=0).max() == 0:
        raise ValueError(f"{name}: all control points coincide; the surface has no area")


def bezier_surface(net, kind="bezier-surface") -> Built:
    """Geom_BezierSurface of the control net (n, m, 3)."""
    net = np.asarray(net, dtype=np.float64)
    _check_net_not_degenerate("net", net)
    with guard.kernel("Geom_BezierSurface"):
        g = Geom_BezierSurface(convert.array2_pnt(net))
    return Built(make.face_from_surface(g, 1e-7), True, 0.0, kind, identity_param,
                 patches=[sheet.Patch((0.0, 1.0), (0.0, 1.0), g)])


@construction(patches.BezierSurface)
def _(s, request: Request, make_solid: bool) -> Built:
    return bezier_surface(s.net)


def bspline_geom(net, weights, knots_u, knots_v, degree_u, degree_v):
    """Geom_BSplineSurface of a net (n, m, 3), weights (n, m) or None and full knot vectors."""
    uk, um = convert.knots_and_mults(knots_u)
    vk, vm = convert.knots_and_mults(knots_v)
    with guard.kernel("Geom_BSplineSurface"):
        if weights is None:
            return Geom_BSplineSurface(convert.array2_pnt(net), convert.array1_real(uk), convert.array1_real(vk),
                                       convert.array1_int(um), convert.array1_int(vm), int(degree_u), int(degree_v))
        return Geom_BSplineSurface(convert.array2_pnt(net), convert.array2_real(weights), convert.array1_real(uk),
                                   convert.array1_real(vk), convert.array1_int(um), convert.array1_int(vm),
                                   int(degree_u), int(degree_v))


@construction(patches.BSplineSurface)
def bspline_surface(s, request: Request, make_solid: bool) -> Built:
    """Geom_BSplineSurface from the analytic surface's own poles, knots (as multiplicities) and weights."""
    net = np.asarray(s.net, dtype=np.float64)
    _check_net_not_degenerate("net", net)
    w = None if s.weights is None else np.asarray(s.weights, dtype=np.float64)
    g = bspline_geom(net, w, s.knots_u, s.knots_v, s.degree_u, s.degree_v)
    (u0, u1), (v0, v1) = s.domain
    with guard.kernel("BRepBuilderAPI_MakeFace"):
        f = guard.done(BRepBuilderAPI_MakeFace(g, u0, u1, v0, v1, 1e-7), "BRepBuilderAPI_MakeFace")
    return Built(f, True, 0.0, "bspline-surface" if w is None else "nurbs-surface", identity_param,
                 patches=[sheet.Patch((u0, u1), (v0, v1), g)])


@construction(ruled_surfaces.Bilinear)
def bilinear(s, request: Request, make_solid: bool) -> Built:
    """Exact degree-(1, 1) Bézier patch; its poles are the four corners (Eq. 6-40 form)."""
    net = np.array([[s.p00, s.p01], [s.p10, s.p11]], dtype=np.float64)
    d = net.reshape(-1, 3)
    if np.linalg.norm(s.p10 - s.p00) == 0 and np.linalg.norm(s.p11 - s.p01) == 0 or \
            np.linalg.norm(s.p01 - s.p00) == 0 and np.linalg.norm(s.p11 - s.p10) == 0:
        raise ValueError(f"p00, p01, p10, p11: two opposite boundary edges have zero length "
                         f"(corners {d.tolist()}); the bilinear surface has no area")
    return bezier_surface(net, kind="bilinear")


# -- compatible B-spline forms ---------------------------------------------------------------

def _bs_curve(spl: curves.Spline) -> Geom_BSplineCurve:
    return spl.reparametrized(0.0, 1.0).geom()


def _read_curve(c: Geom_BSplineCurve):
    """Poles (n, 3), weights (n,), distinct knots, multiplicities and degree of a B-spline curve."""
    n = c.NbPoles()
    poles = np.array([convert.xyz(c.Pole(i)) for i in range(1, n + 1)])
    w = np.array([c.Weight(i) for i in range(1, n + 1)])
    knots = [c.Knot(i) for i in range(1, c.NbKnots() + 1)]
    mults = [c.Multiplicity(i) for i in range(1, c.NbKnots() + 1)]
    return poles, w, np.array(knots), np.array(mults), c.Degree()


def _check_rulings(s, size: float) -> None:
    """Refuse two coincident curves (every ruling has zero length), before the kernel."""
    w = np.linspace(0.0, 1.0, 65)
    a = s.c0.evaluate(s.c0.domain[0] + w * (s.c0.domain[1] - s.c0.domain[0]))
    b = s.c1.evaluate(s.c1.domain[0] + w * (s.c1.domain[1] - s.c1.domain[0]))
    if np.max(np.linalg.norm(a - b, axis=1)) <= 1e-12 * size:
        raise ValueError("c0, c1: the two curves of the ruled surface coincide (every ruling has zero length); "
                         "the surface has no area")


@closes.register
def _(surface: ruled_surfaces.Ruled, size: float) -> tuple[bool, str]:
    if not all(sweeps.profile_closed(c, size) for c in (surface.c0, surface.c1)):
        return False, "its two sections are not both closed curves"
    sec = [c.evaluate(np.linspace(*c.domain, 65)) for c in (surface.c0, surface.c1)]
    if not all(sweeps.planar(p, size) for p in sec):
        return False, "its closed sections are not planar, so they cannot be capped with planar faces"
    return True, ""


@construction(ruled_surfaces.Ruled)
def ruled(s, request: Request, make_solid: bool) -> Built:
    """The ruled surface (Eq. 6-43) as the two-section ruled loft (:mod:`.lofts`): exact where both
    curves have one exact B-spline form, else fitted per smooth piece; capped between closed sections."""
    _check_rulings(s, request.size)
    sections = lofts.Sections.pair(s.c0, s.c1)
    target = request.target(sweeps.section_scale(s.c0) if make_solid else None)
    b = lofts.loft_patches(sections, request, target)
    b.kind = "ruled" if b.exact else "ruled-fitted"
    return lofts.capped(b, sections, request.size) if make_solid else b


def _compatible_surfaces(surfs: list) -> None:
    """Bring B-spline surfaces to common degrees and knot vectors, in place (exact)."""
    udeg = max(x.UDegree() for x in surfs)
    vdeg = max(x.VDegree() for x in surfs)
    for x in surfs:
        x.IncreaseDegree(udeg, vdeg)
    for getk, getm, ins, nb in (("UKnot", "UMultiplicity", "InsertUKnot", "NbUKnots"),
                                ("VKnot", "VMultiplicity", "InsertVKnot", "NbVKnots")):
        union: dict[float, int] = {}
        for x in surfs:
            for i in range(1, getattr(x, nb)() + 1):
                k = round(getattr(x, getk)(i), 14)
                union[k] = max(union.get(k, 0), getattr(x, getm)(i))
        for x in surfs:
            for k, m in union.items():
                getattr(x, ins)(k, m, 1e-12, False)


def _net(x) -> np.ndarray:
    """The poles (n, m, 3) of a B-spline surface."""
    return np.array([[convert.xyz(x.Pole(i, j)) for j in range(1, x.NbVPoles() + 1)]
                     for i in range(1, x.NbUPoles() + 1)])


def _boolean_sum(spl: list) -> Geom_BSplineSurface:
    """ruled_w(P(u,0), P(u,1)) + ruled_u(P(0,w), P(1,w)) - bilinear(corners) of the four
    polynomial boundary splines (u0, u1, 0w, 1w), as one B-spline (Eq. 6-42)."""
    gu0, gu1 = compatible([_bs_curve(spl[0]), _bs_curve(spl[1])])
    g0w, g1w = compatible([_bs_curve(spl[2]), _bs_curve(spl[3])])
    pu0, _, ku, mu, du = _read_curve(gu0)
    pu1, _, _, _, _ = _read_curve(gu1)
    p0w, _, kw, mw, dw = _read_curve(g0w)
    p1w, _, _, _, _ = _read_curve(g1w)
    lin = np.array([0.0, 0.0, 1.0, 1.0])
    # Boundary corners: P(0,0), P(0,1), P(1,0), P(1,1) from the u-curves (the analytic layer
    # has checked that all four boundaries agree there).
    c00, c10 = pu0[0], pu0[-1]
    c01, c11 = pu1[0], pu1[-1]
    surfs = [
        bspline_geom(np.stack([pu0, pu1], axis=1), None, np.repeat(ku, mu), lin, du, 1),   # ruled in w
        bspline_geom(np.stack([p0w, p1w], axis=0), None, lin, np.repeat(kw, mw), 1, dw),   # ruled in u
        bspline_geom(np.array([[c00, c01], [c10, c11]]), None, lin, lin, 1, 1),            # bilinear
    ]
    with guard.kernel("Geom_BSplineSurface compatibility"):
        _compatible_surfaces(surfs)
        nets = [_net(x) for x in surfs]
        if not (nets[0].shape == nets[1].shape == nets[2].shape):
            raise KernelError("Coons compatibility", f"incompatible nets {[n.shape for n in nets]}")
        total = nets[0] + nets[1] - nets[2]
        res = surfs[0]
        for i in range(total.shape[0]):
            for j in range(total.shape[1]):
                res.SetPole(i + 1, j + 1, convert.pnt(total[i, j]))
    return res


@construction(coons.LinearCoons)
def linear_coons(s, request: Request, make_solid: bool) -> Built:
    """LinearCoons of polynomial boundaries as an exact B-spline (:func:`_boolean_sum`); other
    boundaries give a fitted B-spline."""
    spl = [curves.polynomial_spline(c) for c in (s.c_u0, s.c_u1, s.c_0w, s.c_1w)]
    if any(x is None or x.weights is not None for x in spl):
        target = request.target()
        tol = target.distance
        fitted = fit.fit_patch(s, (0.0, 1.0), (0.0, 1.0), tol=tol, angle_tol=target.angle)
        return Built(make.face_from_surface(fitted.geom, 1e-7), False, float(tol), "coons-linear-fitted",
                     identity_param, [f"Coons patch with non-polynomial boundaries: B-spline fitted at "
                                      f"{fitted.samples[0]} x {fitted.samples[1]} samples, deviation "
                                      f"{fitted.deviation:.3g}, {fitted.seconds:.2f} s"],
                     patches=[sheet.Patch((0.0, 1.0), (0.0, 1.0), fitted.geom, exact=False,
                                          deviation=fitted.deviation)], fit_seconds=fitted.seconds)
    g = _boolean_sum(spl)
    return Built(make.face_from_surface(g, 1e-7), True, 0.0, "coons-linear", identity_param,
                 patches=[sheet.Patch((0.0, 1.0), (0.0, 1.0), g)])


@construction(coons.BicubicCoons)
def bicubic_coons(s, request: Request, make_solid: bool) -> Built:
    return bezier_surface(s.bezier_net(), kind="coons-bicubic")


@construction(quadrics.EllipticCone)
def elliptic_cone(s, request: Request, make_solid: bool) -> Built:
    """Exact ruled NURBS (Eq. 6-32): the rational ellipse [a cos w, b sin w, c] (four exact rational
    quadratic quarter arcs) with its poles scaled by u about the apex for the rows u = lo, hi --
    every ruling is the line from the apex through the ellipse. Degree 1 in u, exact."""
    found = curves.rational_spline(Ellipse(s.a, s.b, center=(0.0, 0.0, s.c)))
    assert found is not None  # an ellipse always has its rational form
    spl, _ = found
    ell, w, knots, d = spl.poles, spl.weights, spl.knots, spl.degree
    assert w is not None  # ... with weights
    lo, hi = s.u_range
    net = np.stack([lo * ell, hi * ell])
    weights = np.stack([w, w])
    g = bspline_geom(net, weights, np.array([lo, lo, hi, hi]), knots, 1, d)
    with guard.kernel("BRepBuilderAPI_MakeFace"):
        f = make.face_from_surface(g, 1e-7)
    return Built(f, True, 0.0, "elliptic-cone", None)


@closes.register
def _(surface: quadrics.TriaxialEllipsoid, size: float) -> tuple[bool, str]:
    return True, ""


@construction(quadrics.TriaxialEllipsoid)
def triaxial_ellipsoid(s, request: Request, make_solid: bool) -> Built:
    """A unit sphere about x (revolved exact semicircle) mapped by diag(a, b, c): the affine image
    of the sphere's exact NURBS is exact (poles mapped, weights kept). Its shell unless a solid."""
    x_axis = np.array([1.0, 0, 0])
    with guard.kernel("sphere"):
        circ = Geom_Circle(convert.ax2(np.zeros(3), np.array([0, 0, 1.0]), x_axis), 1.0)
    e = make.edge(circ, 0.0, np.pi)
    closing = curves.line_piece([-1.0, 0, 0], [1.0, 0, 0], 0.0, 1.0).edge()
    face = make.planar_face(make.wire([e, closing]))
    with guard.kernel("BRepPrimAPI_MakeRevol"):
        sh = guard.done(BRepPrimAPI_MakeRevol(face, convert.ax1(np.zeros(3), x_axis), 2 * np.pi, True),
                        "BRepPrimAPI_MakeRevol")
    shape = convert.transform_shape(topo.first(sh, "solid"), np.diag([s.a, s.b, s.c, 1.0]))
    return Built(shape if make_solid else topo.first(shape, "shell"), True, 0.0, "ellipsoid-triaxial", None)
