"""Shared test helpers built directly on OCP (no parasurf code involved): a small B-spline face, and
OpenCascade's own point-to-faces distance as the independent reference of the distance tests."""
from __future__ import annotations

import math

import build123d as bd
import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.Geom import Geom_BSplineSurface
from OCP.gp import gp_Pnt
from OCP.TColgp import TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS_Compound


def bspline_face(nan_at=None) -> bd.Face:
    """A biquadratic B-spline face over [0, 2] x [0, 2], z = 0.1 x y (poles (i, j, 0.1 i j)); optionally one pole NaN."""
    poles = TColgp_Array2OfPnt(1, 3, 1, 3)
    for i in range(3):
        for j in range(3):
            z = math.nan if nan_at == (i, j) else 0.1 * i * j
            poles.SetValue(i + 1, j + 1, gp_Pnt(float(i), float(j), z))
    knots = TColStd_Array1OfReal(1, 2)
    knots.SetValue(1, 0.0)
    knots.SetValue(2, 1.0)
    mults = TColStd_Array1OfInteger(1, 2)
    mults.SetValue(1, 3)
    mults.SetValue(2, 3)
    surf = Geom_BSplineSurface(poles, knots, knots, mults, mults, 2, 2)
    return bd.Face(BRepBuilderAPI_MakeFace(surf, 1e-7).Face())


def brepextrema(shape, points: np.ndarray) -> np.ndarray:
    """Distances (N,) of ``points`` to the faces of ``shape``: one BRepExtrema query per point."""
    compound, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(compound)
    explorer = TopExp_Explorer(shape.wrapped if hasattr(shape, "wrapped") else shape, TopAbs_FACE)
    while explorer.More():
        builder.Add(compound, explorer.Current())
        explorer.Next()
    out = []
    for p in points:
        extrema = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex(), compound)
        assert extrema.IsDone()
        out.append(extrema.Value())
    return np.array(out)
