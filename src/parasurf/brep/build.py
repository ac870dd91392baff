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
Ruled, Loft (ruled or smooth)          B-spline rows A^-1 [sections' poles] where   yes
                                       the sections share an exact form; else the
                                       sections fitted per smooth piece (:mod:`.lofts`) no
Sweep "translation"                    BRepPrimAPI_MakePrism                         yes
Sweep "helical" / PathSweep / general  the exact profile x pole curves fitted in s   no
                                       (:mod:`.sweeps`); 2-D fit without a profile form
anything else                          interpolating B-spline, verified deviation   no
thickness= (any of them)               both offset sheets from Q + tau n, rims,     where the
                                       sewn (:mod:`.walls`)                         offsets are
=====================================  ===========================================  ======

(*) the moved shape is exact; its face_param is kept only for rigid moves.

Surfaces are cut where they lose smoothness (a polygon's corners, C0 knots): one face per
smooth piece, each exact where its piece is. Why the non-translation sweeps are fitted rather
than piped: ``BRepOffsetAPI_MakePipeShell`` (build123d's ``sweep``) re-approximates its result
with its own frame law and parametrisation, so its deviation from the analytic frame (the
text's rotation, Frenet or double-reflection RMF) is unknown until measured; the analytic
surface's own pole curves are fitted instead, with a deviation bound measured before the shape
is returned. Every fit refines only where its measured error is and records its time.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from OCP.TopoDS import TopoDS_Shape

from ..analytic import _validate as validate
from ..analytic.base import Surface, TransformedSurface
from ..analytic.solids import SIDES, solid_measures
from ..analytic.transforms import is_rigid
from ..kernel import convert, guard, topo

# the modules that register their constructions (imported for that)
from . import lofts, make, revolve, surfaces, sweeps, walls  # noqa: F401
from .registry import Request, construct

__all__ = ["BrepBuild", "build", "to_brep"]


@dataclass
class BrepBuild:
    """The result of :func:`build`.

    Attributes
    ----------
    topods : TopoDS_Shape
        The B-rep itself; what parasurf's own stages use.
    shape : build123d Shape
        ``Solid`` where the geometry closes, else ``Face`` or ``Shell`` (or ``Solid`` when
        thickened): ``topods`` wrapped by build123d, made on first use (a run that never asks
        for it never imports build123d).
    exact : bool
        True when the B-rep geometry is the analytic surface itself (no fitting anywhere). A
        thickened spline surface is not: its offset side is a fitted B-spline (the face carrying
        the surface itself stays exact).
    tolerance : float
        The fitting tolerance an approximated construction was built to (absolute, model units),
        the offset fits of a thickened part included; 0.0 for exact constructions.
    kind : str
        What was built, e.g. ``"revolution"``, ``"sphere"``, ``"bspline-surface"``, ``"sweep-path"``.
    notes : list of str
        Decisions and kernel remarks worth reporting (fits, repairs, self-intersection).
    face_param : callable or None
        ``face_param(u, v) -> (..., 2)``: the B-rep face's (U, V) for analytic (u, v), vectorized,
        when one face carries the whole analytic surface with a parametrisation that corresponds
        (the only face, or a capped solid's lateral face beside its caps: the cross-check finds
        which by evaluating it, :func:`parasurf.check.project.bulk`); else None.
    self_intersecting : bool
        The input self-intersects (a profile crossing its axis, built with ``solid=False``): the
        shape was built as requested and ``BRepCheck_Analyzer`` may call it invalid.
    fit_seconds : float
        Time spent fitting (0 for exact constructions).
    """

    topods: Any
    exact: bool
    tolerance: float
    kind: str
    notes: list = field(default_factory=list)
    face_param: Callable | None = None
    self_intersecting: bool = False
    fit_seconds: float = 0.0
    _wrapper: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.topods, TopoDS_Shape):      # a build123d or CadQuery shape given
            self._wrapper = self.topods if hasattr(self.topods, "wrapped") else None
            self.topods = topo.to_topods(self.topods)

    @property
    def shape(self):
        """The build123d Shape of ``topods`` (made once, on first use)."""
        if self._wrapper is None:
            self._wrapper = topo.to_build123d(self.topods)
        return self._wrapper


def _arguments(surface, solid, thickness, side, tolerance):
    """Validate build()'s arguments (ValueError naming the parameter); the thickness and tolerance as floats."""
    if not (isinstance(side, str) and side in SIDES):
        raise ValueError(f"side: expected one of {', '.join(map(repr, SIDES))}, got {side!r}")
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


def build(surface, *, solid="auto", thickness=None, side="outside", tolerance=None) -> BrepBuild:
    """Build the B-rep of an analytic surface.

    Parameters
    ----------
    surface : parasurf Surface
    solid : {"auto", True, False}
        "auto": a Solid where the geometry closes (a full-turn revolution of a closed profile or
        of one that starts and ends on the axis; a closed profile swept or lofted, capped with
        its planar end sections; sphere, ellipsoids, torus), else a Face/Shell. True insists,
        capping with planar faces what planar faces can close (a partial revolution's meridian
        caps, a cylinder's or cone's end discs; ``ValueError`` saying why for a surface they
        cannot close); False always gives the Face/Shell.
    thickness : float, optional
        Thicken the sheet into a Solid over the offsets Q + tau n, n the unit analytic normal
        Q_u x Q_v (Eq. 6-13): tau in [0, t] for side "outside", [-t, 0] "inside", [-t/2, t/2]
        "both"; a negative thickness takes the other side. A closed surface (sphere, torus, ...)
        gives a hollow solid. Refused (``ValueError`` naming ``thickness``) where an offset would
        reach a centre of curvature or the sheet has a crease (``analytic.solids``' own checks).
    side : {"outside", "inside", "both"}
        Where a thickness puts the material (see ``thickness``).
    tolerance : float, optional
        Absolute fitting tolerance for approximated constructions; default
        ``DEFAULT_TOLERANCES.approximation`` times the part size (bounding-box diagonal). Closed
        solids and walls are fitted tighter where their volume needs it (``Request.target``).

    Returns
    -------
    BrepBuild

    Raises
    ------
    ValueError
        Bad input, before any kernel call (a profile crossing the axis, a degenerate surface,
        coincident ruled sections, a zero-length path, solid=True on a surface no planar cap
        closes, a thickness beyond the curvature radius, ...).
    parasurf.errors.KernelError
        The kernel failed or returned a shape that does not pass BRepCheck_Analyzer / has a
        non-positive volume.
    """
    thickness, tolerance = _arguments(surface, solid, thickness, side, tolerance)
    if thickness is not None:
        solid_measures(surface, thickness=thickness, side=side, rtol=1e-8)  # refuses what no wall can be
    notes: list[str] = []
    base, matrix = _unmoved(surface)
    if thickness is None:
        b = construct(base, Request(base, solid, tolerance, notes))
    else:
        # the sheet itself (a shell), fitted as tightly as its wall will be, so that the wall reuses it
        taus = walls.offsets(thickness, side)
        request = Request(base, False, tolerance, notes)
        request.fixed_target = walls.wall_target(request, taus)
        b = construct(base, request)
    notes.extend(b.notes)
    if thickness is not None:
        return _thickened(surface, base, matrix, b, taus, tolerance, notes)
    shape, fp = b.shape, b.face_param
    if matrix is not None:
        shape = convert.transform_shape(shape, matrix)
        if not is_rigid(matrix):
            fp = None
            notes.append("moved by a non-rigid affine map: geometry converted to NURBS (exact)")
    shape = guard.checked(shape, f"build {b.kind}", notes=notes, allow_invalid=b.self_intersecting)
    return BrepBuild(shape, bool(b.exact), float(b.tolerance), b.kind, notes, fp,
                     b.self_intersecting, b.fit_seconds)


def _similarity(matrix) -> tuple[float, float] | None:
    """(scale c, orientation sign) of a similarity (rotation or reflection times c), else None."""
    m3 = np.asarray(matrix, dtype=np.float64)[:3, :3]
    det = float(np.linalg.det(m3))
    c2 = abs(det) ** (2.0 / 3.0)
    if not np.allclose(m3 @ m3.T, c2 * np.eye(3), rtol=0.0, atol=1e-12 * c2):
        return None
    return c2 ** 0.5, float(np.sign(det))


def _thickened(surface, base, matrix, b, taus, tolerance, notes) -> BrepBuild:
    """The wall of the offsets ``taus`` (:mod:`.walls`). A similarity Q' = c Q R + d maps the offset
    Q + tau n onto Q' + c tau n' with n' = sign(det) n R, so the base is thickened by sign tau / c
    and moved; any other affine map does not keep normals: the moved surface is thickened itself."""
    known = b.patches
    sim = None if matrix is None else _similarity(matrix)
    if matrix is None or sim is not None:
        scale, sign = (1.0, 1.0) if sim is None else sim
        base_taus = tuple(sorted(sign * t / scale for t in taus))
        request = Request(base, False, None if tolerance is None else tolerance / scale, notes)
        w = walls.wall(base, base_taus, request, known)
        shape = w.shape if matrix is None else convert.transform_shape(w.shape, matrix)
        tol = w.tolerance * scale
    else:
        w = walls.wall(surface, taus, Request(surface, False, tolerance, notes), None)
        shape, tol = w.shape, w.tolerance
    notes.extend(w.notes)
    notes.append(f"thickness {taus[1] - taus[0]:g} over the offsets tau in [{taus[0]:g}, {taus[1]:g}] along the "
                 "analytic normal Q_u x Q_v")
    shape = guard.checked(shape, "thicken", notes=notes)
    return BrepBuild(shape, bool(w.exact and b.exact), float(tol), b.kind, notes, None,
                     False, b.fit_seconds + w.seconds)


def to_brep(surface, **kw):
    """``build(surface, **kw).shape``: the build123d Shape."""
    return build(surface, **kw).shape
