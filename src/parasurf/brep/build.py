"""``build(surface)``: the analytic surface as an OpenCascade B-rep, exact wherever the kernel can be.

Dispatch (first match wins; every input check happens before the first kernel call):

=====================================  ===========================================  ======
analytic                               B-rep                                        exact
=====================================  ===========================================  ======
TransformedSurface                     the base's B-rep moved (GTransform if not    yes*
                                       rigid: exact on the NURBS form)
Revolution and its quadric subclasses  BRepPrimAPI_MakeRevol of exact edges          yes
(Sphere, Ellipsoid, Torus, Paraboloid,  (:mod:`.revolve`)
Hyperboloid, HyperboloidOneSheet,
Cylinder, Cone)
TriaxialEllipsoid                      unit sphere mapped by diag(a, b, c)           yes
EllipticCone                           rational ruled NURBS, apex to ellipse         yes
BezierSurface / BSplineSurface         Geom_BezierSurface / Geom_BSplineSurface      yes
                                       from the poles, knots, weights
Bilinear, BicubicCoons                 Geom_BezierSurface (1, 1) / bezier_net()      yes
LinearCoons                            Boolean-sum B-spline (polynomial boundaries)  yes
Ruled                                  degree-(1, p) B-spline of compatible curves   yes
                                       (polynomial pairs, equal-range ellipses);
                                       else interpolating B-spline                  no
Sweep "translation"                    BRepPrimAPI_MakePrism                         yes
Sweep "helical" / PathSweep / general  interpolating B-spline, verified deviation   no
anything else                          interpolating B-spline, verified deviation   no
=====================================  ===========================================  ======

(*) the moved shape is exact; its face_param is kept only for rigid moves.

Why the non-translation sweeps are fitted rather than piped: ``BRepOffsetAPI_MakePipeShell``
(build123d's ``sweep``) re-approximates its result too, with its own frame law and its own
parametrisation, so its deviation from the analytic frame (the text's rotation, Frenet or
double-reflection RMF) is unknown until measured. Interpolating the analytic surface at its
own parameters gives the same kind of B-spline with a deviation bound measured before the
shape is returned, and ``face_param`` is then the identity.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Optional

import numpy as np
from OCP.BRepOffsetAPI import BRepOffsetAPI_MakeThickSolid
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID
from OCP.TopoDS import TopoDS

from ..analytic import _validate as V
from ..analytic.surfaces import coons as AC
from ..analytic.surfaces import patches as AP
from ..analytic.surfaces import quadrics as AQ
from ..analytic.surfaces import ruled as AR
from ..analytic.surfaces import sweep as AS
from ..analytic.base import DEFAULT_TOLERANCES, Surface, TransformedSurface
from ..analytic.surfaces.revolution import Revolution
from ..analytic.transforms import is_rigid
from ..errors import KernelError
from ..kernel import guard as K
from . import fit as F
from . import revolve as R
from . import surfaces as S
from . import sweeps as SW

__all__ = ["BrepBuild", "build", "to_brep"]


@dataclass
class BrepBuild:
    """The result of :func:`build`.

    Attributes
    ----------
    shape : build123d Shape
        ``Solid`` where the geometry closes, else ``Face`` or ``Shell`` (or ``Solid`` when thickened).
    exact : bool
        True when the B-rep geometry is the analytic surface itself (no fitting anywhere). A
        thickened spline surface is not: its offset side is a fitted B-spline (the face carrying
        the surface itself stays exact).
    tolerance : float
        The fitting tolerance an approximated construction was built to (absolute, model units),
        including the offset fit of a thickened spline surface (``OFFSET_FIT`` times its size);
        0.0 for exact constructions.
    kind : str
        What was built, e.g. ``"revolution"``, ``"sphere"``, ``"bspline-surface"``, ``"sweep-path"``.
    notes : list of str
        Decisions and kernel remarks worth reporting (fits, repairs, self-intersection).
    face_param : callable or None
        ``face_param(u, v) -> (..., 2)``: the B-rep face's (U, V) for analytic (u, v), vectorized,
        when the shape has one face whose parametrisation corresponds to the analytic one; else None.
    """

    shape: Any
    exact: bool
    tolerance: float
    kind: str
    notes: list = field(default_factory=list)
    face_param: Optional[Callable] = None


def _size(surface) -> float:
    (u0, u1), (v0, v1) = surface.domain
    p = surface.grid(np.linspace(u0, u1, 33), np.linspace(v0, v1, 33)).reshape(-1, 3)
    return float(np.linalg.norm(p.max(0) - p.min(0)))


def _check_area(surface, size: float):
    """Refuse a surface whose normal vanishes everywhere (it has no area), before the kernel."""
    (u0, u1), (v0, v1) = surface.domain
    nu, nv = surface.param_names
    if not size > 0:
        raise ValueError(f"surface: this {type(surface).__name__} collapses to a point (all samples coincide)")
    fr = (np.arange(17) + 0.5) / 17
    uu, vv = np.meshgrid(u0 + fr * (u1 - u0), v0 + fr * (v1 - v0), indexing="ij")
    n = np.linalg.norm(surface.normal(uu, vv, unit=False), axis=-1)
    if not np.nanmax(n) > 1e-12 * size * size:
        raise ValueError(f"surface: this {type(surface).__name__} is degenerate: Q_{nu} x Q_{nv} = 0 at every "
                         "sample, so it has no area (coincident sections or a sweep along its own profile?)")


def _closes(surface, size) -> tuple[bool, str]:
    """(closes into a solid, why not) -- decided on the analytic input, before the kernel."""
    if isinstance(surface, Revolution):
        return False, ""  # decided by revolve.check
    if isinstance(surface, AQ.TriaxialEllipsoid):
        return True, ""
    if isinstance(surface, AS.Sweep):
        if SW.closes(surface, size):
            return True, ""
        return False, "the swept profile is not closed (or its end sections are not planar)"
    if isinstance(surface, AR.Ruled):
        if not all(SW.profile_closed(c, size) for c in (surface.c0, surface.c1)):
            return False, "its two sections are not both closed curves"
        sec = [c.evaluate(np.linspace(*c.domain, 65)) for c in (surface.c0, surface.c1)]
        if not all(SW.planar(p, size) for p in sec):
            return False, "its closed sections are not planar, so they cannot be capped with planar faces"
        return True, ""
    return False, f"a {type(surface).__name__} patch is an open surface"


def _dispatch(surface, solid, tol, notes) -> S.Built:
    if isinstance(surface, Revolution):
        shape, kind, fp, size = R.build(surface, solid, notes)
        return S.Built(shape, True, 0.0, kind, fp, size=size)
    size = _size(surface)
    _check_area(surface, size)
    closes, why = _closes(surface, size)
    if solid is True and not closes:
        raise ValueError(f"solid: a Solid was requested but {why}; use thickness= to thicken it instead")
    make_solid = closes and solid is not False
    if tol is None:
        tol = DEFAULT_TOLERANCES.approximation * size
    if isinstance(surface, AQ.TriaxialEllipsoid):
        b = S.triaxial_ellipsoid(surface)
        if not make_solid:
            b.shape = K.first(b.shape, TopAbs_SHELL)
        return b
    if isinstance(surface, AQ.EllipticCone):
        return S.elliptic_cone(surface)
    if isinstance(surface, AP.BSplineSurface):
        return S.bspline_surface(surface)
    if isinstance(surface, AP.BezierSurface):
        return S.bezier_surface(surface.net)
    if isinstance(surface, AR.Bilinear):
        return S.bilinear(surface)
    if isinstance(surface, AC.BicubicCoons):
        return S.bicubic_coons(surface)
    if isinstance(surface, AC.LinearCoons):
        return S.linear_coons(surface, tol)
    if isinstance(surface, AR.Ruled):
        b = S.ruled(surface, tol)
        if make_solid:
            b = _cap_ruled(surface, b, size)
        return b
    if isinstance(surface, AS.Sweep):
        return SW.build(surface, make_solid, size, tol)
    fitted = F.fit_patch(surface, *surface.domain, degree_u=3, degree_v=3, tol=tol)
    return S.Built(K.face_from_surface(fitted.geom, 1e-7), False, float(tol), "fitted", S.identity_param,
                   [f"no exact kernel form for {type(surface).__name__}: B-spline interpolation at "
                    f"{fitted.samples[0]} x {fitted.samples[1]} samples, deviation {fitted.deviation:.3g}"], size=size)


def _cap_ruled(surface, b: S.Built, size) -> S.Built:
    """Close a ruled loft between closed sections with planar caps (the iso-curves u = 0 and u = 1)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    g, vb = b.geom, b.vbreaks
    caps = []
    with K.kernel("ruled caps"):
        for u in (0.0, 1.0):
            iso = g.UIso(u)
            w = K.wire([K.edge(iso, float(va), float(vb_)) for va, vb_ in zip(vb[:-1], vb[1:])])
            mk = BRepBuilderAPI_MakeFace(w, True)
            if not mk.IsDone():
                b.notes.append("ruled loft: a section is not planar; left open (a shell)")
                return b
            caps.append(mk.Shape())
    shell = K.sew(K.faces(b.shape) + caps, max(1e-7 * size, 10 * b.tolerance))
    b.shape = K.solid_from_shell(shell)
    b.face_param = None
    b.notes.append("closed sections: capped with planar faces into a solid")
    return b


def _normal_sign(surface, shape) -> float:
    """+1 when the B-rep face normal agrees with the analytic normal Q_u x Q_v (Eq. 6-13), else -1."""
    (u0, u1), (v0, v1) = surface.domain
    for fu, fv in ((0.37, 0.61), (0.71, 0.29), (0.53, 0.17)):
        u, v = u0 + fu * (u1 - u0), v0 + fv * (v1 - v0)
        n = surface.normal(u, v)
        if np.all(np.isfinite(n)):
            _, m = K.normal_at(shape, surface.evaluate(u, v))
            return 1.0 if float(n @ m) >= 0 else -1.0
    return 1.0



#: the offset faces of a thickened surface are fitted to this times the part size (absolute)
OFFSET_FIT = 1e-9

#: parameter samples per direction on which a fitted offset face is measured against the
#: exact offset (uniform, plus a staggered grid so that no sample set is a fitting node set)
_OFFSET_SAMPLES = 65


def _shape_size(shape) -> float:
    """Bounding-box diagonal of a shape (model units)."""
    box = K.bbox(shape)
    return float(np.linalg.norm(box[1] - box[0]))


def _offset_deviation(fitted, exact, bounds) -> float:
    """Largest |fitted(u, v) - exact(u, v)| over two grids of the face's (u, v) bounds.

    The fit keeps the offset surface's parametrisation, so this parametric distance bounds
    the distance between the two surfaces. Per-point OCCT calls: Geom surfaces have no
    vectorized evaluator (65 x 65 x 2 points, ~20 ms per face).
    """
    u0, u1, v0, v1 = bounds
    worst = 0.0
    n = _OFFSET_SAMPLES
    for fr in (np.linspace(0.0, 1.0, n), (np.arange(n - 1) + 0.37) / (n - 1)):
        for u in u0 + fr * (u1 - u0):
            for v in v0 + fr * (v1 - v0):
                worst = max(worst, fitted.Value(float(u), float(v)).Distance(exact.Value(float(u), float(v))))
    return worst


def _fit_offset_faces(shape, size: float, notes):
    """Replace every Geom_OffsetSurface face of ``shape`` by a B-spline fitted to it, in place.

    OCCT's thickening leaves the offset side of a spline face as Geom_OffsetSurface
    (base + d n, exact) which STEP writes as OFFSET_SURFACE; readers outside OpenCascade
    may not support it (arris 0.9.1 refuses it). The offset is approximated over the face's
    parameter bounds by GeomConvert_ApproxSurface within ``OFFSET_FIT * size`` (C1: the
    offset of a C2 cubic is only C1 across its knots, and asking C2 there misses by 1e-3),
    keeping the offset surface's (u, v), so the face's pcurves are carried over unchanged
    onto the fitted surface and its edges' tolerances grown by the measured deviation.
    Returns (number of faces fitted, tolerance asked, largest measured deviation).
    ``shape`` must be a fresh result of the kernel (nothing else shares its faces).
    """
    from OCP.BRep import BRep_Builder, BRep_Tool
    from OCP.BRepTools import BRepTools
    from OCP.Geom import Geom_OffsetSurface, Geom_RectangularTrimmedSurface
    from OCP.GeomAbs import GeomAbs_Shape
    from OCP.GeomConvert import GeomConvert_ApproxSurface
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FORWARD, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location

    tol = OFFSET_FIT * size
    builder = BRep_Builder()
    fitted, worst = 0, 0.0
    for face in K.faces(shape):
        face = TopoDS.Face_s(face)
        loc = TopLoc_Location()
        surf = BRep_Tool.Surface_s(face, loc)
        if not isinstance(surf, Geom_OffsetSurface):
            continue
        bounds = BRepTools.UVBounds_s(face)
        with K.kernel("GeomConvert_ApproxSurface (offset face)"):
            trimmed = Geom_RectangularTrimmedSurface(surf, *bounds)
            best = None
            for cont in (GeomAbs_Shape.GeomAbs_C1, GeomAbs_Shape.GeomAbs_C0):
                approx = GeomConvert_ApproxSurface(trimmed, tol, cont, cont, 9, 9, 2000, 0)
                if not approx.HasResult():
                    continue
                g = approx.Surface()
                dev = _offset_deviation(g, surf, bounds)
                if best is None or dev < best[1]:
                    best = (g, dev)
                if dev <= tol:
                    break
        if best is None or not best[1] <= tol:
            got = "no result" if best is None else f"deviation {best[1]:.3g}"
            raise KernelError("GeomConvert_ApproxSurface", f"the offset face could not be fitted within "
                                                          f"{tol:.3g} ({got})")
        g, dev = best
        with K.kernel("BRep_Builder (fitted offset face)"):
            seen = []
            exp = TopExp_Explorer(face, TopAbs_EDGE)
            while exp.More():
                e = TopoDS.Edge_s(exp.Current())
                exp.Next()
                if any(e.IsSame(x) for x in seen):
                    continue
                seen.append(e)
                ef, er = TopoDS.Edge_s(e.Oriented(TopAbs_FORWARD)), TopoDS.Edge_s(e.Oriented(TopAbs_REVERSED))
                etol = max(BRep_Tool.Tolerance_s(ef), dev)
                if BRep_Tool.IsClosed_s(ef, surf, loc):  # a seam: both pcurves
                    c1 = BRep_Tool.CurveOnSurface_s(ef, surf, loc, 0.0, 0.0)
                    c2 = BRep_Tool.CurveOnSurface_s(er, surf, loc, 0.0, 0.0)
                    builder.UpdateEdge(ef, c1, c2, g, loc, etol)
                else:
                    builder.UpdateEdge(ef, BRep_Tool.CurveOnSurface_s(ef, surf, loc, 0.0, 0.0), g, loc, etol)
            builder.UpdateFace(face, g, loc, max(BRep_Tool.Tolerance_s(face), dev))
        fitted += 1
        worst = max(worst, dev)
    if fitted:
        notes.append(f"{fitted} offset face(s) fitted as B-spline surfaces within {tol:.3g} (measured deviation "
                     f"{worst:.3g} from the exact offset on 65 x 65 + 64 x 64 parameter samples), so that the STEP "
                     "file holds no OFFSET_SURFACE (arris 0.9.1 does not read it)")
    return fitted, tol, worst


def _thicken(shape, thickness: float, notes):
    """Thicken an open face/shell (simple offset with side walls), or a closed shell into a hollow solid
    (its offset shell as the other boundary).

    Returns (solid, (offset faces fitted, fit tolerance, measured deviation)): the kernel's
    Geom_OffsetSurface faces are replaced by fitted B-splines (:func:`_fit_offset_faces`);
    offsets of planes, cylinders, cones, spheres and tori are elementary and stay exact."""
    shell = K.closed_shell(shape)
    if shell is not None:
        from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
        from OCP.BRepOffsetAPI import BRepOffsetAPI_MakeOffsetShape
        with K.kernel("BRepOffsetAPI_MakeOffsetShape.PerformBySimple"):
            mk = BRepOffsetAPI_MakeOffsetShape()
            mk.PerformBySimple(shell, float(thickness))
            off = K.first(K.done(mk, "BRepOffsetAPI_MakeOffsetShape.PerformBySimple"), TopAbs_SHELL)
        if off is None:
            raise KernelError("BRepOffsetAPI_MakeOffsetShape", "the offset produced no shell")
        a, b = K.solid_from_shell(shell), K.solid_from_shell(off)
        outer, inner = (a, b) if K.volume(a) > K.volume(b) else (b, a)
        with K.kernel("BRepBuilderAPI_MakeSolid (hollow)"):
            ms = BRepBuilderAPI_MakeSolid(TopoDS.Shell_s(K.first(outer, TopAbs_SHELL)))
            ms.Add(TopoDS.Shell_s(K.first(inner, TopAbs_SHELL).Reversed()))
            sol = K.done(ms, "BRepBuilderAPI_MakeSolid (hollow)")
        notes.append(f"closed shell thickened by {thickness:g} into a hollow solid (offset shell as the "
                     "second boundary)")
        return sol, _fit_offset_faces(sol, _shape_size(sol), notes)
    with K.kernel("BRepOffsetAPI_MakeThickSolid.MakeThickSolidBySimple"):
        mk = BRepOffsetAPI_MakeThickSolid()
        mk.MakeThickSolidBySimple(shape, float(thickness))
        mk.Build()
        out = K.done(mk, "BRepOffsetAPI_MakeThickSolid.MakeThickSolidBySimple")
    sol = out if out.ShapeType() == TopAbs_SOLID else K.first(out, TopAbs_SOLID)
    if sol is None:
        raise KernelError("BRepOffsetAPI_MakeThickSolid", "thickening produced no solid")
    notes.append(f"thickened by {thickness:g} along the face normal (BRepOffsetAPI_MakeThickSolid, simple offset)")
    return sol, _fit_offset_faces(sol, _shape_size(sol), notes)


def build(surface, *, solid="auto", thickness=None, tolerance=None) -> BrepBuild:
    """Build the B-rep of an analytic surface.

    Parameters
    ----------
    surface : parasurf Surface
    solid : {"auto", True, False}
        "auto": a Solid where the geometry closes (a full-turn revolution of a closed profile or
        of one that starts and ends on the axis; a closed profile swept or lofted, capped with
        its planar end sections; sphere, ellipsoids, torus), else a Face/Shell. True insists
        (``ValueError`` saying why for an open surface); False always gives the Face/Shell.
    thickness : float, optional
        Thicken the Face/Shell into a Solid: material on the side of the analytic normal
        Q_u x Q_v (Eq. 6-13) for positive values, the other side for negative ones. A closed surface (sphere, torus, ...) is thickened as
        its shell, giving a hollow solid.
    tolerance : float, optional
        Absolute fitting tolerance for approximated constructions; default
        ``DEFAULT_TOLERANCES.approximation`` times the part size (bounding-box diagonal).

    Returns
    -------
    BrepBuild

    Raises
    ------
    ValueError
        Bad input, before any kernel call (a profile crossing the axis, a degenerate surface,
        coincident ruled sections, a zero-length path, solid=True on an open surface, ...).
    parasurf.errors.KernelError
        The kernel failed or returned a shape that does not pass BRepCheck_Analyzer / has a
        non-positive volume.
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    if not (solid == "auto" and isinstance(solid, str)) and solid is not True and solid is not False:
        raise ValueError(f"solid: expected 'auto', True or False, got {solid!r}")
    if thickness is not None:
        thickness = V.scalar("thickness", thickness)
        if thickness == 0:
            raise ValueError("thickness: expected a non-zero thickness (or None), got 0")
        if solid is True:
            raise ValueError("solid, thickness: solid=True asks for the closed solid of the surface itself; "
                             "thickness= thickens an open surface -- give one or the other")
    if tolerance is not None:
        tolerance = V.scalar("tolerance", tolerance, positive=True)
    notes: list[str] = []

    matrix = None
    base = surface
    while isinstance(base, TransformedSurface):
        matrix = base.matrix if matrix is None else base.matrix @ matrix
        base = base.base
    if matrix is not None and abs(np.linalg.det(np.asarray(matrix)[:3, :3])) <= 1e-300:
        raise ValueError("surface: the TransformedSurface's matrix is singular (it flattens the surface)")

    # A shell is wanted when thickening; otherwise honour `solid`.
    inner_solid = False if thickness is not None else solid
    b = _dispatch(base, inner_solid, tolerance, notes)
    shape = b.shape
    fp = b.face_param
    exact, fit_tolerance = bool(b.exact), float(b.tolerance)
    if matrix is not None:
        shape = K.transform_shape(shape, matrix)
        if not is_rigid(matrix):
            fp = None
            notes.append("moved by a non-rigid affine map: geometry converted to NURBS (exact)")
    notes.extend(b.notes)
    shape = K.checked(shape, f"build {b.kind}", notes=notes,
                      allow_invalid=any("self-intersects" in n for n in notes))
    if thickness is not None:
        sign = _normal_sign(surface, shape)
        notes.append(f"thickness {thickness:g} taken on the side of the analytic normal Q_u x Q_v "
                     f"(kernel offset {sign * thickness:g} along the B-rep face normal)")
        thick, (n_fitted, fit_tol, _) = _thicken(shape, thickness * sign, notes)
        shape = K.checked(thick, "thicken", notes=notes)
        fp = None
        if n_fitted:
            # the offset side is fitted: no longer exact, and the fit's tolerance is recorded
            exact, fit_tolerance = False, max(fit_tolerance, fit_tol)
    if K.count(shape, TopAbs_FACE) != 1:
        fp = None
    return BrepBuild(K.wrap(shape), exact, fit_tolerance, b.kind, notes, fp)


def to_brep(surface, **kw):
    """``build(surface, **kw).shape``: the build123d Shape."""
    return build(surface, **kw).shape
