"""Triangulated copies of shapes and OpenCascade's STL and glTF writers.

:func:`meshed_copy` meshes a geometry-sharing copy (the caller's shape keeps whatever
triangulation it has); :func:`write_stl` and :func:`write_glb` write an already meshed shape
into the temporary path the caller gives them (:mod:`parasurf.io.mesh` reads it back).
"""
from __future__ import annotations

from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.Message import Message_ProgressRange
from OCP.RWGltf import RWGltf_CafWriter
from OCP.RWMesh import RWMesh_CoordinateSystem
from OCP.StlAPI import StlAPI_Writer
from OCP.TCollection import TCollection_AsciiString
from OCP.TColStd import TColStd_IndexedDataMapOfStringString
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Shape

from ..errors import KernelError
from . import exchange, topo

__all__ = ["meshed_copy", "triangle_count", "write_stl", "write_glb"]


def _triangulations(meshed: TopoDS_Shape) -> list:
    """The triangulation of every face (None where a face has none)."""
    return [BRep_Tool.Triangulation_s(face, TopLoc_Location()) for face in topo.faces(meshed)]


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
    missing = sum(tri is None for tri in _triangulations(copy))
    if missing:
        raise KernelError("BRepMesh_IncrementalMesh", f"{missing} face(s) got no triangulation")
    return copy


def triangle_count(meshed: TopoDS_Shape) -> int:
    """Triangles of a meshed shape, summed over its faces (as any exporter sees them)."""
    return sum(tri.NbTriangles() for tri in _triangulations(meshed) if tri is not None)


def write_stl(meshed: TopoDS_Shape, path: str) -> None:
    """Binary STL of an already meshed shape into ``path`` (the caller's temporary file)."""
    with exchange.occt_settings({}):
        writer = StlAPI_Writer()
        writer.ASCIIMode = False
        try:
            ok = writer.Write(meshed, str(path))
        except Exception as exc:  # noqa: BLE001
            raise KernelError("StlAPI_Writer.Write", str(exc)) from None
    if not ok:
        raise KernelError("StlAPI_Writer.Write", f"writing {path} failed")


def write_glb(entries: list[exchange.DocEntry], path: str) -> None:
    """Binary glTF (.glb) of already meshed entries, named and coloured, in metres with +Y up.

    The glTF convention (metres, +Y up) is applied by the writer's coordinate converter
    from the document's millimetres and OCCT's +Z up: (x, y, z) mm -> (x, z, -y) / 1000 m.
    """
    doc = exchange.build_doc(entries, with_props=False)
    with exchange.occt_settings({}):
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
