"""``build(surface)``: the analytic surface as an OpenCascade B-rep, exact wherever the kernel can be.

Constructions (a registry on the analytic class, :mod:`.registry`; every input check happens
before the first kernel call):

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

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
from OCP.BRepOffsetAPI import BRepOffsetAPI_MakeOffsetShape, BRepOffsetAPI_MakeThickSolid
from OCP.BRepTools import BRepTools
from OCP.Geom import Geom_OffsetSurface, Geom_RectangularTrimmedSurface
from OCP.GeomAbs import GeomAbs_Shape
from OCP.GeomConvert import GeomConvert_ApproxSurface
from OCP.TopAbs import TopAbs_FORWARD, TopAbs_REVERSED, TopAbs_SOLID
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS

from ..analytic import _validate as validate
from ..analytic.base import Surface, TransformedSurface
from ..analytic.transforms import is_rigid
from ..errors import KernelError
from ..kernel import convert, guard, project, topo

# the modules that register their constructions (imported for that)
from . import lofts, make, revolve, surfaces, sweeps  # noqa: F401
from .registry import Request, construct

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
    self_intersecting : bool
        The input self-intersects (a profile crossing its axis, built with ``solid=False``): the
        shape was built as requested and ``BRepCheck_Analyzer`` may call it invalid.
    """

    shape: Any
    exact: bool
    tolerance: float
    kind: str
    notes: list = field(default_factory=list)
    face_param: Callable | None = None
    self_intersecting: bool = False


def _normal_sign(surface, shape) -> float:
    """+1 when the B-rep face normal agrees with the analytic normal Q_u x Q_v (Eq. 6-13), else -1."""
    (u0, u1), (v0, v1) = surface.domain
    for fu, fv in ((0.37, 0.61), (0.71, 0.29), (0.53, 0.17)):
        u, v = u0 + fu * (u1 - u0), v0 + fv * (v1 - v0)
        n = surface.normal(u, v)
        if np.all(np.isfinite(n)):
            _, m = project.normal_at(shape, surface.evaluate(u, v))
            return 1.0 if float(n @ m) >= 0 else -1.0
    return 1.0


#: the offset faces of a thickened surface are fitted to this times the part size (absolute)
OFFSET_FIT = 1e-9

#: parameter samples per direction on which a fitted offset face is measured against the
#: exact offset (uniform, plus a staggered grid so that no sample set is a fitting node set)
_OFFSET_SAMPLES = 65


@dataclass(frozen=True)
class OffsetFit:
    """What :func:`_fit_offset_faces` did: faces fitted, the tolerance asked, the largest deviation."""

    faces: int
    tolerance: float
    deviation: float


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


def _approximated(surf, bounds, tol: float):
    """(B-spline, measured deviation) of the offset surface ``surf`` over the face ``bounds``
    within ``tol`` (C1, else C0); KernelError when neither continuity reaches it."""
    with guard.kernel("GeomConvert_ApproxSurface (offset face)"):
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
    return best


def _rebind(face, surf, loc, g, dev: float) -> None:
    """Put the face (in place) and its edges' p-curves on ``g`` instead of ``surf``, tolerances
    grown by ``dev``; the (u, v) are the same, so the p-curves carry over unchanged."""
    builder = BRep_Builder()
    with guard.kernel("BRep_Builder (fitted offset face)"):
        for e in topo.edges(face, unique=True):
            ef, er = TopoDS.Edge_s(e.Oriented(TopAbs_FORWARD)), TopoDS.Edge_s(e.Oriented(TopAbs_REVERSED))
            etol = max(BRep_Tool.Tolerance_s(ef), dev)
            if BRep_Tool.IsClosed_s(ef, surf, loc):  # a seam: both pcurves
                c1 = BRep_Tool.CurveOnSurface_s(ef, surf, loc, 0.0, 0.0)
                c2 = BRep_Tool.CurveOnSurface_s(er, surf, loc, 0.0, 0.0)
                builder.UpdateEdge(ef, c1, c2, g, loc, etol)
            else:
                builder.UpdateEdge(ef, BRep_Tool.CurveOnSurface_s(ef, surf, loc, 0.0, 0.0), g, loc, etol)
        builder.UpdateFace(face, g, loc, max(BRep_Tool.Tolerance_s(face), dev))


def _fit_offset_faces(shape, size: float, notes) -> OffsetFit:
    """Replace every Geom_OffsetSurface face of ``shape`` by a B-spline fitted to it, in place.

    OCCT's thickening leaves the offset side of a spline face as Geom_OffsetSurface
    (base + d n, exact) which STEP writes as OFFSET_SURFACE; readers outside OpenCascade
    may not support it (arris 0.9.1 refuses it). The offset is approximated over the face's
    parameter bounds by GeomConvert_ApproxSurface within ``OFFSET_FIT * size`` (C1: the
    offset of a C2 cubic is only C1 across its knots, and asking C2 there misses by 1e-3),
    keeping the offset surface's (u, v), so the face's pcurves are carried over unchanged
    onto the fitted surface and its edges' tolerances grown by the measured deviation.
    ``shape`` must be a fresh result of the kernel (nothing else shares its faces).
    """
    tol = OFFSET_FIT * size
    fitted, worst = 0, 0.0
    for face in topo.faces(shape):
        loc = TopLoc_Location()
        surf = BRep_Tool.Surface_s(face, loc)
        if not isinstance(surf, Geom_OffsetSurface):
            continue
        g, dev = _approximated(surf, BRepTools.UVBounds_s(face), tol)
        _rebind(face, surf, loc, g, dev)
        fitted += 1
        worst = max(worst, dev)
    if fitted:
        notes.append(f"{fitted} offset face(s) fitted as B-spline surfaces within {tol:.3g} (measured deviation "
                     f"{worst:.3g} from the exact offset on 65 x 65 + 64 x 64 parameter samples), so that the STEP "
                     "file holds no OFFSET_SURFACE (arris 0.9.1 does not read it)")
    return OffsetFit(fitted, tol, worst)


def _hollow(shell, thickness: float, notes):
    """A closed shell and its offset shell as the two boundaries of one hollow solid."""
    with guard.kernel("BRepOffsetAPI_MakeOffsetShape.PerformBySimple"):
        mk = BRepOffsetAPI_MakeOffsetShape()
        mk.PerformBySimple(shell, float(thickness))
        off = topo.first(guard.done(mk, "BRepOffsetAPI_MakeOffsetShape.PerformBySimple"), "shell")
    if off is None:
        raise KernelError("BRepOffsetAPI_MakeOffsetShape", "the offset produced no shell")
    a, b = make.solid_from_shell(shell), make.solid_from_shell(off)
    outer, inner = (a, b) if guard.volume(a) > guard.volume(b) else (b, a)
    with guard.kernel("BRepBuilderAPI_MakeSolid (hollow)"):
        ms = BRepBuilderAPI_MakeSolid(topo.first(outer, "shell"))
        ms.Add(TopoDS.Shell_s(topo.first(inner, "shell").Reversed()))
        sol = guard.done(ms, "BRepBuilderAPI_MakeSolid (hollow)")
    notes.append(f"closed shell thickened by {thickness:g} into a hollow solid (offset shell as the "
                 "second boundary)")
    return sol


def _thick(shape, thickness: float, notes):
    """An open face or shell thickened by a simple offset with side walls."""
    with guard.kernel("BRepOffsetAPI_MakeThickSolid.MakeThickSolidBySimple"):
        mk = BRepOffsetAPI_MakeThickSolid()
        mk.MakeThickSolidBySimple(shape, float(thickness))
        mk.Build()
        out = guard.done(mk, "BRepOffsetAPI_MakeThickSolid.MakeThickSolidBySimple")
    sol = out if out.ShapeType() == TopAbs_SOLID else topo.first(out, "solid")
    if sol is None:
        raise KernelError("BRepOffsetAPI_MakeThickSolid", "thickening produced no solid")
    notes.append(f"thickened by {thickness:g} along the face normal (BRepOffsetAPI_MakeThickSolid, simple offset)")
    return sol


def _thicken(shape, thickness: float, notes) -> tuple[Any, OffsetFit]:
    """Thicken an open face/shell (simple offset with side walls), or a closed shell into a hollow solid
    (its offset shell as the other boundary).

    Returns (solid, what was fitted): the kernel's Geom_OffsetSurface faces are replaced by
    fitted B-splines (:func:`_fit_offset_faces`); offsets of planes, cylinders, cones, spheres
    and tori are elementary and stay exact."""
    shell = make.closed_shell(shape)
    sol = _hollow(shell, thickness, notes) if shell is not None else _thick(shape, thickness, notes)
    return sol, _fit_offset_faces(sol, topo.bbox_diagonal(sol, optimal=False), notes)


def _arguments(surface, solid, thickness, tolerance):
    """Validate build()'s arguments (ValueError naming the parameter); the thickness and tolerance as floats."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    if not (solid == "auto" and isinstance(solid, str)) and solid is not True and solid is not False:
        raise ValueError(f"solid: expected 'auto', True or False, got {solid!r}")
    if thickness is not None:
        thickness = validate.scalar("thickness", thickness)
        if thickness == 0:
            raise ValueError("thickness: expected a non-zero thickness (or None), got 0")
        if solid is True:
            raise ValueError("solid, thickness: solid=True asks for the closed solid of the surface itself; "
                             "thickness= thickens an open surface -- give one or the other")
    if tolerance is not None:
        tolerance = validate.scalar("tolerance", tolerance, positive=True)
    return thickness, tolerance


def _unmoved(surface):
    """(the surface under any TransformedSurface wrappers, their combined matrix or None)."""
    matrix = None
    base = surface
    while isinstance(base, TransformedSurface):
        matrix = base.matrix if matrix is None else base.matrix @ matrix
        base = base.base
    if matrix is not None and abs(np.linalg.det(np.asarray(matrix)[:3, :3])) <= 1e-300:
        raise ValueError("surface: the TransformedSurface's matrix is singular (it flattens the surface)")
    return base, matrix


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
        Q_u x Q_v (Eq. 6-13) for positive values, the other side for negative ones. A closed
        surface (sphere, torus, ...) is thickened as its shell, giving a hollow solid.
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
    thickness, tolerance = _arguments(surface, solid, thickness, tolerance)
    notes: list[str] = []
    base, matrix = _unmoved(surface)
    # A shell is wanted when thickening; otherwise honour `solid`.
    b = construct(base, Request(base, False if thickness is not None else solid, tolerance, notes))
    shape, fp = b.shape, b.face_param
    exact, fit_tolerance = bool(b.exact), float(b.tolerance)
    if matrix is not None:
        shape = convert.transform_shape(shape, matrix)
        if not is_rigid(matrix):
            fp = None
            notes.append("moved by a non-rigid affine map: geometry converted to NURBS (exact)")
    notes.extend(b.notes)
    shape = guard.checked(shape, f"build {b.kind}", notes=notes, allow_invalid=b.self_intersecting)
    if thickness is not None:
        sign = _normal_sign(surface, shape)
        notes.append(f"thickness {thickness:g} taken on the side of the analytic normal Q_u x Q_v "
                     f"(kernel offset {sign * thickness:g} along the B-rep face normal)")
        thick, offset_fit = _thicken(shape, thickness * sign, notes)
        shape = guard.checked(thick, "thicken", notes=notes)
        fp = None
        if offset_fit.faces:
            # the offset side is fitted: no longer exact, and the fit's tolerance is recorded
            exact, fit_tolerance = False, max(fit_tolerance, offset_fit.tolerance)
    if topo.count(shape, "face") != 1:
        fp = None
    return BrepBuild(topo.to_build123d(shape), exact, fit_tolerance, b.kind, notes, fp, b.self_intersecting)


def to_brep(surface, **kw):
    """``build(surface, **kw).shape``: the build123d Shape."""
    return build(surface, **kw).shape
