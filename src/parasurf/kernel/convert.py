"""numpy <-> OpenCascade values: points, directions, frames, arrays, knot vectors, transforms.

OCCT wants ``gp_*`` values and 1-based ``TColgp``/``TColStd`` arrays; parasurf holds float64
numpy arrays of shape (..., 3). Every conversion is written here once. A row-vector 4 x 4
matrix ``[x y z 1] @ M`` (the analytic layer's convention) becomes a column-vector ``gp_Trsf``
or ``gp_GTrsf`` by transposing its 3 x 3 part.
"""
from __future__ import annotations

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_GTransform, BRepBuilderAPI_Transform
from OCP.gp import gp_Ax1, gp_Ax2, gp_Ax3, gp_Dir, gp_GTrsf, gp_Mat, gp_Pnt, gp_Trsf, gp_Vec, gp_XYZ
from OCP.TColgp import TColgp_Array1OfPnt, TColgp_Array2OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal
from OCP.TopoDS import TopoDS_Shape

from ..analytic.transforms import is_rigid
from . import guard

__all__ = ["pnt", "vec", "direction", "ax1", "ax2", "ax3", "xyz", "array1_pnt", "array2_pnt", "array1_real",
           "array2_real", "array1_int", "values", "knots_and_mults", "rigid_trsf", "general_trsf",
           "transform_shape"]


def pnt(p) -> gp_Pnt:
    """``gp_Pnt`` of a point (3,)."""
    return gp_Pnt(float(p[0]), float(p[1]), float(p[2]))


def vec(v) -> gp_Vec:
    """``gp_Vec`` of a vector (3,)."""
    return gp_Vec(float(v[0]), float(v[1]), float(v[2]))


def direction(v) -> gp_Dir:
    """``gp_Dir`` of a non-zero vector (3,) (OCCT normalises it)."""
    return gp_Dir(float(v[0]), float(v[1]), float(v[2]))


def ax1(point, axis) -> gp_Ax1:
    """Axis through ``point`` (3,) along ``axis`` (3,)."""
    return gp_Ax1(pnt(point), direction(axis))


def ax2(point, z, x) -> gp_Ax2:
    """Right-handed frame at ``point`` with main direction ``z`` and X direction ``x`` (each (3,))."""
    return gp_Ax2(pnt(point), direction(z), direction(x))


def ax3(point, z, x) -> gp_Ax3:
    """As :func:`ax2`, as a ``gp_Ax3``."""
    return gp_Ax3(pnt(point), direction(z), direction(x))


def xyz(v) -> np.ndarray:
    """Coordinates (3,) of a ``gp_Pnt``, ``gp_Vec``, ``gp_Dir`` or ``gp_XYZ``."""
    return np.array([v.X(), v.Y(), v.Z()], dtype=np.float64)


def array1_pnt(points) -> TColgp_Array1OfPnt:
    """1-based array of the points (n, 3)."""
    pts = np.asarray(points, dtype=np.float64)
    arr = TColgp_Array1OfPnt(1, len(pts))
    for i, p in enumerate(pts, start=1):
        arr.SetValue(i, pnt(p))
    return arr


def array2_pnt(net) -> TColgp_Array2OfPnt:
    """1-based (row, column) array of a control net (n, m, 3)."""
    net = np.asarray(net, dtype=np.float64)
    n, m = net.shape[:2]
    arr = TColgp_Array2OfPnt(1, n, 1, m)
    for i in range(n):
        for j in range(m):
            arr.SetValue(i + 1, j + 1, pnt(net[i, j]))
    return arr


def array1_real(numbers) -> TColStd_Array1OfReal:
    """1-based array of the numbers (raveled)."""
    vals = np.asarray(numbers, dtype=np.float64).ravel()
    arr = TColStd_Array1OfReal(1, len(vals))
    for i, x in enumerate(vals, start=1):
        arr.SetValue(i, float(x))
    return arr


def array2_real(numbers) -> TColStd_Array2OfReal:
    """1-based (row, column) array of a table (n, m), e.g. a net's weights."""
    vals = np.asarray(numbers, dtype=np.float64)
    n, m = vals.shape
    arr = TColStd_Array2OfReal(1, n, 1, m)
    for i in range(n):
        for j in range(m):
            arr.SetValue(i + 1, j + 1, float(vals[i, j]))
    return arr


def array1_int(numbers) -> TColStd_Array1OfInteger:
    """1-based array of the integers."""
    vals = [int(x) for x in numbers]
    arr = TColStd_Array1OfInteger(1, len(vals))
    for i, x in enumerate(vals, start=1):
        arr.SetValue(i, x)
    return arr


def values(array) -> np.ndarray:
    """The numbers (n,) of a 1-D ``TColStd`` array (any lower bound)."""
    return np.array([array.Value(i) for i in range(array.Lower(), array.Upper() + 1)], dtype=np.float64)


def knots_and_mults(flat) -> tuple[np.ndarray, np.ndarray]:
    """Split a full knot vector into distinct knots and their multiplicities (OCC's form)."""
    flat = np.asarray(flat, dtype=np.float64)
    knots, mults = np.unique(flat, return_counts=True)
    return knots, mults


def rigid_trsf(matrix) -> gp_Trsf:
    """gp_Trsf of a rigid 4x4 row-vector matrix ``[x y z 1] @ M``."""
    m = np.asarray(matrix, dtype=np.float64)
    r = m[:3, :3].T  # column-vector rotation
    t = m[3, :3]
    trsf = gp_Trsf()
    trsf.SetValues(r[0, 0], r[0, 1], r[0, 2], t[0],
                   r[1, 0], r[1, 1], r[1, 2], t[1],
                   r[2, 0], r[2, 1], r[2, 2], t[2])
    return trsf


def general_trsf(matrix) -> gp_GTrsf:
    """gp_GTrsf (general affine map) of a 4x4 row-vector matrix."""
    m = np.asarray(matrix, dtype=np.float64)
    r = m[:3, :3].T
    t = m[3, :3]
    mat = gp_Mat(r[0, 0], r[0, 1], r[0, 2], r[1, 0], r[1, 1], r[1, 2], r[2, 0], r[2, 1], r[2, 2])
    return gp_GTrsf(mat, gp_XYZ(float(t[0]), float(t[1]), float(t[2])))


def transform_shape(shape: TopoDS_Shape, matrix) -> TopoDS_Shape:
    """Move a shape by an affine matrix; rigid maps keep the geometry types, others go through NURBS.

    A general affine map applied to a NURBS representation (BRepBuilderAPI_GTransform) is exact:
    it maps the control points and keeps knots and weights.
    """
    with guard.kernel("BRepBuilderAPI_Transform"):
        if is_rigid(matrix, tol=1e-12):
            return guard.done(BRepBuilderAPI_Transform(shape, rigid_trsf(matrix), True), "BRepBuilderAPI_Transform")
        return guard.done(BRepBuilderAPI_GTransform(shape, general_trsf(matrix), True),
                          "BRepBuilderAPI_GTransform")
