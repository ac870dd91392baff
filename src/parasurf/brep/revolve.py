"""Surfaces of revolution (and the quadrics that are revolutions) as exact B-rep.

The profile becomes exact kernel edges (:mod:`.curves`) and is revolved with
``BRepPrimAPI_MakeRevol``; OpenCascade's sweep recognises lines and circles and
produces Geom_CylindricalSurface / Geom_ConicalSurface / Geom_Plane /
Geom_SphericalSurface / Geom_ToroidalSurface for them, and a Geom_SurfaceOfRevolution
of the exact curve (ellipse, parabola, hyperbola, Bézier, B-spline) otherwise.

Refusal rule (checked on samples before any kernel call)
--------------------------------------------------------
Let w(t) = P(t) - a0, a(t) = w . n the axial position and r(t) = |w - a n| the radius.

* Coplanar profile (the profile lies in a plane through the axis): with s(t) the signed
  distance from the axis in that plane, the profile **crosses the axis** when s takes both
  signs; it **touches** the axis when s = 0 at an interior point. Both are refused for a
  surface or solid ("auto"/True) because the two halves sweep intersecting surfaces (or
  pinch to a point); with ``solid=False`` a crossing profile is split at its crossings
  (roots of s by Brent's method), each arc revolved on its own (the kernel refuses a curve
  through the axis) and the pieces returned as one compound, flagged with a note (Ex. 6-3
  is such a self-intersecting surface). Touching at the ends is fine (it closes the surface
  at a pole). A straight span lying on the axis (a closed section that includes its axis
  segment) is not a touch: it revolves to nothing.
* Non-coplanar profile: the revolution is regular where r > 0 and the meridian
  (a(t), r(t)) moves, i.e. Q_t x Q_phi = r sqrt(a'^2 + r'^2) != 0. A profile is refused
  when its meridian stalls (sqrt(a'^2 + r'^2) <= 1e-9 |P'|: the profile runs along a circle
  of rotation there) or reverses inside a smooth span (the surface folds back over
  itself), or when it meets the axis at an interior point. So a skew line (hyperboloid of
  one sheet) and a radial line in a plane normal to the axis (a disc) are accepted; a
  circle centred on the axis in a plane normal to it (the revolution is that circle
  again) and an offset line in a plane normal to the axis (the annulus is swept twice)
  are refused.
* A profile lying on the axis is refused (the revolution has no area).

Solids: a full-turn revolution of a profile coplanar with the axis that is closed, or
starts and ends on the axis, encloses a volume ("auto" builds it); the planar face bounded by
the profile (and the axis segment between its ends) is revolved into a Solid. With
``solid=True`` any coplanar profile that does not cross the axis is capped, through any
angle: an open profile is closed by the radial segments from its ends to the axis and the
axis between them (the meridian region of ``analytic.solids``, whose revolution gives the
end discs of a cylinder or a cone), and a partial turn gets its two planar meridian caps.
A closed smooth profile (a full ellipse) is revolved as two half arcs, so that no face
closes on itself in both directions (such faces do not survive a STEP round trip). A
profile is cut where its tangent jumps (a spline's C0 knots): one face per smooth piece.

The meridian samples: 65 per smooth span (at least 9; more spans share 8 x 65), strictly
inside the spans for derivatives, plus the span ends.
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
from OCP.Geom import Geom_SurfaceOfRevolution

from ..analytic.surfaces.revolution import Revolution
from ..errors import KernelError
from ..kernel import convert, guard, topo
from . import curves, make, profiles
from .registry import Built, Request, construct

__all__: list[str] = []

_TWO_PI = 2.0 * np.pi
_KINDS = {
    "Sphere": "sphere", "Ellipsoid": "ellipsoid", "Torus": "torus", "Paraboloid": "paraboloid",
    "Hyperboloid": "hyperboloid-two-sheets", "HyperboloidOneSheet": "hyperboloid-one-sheet",
    "Cylinder": "cylinder", "Cone": "cone",
}


def breakpoints(curve) -> np.ndarray:
    """Parameters where the curve may lose smoothness (span ends), sorted, including the domain ends."""
    lo, hi = curve.domain
    return np.unique(np.r_[lo, hi, curve.breakpoints()].astype(np.float64))


def span_samples(curve, per_span: int = 65):
    """Samples strictly inside each smooth span (for derivatives) and the span index of each."""
    bp = breakpoints(curve)
    n_span = len(bp) - 1
    per = max(9, int(np.ceil(per_span * 8 / max(n_span, 8))))
    f = (np.arange(per) + 0.5) / per
    t = (bp[:-1, None] + (bp[1:] - bp[:-1])[:, None] * f[None, :])
    return t.ravel(), np.repeat(np.arange(n_span), per)


class Analysis:
    """What the refusal rule and the solid decision need to know about a profile and an axis.

    ``size`` is the profile's own bounding-box diagonal and ``eps = 1e-9 max(size, largest
    radius)`` the distance below which a point counts as on the axis.
    """

    def __init__(self, surface):
        prof = surface.profile
        self.a0 = np.asarray(surface.axis_point, dtype=np.float64)
        self.n = np.asarray(surface.axis_direction, dtype=np.float64)
        lo, hi = prof.domain
        t_int, span = span_samples(prof)
        t_all = np.unique(np.r_[lo, hi, t_int, breakpoints(prof)])
        p = prof.evaluate(t_all)
        ax, rv, r = self._cylindrical(p)
        self.size = float(np.linalg.norm(p.max(0) - p.min(0))) or float(np.max(np.abs(p))) or 1.0
        self.eps = 1e-9 * max(self.size, float(r.max()))
        self.t, self.points, self.axial, self.radius = t_all, p, ax, r
        ends = prof.evaluate(np.array([lo, hi]))
        self.closed = bool(np.linalg.norm(ends[1] - ends[0]) <= self.eps)
        self.ends_on_axis = bool(np.all(self._cylindrical(ends)[2] <= self.eps))
        self.full_turn = bool(surface.angle >= _TWO_PI * (1 - 1e-12))
        self.on_axis = bool(r.max() <= self.eps)
        self.crosses = False
        self.touch_t = None
        self.coplanar = False
        self.fold = None
        self.on_axis_spans = False
        if self.on_axis:
            return
        e1 = rv[int(np.argmax(r))] / r.max()
        self.coplanar = bool(np.all(np.abs(rv @ np.cross(self.n, e1)) <= self.eps))
        interior = (t_all > lo) & (t_all < hi)
        if self.coplanar:
            self._coplanar(prof, rv, e1, interior)
        else:
            self._skew(prof, r, interior, t_int, span)

    def _cylindrical(self, p: np.ndarray):
        """Axial position (N,), radial vector (N, 3) and radius (N,) of points (N, 3)."""
        w = p - self.a0
        ax = w @ self.n
        rv = w - ax[:, None] * self.n
        return ax, rv, np.linalg.norm(rv, axis=1)

    def _coplanar(self, prof, rv: np.ndarray, e1: np.ndarray, interior: np.ndarray) -> None:
        """Crossing and touching of a profile in a plane through the axis (signed distance s)."""
        t_all = self.t
        s = rv @ e1
        self.e1 = e1
        self.signed = s
        self.crosses = bool(s.min() < -self.eps and s.max() > self.eps)
        near = interior & (np.abs(s) <= self.eps)
        # a straight span lying on the axis (a closed profile that includes its axis segment)
        # revolves to nothing: it only closes the section, so it is not a pinch
        bp = breakpoints(prof)
        for a, b in zip(bp[:-1], bp[1:]):
            inside = (t_all >= a) & (t_all <= b)
            if np.all(np.abs(s[inside]) <= self.eps):
                near &= ~inside
                self.on_axis_spans = True
        if not self.crosses and np.any(near):
            self.touch_t = float(t_all[np.flatnonzero(near)[0]])

    def _skew(self, prof, r: np.ndarray, interior: np.ndarray, t_int: np.ndarray, span: np.ndarray) -> None:
        """Touching, stalling and folding of a profile not coplanar with the axis: the meridian
        (a(t), r(t)) must move (sqrt(a'^2 + r'^2) > 1e-9 |P'|) and not turn back inside a span."""
        near = interior & (r <= self.eps)
        if np.any(near):
            self.touch_t = float(self.t[np.flatnonzero(near)[0]])
        d1 = prof.derivative(t_int)
        _, rvw, rw = self._cylindrical(prof.evaluate(t_int))
        da = d1 @ self.n
        with np.errstate(invalid="ignore", divide="ignore"):
            dr = np.einsum("ij,ij->i", rvw, d1) / rw
        speed = np.linalg.norm(d1, axis=1)
        msp = np.hypot(da, dr)
        stall = msp <= 1e-9 * speed
        if np.any(stall):
            self.fold = float(t_int[np.flatnonzero(stall)[0]])
            return
        m = np.stack([da, dr], axis=1) / msp[:, None]
        same = span[1:] == span[:-1]
        rev = same & (np.einsum("ij,ij->i", m[1:], m[:-1]) < 0)
        if np.any(rev):
            self.fold = float(t_int[np.flatnonzero(rev)[0]])

    @property
    def closes(self) -> bool:
        """The revolution itself encloses a volume (what ``solid="auto"`` builds)."""
        return self.full_turn and self.can_solid and (self.closed or self.ends_on_axis)

    @property
    def can_solid(self) -> bool:
        """Planar caps can close it (what ``solid=True`` builds): a coplanar profile off the axis."""
        return self.coplanar and not self.crosses

    def closing(self, ends: np.ndarray) -> list:
        """The points (k, 3) from the profile's end back to its start along the radial segments and
        the axis (the meridian region's boundary), consecutive duplicates dropped; two radial
        segments at one axial position overlap, so the end and the start are then joined directly."""
        feet = self.a0 + ((ends - self.a0) @ self.n)[:, None] * self.n
        if np.linalg.norm(feet[1] - feet[0]) <= self.eps:
            path = [ends[1], ends[0]]
        else:
            path = [ends[1], feet[1], feet[0], ends[0]]
        out = [path[0]]
        for q in path[1:]:
            if np.linalg.norm(q - out[-1]) > self.eps:
                out.append(q)
        return out


def check(surface, solid, notes: list[str]) -> Analysis:
    """Apply the refusal rule of the module docstring; return the analysis."""
    name = type(surface).__name__
    if not curves.is_supported(surface.profile):
        curves.pieces(surface.profile)  # raises the ValueError naming the unsupported profile type
    an = Analysis(surface)
    if an.on_axis:
        raise ValueError(f"profile: the {type(surface.profile).__name__} profile of this {name} lies on the axis of "
                         "revolution; its revolution has no area")
    if an.crosses:
        if solid is False:
            notes.append("the profile crosses the axis: the surface self-intersects (built as requested with "
                         "solid=False; it cannot pass a validity cross-check)")
        else:
            raise ValueError(f"profile: the {type(surface.profile).__name__} profile of this {name} crosses the axis "
                             f"of revolution (through {an.a0.tolist()} along {an.n.tolist()}); its two sides sweep "
                             "intersecting surfaces. Pass solid=False to build the self-intersecting shell anyway")
    if an.touch_t is not None:
        raise ValueError(f"profile: the profile of this {name} touches the axis of revolution at the interior "
                         f"parameter t = {an.touch_t:.6g}; only its ends may lie on the axis (the surface would "
                         "pinch to a point there)")
    if an.fold is not None:
        raise ValueError(f"profile: the profile of this {name} is not coplanar with the axis and runs along a "
                         f"circle of rotation at t = {an.fold:.6g} (its meridian stalls or turns back), so the "
                         "revolution is degenerate (it folds over itself)")
    if solid is True and not an.can_solid:
        why = "the profile is not coplanar with the axis" if not an.coplanar else "the profile crosses the axis"
        raise ValueError(f"solid: a Solid was requested but this {name} cannot be capped with planar faces "
                         f"({why}); use thickness= to thicken it instead")
    return an


def _profile_edges(surface, an: Analysis, pcs: list, make_solid: bool):
    """The edge, wire or planar face to revolve."""
    if an.closed and len(pcs) == 1:
        # A closed smooth profile as two half edges: the revolved surface then has no face that
        # closes on itself in both directions, which STEP round trips (and other readers) need.
        p = pcs[0]
        um = 0.5 * (p.u0 + p.u1)
        edges = [make.edge(p.geom, p.u0, um), make.edge(p.geom, um, p.u1)]
    else:
        edges = [p.edge() for p in pcs]
    if make_solid:
        if not an.closed:
            lo, hi = surface.profile.domain
            path = an.closing(surface.profile.evaluate(np.array([lo, hi])))
            # segments on the axis revolve to nothing; radial ones to the end discs (or sectors)
            edges += [curves.line_piece(a, b, 0.0, 1.0).edge() for a, b in zip(path[:-1], path[1:])]
        return make.planar_face(make.wire(edges))
    return edges[0] if len(edges) == 1 else make.wire(edges)


def _curve_face_param(shape, pcs: list):
    """face_param of a one-piece profile revolved into one Geom_SurfaceOfRevolution face, else None."""
    if len(pcs) != 1 or pcs[0].to_kernel is None:
        return None
    lateral = [f for f in topo.faces(shape) if isinstance(BRep_Tool.Surface_s(f), Geom_SurfaceOfRevolution)]
    if len(lateral) != 1:
        return None
    f = pcs[0].to_kernel

    def face_param(t, phi):
        # Geom_SurfaceOfRevolution: U is the angle from the meridian (phi), V the curve parameter
        t, phi = np.broadcast_arrays(np.asarray(t, dtype=np.float64), np.asarray(phi, dtype=np.float64))
        return np.stack([phi, f(t)], axis=-1)
    return face_param


@construct.register
def build(surface: Revolution, request: Request) -> Built:
    """BRepPrimAPI_MakeRevol of the exact profile edges, after the refusal rule (module docstring)."""
    an = check(surface, request.solid, request.notes)
    make_solid = an.closes if request.solid == "auto" else (request.solid is True)
    kind = _KINDS.get(type(surface).__name__, "revolution")
    pcs = curves.split(curves.pieces(surface.profile), profiles.c1_breaks(surface.profile))
    axis = convert.ax1(an.a0, an.n)
    angle = float(surface.angle)
    if an.crosses:
        return Built(_build_crossing(surface, an, pcs, axis, angle, request.notes), True, 0.0, kind, None,
                     self_intersecting=True)
    prof = _profile_edges(surface, an, pcs, make_solid)
    with guard.kernel("BRepPrimAPI_MakeRevol"):
        shape = guard.done(BRepPrimAPI_MakeRevol(prof, axis, angle, True), "BRepPrimAPI_MakeRevol")
    if make_solid:
        sol = topo.first(shape, "solid")
        if sol is None:
            raise KernelError("BRepPrimAPI_MakeRevol", "revolving the closed profile gave no solid")
        shape = sol
    face_param = _elementary_face_param(surface, shape, an.size) or _curve_face_param(shape, pcs)
    return Built(shape, True, 0.0, kind, face_param, _cap_notes(an) if make_solid else [])


def _cap_notes(an: Analysis) -> list[str]:
    """What closes a capped revolution that does not close by itself."""
    caps = [] if an.full_turn else ["the planar meridian caps at phi = 0 and phi = angle"]
    if not (an.closed or an.ends_on_axis):
        caps.append("the end discs swept by the radial segments to the axis")
    return [f"capped into a solid with {' and '.join(caps)}"] if caps else []


def _elementary_face_param(surface, shape, size):
    """face_param for a one-face revolution on an elementary surface, by the surface's own inverse.

    With (x, y, z) the point in the surface's frame (Position(): origin, XDirection, YDirection,
    axis): plane U = x, V = y; cylinder U = angle, V = z; cone U = angle, V = z / cos(semi-angle);
    sphere U = angle, V = atan2(z, rho). U is affine in phi with slope +-1 (the kernel's angle and
    phi turn about the same axis), fixed once from the first meridian so no wrap-around occurs.
    Verified on sample points; None when it does not reproduce them.
    """
    from OCP.BRepTools import BRepTools
    fs = topo.faces(shape)
    if len(fs) != 1:
        return None
    g = BRep_Tool.Surface_s(fs[0])
    name = type(g).__name__
    if name not in ("Geom_Plane", "Geom_CylindricalSurface", "Geom_ConicalSurface", "Geom_SphericalSurface"):
        return None
    pos = g.Position()
    o = np.array(pos.Location().Coord())
    ex, ey, ez = (np.array(d.Coord()) for d in (pos.XDirection(), pos.YDirection(), pos.Direction()))
    cos_semi = float(np.cos(g.SemiAngle())) if name == "Geom_ConicalSurface" else 1.0
    u0, u1, _, _ = BRepTools.UVBounds_s(fs[0])
    (t0, t1), (p0, p1) = surface.domain

    def local(t, phi):
        d = surface.evaluate(t, phi) - o
        return d @ ex, d @ ey, d @ ez

    tm = 0.5 * (t0 + t1)
    x, y, _ = local(np.array([tm, tm]), np.array([p0, p0 + 0.25 * (p1 - p0)]))
    a0, a1 = np.arctan2(y, x)
    sigma = 1.0 if np.sin(a1 - a0) >= 0 else -1.0
    span = sigma * (p1 - p0)
    base = None
    for k in range(-2, 3):
        c = a0 + 2 * np.pi * k
        if min(c, c + span) >= u0 - 1e-9 and max(c, c + span) <= u1 + 1e-9:
            base = c
            break
    if base is None and name != "Geom_Plane":
        return None

    def face_param(t, phi):
        t, phi = np.broadcast_arrays(np.asarray(t, dtype=np.float64), np.asarray(phi, dtype=np.float64))
        x, y, z = local(t, phi)
        if name == "Geom_Plane":
            return np.stack([x, y], axis=-1)
        u = base + sigma * (phi - p0)
        if name == "Geom_SphericalSurface":
            v = np.arctan2(z, np.hypot(x, y))
        else:
            v = z / cos_semi
        return np.stack([u, v], axis=-1)

    tt, pp = np.meshgrid(np.linspace(t0, t1, 5), np.linspace(p0, p1, 7), indexing="ij")
    uv = face_param(tt, pp).reshape(-1, 2)
    got = np.array([g.Value(float(u), float(v)).Coord() for u, v in uv])
    if np.max(np.linalg.norm(got - surface.evaluate(tt, pp).reshape(-1, 3), axis=1)) > 1e-9 * size:
        return None
    return face_param


def _crossings(surface, an) -> np.ndarray:
    """Parameters where a coplanar profile crosses the axis (roots of the signed distance)."""
    from scipy.optimize import brentq
    prof = surface.profile

    def sd(t):
        w = prof.evaluate(np.asarray(t, dtype=np.float64)) - an.a0
        return float((w - (w @ an.n) * an.n) @ an.e1)

    s = an.signed
    idx = np.flatnonzero(np.sign(s[1:]) * np.sign(s[:-1]) < 0)
    return np.array([brentq(sd, an.t[i], an.t[i + 1], xtol=1e-15) for i in idx])


def _build_crossing(surface, an, pcs, axis, angle, notes):
    """A profile crossing the axis cannot be revolved in one piece (the kernel refuses); revolve each
    arc between crossings (each touches the axis only at its ends) and keep them as one compound."""
    cuts = _crossings(surface, an)
    lo, hi = surface.profile.domain
    bounds = np.unique(np.r_[lo, cuts, hi])
    parts = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        edges = []
        for p in pcs:
            ta, tb = max(a, p.t0), min(b, p.t1)
            if tb <= ta:
                continue
            if p.to_kernel is None:
                raise KernelError("split profile at the axis", f"no parameter map for a {p.kind} piece")
            edges.append(make.edge(p.geom, float(p.to_kernel(ta)), float(p.to_kernel(tb))))
        prof = edges[0] if len(edges) == 1 else make.wire(edges)
        with guard.kernel("BRepPrimAPI_MakeRevol"):
            parts.append(guard.done(BRepPrimAPI_MakeRevol(prof, axis, angle, True), "BRepPrimAPI_MakeRevol"))
    notes.append(f"split at {len(cuts)} axis crossing(s) (t = {', '.join(f'{c:.6g}' for c in cuts)}); "
                 f"{len(bounds) - 1} revolved pieces kept as one compound")
    return topo.compound(parts)
