"""OpenCascade side of :mod:`parasurf.export`: every OCP call of the export layer lives here.

Nothing in this module touches the target path of an export: it measures shapes,
builds XCAF documents, renders STEP text into memory, writes meshes into a
temporary path it is given, and reads files back. Atomicity, validation policy
and reports belong to :mod:`parasurf.export`.

OCCT keeps its STEP writer settings (``write.step.unit``, ``write.step.schema``)
and its message printers in process-wide state, and OCP 7.9.3 does not expose the
``DESTEP_Parameters`` object that would avoid it; :func:`_occt_settings` sets them
under a lock for one write and restores the previous values afterwards, so no
setting leaks out of a call.
"""
from __future__ import annotations

import contextlib
import io
import threading
from dataclasses import dataclass

import numpy as np

from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy, BRepBuilderAPI_NurbsConvert, BRepBuilderAPI_Transform
from OCP.BRepTools import BRepTools
from OCP.Geom import Geom_Ellipse, Geom_Hyperbola, Geom_Parabola, Geom_SurfaceOfRevolution, Geom_TrimmedCurve
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.gp import gp_Pnt
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Interface import Interface_Static
from OCP.Message import Message, Message_Gravity, Message_ProgressRange
from OCP.Quantity import Quantity_Color, Quantity_TypeOfColor
from OCP.RWGltf import RWGltf_CafWriter
from OCP.RWMesh import RWMesh_CoordinateSystem
from OCP.StlAPI import StlAPI_Writer
from OCP.ShapeUpgrade import ShapeUpgrade_ShapeDivideClosed
from OCP.STEPCAFControl import STEPCAFControl_Controller, STEPCAFControl_Reader, STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_StepModelType
from OCP.TCollection import TCollection_AsciiString, TCollection_ExtendedString
from OCP.TColStd import TColStd_IndexedDataMapOfStringString
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_LabelSequence
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_COMPOUND, TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID, TopAbs_VERTEX
from OCP.TopExp import TopExp_Explorer
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Shape
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import (XCAFDoc_Area, XCAFDoc_Centroid, XCAFDoc_ColorTool, XCAFDoc_ColorType,
                         XCAFDoc_DocumentTool, XCAFDoc_Volume)

from ..errors import KernelError
from ..kernel.props import AREA_PIECES, PROPS_EPS, Props, _pieces, _spans, props, solid_props  # noqa: F401  # moved to kernel/props.py

__all__: list[str] = []

_LOCK = threading.RLock()


# --------------------------------------------------------------------------- shapes

def topods(obj) -> TopoDS_Shape | None:
    """The ``TopoDS_Shape`` behind a build123d Shape (``.wrapped``) or a raw one; None otherwise."""
    if isinstance(obj, TopoDS_Shape):
        return obj
    wrapped = getattr(obj, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):
        return wrapped
    return None


def _sub(shape: TopoDS_Shape, kind) -> list:
    out = []
    exp = TopExp_Explorer(shape, kind)
    while exp.More():
        out.append(exp.Current())
        exp.Next()
    return out


def count(shape: TopoDS_Shape, what: str) -> int:
    """Number of sub-shapes of a kind ("face", "solid"), shared ones counted once per use."""
    return len(_sub(shape, {"face": TopAbs_FACE, "solid": TopAbs_SOLID}[what]))


def bbox(shape: TopoDS_Shape, *, optimal: bool = True) -> np.ndarray | None:
    """Axis-aligned bounding box ``(2, 3)`` [[xmin, ymin, zmin], [xmax, ymax, zmax]] of the exact
    geometry (not of a triangulation; OCCT still widens it by ~1e-7); None when void or open."""
    box = Bnd_Box()
    try:
        if optimal:
            BRepBndLib.AddOptimal_s(shape, box, False, False)
        else:
            BRepBndLib.Add_s(shape, box, False)
    except Exception as exc:  # noqa: BLE001 - OCCT raises Standard_Failure subclasses
        raise KernelError("bounding box", str(exc)) from None
    if box.IsVoid() or box.IsOpen():
        return None
    return np.array(box.Get(), dtype=np.float64).reshape(2, 3)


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
        p = c.Pole(i)
        nums += [p.X(), p.Y(), p.Z()]
        if c.IsRational():
            nums.append(c.Weight(i))
    return nums


def _curve_numbers(edge) -> list[float]:
    """Poles (and weights, knots) of the edge's 3-D curve when it is a spline or Bezier."""
    if not BRep_Tool.IsGeometric_s(TopoDS.Edge_s(edge)):
        return []
    try:
        return _spline_curve_numbers(BRepAdaptor_Curve(TopoDS.Edge_s(edge)))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepAdaptor_Curve", str(exc)) from None


def _surface_numbers(face) -> list[float]:
    """Poles, weights and knots of the face's surface when it is a spline or Bezier, of the
    curve it sweeps when it is a revolution or extrusion, and an offset surface's distance."""
    ad = BRepAdaptor_Surface(TopoDS.Face_s(face), False)
    kind = ad.GetType()
    T = GeomAbs_SurfaceType
    if kind in (T.GeomAbs_SurfaceOfRevolution, T.GeomAbs_SurfaceOfExtrusion):
        return _spline_curve_numbers(ad.BasisCurve())
    if kind == T.GeomAbs_OffsetSurface:
        return [ad.OffsetValue()]
    if kind == T.GeomAbs_BSplineSurface:
        s = ad.BSpline()
        nums = [s.UKnot(i) for i in range(1, s.NbUKnots() + 1)]
        nums += [s.VKnot(i) for i in range(1, s.NbVKnots() + 1)]
    elif kind == T.GeomAbs_BezierSurface:
        s = ad.Bezier()
        nums = []
    else:
        return []  # elementary surfaces: a bad number shows in the vertices or the box
    for i in range(1, s.NbUPoles() + 1):
        for j in range(1, s.NbVPoles() + 1):
            p = s.Pole(i, j)
            nums += [p.X(), p.Y(), p.Z()]
            if s.IsURational() or s.IsVRational():
                nums.append(s.Weight(i, j))
    return nums


def non_finite(shape: TopoDS_Shape) -> str | None:
    """Describe the first non-finite number of ``shape`` (vertex, pole, weight, knot, location,
    bounding box), or None when every one is finite."""
    loc = shape.Location().Transformation()
    trsf = [loc.Value(r, c) for r in (1, 2, 3) for c in (1, 2, 3, 4)]
    if not np.all(np.isfinite(trsf)):
        return "its placement (location) is not finite"
    for k, face in enumerate(_sub(shape, TopAbs_FACE)):
        nums = np.array(_surface_numbers(face), dtype=np.float64)
        if nums.size and not np.all(np.isfinite(nums)):
            return f"face {k} has a surface with non-finite poles, weights or knots"
    for k, edge in enumerate(_sub(shape, TopAbs_EDGE)):
        nums = np.array(_curve_numbers(edge), dtype=np.float64)
        if nums.size and not np.all(np.isfinite(nums)):
            return f"edge {k} has a curve with non-finite poles, weights, knots or range"
    verts = _sub(shape, TopAbs_VERTEX)
    if verts:
        xyz = np.array([BRep_Tool.Pnt_s(TopoDS.Vertex_s(v)).Coord() for v in verts], dtype=np.float64)
        bad = ~np.isfinite(xyz)
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            return f"vertex {i} has coordinates {tuple(float(x) for x in xyz[i])}"
    if count(shape, "face"):
        try:
            box = bbox(shape, optimal=False)
        except KernelError as exc:
            return f"its bounding box cannot be computed ({exc.kernel_message})"
        if box is None:
            return "its bounding box is void or unbounded"
        if not np.all(np.isfinite(box)):
            return f"its bounding box is not finite ({box.tolist()})"
    return None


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
    out = shape
    if split_closed:
        try:
            div = ShapeUpgrade_ShapeDivideClosed(shape)
            div.SetNbSplitPoints(1)
            div.Perform()
            out = div.Result()
        except Exception as exc:  # noqa: BLE001
            raise KernelError("ShapeUpgrade_ShapeDivideClosed", str(exc)) from None
        if out.IsNull():
            raise KernelError("ShapeUpgrade_ShapeDivideClosed", "returned a null shape")
        out = _segmented_closed_curves(out)
    return out if out.ShapeType() == TopAbs_COMPOUND else compound([out])


def _segmented_closed_curves(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A copy of ``shape`` in which every edge lying on part of a closed B-spline curve has the
    segment of that curve over its own range as its 3-D curve.

    Splitting a closed face in two halves its boundary edges but keeps each half on the
    whole closed curve (an offset rim, approximated by OCCT as a closed B-spline); a reader
    locating the vertices on a closed curve may put the end of a half at the curve's start
    (arris 0.9.1 refuses such an edge: "the edge's end is at 0 on its curve, not past its
    start"). ``Geom_BSplineCurve.Segment`` keeps the parametrisation, so the pcurves and the
    edge's range stay valid and the geometry is unchanged.
    """
    from OCP.Geom import Geom_BSplineCurve
    try:
        copy = BRepBuilderAPI_Copy(shape, True, False).Shape()
        builder = BRep_Builder()
        for edge in _sub(copy, TopAbs_EDGE):
            e = TopoDS.Edge_s(edge)
            if BRep_Tool.Degenerated_s(e) or not BRep_Tool.IsGeometric_s(e):
                continue
            loc = TopLoc_Location()
            curve = BRep_Tool.Curve_s(e, loc, 0.0, 0.0)
            first, last = BRep_Tool.Range_s(e)
            if not isinstance(curve, Geom_BSplineCurve) or not curve.IsClosed():
                continue
            c0, c1 = curve.FirstParameter(), curve.LastParameter()
            eps = 1e-12 * (c1 - c0)
            if first <= c0 + eps and last >= c1 - eps:
                continue
            seg = curve.Copy()
            seg.Segment(first, last)
            builder.UpdateEdge(e, seg, loc, BRep_Tool.Tolerance_s(e))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("segment closed edge curves", str(exc)) from None
    return copy


#: conics whose surfaces of revolution are written as their exact rational B-spline form
_CONICS = (Geom_Ellipse, Geom_Parabola, Geom_Hyperbola)


def _conic_revolution(face) -> str | None:
    """The conic's name when ``face`` lies on a Geom_SurfaceOfRevolution of an ellipse,
    parabola or hyperbola (possibly trimmed), else None."""
    surf = BRep_Tool.Surface_s(TopoDS.Face_s(face))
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
    target = BRep_Tool.Surface_s(TopoDS.Face_s(original))
    conv = BRep_Tool.Surface_s(TopoDS.Face_s(converted))
    u0, u1, v0, v1 = BRepTools.UVBounds_s(TopoDS.Face_s(converted))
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


def exact_nurbs_conics(shape: TopoDS_Shape, max_deviation: float) -> tuple[TopoDS_Shape, list[str]]:
    """``shape`` with its surfaces of revolution of conics as exact rational B-splines, and notes.

    OCCT writes a revolved ellipse, parabola or hyperbola as SURFACE_OF_REVOLUTION of the
    conic with no edge at the pole (STEP has no degenerate edges); arris 0.9.1 refuses
    such faces ("pcurves jump" on a split ellipsoid, "degenerate circle ... winds 0.5 of a
    turn" on a paraboloid dish) while it reads the rational B-spline form of the same
    surface, whose pole is a row of coincident poles. ``BRepBuilderAPI_NurbsConvert``
    builds that form exactly: the conic as a rational quadratic B-spline times the
    rational quadratic circle (GeomConvert), weights and all. The exactness is verified
    here, not assumed: every converted face is sampled at the 9 x 9 cell centres of its parameter range
    and each point projected onto the original surface; a distance above
    ``max_deviation`` (mm) is a KernelError. Shapes without such faces are returned as
    they are (the same object) with no notes. The input is not touched.
    """
    faces = _sub(shape, TopAbs_FACE)
    kinds = sorted({k for k in (_conic_revolution(f) for f in faces) if k is not None})
    if not kinds:
        return shape, []
    try:
        conv = BRepBuilderAPI_NurbsConvert(shape, True)
        out = conv.Shape()
        worst = 0.0
        for f in faces:
            if _conic_revolution(f) is None:
                continue
            # ModifiedShape maps the face to its converted copy (the conversion keeps topology)
            worst = max(worst, _surface_deviation(conv.ModifiedShape(f), f))
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepBuilderAPI_NurbsConvert", str(exc)) from None
    if not worst <= max_deviation:
        raise KernelError("BRepBuilderAPI_NurbsConvert",
                          f"the rational B-spline form of a revolved {'/'.join(kinds)} deviates by {worst:.3g} mm "
                          f"from the surface (allowed {max_deviation:.3g} mm)")
    note = (f"surface(s) of revolution of {', '.join(kinds)} written as their exact rational B-spline form "
            f"(BRepBuilderAPI_NurbsConvert; largest distance to the original surface {worst:.2g} mm on "
            f"9 x 9 cell centres per face), since arris 0.9.1 refuses SURFACE_OF_REVOLUTION faces of conics "
            "that meet the axis; every face was converted (planes and other faces stay exact too)")
    return out, [note]


def compound(shapes: list[TopoDS_Shape]) -> TopoDS_Compound:
    """A compound holding ``shapes`` (shared, not copied)."""
    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    for s in shapes:
        builder.Add(comp, s)
    return comp


# --------------------------------------------------------------------------- settings

@contextlib.contextmanager
def _occt_settings(cvals: dict[str, str], ivals: dict[str, int] | None = None):
    """Set Interface_Static text and integer values and silence OCCT's printers, restoring all on exit."""
    ivals = ivals or {}
    with _LOCK:
        STEPCAFControl_Controller.Init_s()
        before = {k: Interface_Static.CVal_s(k) for k in cvals}
        before_i = {k: Interface_Static.IVal_s(k) for k in ivals}
        printers = list(Message.DefaultMessenger_s().Printers())
        levels = [p.GetTraceLevel() for p in printers]
        try:
            for p in printers:
                p.SetTraceLevel(Message_Gravity.Message_Fail)
            for k, v in cvals.items():
                if not Interface_Static.SetCVal_s(k, v):
                    raise KernelError("Interface_Static", f"{k} = {v!r} was refused")
            for k, v in ivals.items():
                if not Interface_Static.SetIVal_s(k, int(v)):
                    raise KernelError("Interface_Static", f"{k} = {v!r} was refused")
            yield
        finally:
            for k, v in before.items():
                if v:
                    Interface_Static.SetCVal_s(k, v)
            for k, v in before_i.items():
                Interface_Static.SetIVal_s(k, v)
            for p, lev in zip(printers, levels):
                p.SetTraceLevel(lev)


# --------------------------------------------------------------------------- XCAF documents

def _new_doc() -> TDocStd_Document:
    doc = TDocStd_Document(TCollection_ExtendedString("MDTV-XCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(doc)
    # parasurf's model unit is the millimetre: the document says so, the writer scales
    # to the file unit from it and the reader scales back to it.
    XCAFDoc_DocumentTool.SetLengthUnit_s(doc, 0.001)
    return doc


@dataclass(frozen=True)
class DocEntry:
    """One product of an XCAF document: name, sRGB colour, shape (identity location), properties."""

    name: str
    color: tuple[float, float, float]
    shape: TopoDS_Shape
    props: Props


def _srgb(rgb) -> Quantity_Color:
    return Quantity_Color(float(rgb[0]), float(rgb[1]), float(rgb[2]), Quantity_TypeOfColor.Quantity_TOC_sRGB)


def build_doc(entries: list[DocEntry], *, centroid_scale: float = 1.0, with_props: bool = True) -> TDocStd_Document:
    """An XCAF document with one free shape per entry, named, coloured and with validation props.

    ``centroid_scale`` divides the centroid written as a validation property: OCCT 7.9
    writes XCAFDoc_Centroid unscaled into the file's (possibly inch or metre) geometric
    context while it scales the geometry, so the point must be given in file units
    (volume and area are written with their own derived millimetre units and need nothing).
    """
    doc = _new_doc()
    shape_tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    color_tool = XCAFDoc_DocumentTool.ColorTool_s(doc.Main())
    shape_tool.SetAutoNaming_s(False)
    for e in entries:
        label = shape_tool.AddShape(e.shape, False, False)
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(e.name))
        color_tool.SetColor(label, _srgb(e.color), XCAFDoc_ColorType.XCAFDoc_ColorGen)
        color_tool.SetColor(label, _srgb(e.color), XCAFDoc_ColorType.XCAFDoc_ColorSurf)
        if with_props:
            if e.props.volume is not None:
                XCAFDoc_Volume.Set_s(label, float(e.props.volume))
            XCAFDoc_Area.Set_s(label, float(e.props.area))
            cx, cy, cz = (float(c) / centroid_scale for c in e.props.centroid)
            XCAFDoc_Centroid.Set_s(label, gp_Pnt(cx, cy, cz))
    return doc


def step_bytes(entries: list[DocEntry], *, unit_code: str, schema_code: str, centroid_scale: float,
               pcurves: bool = False) -> bytes:
    """The STEP Part 21 text of ``entries`` (names, colours, validation properties) as bytes.

    Parameters
    ----------
    unit_code : str
        OCCT ``write.step.unit`` value ("MM", "INCH", "M").
    schema_code : str
        OCCT ``write.step.schema`` value ("AP214IS", "AP242DIS").
    centroid_scale : float
        Millimetres per file unit (see :func:`build_doc`).
    pcurves : bool
        Write the edges' parametric curves on their faces (``write.surfacecurve.mode``).
    """
    doc = build_doc(entries, centroid_scale=centroid_scale)
    with _occt_settings({"write.step.unit": unit_code, "write.step.schema": schema_code},
                        {"write.surfacecurve.mode": int(pcurves)}):
        writer = STEPCAFControl_Writer()
        writer.SetColorMode(True)
        writer.SetNameMode(True)
        writer.SetPropsMode(True)
        writer.SetLayerMode(False)
        try:
            ok = writer.Transfer(doc, STEPControl_StepModelType.STEPControl_AsIs)
        except Exception as exc:  # noqa: BLE001
            raise KernelError("STEPCAFControl_Writer.Transfer", str(exc)) from None
        if not ok:
            raise KernelError("STEPCAFControl_Writer.Transfer", "the document was not translated")
        buf = io.BytesIO()
        status = writer.WriteStream(buf)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise KernelError("STEPCAFControl_Writer.WriteStream", f"status {status.name}")
    return buf.getvalue()


@dataclass(frozen=True)
class ReadEntry:
    """One free shape read back from a STEP file (model units, mm)."""

    name: str | None
    color: tuple[float, float, float] | None
    shape: TopoDS_Shape
    props: Props
    solids: list[Props]
    file_volume: float | None
    file_area: float | None
    file_centroid: tuple[float, float, float] | None


def read_step(path: str) -> list[ReadEntry]:
    """Read a STEP file with names, colours and validation properties, lengths in mm."""
    with _occt_settings({}):
        doc = _new_doc()
        reader = STEPCAFControl_Reader()
        reader.SetColorMode(True)
        reader.SetNameMode(True)
        reader.SetPropsMode(True)
        status = reader.ReadFile(str(path))
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise KernelError("STEPCAFControl_Reader.ReadFile", f"status {status.name} for {path}")
        try:
            ok = reader.Transfer(doc)
        except Exception as exc:  # noqa: BLE001
            raise KernelError("STEPCAFControl_Reader.Transfer", str(exc)) from None
        if not ok:
            raise KernelError("STEPCAFControl_Reader.Transfer", f"nothing translated from {path}")
    shape_tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    color_tool = XCAFDoc_DocumentTool.ColorTool_s(doc.Main())
    labels = TDF_LabelSequence()
    shape_tool.GetFreeShapes(labels)
    out = []
    for i in range(1, labels.Length() + 1):
        label = labels.Value(i)
        # IsAttribute first: OCP's FindAttribute crashes when the attribute is absent.
        def found(attr, guid):
            return label.IsAttribute(guid) and label.FindAttribute(guid, attr)

        name_attr = TDataStd_Name()
        name = name_attr.Get().ToExtString() if found(name_attr, TDataStd_Name.GetID_s()) else None
        color = None
        qc = Quantity_Color()
        shape = shape_tool.GetShape_s(label)
        gen, surf = XCAFDoc_ColorType.XCAFDoc_ColorGen, XCAFDoc_ColorType.XCAFDoc_ColorSurf
        # The colour comes back on the label for a single solid, on the solids of a
        # compound of several, on the shells of a surface model of several shells (the
        # split pieces of a revolution about an axis its profile crosses) and on the faces
        # of a shell-based surface model.
        if (XCAFDoc_ColorTool.GetColor_s(label, gen, qc) or XCAFDoc_ColorTool.GetColor_s(label, surf, qc)
                or any(color_tool.GetColor(f, surf, qc) or color_tool.GetColor(f, gen, qc)
                       for f in [shape, *_sub(shape, TopAbs_SOLID), *_sub(shape, TopAbs_SHELL),
                                 *_sub(shape, TopAbs_FACE)])):
            color = tuple(float(c) for c in qc.Values(Quantity_TypeOfColor.Quantity_TOC_sRGB))
        vol, area, cen = XCAFDoc_Volume(), XCAFDoc_Area(), XCAFDoc_Centroid()
        file_volume = vol.Get() if found(vol, XCAFDoc_Volume.GetID_s()) else None
        file_area = area.Get() if found(area, XCAFDoc_Area.GetID_s()) else None
        file_centroid = None
        if found(cen, XCAFDoc_Centroid.GetID_s()):
            p = cen.Get()
            file_centroid = (p.X(), p.Y(), p.Z())
        whole = props(shape)
        out.append(ReadEntry(name, color, shape, whole, solid_props(shape, whole),
                             file_volume, file_area, file_centroid))
    return out


# --------------------------------------------------------------------------- meshes

def meshed_copy(shape: TopoDS_Shape, deflection: float, angular: float) -> TopoDS_Shape:
    """A geometry-sharing copy of ``shape`` carrying a fresh triangulation.

    BRepMesh stores triangles on the shape's faces; meshing a copy keeps the caller's
    shape (and any triangulation it already has) untouched.
    """
    try:
        copy = BRepBuilderAPI_Copy(shape, False, False).Shape()
        mesher = BRepMesh_IncrementalMesh(copy, deflection, False, angular, False)
        mesher.Perform()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepMesh_IncrementalMesh", str(exc)) from None
    if not mesher.IsDone():
        raise KernelError("BRepMesh_IncrementalMesh", "meshing did not complete")
    missing = 0
    for face in _sub(copy, TopAbs_FACE):
        if BRep_Tool.Triangulation_s(TopoDS.Face_s(face), TopLoc_Location()) is None:
            missing += 1
    if missing:
        raise KernelError("BRepMesh_IncrementalMesh", f"{missing} face(s) got no triangulation")
    return copy


def triangle_count(meshed: TopoDS_Shape) -> int:
    """Triangles of a meshed shape, summed over its faces (as any exporter sees them)."""
    n = 0
    for face in _sub(meshed, TopAbs_FACE):
        tri = BRep_Tool.Triangulation_s(TopoDS.Face_s(face), TopLoc_Location())
        if tri is not None:
            n += tri.NbTriangles()
    return n


def write_stl(meshed: TopoDS_Shape, path: str) -> None:
    """Binary STL of an already meshed shape into ``path`` (the caller's temporary file)."""
    with _occt_settings({}):
        writer = StlAPI_Writer()
        writer.ASCIIMode = False
        try:
            ok = writer.Write(meshed, str(path))
        except Exception as exc:  # noqa: BLE001
            raise KernelError("StlAPI_Writer.Write", str(exc)) from None
    if not ok:
        raise KernelError("StlAPI_Writer.Write", f"writing {path} failed")


def write_glb(entries: list[DocEntry], path: str) -> None:
    """Binary glTF (.glb) of already meshed entries, named and coloured, in metres with +Y up.

    The glTF convention (metres, +Y up) is applied by the writer's coordinate converter
    from the document's millimetres and OCCT's +Z up: (x, y, z) mm -> (x, z, -y) / 1000 m.
    """
    doc = build_doc(entries, with_props=False)
    with _occt_settings({}):
        writer = RWGltf_CafWriter(TCollection_AsciiString(str(path)), True)
        conv = writer.ChangeCoordinateSystemConverter()
        conv.SetInputLengthUnit(0.001)
        conv.SetInputCoordinateSystem(RWMesh_CoordinateSystem.RWMesh_CoordinateSystem_Zup)
        conv.SetOutputLengthUnit(1.0)
        conv.SetOutputCoordinateSystem(RWMesh_CoordinateSystem.RWMesh_CoordinateSystem_glTF)
        writer.SetParallel(False)
        try:
            ok = writer.Perform(doc, TColStd_IndexedDataMapOfStringString(), Message_ProgressRange())
        except Exception as exc:  # noqa: BLE001
            raise KernelError("RWGltf_CafWriter.Perform", str(exc)) from None
    if not ok:
        raise KernelError("RWGltf_CafWriter.Perform", f"writing {path} failed")
