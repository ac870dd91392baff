"""The small constructions every builder uses: edges, wires, faces, sewing, shells and solids.

Each is one OCCT algorithm run under :func:`parasurf.kernel.guard.kernel` and checked with
:func:`~parasurf.kernel.guard.done`, so a failure is a ``KernelError`` in the kernel's words.
"""
from __future__ import annotations

from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeSolid,
    BRepBuilderAPI_MakeWire,
    BRepBuilderAPI_Sewing,
)
from OCP.BRepLib import BRepLib
from OCP.TopAbs import TopAbs_SHELL
from OCP.TopoDS import TopoDS, TopoDS_Shell

from ..errors import KernelError
from ..kernel import guard, topo

__all__ = ["edge", "wire", "face_from_surface", "planar_face", "sew", "solid_from_shell", "closed_shell"]


def edge(curve, u0=None, u1=None):
    """The edge of a ``Geom_Curve``, over [u0, u1] when given, else over its whole range."""
    with guard.kernel("BRepBuilderAPI_MakeEdge"):
        mk = BRepBuilderAPI_MakeEdge(curve) if u0 is None else BRepBuilderAPI_MakeEdge(curve, float(u0), float(u1))
        return TopoDS.Edge_s(guard.done(mk, "BRepBuilderAPI_MakeEdge"))


def wire(edges):
    """One wire of connected ``edges``, in order."""
    with guard.kernel("BRepBuilderAPI_MakeWire"):
        mk = BRepBuilderAPI_MakeWire()
        for e in edges:
            mk.Add(e)
        return TopoDS.Wire_s(guard.done(mk, "BRepBuilderAPI_MakeWire"))


def face_from_surface(surface, tol=1e-7):
    """The face of a whole ``Geom_Surface`` (its natural bounds)."""
    with guard.kernel("BRepBuilderAPI_MakeFace"):
        return TopoDS.Face_s(guard.done(BRepBuilderAPI_MakeFace(surface, tol), "BRepBuilderAPI_MakeFace"))


def planar_face(boundary):
    """The planar face bounded by the wire ``boundary``."""
    with guard.kernel("BRepBuilderAPI_MakeFace (planar)"):
        return TopoDS.Face_s(guard.done(BRepBuilderAPI_MakeFace(boundary, True), "BRepBuilderAPI_MakeFace (planar)"))


def sew(faces, tol: float):
    """Sew faces into one shape (a shell when they connect)."""
    with guard.kernel("BRepBuilderAPI_Sewing"):
        sewing = BRepBuilderAPI_Sewing(float(tol))
        for f in faces:
            sewing.Add(f)
        sewing.Perform()
        shape = sewing.SewedShape()
        if shape.IsNull():
            raise KernelError("BRepBuilderAPI_Sewing", "the kernel returned a null shape")
        return shape


def solid_from_shell(shape):
    """Make a solid from a closed shell, oriented so that its volume is positive."""
    shell = shape if shape.ShapeType() == TopAbs_SHELL else topo.first(shape, "shell")
    if shell is None:
        raise KernelError("BRepBuilderAPI_MakeSolid", "sewing produced no shell")
    with guard.kernel("BRepBuilderAPI_MakeSolid"):
        mk = BRepBuilderAPI_MakeSolid(TopoDS.Shell_s(shell))
        sol = TopoDS.Solid_s(guard.done(mk, "BRepBuilderAPI_MakeSolid"))
        BRepLib.OrientClosedSolid_s(sol)
    return sol


def closed_shell(shape):
    """The shape as one shell when it has no free (boundary) edges, else None."""
    if topo.free_edge_count(shape):
        return None
    if topo.count(shape, "shell") == 1:
        return topo.first(shape, "shell")
    builder = BRep_Builder()
    shell = TopoDS_Shell()
    builder.MakeShell(shell)
    for f in topo.faces(shape):
        builder.Add(shell, f)
    shell.Closed(True)
    return shell
