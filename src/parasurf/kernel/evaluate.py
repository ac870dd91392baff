"""Bulk evaluation of OpenCascade face geometry in numpy, and fast foot-point projection.

Private helper of :mod:`parasurf.check`; together with it, the only place outside
``parasurf.brep`` that imports OCP.

Why it exists: an OCP call from Python costs 0.5-5 µs (a projection on a B-spline surface
much more), so a per-point loop cannot project 10,000 points in 50 ms. Here the face's own
``Geom_Surface`` is read once (its frame and radii, or its poles, knots and weights) and then
evaluated in numpy for all points at once:

* elementary surfaces (plane, cylinder, cone, sphere, torus) with their exact formulas
  (those of ``ElSLib``), and the foot point in closed form;
* B-spline and Bézier surfaces (rational too), surfaces of revolution and of linear extrusion
  whose basis curve is a line, circle, ellipse, parabola, hyperbola, B-spline or Bézier curve
  (trimmed or not), with exact first and
  second derivatives; the foot point by a damped Newton iteration on |S(U, V) - P|^2, seeded
  by the caller's parameters or by the nearest point of a grid on the face (k-d tree).

What is verified by the kernel: :mod:`parasurf.check` re-evaluates every foot point with
``GeomLProp_SLProps`` (point, normal, curvature) and measures the distance from the kernel's
point, so distances are the kernel's; the numpy evaluation only chooses the parameters. A
wrong numpy evaluation could therefore only make a distance too large (a point on the face that
is not the nearest), never too small. Where the kernel's normal says the found point is not a
true foot point, the check falls back to OCP's own unseeded projection.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from OCP.BRep import BRep_Tool
from OCP.BRepTools import BRepTools
from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.GeomAdaptor import GeomAdaptor_Surface, GeomAdaptor_Curve
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS

from ..analytic import basis as _basis

__all__: list[str] = []

_TWO_PI = 2.0 * np.pi


def _xyz(v) -> np.ndarray:
    return np.array([v.X(), v.Y(), v.Z()], dtype=float)


def faces_of(shape) -> list:
    """The TopoDS_Face objects of ``shape`` in exploration order."""
    out = []
    exp = TopExp_Explorer(shape, TopAbs_FACE)
    while exp.More():
        out.append(TopoDS.Face_s(exp.Current()))
        exp.Next()
    return out


# ---------------------------------------------------------------------------
# B-spline evaluation (poles, flat knots, weights) with derivatives
# ---------------------------------------------------------------------------
def _array1(arr) -> np.ndarray:
    return np.array([arr.Value(i) for i in range(arr.Lower(), arr.Upper() + 1)], dtype=float)


def _local(knots: np.ndarray, degree: int, t: np.ndarray, nder: int):
    n = knots.shape[0] - degree - 1
    t = np.clip(t, knots[degree], knots[n])
    span = _basis.find_span(knots, degree, n, t)
    return span, _basis.local_basis(knots, degree, t, span, nder)


class _BSplineCurveEval:
    """Exact numpy evaluation of a Geom_BSplineCurve (made non-periodic first)."""

    def __init__(self, curve):
        c = curve.Copy()
        if c.IsPeriodic():
            c.SetNotPeriodic()
        self.degree = c.Degree()
        self.knots = _array1(c.KnotSequence())
        n = c.NbPoles()
        self.poles = np.array([_xyz(c.Pole(i)) for i in range(1, n + 1)])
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
            rational = s.IsURational() or s.IsVRational()
        else:
            s = surf.Copy()
            if s.IsUPeriodic():
                s.SetUNotPeriodic()
            if s.IsVPeriodic():
                s.SetVNotPeriodic()
            self.du, self.dv = s.UDegree(), s.VDegree()
            self.ku = _array1(s.UKnotSequence())
            self.kv = _array1(s.VKnotSequence())
            rational = s.IsURational() or s.IsVRational()
        nu, nv = s.NbUPoles(), s.NbVPoles()
        self.poles = np.array([[_xyz(s.Pole(i, j)) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
        if rational:
            self.weights = np.array([[s.Weight(i, j) for j in range(1, nv + 1)] for i in range(1, nu + 1)])
            self.hom = np.concatenate([self.poles * self.weights[..., None], self.weights[..., None]], axis=-1)
        else:
            self.weights = None
            self.hom = self.poles

    def __call__(self, U: np.ndarray, V: np.ndarray, nder: int = 2):
        su, bu = _local(self.ku, self.du, U, nder)
        sv, bv = _local(self.kv, self.dv, V, nder)
        iu = su[:, None] - self.du + np.arange(self.du + 1)
        iv = sv[:, None] - self.dv + np.arange(self.dv + 1)
        net = self.hom[iu[:, :, None], iv[:, None, :]]            # (N, p+1, q+1, c)
        orders = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)][: (1 if nder == 0 else 3 if nder == 1 else 6)]
        # contract v first, once per v-derivative order, then u (two 2-operand contractions are
        # much faster than one 3-operand einsum)
        tv = {b: np.matmul(bv[b][:, None, None, :], net)[:, :, 0, :] for b in sorted({o[1] for o in orders})}
        h = {(a, b): np.matmul(bu[a][:, None, :], tv[b])[:, 0, :] for a, b in orders}
        if self.weights is None:
            return [h[o] for o in orders]
        return _rational_surface(h, orders)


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
def _curve_eval(curve) -> Callable | None:
    """A numpy evaluator t -> [C, C', C''] of a Geom_Curve, or None when unsupported."""
    ad = GeomAdaptor_Curve(curve)
    kind = ad.GetType()
    if kind == GeomAbs_CurveType.GeomAbs_Line:
        lin = ad.Line()
        o, d = _xyz(lin.Location()), _xyz(lin.Direction())
        return lambda t, nder=2: [o + t[:, None] * d, np.broadcast_to(d, (t.shape[0], 3)), np.zeros((t.shape[0], 3))]
    if kind in (GeomAbs_CurveType.GeomAbs_Circle, GeomAbs_CurveType.GeomAbs_Ellipse):
        if kind == GeomAbs_CurveType.GeomAbs_Circle:
            c = ad.Circle()
            r1 = r2 = c.Radius()
        else:
            c = ad.Ellipse()
            r1, r2 = c.MajorRadius(), c.MinorRadius()
        pos = c.Position()
        o, x, y = _xyz(pos.Location()), _xyz(pos.XDirection()), _xyz(pos.YDirection())

        def ell(t, nder=2):
            ct, st = np.cos(t)[:, None], np.sin(t)[:, None]
            return [o + r1 * ct * x + r2 * st * y, -r1 * st * x + r2 * ct * y, -r1 * ct * x - r2 * st * y]
        return ell
    if kind == GeomAbs_CurveType.GeomAbs_Parabola:
        c = ad.Parabola()
        pos, f = c.Position(), c.Focal()
        o, x, y = _xyz(pos.Location()), _xyz(pos.XDirection()), _xyz(pos.YDirection())

        def parab(t, nder=2):
            # ElCLib: P = O + t^2 / (4 f) X + t Y
            tt = t[:, None]
            return [o + tt * tt / (4 * f) * x + tt * y, tt / (2 * f) * x + y,
                    np.broadcast_to(x / (2 * f), (t.shape[0], 3))]
        return parab
    if kind == GeomAbs_CurveType.GeomAbs_Hyperbola:
        c = ad.Hyperbola()
        pos, r1, r2 = c.Position(), c.MajorRadius(), c.MinorRadius()
        o, x, y = _xyz(pos.Location()), _xyz(pos.XDirection()), _xyz(pos.YDirection())

        def hyp(t, nder=2):
            # ElCLib: P = O + R1 cosh t X + R2 sinh t Y
            ch, sh = np.cosh(t)[:, None], np.sinh(t)[:, None]
            return [o + r1 * ch * x + r2 * sh * y, r1 * sh * x + r2 * ch * y, r1 * ch * x + r2 * sh * y]
        return hyp
    if kind == GeomAbs_CurveType.GeomAbs_BSplineCurve:
        return _BSplineCurveEval(ad.BSpline())
    if kind == GeomAbs_CurveType.GeomAbs_BezierCurve:
        from OCP.GeomConvert import GeomConvert
        return _BSplineCurveEval(GeomConvert.CurveToBSplineCurve_s(ad.Bezier()))
    return None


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
        Axis-aligned bounding box (``BRepBndLib.AddOptimal`` on the geometry).
    evaluate : callable or None
        (U, V, nder) -> [S, S_U, S_V, S_UU, S_UV, S_VV] (first 1, 3 or 6 entries), each (N, 3).
    foot : callable or None
        Closed-form foot-point parameters P (N, 3) -> (U, V) for elementary surfaces.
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
    _grid: tuple | None = field(default=None, repr=False)


def _frame(pos):
    return _xyz(pos.Location()), _xyz(pos.XDirection()), _xyz(pos.YDirection()), _xyz(pos.Direction())


def _local_coords(P, o, x, y, z):
    d = P - o
    return d @ x, d @ y, d @ z


def _elementary(ad, kind):
    """Exact formulas (ElSLib) and closed-form foot points for elementary surfaces."""
    zeros = lambda n: np.zeros((n, 3))
    if kind == "plane":
        o, x, y, z = _frame(ad.Plane().Position())

        def ev(U, V, nder=2):
            n = U.shape[0]
            out = [o + U[:, None] * x + V[:, None] * y, np.broadcast_to(x, (n, 3)), np.broadcast_to(y, (n, 3))]
            return (out + [zeros(n)] * 3)[: (1, 3, 6)[min(nder, 2)]]

        def foot(P):
            a, b, _ = _local_coords(P, o, x, y, z)
            return a, b
        return ev, foot
    if kind == "cylinder":
        g = ad.Cylinder()
        o, x, y, z = _frame(g.Position())
        R = g.Radius()

        def ev(U, V, nder=2):
            c, s = np.cos(U)[:, None], np.sin(U)[:, None]
            e, de = c * x + s * y, -s * x + c * y
            n = U.shape[0]
            out = [o + R * e + V[:, None] * z, R * de, np.broadcast_to(z, (n, 3)), -R * e, zeros(n), zeros(n)]
            return out[: (1, 3, 6)[min(nder, 2)]]

        def foot(P):
            a, b, h = _local_coords(P, o, x, y, z)
            return np.arctan2(b, a), h
        return ev, foot
    if kind == "cone":
        g = ad.Cone()
        o, x, y, z = _frame(g.Position())
        R, al = g.RefRadius(), g.SemiAngle()
        sa, ca = np.sin(al), np.cos(al)

        def ev(U, V, nder=2):
            c, s = np.cos(U)[:, None], np.sin(U)[:, None]
            e, de = c * x + s * y, -s * x + c * y
            r = (R + V * sa)[:, None]
            n = U.shape[0]
            out = [o + r * e + (V * ca)[:, None] * z, r * de, sa * e + ca * z, -r * e, sa * de, zeros(n)]
            return out[: (1, 3, 6)[min(nder, 2)]]

        def foot(P):
            a, b, h = _local_coords(P, o, x, y, z)
            rho = np.hypot(a, b)
            return np.arctan2(b, a), (rho - R) * sa + h * ca
        return ev, foot
    if kind == "sphere":
        g = ad.Sphere()
        o, x, y, z = _frame(g.Position())
        R = g.Radius()

        def ev(U, V, nder=2):
            cu, su = np.cos(U)[:, None], np.sin(U)[:, None]
            cv, sv = np.cos(V)[:, None], np.sin(V)[:, None]
            e, de = cu * x + su * y, -su * x + cu * y
            out = [o + R * cv * e + R * sv * z, R * cv * de, -R * sv * e + R * cv * z,
                   -R * cv * e, -R * sv * de, -R * cv * e - R * sv * z]
            return out[: (1, 3, 6)[min(nder, 2)]]

        def foot(P):
            a, b, h = _local_coords(P, o, x, y, z)
            return np.arctan2(b, a), np.arctan2(h, np.hypot(a, b))
        return ev, foot
    if kind == "torus":
        g = ad.Torus()
        o, x, y, z = _frame(g.Position())
        R, r = g.MajorRadius(), g.MinorRadius()

        def ev(U, V, nder=2):
            cu, su = np.cos(U)[:, None], np.sin(U)[:, None]
            cv, sv = np.cos(V)[:, None], np.sin(V)[:, None]
            e, de = cu * x + su * y, -su * x + cu * y
            rr = R + r * cv
            out = [o + rr * e + r * sv * z, rr * de, -r * sv * e + r * cv * z,
                   -rr * e, -r * sv * de, -r * cv * e - r * sv * z]
            return out[: (1, 3, 6)[min(nder, 2)]]

        def foot(P):
            a, b, h = _local_coords(P, o, x, y, z)
            return np.arctan2(b, a), np.arctan2(h, np.hypot(a, b) - R)
        return ev, foot
    raise AssertionError(kind)


def _unwrap(surf):
    """The basis surface under any Geom_RectangularTrimmedSurface wrappers."""
    while type(surf).__name__ == "Geom_RectangularTrimmedSurface":
        surf = surf.BasisSurface()
    return surf


def _revolution_eval(surf):
    surf = _unwrap(surf)
    axis = surf.Axis()
    A, d = _xyz(axis.Location()), _xyz(axis.Direction())
    cev = _curve_eval(surf.BasisCurve())
    if cev is None:
        return None

    # an orthonormal frame (d, e1, e2) with d x e1 = e2: rotating by U about d maps
    # a d + b1 e1 + b2 e2 to a d + (b1 cos U - b2 sin U) e1 + (b1 sin U + b2 cos U) e2
    e1 = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    F = np.array([d, e1, e2])

    def rot(v, cu, su, k=0):
        # k-th U derivative of the rotated vectors v (N, 3); the axial part only for k = 0
        a, b1, b2 = (v @ F.T).T
        c, s_ = cu[:, 0], su[:, 0]
        if k == 0:
            x, y, ax = b1 * c - b2 * s_, b1 * s_ + b2 * c, a
        elif k == 1:
            x, y, ax = -b1 * s_ - b2 * c, b1 * c - b2 * s_, 0.0 * a
        else:
            x, y, ax = -b1 * c + b2 * s_, -b1 * s_ - b2 * c, 0.0 * a
        return np.stack([ax, x, y], axis=1) @ F

    def ev(U, V, nder=2):
        C = cev(V, min(nder, 2))
        c = C[0] - A
        cu, su = np.cos(U)[:, None], np.sin(U)[:, None]
        S = A + rot(c, cu, su)
        if nder == 0:
            return [S]
        if nder == 1:
            return [S, rot(c, cu, su, 1), rot(C[1], cu, su)]
        return [S, rot(c, cu, su, 1), rot(C[1], cu, su),
                rot(c, cu, su, 2), rot(C[1], cu, su, 1), rot(C[2], cu, su)]
    ev.breaks = ([], list(getattr(cev, "knots", [])))
    return ev


def _extrusion_eval(surf):
    surf = _unwrap(surf)
    D = _xyz(surf.Direction())
    cev = _curve_eval(surf.BasisCurve())
    if cev is None:
        return None

    def ev(U, V, nder=2):
        C = cev(U, min(nder, 2))
        C = C + [np.zeros((U.shape[0], 3))] * (3 - len(C))
        n = U.shape[0]
        out = [C[0] + V[:, None] * D, C[1], np.broadcast_to(D, (n, 3)), C[2], np.zeros((n, 3)), np.zeros((n, 3))]
        return out[: (1, 3, 6)[min(nder, 2)]]
    ev.breaks = (list(getattr(cev, "knots", [])), [])
    return ev


_KINDS = {
    GeomAbs_SurfaceType.GeomAbs_Plane: "plane",
    GeomAbs_SurfaceType.GeomAbs_Cylinder: "cylinder",
    GeomAbs_SurfaceType.GeomAbs_Cone: "cone",
    GeomAbs_SurfaceType.GeomAbs_Sphere: "sphere",
    GeomAbs_SurfaceType.GeomAbs_Torus: "torus",
    GeomAbs_SurfaceType.GeomAbs_BSplineSurface: "bspline",
    GeomAbs_SurfaceType.GeomAbs_BezierSurface: "bezier",
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfRevolution: "revolution",
    GeomAbs_SurfaceType.GeomAbs_SurfaceOfExtrusion: "extrusion",
}


def face_geometry(face) -> FaceGeom:
    """Read ``face`` once for bulk numpy evaluation (see :class:`FaceGeom`)."""
    surf = BRep_Tool.Surface_s(face)
    ad = GeomAdaptor_Surface(surf)
    kind = _KINDS.get(ad.GetType(), str(ad.GetType()).split(".")[-1])
    bounds = np.array(BRepTools.UVBounds_s(face), dtype=float)
    periodic = (bool(surf.IsUPeriodic()), bool(surf.IsVPeriodic()))
    periods = (surf.UPeriod() if periodic[0] else 0.0, surf.VPeriod() if periodic[1] else 0.0)
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(face, box, False, False)
    xmin, ymin, zmin, xmax, ymax, zmax = box.Get()
    fg = FaceGeom(face, surf, kind, bounds, periodic, periods,
                  np.array([[xmin, ymin, zmin], [xmax, ymax, zmax]]))
    try:
        if kind in ("plane", "cylinder", "cone", "sphere", "torus"):
            fg.evaluate, fg.foot = _elementary(ad, kind)
        elif kind == "bspline":
            fg.evaluate = _BSplineSurfaceEval(ad.BSpline())
        elif kind == "bezier":
            fg.evaluate = _BSplineSurfaceEval(ad.Bezier(), bezier=True)
        elif kind == "revolution":
            fg.evaluate = _revolution_eval(surf)
        elif kind == "extrusion":
            fg.evaluate = _extrusion_eval(surf)
    except Exception:  # noqa: BLE001 - unsupported geometry falls back to the kernel's projection
        fg.evaluate, fg.foot = None, None
    return fg


# ---------------------------------------------------------------------------
# projection
# ---------------------------------------------------------------------------
def box_distance(P: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Distance from points (N, 3) to an axis-aligned box (2, 3); 0 inside."""
    d = np.maximum(np.maximum(box[0] - P, P - box[1]), 0.0)
    return np.linalg.norm(d, axis=-1)


def _wrap_clip(fg: FaceGeom, U: np.ndarray, V: np.ndarray):
    """Bring parameters into the face's UV rectangle: wrap periodic ones, clip the rest.

    Returns U, V and a boolean mask of points that had to be clipped (foot outside the face).
    """
    umin, umax, vmin, vmax = fg.bounds
    out = []
    clipped = np.zeros(U.shape, dtype=bool)
    for x, lo, hi, per, T in ((U, umin, umax, fg.periodic[0], fg.periods[0]),
                              (V, vmin, vmax, fg.periodic[1], fg.periods[1])):
        eps = 1e-12 * max(1.0, abs(lo), abs(hi))
        if per and T > 0:
            x = lo + np.mod(x - lo, T)
            # a value just below lo wraps to lo + T; bring it back when that is outside the face
            x = np.where((x > hi + eps) & (lo + T - x < x - hi), x - T, x)
        c = np.clip(x, lo, hi)
        clipped |= np.abs(c - x) > eps * 10
        out.append(c)
    return out[0], out[1], clipped


def _face_grid(fg: FaceGeom, n: int = 65):
    if fg._grid is None:
        from scipy.spatial import cKDTree
        umin, umax, vmin, vmax = fg.bounds
        us, vs = np.linspace(umin, umax, n), np.linspace(vmin, vmax, n)
        UU, VV = np.meshgrid(us, vs, indexing="ij")
        pts = fg.evaluate(UU.ravel(), VV.ravel(), 0)[0]
        fg._grid = (cKDTree(pts), UU.ravel(), VV.ravel())
    return fg._grid


def project(fg: FaceGeom, P: np.ndarray, seeds: tuple[np.ndarray, np.ndarray] | None, size: float,
            max_iter: int = 30):
    """Foot-point parameters of points ``P`` (N, 3) on face ``fg`` (numpy only).

    Returns
    -------
    U, V : (N,) float
    dist : (N,) float
        |P - S(U, V)| with the numpy evaluation.
    clipped : (N,) bool
        The unconstrained foot lies outside the face's UV rectangle (the point returned is on
        the face boundary, so ``dist`` is an upper bound of the distance to the face).
    converged : (N,) bool
        Newton converged (always True for closed-form feet).
    """
    n = P.shape[0]
    if fg.foot is not None:
        U, V = fg.foot(P)
        U, V, clipped = _wrap_clip(fg, U, V)
        S = fg.evaluate(U, V, 0)[0]
        return U, V, np.linalg.norm(P - S, axis=-1), clipped, np.ones(n, dtype=bool)
    if seeds is not None:
        U, V, _ = _wrap_clip(fg, np.asarray(seeds[0], float), np.asarray(seeds[1], float))
        U, V = U.copy(), V.copy()
        grid_pending = True           # decided after the first iteration, from its residuals
    else:
        tree, gu, gv = _face_grid(fg)
        _, idx = tree.query(P)
        U, V = gu[idx].copy(), gv[idx].copy()
        grid_pending = False
    converged = np.zeros(n, dtype=bool)
    S_final = np.empty((n, 3))
    active = np.arange(n)
    # Newton converges quadratically: after a step of length delta the error left is about
    # kappa delta^2 (kappa ~ 10 / size for a reasonable patch), so delta <= 1e-9 size leaves
    # ~1e-17 size -- the kernel's foot-point test in cross_check re-verifies every point.
    step_tol = 1e-9 * max(size, 1e-300)
    for _ in range(max_iter):
        if active.size == 0:
            break
        u, v, p = U[active], V[active], P[active]
        S, Su, Sv, Suu, Suv, Svv = fg.evaluate(u, v, 2)
        r = S - p
        if grid_pending:
            # seeds farther than 1e-6 of the size from their point also try the grid
            grid_pending = False
            d_seed = np.linalg.norm(r, axis=-1)
            doubt = np.nonzero(~(d_seed <= 1e-6 * size))[0]
            if doubt.size:
                tree, gu, gv = _face_grid(fg)
                _, idx = tree.query(p[doubt])
                ug, vg = gu[idx], gv[idx]
                d_grid = np.linalg.norm(fg.evaluate(ug, vg, 0)[0] - p[doubt], axis=-1)
                better = doubt[d_grid < d_seed[doubt]]
                if better.size:
                    # restart those from the grid point (their Newton step at the seed is dropped)
                    U[active[better]], V[active[better]] = gu[idx][d_grid < d_seed[doubt]], gv[idx][d_grid < d_seed[doubt]]
                    keep = np.ones(active.size, dtype=bool)
                    keep[better] = False
                    restart = active[better]
                    active, u, v, p = active[keep], u[keep], v[keep], p[keep]
                    S, Su, Sv, Suu, Suv, Svv, r = (x[keep] for x in (S, Su, Sv, Suu, Suv, Svv, r))
                else:
                    restart = np.empty(0, dtype=int)
            else:
                restart = np.empty(0, dtype=int)
        else:
            restart = np.empty(0, dtype=int)
        gu_, gv_ = np.einsum("ij,ij->i", Su, r), np.einsum("ij,ij->i", Sv, r)
        guu, guv, gvv = (np.einsum("ij,ij->i", Su, Su), np.einsum("ij,ij->i", Su, Sv),
                         np.einsum("ij,ij->i", Sv, Sv))
        a = guu + np.einsum("ij,ij->i", r, Suu)
        b = guv + np.einsum("ij,ij->i", r, Suv)
        c = gvv + np.einsum("ij,ij->i", r, Svv)
        det = a * c - b * b
        # Gauss-Newton where the full Hessian is not positive definite (far from the foot)
        bad = (det <= 0) | (a <= 0)
        a, b, c = np.where(bad, guu, a), np.where(bad, guv, b), np.where(bad, gvv, c)
        lam = 1e-14 * (guu + gvv) + 1e-300   # damping keeps poles (|S_U| = 0) solvable
        a, c = a + lam, c + lam
        det = a * c - b * b
        du = -(c * gu_ - b * gv_) / det
        dv = -(a * gv_ - b * gu_) / det
        nu, nv, _ = _wrap_clip(fg, u + du, v + dv)
        step_u, step_v = nu - u, nv - v
        # a step across the seam of a periodic direction is short, not a whole period
        if fg.periodic[0] and fg.periods[0] > 0:
            step_u = np.mod(step_u + 0.5 * fg.periods[0], fg.periods[0]) - 0.5 * fg.periods[0]
        if fg.periodic[1] and fg.periods[1] > 0:
            step_v = np.mod(step_v + 0.5 * fg.periods[1], fg.periods[1]) - 0.5 * fg.periods[1]
        move = np.sqrt(guu) * np.abs(step_u) + np.sqrt(gvv) * np.abs(step_v)
        U[active], V[active] = nu, nv
        done = move <= step_tol
        # the point after a converged step, to first order (error ~ kappa step^2 <= 1e-17 size);
        # it only ranks faces: cross_check re-evaluates every foot with the kernel
        S_final[active[done]] = (S + Su * step_u[:, None] + Sv * step_v[:, None])[done]
        converged[active[done]] = True
        active = np.concatenate([active[~done], restart])
    U, V, clipped = _wrap_clip(fg, U, V)
    # a foot that Newton pushed against the boundary is clipped too
    umin, umax, vmin, vmax = fg.bounds
    eps_u, eps_v = 1e-12 * max(1.0, abs(umin), abs(umax)), 1e-12 * max(1.0, abs(vmin), abs(vmax))
    on_edge = np.zeros(n, dtype=bool)
    if not fg.periodic[0]:
        on_edge |= (U <= umin + eps_u) | (U >= umax - eps_u)
    if not fg.periodic[1]:
        on_edge |= (V <= vmin + eps_v) | (V >= vmax - eps_v)
    rest = np.nonzero(~converged)[0]
    if rest.size:
        S_final[rest] = fg.evaluate(U[rest], V[rest], 0)[0]
    return U, V, np.linalg.norm(P - S_final, axis=-1), clipped | on_edge, converged


# ---------------------------------------------------------------------------
# integrals over a face's UV rectangle
# ---------------------------------------------------------------------------
def face_breaks(fg: FaceGeom) -> tuple[list[float], list[float]]:
    """Interior knots of the face's geometry inside its UV rectangle (panel edges for quadrature)."""
    umin, umax, vmin, vmax = fg.bounds
    ev = fg.evaluate
    if isinstance(ev, _BSplineSurfaceEval):
        bu, bv = list(ev.ku), list(ev.kv)
    else:
        bu, bv = getattr(ev, "breaks", ([], []))

    def inside(b, lo, hi):
        eps = 1e-12 * max(1.0, abs(lo), abs(hi))
        return sorted({float(x) for x in b if lo + eps < x < hi - eps})
    return inside(bu, umin, umax), inside(bv, vmin, vmax)


def face_integrals(fg: FaceGeom, converged: float = 1e-14, max_nodes: int = 8192,
                   max_points: int = 1 << 22) -> tuple[float, float, np.ndarray]:
    """Area, flux ∬ S . (S_U x S_V) dU dV and vector ∬ S_U x S_V dU dV over the UV rectangle.

    The flux about another centre c is ``flux - c . vector``. Composite 16-node Gauss-Legendre
    on panels aligned with the geometry's knots (one panel per span to start where there are
    many spans, else two), each direction doubled in turn until the change is at most
    ``converged`` times the integral of the absolute integrand (as
    :func:`parasurf.analytic.measure.area`). Valid as the face's integrals only when the face is
    not trimmed inside its UV rectangle (see :func:`is_untrimmed`). The flux is for the
    parametric normal S_U x S_V; the face orientation is the caller's. Cached on ``fg``.
    Raises RuntimeError when the node caps are reached.
    """
    cached = getattr(fg, "_integrals", None)
    if cached is not None:
        return cached
    from ..analytic.measure import _graded_breaks, _refine, _rule
    umin, umax, vmin, vmax = (float(x) for x in fg.bounds)
    bu, bv = face_breaks(fg)

    def normal_length(uu, vv):
        _, su, sv = fg.evaluate(uu.ravel(), vv.ravel(), 1)
        return np.linalg.norm(np.cross(su, sv), axis=-1).reshape(uu.shape)

    gu, gv = _graded_breaks(normal_length, (umin, umax), (vmin, vmax))
    eu, ev = 1e-12 * max(1.0, abs(umin), abs(umax)), 1e-12 * max(1.0, abs(vmin), abs(vmax))
    bu = sorted({x for x in bu + gu if umin + eu < x < umax - eu})
    bv = sorted({x for x in bv + gv if vmin + ev < x < vmax - ev})
    centre = 0.5 * (fg.box[0] + fg.box[1])     # for conditioning; shifted back below

    def est(pu, pv):
        us, wu = _rule(umin, umax, bu, pu)
        vs, wv = _rule(vmin, vmax, bv, pv)
        out, vec = np.zeros(3), np.zeros(3)
        step = max(1, (1 << 17) // vs.size)      # rows per block: memory stays bounded
        for i in range(0, us.size, step):
            UU, VV = np.meshgrid(us[i:i + step], vs, indexing="ij")
            S, Su, Sv = fg.evaluate(UU.ravel(), VV.ravel(), 1)
            n = np.cross(Su, Sv)
            a = np.linalg.norm(n, axis=-1).reshape(UU.shape)
            f = np.einsum("ij,ij->i", S - centre, n).reshape(UU.shape)
            w = wu[i:i + step]
            out += [w @ a @ wv, w @ f @ wv, w @ np.abs(f) @ wv]
            vec += np.outer(w, wv).ravel() @ n
        return out, vec

    start = (1 if len(bu) >= 3 else 2, 1 if len(bv) >= 3 else 2)
    (cur, vec), ok = _refine(est, start, (len(bu) + 1, len(bv) + 1),
                             lambda old, new: (abs(new[0][0] - old[0][0]) <= converged * abs(new[0][0])
                                               and abs(new[0][1] - old[0][1]) <= converged * max(new[0][2], 1e-300)),
                             max_nodes=max_nodes, max_points=max_points)
    if not ok:
        raise RuntimeError("face quadrature did not converge")
    out = (float(cur[0]), float(cur[1] + centre @ vec), vec)
    fg._integrals = out
    return out


def is_untrimmed(fg: FaceGeom) -> bool:
    """True when the face is its whole UV rectangle: one wire whose edges' p-curves all run on
    the rectangle's sides (iso-lines U = umin/umax, V = vmin/vmax), checked at 7 points each."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve2d
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_WIRE
    from OCP.TopoDS import TopoDS as TD
    umin, umax, vmin, vmax = fg.bounds
    eu, ev = 1e-9 * max(1.0, umax - umin), 1e-9 * max(1.0, vmax - vmin)
    wires = TopExp_Explorer(fg.face, TopAbs_WIRE)
    n_wires = 0
    while wires.More():
        n_wires += 1
        wires.Next()
    if n_wires != 1:
        return False
    exp = TopExp_Explorer(fg.face, TopAbs_EDGE)
    while exp.More():
        edge = TD.Edge_s(exp.Current())
        exp.Next()
        try:
            c2d = BRepAdaptor_Curve2d(edge, fg.face)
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
