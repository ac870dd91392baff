"""Shapes made ready for a file: finiteness checked, placement baked, closed faces split,
revolved conics as their exact rational B-spline form. The input is never touched.

Each function answers one question a writer of STEP (or a mesh) has before it starts: is
every number of the shape finite (:func:`non_finite`), is the shape at the identity
placement (:func:`baked`), which faces must be divided for readers outside OpenCascade
(:func:`prepared`, :func:`exact_nurbs_conics`).
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy, BRepBuilderAPI_NurbsConvert, BRepBuilderAPI_Transform
from OCP.BRepTools import BRepTools
from OCP.Geom import (
    Geom_BSplineCurve,
    Geom_Ellipse,
    Geom_Hyperbola,
    Geom_Parabola,
    Geom_SurfaceOfRevolution,
    Geom_TrimmedCurve,
)
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.ShapeUpgrade import ShapeUpgrade_ShapeDivideClosed
from OCP.TopAbs import TopAbs_COMPOUND
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS, TopoDS_Shape

from ..errors import KernelError
from . import convert, topo

__all__ = ["non_finite", "baked", "prepared", "exact_nurbs_conics"]


def _spline_curve_numbers(ad) -> list[float]:
    """Poles, weights and knots of an adaptor's curve when it is a spline or Bezier, else []."""
    kind = ad.GetType()
    if kind == GeomAbs_CurveType.GeomAbs_BSplineCurve:
        c = ad.BSpline()
        nums = [c.Knot(i) for i in range(1, c.NbKnots() + 1)]
    elif kind == GeomAbs_CurveType.GeomAbs_BezierCurve:
        c = ad.Bezier()
        nums = []
    else:
        return []  # elementary curves: a bad number shows in the vertices or the box
    for i in range(1, c.NbPoles() + 1):
        nums += list(convert.xyz(c.Pole(i)))
        if c.IsRational():
            nums.append(c.Weight(i))
    return nums


def _curve_numbers(edge) -> list[float]:
    """Poles (and weights, knots) of the edge's 3-D curve when it is a spline or Bezier."""
    if not BRep_Tool.IsGeometric_s(edge):
        return []
    try:
        return _spline_curve_numbers(BRepAdaptor_Curve(edge))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepAdaptor_Curve", str(exc)) from None


def _surface_numbers(face) -> list[float]:
    """Poles, weights and knots of the face's surface when it is a spline or Bezier, of the
    curve it sweeps when it is a revolution or extrusion, and an offset surface's distance."""
    ad = BRepAdaptor_Surface(face, False)
    kind = ad.GetType()
    types = GeomAbs_SurfaceType
    if kind in (types.GeomAbs_SurfaceOfRevolution, types.GeomAbs_SurfaceOfExtrusion):
        return _spline_curve_numbers(ad.BasisCurve())
    if kind == types.GeomAbs_OffsetSurface:
        return [ad.OffsetValue()]
    if kind == types.GeomAbs_BSplineSurface:
        s = ad.BSpline()
        nums = [s.UKnot(i) for i in range(1, s.NbUKnots() + 1)]
        nums += [s.VKnot(i) for i in range(1, s.NbVKnots() + 1)]
    elif kind == types.GeomAbs_BezierSurface:
        s = ad.Bezier()
        nums = []
    else:
        return []  # elementary surfaces: a bad number shows in the vertices or the box
    for i in range(1, s.NbUPoles() + 1):
        for j in range(1, s.NbVPoles() + 1):
            nums += list(convert.xyz(s.Pole(i, j)))
            if s.IsURational() or s.IsVRational():
                nums.append(s.Weight(i, j))
    return nums


def _finite(numbers: list[float]) -> bool:
    nums = np.array(numbers, dtype=np.float64)
    return not nums.size or bool(np.all(np.isfinite(nums)))


def _non_finite_box(shape: TopoDS_Shape) -> str | None:
    try:
        box = topo.bbox(shape, optimal=False)
    except KernelError as exc:
        return f"its bounding box cannot be computed ({exc.kernel_message})"
    if box is None:
        return "its bounding box is void or unbounded"
    if not np.all(np.isfinite(box)):
        return f"its bounding box is not finite ({box.tolist()})"
    return None


def non_finite(shape: TopoDS_Shape) -> str | None:
    """Describe the first non-finite number of ``shape`` (vertex, pole, weight, knot, location,
    bounding box), or None when every one is finite."""
    loc = shape.Location().Transformation()
    trsf = [loc.Value(r, c) for r in (1, 2, 3) for c in (1, 2, 3, 4)]
    if not np.all(np.isfinite(trsf)):
        return "its placement (location) is not finite"
    for k, face in enumerate(topo.faces(shape)):
        if not _finite(_surface_numbers(face)):
            return f"face {k} has a surface with non-finite poles, weights or knots"
    for k, edge in enumerate(topo.edges(shape)):
        if not _finite(_curve_numbers(edge)):
            return f"edge {k} has a curve with non-finite poles, weights, knots or range"
    verts = topo.entities(shape, "vertex")
    if verts:
        xyz = np.array([BRep_Tool.Pnt_s(v).Coord() for v in verts], dtype=np.float64)
        bad = ~np.isfinite(xyz)
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            return f"vertex {i} has coordinates {tuple(float(x) for x in xyz[i])}"
    return _non_finite_box(shape) if topo.count(shape, "face") else None


def baked(shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape`` with its top-level placement moved into the geometry.

    XCAF turns a located top-level shape into an assembly with one component, which
    would put the name and validation properties on a different STEP product than the
    geometry; a copy with the identity location avoids that. The input is not touched.
    """
    loc = shape.Location()
    if loc.IsIdentity():
        return shape
    try:
        return BRepBuilderAPI_Transform(shape.Located(TopLoc_Location()), loc.Transformation(), True).Shape()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepBuilderAPI_Transform", str(exc)) from None


def _split_closed(shape: TopoDS_Shape) -> TopoDS_Shape:
    """``shape`` with every face closed in a periodic direction divided in two along it."""
    try:
        div = ShapeUpgrade_ShapeDivideClosed(shape)
        div.SetNbSplitPoints(1)
        div.Perform()
        out = div.Result()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("ShapeUpgrade_ShapeDivideClosed", str(exc)) from None
    if out.IsNull():
        raise KernelError("ShapeUpgrade_ShapeDivideClosed", "returned a null shape")
    return out


def prepared(shape: TopoDS_Shape, *, split_closed: bool) -> TopoDS_Shape:
    """The shape as it is written to STEP: closed faces split, wrapped in a compound.

    A face closed in a periodic direction and bounded only by its seam and poles (the one
    face of a full sphere) is written by OCCT with a VERTEX_LOOP bound, which readers
    outside OpenCascade may refuse (arris 0.9.1 does); ``split_closed`` divides every such
    face in two along its periodic directions (ShapeUpgrade_ShapeDivideClosed), which
    changes the topology but not the geometry. The compound makes XCAF put the names and
    validation properties on the product itself rather than on a shape aspect of it.
    The input is not touched.
    """
    out = _segmented_closed_curves(_split_closed(shape) if split_closed else shape)
    return out if out.ShapeType() == TopAbs_COMPOUND else topo.compound([out])


def _segmented_closed_curves(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A copy of ``shape`` in which every edge lying on part of a closed B-spline curve has the
    segment of that curve over its own range as its 3-D curve.

    Splitting a closed face in two halves its boundary edges but keeps each half on the
    whole closed curve (an offset rim, approximated by OCCT as a closed B-spline); a reader
    locating the vertices on a closed curve may put the end of a half at the curve's start
    (arris 0.9.1 refuses such an edge: "the edge's end is at 0 on its curve, not past its
    start"). ``Geom_BSplineCurve.Segment`` keeps the parametrisation, so the pcurves and the
    edge's range stay valid and the geometry is unchanged.

    Only the edges with a vertex at the curve's closing point are segmented, since only there is
    the vertex ambiguous; an interior piece is left on the whole curve.
    """
    try:
        copy = BRepBuilderAPI_Copy(shape, True, False).Shape()
        builder = BRep_Builder()
        for e in topo.edges(copy):
            if BRep_Tool.Degenerated_s(e) or not BRep_Tool.IsGeometric_s(e):
                continue
            loc = TopLoc_Location()
            curve = BRep_Tool.Curve_s(e, loc, 0.0, 0.0)
            first, last = BRep_Tool.Range_s(e)
            if not isinstance(curve, Geom_BSplineCurve) or not curve.IsClosed():
                continue
            c0, c1 = curve.FirstParameter(), curve.LastParameter()
            eps = 1e-12 * (c1 - c0)
            at_start, at_end = first <= c0 + eps, last >= c1 - eps
            if at_start == at_end:  # the whole curve, or an interior piece (no seam vertex)
                continue
            seg = curve.Copy()
            seg.Segment(first, last)
            if _same_curve(seg, curve, first, last, BRep_Tool.Tolerance_s(e)):
                builder.UpdateEdge(e, seg, loc, BRep_Tool.Tolerance_s(e))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("segment closed edge curves", str(exc)) from None
    return copy


def _same_curve(seg, curve, first: float, last: float, tolerance: float) -> bool:
    """Whether ``seg`` has ``curve``'s range and points over [first, last] (a periodic curve's
    segment may be re-parametrised by a period; such an edge keeps its whole curve)."""
    if abs(seg.FirstParameter() - first) > 1e-12 * (1 + abs(first)) or \
            abs(seg.LastParameter() - last) > 1e-12 * (1 + abs(last)):
        return False
    ts = [first + (last - first) * k / 8 for k in range(9)]
    return max(seg.Value(t).Distance(curve.Value(t)) for t in ts) <= 1e-3 * tolerance


#: conics whose surfaces of revolution are written as their exact rational B-spline form
_CONICS = (Geom_Ellipse, Geom_Parabola, Geom_Hyperbola)


def _conic_revolution(face) -> str | None:
    """The conic's name when ``face`` lies on a Geom_SurfaceOfRevolution of an ellipse,
    parabola or hyperbola (possibly trimmed), else None."""
    surf = BRep_Tool.Surface_s(face)
    if not isinstance(surf, Geom_SurfaceOfRevolution):
        return None
    curve = surf.BasisCurve()
    while isinstance(curve, Geom_TrimmedCurve):
        curve = curve.BasisCurve()
    return type(curve).__name__[5:].lower() if isinstance(curve, _CONICS) else None


def _surface_deviation(converted, original, n: int = 9) -> float:
    """Largest distance (mm) from an ``n x n`` grid of points of the face ``converted`` (cell
    centres of its UV bounds, so none sits on a pole, where the projection is undefined) to
    the surface of the face ``original``, by orthogonal projection; inf when a projection fails."""
    target = BRep_Tool.Surface_s(original)
    conv = BRep_Tool.Surface_s(converted)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(converted)
    f = (np.arange(n) + 0.5) / n
    worst = 0.0
    for u in u0 + f * (u1 - u0):
        for v in v0 + f * (v1 - v0):
            p = conv.Value(float(u), float(v))
            proj = GeomAPI_ProjectPointOnSurf(p, target)
            if proj.NbPoints() == 0:
                return float("inf")
            worst = max(worst, proj.LowerDistance())
    return worst


def _converted(shape: TopoDS_Shape, faces: list) -> tuple[TopoDS_Shape, float]:
    """``BRepBuilderAPI_NurbsConvert`` of ``shape`` and the largest deviation of its revolved-conic faces."""
    try:
        conv = BRepBuilderAPI_NurbsConvert(shape, True)
        out = conv.Shape()
        worst = 0.0
        for f in faces:
            if _conic_revolution(f) is None:
                continue
            # ModifiedShape maps the face to its converted copy (the conversion keeps topology)
            worst = max(worst, _surface_deviation(TopoDS.Face_s(conv.ModifiedShape(f)), f))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepBuilderAPI_NurbsConvert", str(exc)) from None
    return out, worst


def exact_nurbs_conics(shape: TopoDS_Shape, max_deviation: float) -> tuple[TopoDS_Shape, list[str]]:
    """``shape`` with its surfaces of revolution of conics as exact rational B-splines, and notes.

    OCCT writes a revolved ellipse, parabola or hyperbola as SURFACE_OF_REVOLUTION of the
    conic with no edge at the pole (STEP has no degenerate edges); arris 0.9.1 refuses
    such faces ("pcurves jump" on a split ellipsoid, "degenerate circle ... winds 0.5 of a
    turn" on a paraboloid dish) while it reads the rational B-spline form of the same
    surface, whose pole is a row of coincident poles. ``BRepBuilderAPI_NurbsConvert``
    builds that form exactly: the conic as a rational quadratic B-spline times the
    rational quadratic circle (GeomConvert), weights and all. The exactness is verified
    here, not assumed: every converted face is sampled at the 9 x 9 cell centres of its
    parameter range and each point projected onto the original surface; a distance above
    ``max_deviation`` (mm) is a KernelError. Shapes without such faces are returned as
    they are (the same object) with no notes. The input is not touched.
    """
    faces = topo.faces(shape)
    kinds = sorted({k for k in (_conic_revolution(f) for f in faces) if k is not None})
    if not kinds:
        return shape, []
    out, worst = _converted(shape, faces)
    if not worst <= max_deviation:
        raise KernelError("BRepBuilderAPI_NurbsConvert",
                          f"the rational B-spline form of a revolved {'/'.join(kinds)} deviates by {worst:.3g} mm "
                          f"from the surface (allowed {max_deviation:.3g} mm)")
    note = (f"surface(s) of revolution of {', '.join(kinds)} written as their exact rational B-spline form "
            f"(BRepBuilderAPI_NurbsConvert; largest distance to the original surface {worst:.2g} mm on "
            f"9 x 9 cell centres per face), since arris 0.9.1 refuses SURFACE_OF_REVOLUTION faces of conics "
            "that meet the axis; every face was converted (planes and other faces stay exact too)")
    return out, [note]
