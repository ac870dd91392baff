"""XCAF documents and STEP text: OpenCascade's exchange layer, behind a lock.

:func:`build_doc` puts named, coloured shapes with their validation properties into an XCAF
document; :func:`step_bytes` renders it as STEP Part 21 text in memory; :func:`read_step`
reads a file back with names, colours and validation properties, in this process;
:func:`read_step_isolated` (from :mod:`parasurf.kernel.isolated_read`) checks the text first and
reads it in a child process with a time limit and a memory cap, for files that may be damaged or
hostile. Nothing here touches the target path of an export: atomicity and verification belong to
:mod:`parasurf.io`.

OCCT keeps its STEP writer settings (``write.step.unit``, ``write.step.schema``) and its
message printers in process-wide state, and OCP 7.9.3 does not expose the
``DESTEP_Parameters`` object that would avoid it; :func:`occt_settings` sets them under a lock
for one write and restores the previous values afterwards, so no setting leaks out of a call.
"""
from __future__ import annotations

import contextlib
import io
import threading
from dataclasses import dataclass

from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Interface import Interface_Static
from OCP.Message import Message, Message_Gravity
from OCP.Quantity import Quantity_Color, Quantity_TypeOfColor
from OCP.STEPCAFControl import STEPCAFControl_Controller, STEPCAFControl_Reader, STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_StepModelType
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_LabelSequence
from OCP.TDocStd import TDocStd_Document
from OCP.TopoDS import TopoDS_Shape
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import (
    XCAFDoc_Area,
    XCAFDoc_Centroid,
    XCAFDoc_ColorTool,
    XCAFDoc_ColorType,
    XCAFDoc_DocumentTool,
    XCAFDoc_Volume,
)

from ..errors import KernelError
from . import convert, topo
from .isolated_read import read_step_isolated
from .props import Props, props, solid_props

__all__ = ["DocEntry", "ReadEntry", "occt_settings", "build_doc", "step_bytes", "read_step", "read_step_isolated"]

_LOCK = threading.RLock()


def _set_values(cvals: dict[str, str], ivals: dict[str, int]) -> None:
    for k, v in cvals.items():
        if not Interface_Static.SetCVal_s(k, v):
            raise KernelError("Interface_Static", f"{k} = {v!r} was refused")
    for name, number in ivals.items():
        if not Interface_Static.SetIVal_s(name, int(number)):
            raise KernelError("Interface_Static", f"{name} = {number!r} was refused")


@contextlib.contextmanager
def occt_settings(cvals: dict[str, str], ivals: dict[str, int] | None = None):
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
            _set_values(cvals, ivals)
            yield
        finally:
            for k, v in before.items():
                if v:
                    Interface_Static.SetCVal_s(k, v)
            for k, v in before_i.items():
                Interface_Static.SetIVal_s(k, v)
            for p, lev in zip(printers, levels):
                p.SetTraceLevel(lev)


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


def _set_props(label, entry: DocEntry, centroid_scale: float) -> None:
    if entry.props.volume is not None:
        XCAFDoc_Volume.Set_s(label, float(entry.props.volume))
    XCAFDoc_Area.Set_s(label, float(entry.props.area))
    centroid = [float(c) / centroid_scale for c in entry.props.centroid]
    XCAFDoc_Centroid.Set_s(label, convert.pnt(centroid))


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
            _set_props(label, e, centroid_scale)
    return doc


def _write(doc: TDocStd_Document) -> bytes:
    """The STEP text of ``doc`` with the settings in force (names, colours, validation properties)."""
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
    with occt_settings({"write.step.unit": unit_code, "write.step.schema": schema_code},
                       {"write.surfacecurve.mode": int(pcurves)}):
        return _write(doc)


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


def _read_doc(path: str) -> TDocStd_Document:
    with occt_settings({}):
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
    return doc


def _found(label, attr, guid) -> bool:
    # IsAttribute first: OCP's FindAttribute crashes when the attribute is absent.
    return label.IsAttribute(guid) and label.FindAttribute(guid, attr)


def _color(label, shape, color_tool) -> tuple[float, float, float] | None:
    """The colour of a free shape as read back. It comes back on the label for a single solid,
    on the solids of a compound of several, on the shells of a surface model of several shells
    (the split pieces of a revolution about an axis its profile crosses) and on the faces of a
    shell-based surface model."""
    qc = Quantity_Color()
    gen, surf = XCAFDoc_ColorType.XCAFDoc_ColorGen, XCAFDoc_ColorType.XCAFDoc_ColorSurf
    if (XCAFDoc_ColorTool.GetColor_s(label, gen, qc) or XCAFDoc_ColorTool.GetColor_s(label, surf, qc)
            or any(color_tool.GetColor(f, surf, qc) or color_tool.GetColor(f, gen, qc)
                   for f in [shape, *topo.entities(shape, "solid"), *topo.entities(shape, "shell"),
                             *topo.faces(shape)])):
        red, green, blue = (float(c) for c in qc.Values(Quantity_TypeOfColor.Quantity_TOC_sRGB))
        return red, green, blue
    return None


def _entry(label, shape_tool, color_tool) -> ReadEntry:
    name_attr = TDataStd_Name()
    name = name_attr.Get().ToExtString() if _found(label, name_attr, TDataStd_Name.GetID_s()) else None
    shape = shape_tool.GetShape_s(label)
    color = _color(label, shape, color_tool)
    vol, area, cen = XCAFDoc_Volume(), XCAFDoc_Area(), XCAFDoc_Centroid()
    file_volume = vol.Get() if _found(label, vol, XCAFDoc_Volume.GetID_s()) else None
    file_area = area.Get() if _found(label, area, XCAFDoc_Area.GetID_s()) else None
    file_centroid = tuple(convert.xyz(cen.Get()).tolist()) if _found(label, cen, XCAFDoc_Centroid.GetID_s()) else None
    whole = props(shape)
    return ReadEntry(name, color, shape, whole, solid_props(shape, whole), file_volume, file_area, file_centroid)


def read_step(path: str) -> list[ReadEntry]:
    """Read a STEP file with names, colours and validation properties, lengths in mm."""
    doc = _read_doc(path)
    shape_tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    color_tool = XCAFDoc_DocumentTool.ColorTool_s(doc.Main())
    labels = TDF_LabelSequence()
    shape_tool.GetFreeShapes(labels)
    return [_entry(labels.Value(i), shape_tool, color_tool) for i in range(1, labels.Length() + 1)]
