"""Topology, written once: unwrap any shape to ``TopoDS_Shape``, explore its sub-shapes, box it.

Every other module asks here instead of writing its own ``TopExp_Explorer`` loop. Sub-shapes come
downcast to their own TopoDS type (``TopoDS_Face`` for "face", ...), in exploration order;
``unique=True`` counts a shared sub-shape once (``TopExp.MapShapes``), otherwise once per use.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from OCP.Bnd import Bnd_Box
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepBndLib import BRepBndLib
from OCP.TopAbs import (
    TopAbs_COMPOUND,
    TopAbs_EDGE,
    TopAbs_FACE,
    TopAbs_ShapeEnum,
    TopAbs_SHELL,
    TopAbs_SOLID,
    TopAbs_VERTEX,
    TopAbs_WIRE,
)
from OCP.TopExp import TopExp, TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Shape
from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape, TopTools_IndexedMapOfShape

from ..errors import KernelError

__all__ = ["KINDS", "to_topods", "to_build123d", "is_shape", "entities", "first", "count", "faces", "edges",
           "solids", "compound", "free_edge_count", "bbox", "bbox_diagonal"]

#: the sub-shape kinds by name, with the downcast that gives the typed TopoDS object
KINDS: dict[str, tuple[TopAbs_ShapeEnum, Any]] = {
    "vertex": (TopAbs_VERTEX, TopoDS.Vertex_s),
    "edge": (TopAbs_EDGE, TopoDS.Edge_s),
    "wire": (TopAbs_WIRE, TopoDS.Wire_s),
    "face": (TopAbs_FACE, TopoDS.Face_s),
    "shell": (TopAbs_SHELL, TopoDS.Shell_s),
    "solid": (TopAbs_SOLID, TopoDS.Solid_s),
    "compound": (TopAbs_COMPOUND, TopoDS.Compound_s),
}


def is_shape(obj: Any) -> bool:
    """True for a ``TopoDS_Shape`` or an object wrapping one (build123d ``.wrapped``, CadQuery)."""
    return to_topods(obj, strict=False) is not None


def to_topods(obj: Any, *, strict: bool = True) -> TopoDS_Shape | None:
    """The ``TopoDS_Shape`` behind ``obj``.

    Accepts a ``TopoDS_Shape``, a build123d or CadQuery shape (``.wrapped``), a CadQuery
    ``Workplane`` (its solids or shapes on the stack, fused into one compound by ``.val()``
    when single) and a parasurf ``BrepBuild`` (``.shape``).

    Raises
    ------
    ValueError
        ``strict`` and ``obj`` is none of these (the message names the type given).
    """
    if isinstance(obj, TopoDS_Shape):
        return obj
    built = getattr(obj, "topods", None)
    if isinstance(built, TopoDS_Shape) and hasattr(obj, "exact"):   # a BrepBuild: no build123d wrapper made
        return built
    inner = getattr(obj, "shape", None)
    if inner is not None and hasattr(obj, "exact"):          # a BrepBuild
        return to_topods(inner, strict=strict)
    wrapped = getattr(obj, "wrapped", None)
    if isinstance(wrapped, TopoDS_Shape):
        return wrapped
    if strict:
        raise ValueError(f"shape: expected a build123d or CadQuery shape, an OCP TopoDS_Shape or a "
                         f"parasurf BrepBuild, got {type(obj).__name__}")
    return None


def to_build123d(shape: TopoDS_Shape):
    """The build123d wrapper (Solid, Shell, Face, Compound, ...) of a ``TopoDS_Shape``."""
    from build123d import Shape  # the wrapper library, only where a wrapper is wanted

    from .guard import kernel  # guard imports topo (checked() boxes its result)
    with kernel("build123d Shape.cast"):
        return Shape.cast(shape)


def _kind(kind: str) -> tuple[TopAbs_ShapeEnum, Any]:
    try:
        return KINDS[kind]
    except KeyError:
        raise ValueError(f"kind: expected one of {', '.join(KINDS)}, got {kind!r}") from None


def entities(shape: Any, kind: str, *, unique: bool = False) -> list:
    """The sub-shapes of ``kind`` ("vertex", "edge", "wire", "face", "shell", "solid", "compound").

    Parameters
    ----------
    shape : TopoDS_Shape or a wrapper of one (see ``to_topods``)
    kind : str
    unique : bool
        Count a sub-shape shared by several parents once (edges of a closed shell), instead of
        once per use as ``TopExp_Explorer`` does.

    Returns
    -------
    list of the typed TopoDS objects, in exploration order.
    """
    topo = to_topods(shape)
    enum, cast = _kind(kind)
    if unique:
        found = TopTools_IndexedMapOfShape()
        TopExp.MapShapes_s(topo, enum, found)
        return [cast(found.FindKey(i)) for i in range(1, found.Extent() + 1)]
    out = []
    exp = TopExp_Explorer(topo, enum)
    while exp.More():
        out.append(cast(exp.Current()))
        exp.Next()
    return out


def first(shape: Any, kind: str):
    """The first sub-shape of ``kind`` (typed), or None when there is none."""
    enum, cast = _kind(kind)
    exp = TopExp_Explorer(to_topods(shape), enum)
    return cast(exp.Current()) if exp.More() else None


def count(shape: Any, kind: str, *, unique: bool = False) -> int:
    """Number of sub-shapes of ``kind`` (see ``entities`` for ``unique``)."""
    return len(entities(shape, kind, unique=unique))


def faces(shape: Any) -> list:
    """The faces of ``shape`` (``TopoDS_Face``), in exploration order."""
    return entities(shape, "face")


def edges(shape: Any, *, unique: bool = False) -> list:
    """The edges of ``shape`` (``TopoDS_Edge``)."""
    return entities(shape, "edge", unique=unique)


def solids(shape: Any) -> list:
    """The solids of ``shape`` (``TopoDS_Solid``)."""
    return entities(shape, "solid")


def compound(shapes: list) -> TopoDS_Compound:
    """A compound holding ``shapes`` (shared, not copied)."""
    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    for s in shapes:
        builder.Add(comp, to_topods(s))
    return comp


def free_edge_count(shape: Any) -> int:
    """Edges bounding only one face (seams, which a face uses twice, and degenerate edges excluded)."""
    from .guard import kernel  # guard imports topo (checked() boxes its result)
    found = TopTools_IndexedDataMapOfShapeListOfShape()
    with kernel("TopExp.MapShapesAndAncestors"):
        TopExp.MapShapesAndAncestors_s(to_topods(shape), TopAbs_EDGE, TopAbs_FACE, found)
        n = 0
        for i in range(1, found.Extent() + 1):
            edge = TopoDS.Edge_s(found.FindKey(i))
            if BRep_Tool.Degenerated_s(edge):
                continue
            parents = found.FindFromIndex(i)
            if parents.Size() == 1 and not BRep_Tool.IsClosed_s(edge, TopoDS.Face_s(parents.First())):
                n += 1
    return n


def bbox(shape: Any, *, optimal: bool = True) -> np.ndarray | None:
    """Axis-aligned box ``(2, 3)`` [[xmin, ymin, zmin], [xmax, ymax, zmax]], or None when void or open.

    ``optimal`` boxes the exact geometry (``AddOptimal``, OCCT still widens it by ~1e-7);
    otherwise the fast, looser box of ``BRepBndLib.Add``.
    """
    box = Bnd_Box()
    topo = to_topods(shape)
    try:
        if optimal:
            BRepBndLib.AddOptimal_s(topo, box, False, False)
        else:
            BRepBndLib.Add_s(topo, box, False)
    except Exception as exc:  # noqa: BLE001 - OCCT raises Standard_Failure subclasses
        raise KernelError("bounding box", str(exc)) from None
    if box.IsVoid() or box.IsOpen():
        return None
    return np.array(box.Get(), dtype=np.float64).reshape(2, 3)


def bbox_diagonal(shape: Any, *, optimal: bool = True) -> float:
    """Length of the bounding box diagonal (0.0 for a void shape): the B-rep's size."""
    box = bbox(shape, optimal=optimal)
    return 0.0 if box is None else float(np.linalg.norm(box[1] - box[0]))
