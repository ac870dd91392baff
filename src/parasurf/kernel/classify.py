"""Is a face point inside the face: the trimmed domain, not the UV rectangle of its surface.

A face of an edited part (a boolean cut, a fillet) is its surface trimmed by the cut's edges;
its ``BRepTools.UVBounds`` rectangle still spans the part that was cut away. A foot point found
on the surface within that rectangle (:mod:`parasurf.kernel.project`) may then lie on nothing of
the shape. :func:`inside_face` classifies (U, V) by ``BRepTopAdaptor_FClass2d``, the 2-D
classifier of the face's own wires (a point on the boundary, within the face's tolerance,
counts as inside).
"""
from __future__ import annotations

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepTopAdaptor import BRepTopAdaptor_FClass2d
from OCP.gp import gp_Pnt2d
from OCP.TopAbs import TopAbs_OUT

from ..errors import KernelError

__all__ = ["inside_face"]


def inside_face(face, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Which parameter pairs (U, V) of ``face`` (a ``TopoDS_Face``) lie in the trimmed face.

    Parameters
    ----------
    face : TopoDS_Face
    u, v : (N,) ndarray
        Parameters on the face's surface.

    Returns
    -------
    (N,) bool ndarray
        True inside or on the boundary, False outside.

    Examples
    --------
    >>> import numpy as np, build123d as bd
    >>> square = bd.Face.make_rect(2, 2).wrapped
    >>> inside_face(square, np.array([0.0, 3.0]), np.array([0.0, 0.0])).tolist()
    [True, False]
    """
    u, v = np.asarray(u, dtype=float).ravel(), np.asarray(v, dtype=float).ravel()
    try:
        classifier = BRepTopAdaptor_FClass2d(face, float(BRep_Tool.Tolerance_s(face)))
        return np.array([classifier.Perform(gp_Pnt2d(float(a), float(b))) != TopAbs_OUT for a, b in zip(u, v)],
                        dtype=bool)
    except Exception as exc:  # noqa: BLE001 - OCCT raises Standard_Failure subclasses
        raise KernelError("BRepTopAdaptor_FClass2d", str(exc)) from None
