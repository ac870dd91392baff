"""Exact B-rep of the patch surfaces: Bézier, B-spline, bilinear, Coons, ruled, elliptic cone, triaxial ellipsoid.

Each builder returns ``(shape, exact, tolerance, kind, face_param, notes)`` pieces through
:class:`Built`; where the kernel parametrisation is the analytic one (up to an affine map)
``face_param`` says so.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
from OCP.Geom import Geom_BezierSurface, Geom_BSplineCurve, Geom_BSplineSurface, Geom_Circle
from OCP.TopAbs import TopAbs_SOLID

from ..errors import KernelError
from ..kernel import guard as K
from . import curves as KC
from . import fit as F

__all__: list[str] = []


@dataclass
class Built:
    shape: object
    exact: bool
    tolerance: float
    kind: str
    face_param: Optional[Callable] = None
    notes: list = field(default_factory=list)
    size: float = 1.0
    geom: object = None
    vbreaks: object = None


def c0_breaks(g, closed: bool) -> np.ndarray:
    """V-parameters at which to split a ruled B-spline into faces: its C0 knots (polygon vertices)
    and, for a smooth closed section, the middle -- a single face closing on itself has two
    coincident boundary edges, which the Boolean checks read as self-interference."""
    v0, v1 = g.Bounds()[2], g.Bounds()[3]
    deg = g.VDegree()
    inner = [g.VKnot(i) for i in range(2, g.NbVKnots()) if g.VMultiplicity(i) >= deg]
    if not inner and closed:
        inner = [0.5 * (v0 + v1)]
    return np.r_[v0, inner, v1]


def split_faces(g, vb, size):
    """Faces of the surface ``g`` over consecutive V ranges ``vb``, sewn into a shell (or one face)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    u0, u1 = g.Bounds()[0], g.Bounds()[1]
    faces = []
    with K.kernel("BRepBuilderAPI_MakeFace (span)"):
        for a, b in zip(vb[:-1], vb[1:]):
            faces.append(K.done(BRepBuilderAPI_MakeFace(g, u0, u1, float(a), float(b), 1e-7),
                                "BRepBuilderAPI_MakeFace (span)"))
    if len(faces) == 1:
        return faces[0]
    return K.sew(faces, 1e-7 * size)


def identity_param(u, v):
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    return np.stack([u, v], axis=-1)


def _size(points) -> float:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return float(np.linalg.norm(p.max(0) - p.min(0))) or 1.0


def _check_net_not_degenerate(name, net):
    net = np.asarray(net, dtype=np.float64)
    if _size(net) <= 0 or np.ptp(net.reshape(-1, 3), axis=0).max() == 0:
        raise ValueError(f"{name}: all control points coincide; the surface has no area")


def bezier_surface(net, kind="bezier-surface") -> Built:
    net = np.asarray(net, dtype=np.float64)
    _check_net_not_degenerate("net", net)
    with K.kernel("Geom_BezierSurface"):
        g = Geom_BezierSurface(K.array2_pnt(net))
    return Built(K.face_from_surface(g, 1e-7), True, 0.0, kind, identity_param, size=_size(net))


def bspline_geom(net, weights, knots_u, knots_v, degree_u, degree_v):
    uk, um = K.knots_and_mults(knots_u)
    vk, vm = K.knots_and_mults(knots_v)
    with K.kernel("Geom_BSplineSurface"):
        if weights is None:
            return Geom_BSplineSurface(K.array2_pnt(net), K.array1_real(uk), K.array1_real(vk), K.array1_int(um),
                                       K.array1_int(vm), int(degree_u), int(degree_v))
        return Geom_BSplineSurface(K.array2_pnt(net), K.array2_real(weights), K.array1_real(uk), K.array1_real(vk),
                                   K.array1_int(um), K.array1_int(vm), int(degree_u), int(degree_v))


def bspline_surface(s) -> Built:
    """Geom_BSplineSurface from the analytic surface's own poles, knots (as multiplicities) and weights."""
    net = np.asarray(s.net, dtype=np.float64)
    _check_net_not_degenerate("net", net)
    w = None if getattr(s, "weights", None) is None else np.asarray(s.weights, dtype=np.float64)
    g = bspline_geom(net, w, s.knots_u, s.knots_v, s.degree_u, s.degree_v)
    (u0, u1), (v0, v1) = s.domain
    with K.kernel("BRepBuilderAPI_MakeFace"):
        from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
        f = K.done(BRepBuilderAPI_MakeFace(g, u0, u1, v0, v1, 1e-7), "BRepBuilderAPI_MakeFace")
    return Built(f, True, 0.0, "bspline-surface" if w is None else "nurbs-surface", identity_param, size=_size(net))


def bilinear(s) -> Built:
    """Exact degree-(1, 1) Bézier patch; its poles are the four corners (Eq. 6-40 form)."""
    net = np.array([[s.p00, s.p01], [s.p10, s.p11]], dtype=np.float64)
    d = net.reshape(-1, 3)
    if np.linalg.norm(s.p10 - s.p00) == 0 and np.linalg.norm(s.p11 - s.p01) == 0 or \
            np.linalg.norm(s.p01 - s.p00) == 0 and np.linalg.norm(s.p11 - s.p10) == 0:
        raise ValueError(f"p00, p01, p10, p11: two opposite boundary edges have zero length "
                         f"(corners {d.tolist()}); the bilinear surface has no area")
    b = bezier_surface(net, kind="bilinear")
    return b


# -- compatible B-spline forms ---------------------------------------------------------------

def _bs_curve(spl: "KC.Spline") -> Geom_BSplineCurve:
    return spl.reparametrized(0.0, 1.0).geom()


def _read_curve(c: Geom_BSplineCurve):
    n = c.NbPoles()
    poles = np.array([[c.Pole(i).X(), c.Pole(i).Y(), c.Pole(i).Z()] for i in range(1, n + 1)])
    w = np.array([c.Weight(i) for i in range(1, n + 1)])
    knots = [c.Knot(i) for i in range(1, c.NbKnots() + 1)]
    mults = [c.Multiplicity(i) for i in range(1, c.NbKnots() + 1)]
    return poles, w, np.array(knots), np.array(mults), c.Degree()


def compatible(curves: list) -> list:
    """Bring B-spline curves on [0, 1] to one degree and one knot vector (exact: degree
    elevation and knot insertion do not change a curve)."""
    with K.kernel("Geom_BSplineCurve compatibility"):
        deg = max(c.Degree() for c in curves)
        for c in curves:
            if c.Degree() < deg:
                c.IncreaseDegree(deg)
        union: dict[float, int] = {}
        for c in curves:
            for i in range(1, c.NbKnots() + 1):
                k = round(c.Knot(i), 14)
                union[k] = max(union.get(k, 0), c.Multiplicity(i))
        for c in curves:
            for k, m in union.items():
                c.InsertKnot(k, m, 1e-12, False)
    return curves


def ruled_exact(c0, c1) -> Optional[tuple]:
    """Exact ruled B-spline (degree 1 across) when both curves have a B-spline form whose kernel
    parameter maps the same way onto their own parameter, with equal weights; else None.

    Returns (net, weights, knots_u, knots_w, degree_u, degree_w, kernel_is_own_parameter).
    """
    r0, r1 = KC.rational_spline(c0), KC.rational_spline(c1)
    if r0 is None or r1 is None or r0[1] != r1[1]:
        return None
    s0, s1 = r0[0], r1[0]
    g0, g1 = compatible([_bs_curve(s0), _bs_curve(s1)])
    p0, w0, k, m, d = _read_curve(g0)
    p1, w1, _, _, _ = _read_curve(g1)
    rational = (s0.weights is not None) or (s1.weights is not None)
    if rational and not np.allclose(w0, w1, rtol=1e-14, atol=0):
        # (1 - u) c0 + u c1 with different weight functions is not a NURBS with these rows
        return None
    net = np.stack([p0, p1])
    flat_w = np.repeat(k, m)
    weights = np.stack([w0, w1]) if rational else None
    return net, weights, np.array([0.0, 0.0, 1.0, 1.0]), flat_w, 1, d, r0[1] == ("own",)


def ruled(s, tol) -> Built:
    c0, c1 = s.c0, s.c1
    sample_w = np.linspace(0.0, 1.0, 65)
    a = c0.evaluate(c0.domain[0] + sample_w * (c0.domain[1] - c0.domain[0]))
    b = c1.evaluate(c1.domain[0] + sample_w * (c1.domain[1] - c1.domain[0]))
    size = _size(np.r_[a, b])
    if np.max(np.linalg.norm(a - b, axis=1)) <= 1e-12 * size:
        raise ValueError("c0, c1: the two curves of the ruled surface coincide (every ruling has zero length); "
                         "the surface has no area")
    closed = bool(np.linalg.norm(a[0] - a[-1]) <= 1e-9 * size and np.linalg.norm(b[0] - b[-1]) <= 1e-9 * size)
    ex = ruled_exact(c0, c1)
    if ex is not None:
        net, w, ku, kw, du, dw, own = ex
        g = bspline_geom(net, w, ku, kw, du, dw)
        vb = c0_breaks(g, closed)
        return Built(split_faces(g, vb, size), True, 0.0, "ruled", identity_param if own else None, size=size,
                     geom=g, vbreaks=vb)
    fitted = F.fit_patch(s, (0.0, 1.0), (0.0, 1.0), degree_u=1, degree_v=3, tol=tol)
    vb = c0_breaks(fitted.geom, closed)
    return Built(split_faces(fitted.geom, vb, size), False, float(tol), "ruled-fitted", identity_param,
                 [f"ruled surface between curves without a common rational form: B-spline fitted at "
                  f"{fitted.samples[0]} x {fitted.samples[1]} samples, deviation {fitted.deviation:.3g} "
                  f"(tolerance {tol:.3g})"], size=size, geom=fitted.geom, vbreaks=vb)


def linear_coons(s, tol) -> Built:
    """LinearCoons of polynomial boundaries as an exact B-spline: the Boolean sum
    ruled_w(P(u,0), P(u,1)) + ruled_u(P(0,w), P(1,w)) - bilinear(corners), made compatible."""
    spl = [KC.polynomial_spline(c) for c in (s.c_u0, s.c_u1, s.c_0w, s.c_1w)]
    pts = np.concatenate([c.evaluate(np.linspace(*c.domain, 33)) for c in (s.c_u0, s.c_u1, s.c_0w, s.c_1w)])
    size = _size(pts)
    if any(x is None or x.weights is not None for x in spl):
        fitted = F.fit_patch(s, (0.0, 1.0), (0.0, 1.0), degree_u=3, degree_v=3, tol=tol)
        return Built(K.face_from_surface(fitted.geom, 1e-7), False, float(tol), "coons-linear-fitted",
                     identity_param, [f"Coons patch with non-polynomial boundaries: B-spline fitted at "
                                      f"{fitted.samples[0]} x {fitted.samples[1]} samples, deviation "
                                      f"{fitted.deviation:.3g}"], size=size)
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
    with K.kernel("Geom_BSplineSurface compatibility"):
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
        nets = []
        for x in surfs:
            nets.append(np.array([[[x.Pole(i, j).X(), x.Pole(i, j).Y(), x.Pole(i, j).Z()]
                                   for j in range(1, x.NbVPoles() + 1)] for i in range(1, x.NbUPoles() + 1)]))
        if not (nets[0].shape == nets[1].shape == nets[2].shape):
            raise KernelError("Coons compatibility", f"incompatible nets {[n.shape for n in nets]}")
        total = nets[0] + nets[1] - nets[2]
        res = surfs[0]
        for i in range(total.shape[0]):
            for j in range(total.shape[1]):
                res.SetPole(i + 1, j + 1, K.pnt(total[i, j]))
    return Built(K.face_from_surface(res, 1e-7), True, 0.0, "coons-linear", identity_param, size=size)


def bicubic_coons(s) -> Built:
    b = bezier_surface(s.bezier_net(), kind="coons-bicubic")
    return b


def elliptic_cone(s) -> Built:
    """Exact ruled NURBS (Eq. 6-32): the rational ellipse [a cos w, b sin w, c] (four exact rational
    quadratic quarter arcs) with its poles scaled by u about the apex for the rows u = lo, hi --
    every ruling is the line from the apex through the ellipse. Degree 1 in u, exact."""
    from ..analytic.curves import Ellipse
    spl, _ = KC.rational_spline(Ellipse(s.a, s.b, center=(0.0, 0.0, s.c)))
    ell, w, knots, d = spl.poles, spl.weights, spl.knots, spl.degree
    lo, hi = s.u_range
    net = np.stack([lo * ell, hi * ell])
    weights = np.stack([w, w])
    g = bspline_geom(net, weights, np.array([lo, lo, hi, hi]), knots, 1, d)
    with K.kernel("BRepBuilderAPI_MakeFace"):
        f = K.face_from_surface(g, 1e-7)
    size = _size(net)
    return Built(f, True, 0.0, "elliptic-cone", None, size=size)


def triaxial_ellipsoid(s) -> Built:
    """A unit sphere about x (revolved exact semicircle) mapped by diag(a, b, c): the affine image
    of the sphere's exact NURBS is exact (poles mapped, weights kept)."""
    with K.kernel("sphere"):
        circ = Geom_Circle(K.ax2(np.zeros(3), np.array([0, 0, 1.0]), np.array([1.0, 0, 0])), 1.0)
    e = K.edge(circ, 0.0, np.pi)
    closing = KC._line_piece([-1.0, 0, 0], [1.0, 0, 0], 0.0, 1.0).edge()
    face = K.planar_face(K.wire([e, closing]))
    with K.kernel("BRepPrimAPI_MakeRevol"):
        sh = K.done(BRepPrimAPI_MakeRevol(face, K.ax1(np.zeros(3), np.array([1.0, 0, 0])), 2 * np.pi, True),
                    "BRepPrimAPI_MakeRevol")
    sol = K.first(sh, TopAbs_SOLID)
    m = np.diag([s.a, s.b, s.c, 1.0])
    shape = K.transform_shape(sol, m)
    return Built(shape, True, 0.0, "ellipsoid-triaxial", None, size=2 * max(s.a, s.b, s.c))
