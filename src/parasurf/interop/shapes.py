"""The ``TopoDS_Shape`` behind whatever a CAD user holds: build123d, CadQuery (Shape or Workplane), OCP.

:func:`parasurf.kernel.topo.to_topods` unwraps TopoDS shapes, ``.wrapped`` shapes of either
library and parasurf's ``BrepBuild``; a CadQuery ``Workplane`` is a stack of objects, so it is
registered here: its shapes are gathered into one compound (or the single one is taken).
"""
from __future__ import annotations

import sys
from typing import Any

from OCP.TopoDS import TopoDS_Shape

from ..kernel import topo

__all__ = ["topods"]


def topods(obj: Any) -> TopoDS_Shape:
    """The ``TopoDS_Shape`` of ``obj`` (``ValueError`` naming the type when there is none).

    CadQuery is not imported here: a ``Workplane`` can only come from a process that has
    imported it already (a build needs 0.9 s less without it).

    Parameters
    ----------
    obj : build123d Shape, cadquery Shape or Workplane, TopoDS_Shape or BrepBuild

    Returns
    -------
    TopoDS_Shape

    Examples
    --------
    >>> import cadquery
    >>> from parasurf.interop.shapes import topods
    >>> topods(cadquery.Workplane("XY").box(1, 2, 3)).ShapeType().name
    'TopAbs_SOLID'
    """
    cadquery = sys.modules.get("cadquery")
    if cadquery is not None and isinstance(obj, cadquery.Workplane):
        return _workplane(cadquery, obj)
    return topo.to_topods(obj)


def _workplane(cadquery, obj) -> TopoDS_Shape:
    shapes = [v for v in obj.vals() if isinstance(v, cadquery.Shape)]
    if not shapes:
        raise ValueError("shape: the CadQuery Workplane holds no shape (its stack is empty or holds only "
                         "vectors / locations)")
    if len(shapes) == 1:
        return shapes[0].wrapped
    return topo.compound([s.wrapped for s in shapes])
