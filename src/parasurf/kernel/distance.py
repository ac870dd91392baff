"""The kernel's own distances and local properties, one OCP call per point.

The cross-check chooses foot parameters in bulk (:mod:`parasurf.kernel.evaluate`) and then asks
the kernel here: ``local_props`` re-evaluates point, normal and curvature at those parameters
(``GeomLProp_SLProps``), ``project_on_face`` is OCP's unseeded projection onto one face's surface
(``GeomAPI_ProjectPointOnSurf``), ``shape_distance`` and ``face_distances`` measure against a whole
shape (``BRepExtrema_DistShapeShape``). These are per-point loops on purpose: they are the
independent kernel figures the bulk numpy evaluation is checked against.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.gp import gp_Pnt

from ..errors import KernelError
from . import topo

__all__ = ["LocalProps", "local_props", "project_on_face", "shape_distance", "face_distances"]

#: resolution of ``GeomLProp_SLProps`` (its linear tolerance for "normal defined")
_SLPROPS_RESOLUTION = 1e-12


@dataclass(frozen=True)
class LocalProps:
    """Point, unit normal and curvature of a face's surface at N parameter pairs.

    Attributes
    ----------
    points : (N, 3) ndarray
    normals : (N, 3) ndarray
        Unit normals, NaN where the kernel reports none (poles, apices).
    gaussian, mean : (N,) ndarray
        K and H (Eq. 6-45 to 6-48 on the kernel's side), NaN where the curvature is undefined.
    """

    points: np.ndarray
    normals: np.ndarray
    gaussian: np.ndarray
    mean: np.ndarray


def _point(p: np.ndarray) -> gp_Pnt:
    return gp_Pnt(*map(float, p))


def local_props(surface, u: np.ndarray, v: np.ndarray) -> LocalProps:
    """The kernel's point, normal, K and H of ``surface`` (a ``Geom_Surface``) at (u, v), each (N,)."""
    n = u.shape[0]
    points = np.empty((n, 3))
    normals = np.full((n, 3), np.nan)
    gaussian = np.full(n, np.nan)
    mean = np.full(n, np.nan)
    props = GeomLProp_SLProps(surface, 2, _SLPROPS_RESOLUTION)
    for i in range(n):
        props.SetParameters(float(u[i]), float(v[i]))
        p = props.Value()
        points[i] = (p.X(), p.Y(), p.Z())
        if props.IsNormalDefined():
            d = props.Normal()
            normals[i] = (d.X(), d.Y(), d.Z())
            if props.IsCurvatureDefined():
                gaussian[i] = props.GaussianCurvature()
                mean[i] = props.MeanCurvature()
    return LocalProps(points, normals, gaussian, mean)


def project_on_face(surface, bounds, point: np.ndarray) -> tuple[float, float, float] | None:
    """OCP's own unseeded projection of one point (3,) onto ``surface`` within its UV ``bounds``.

    Returns (distance, U, V) of the nearest solution, or None when OCP finds none.
    """
    umin, umax, vmin, vmax = (float(x) for x in bounds)
    projection = GeomAPI_ProjectPointOnSurf(_point(point), surface, umin, umax, vmin, vmax)
    if projection.NbPoints() == 0:
        return None
    u, v = projection.LowerDistanceParameters()
    return float(projection.LowerDistance()), float(u), float(v)


def shape_distance(shape, point: np.ndarray) -> float:
    """Distance from one point (3,) to ``shape`` (zero inside a solid), by ``BRepExtrema_DistShapeShape``."""
    vertex = BRepBuilderAPI_MakeVertex(_point(point)).Vertex()
    extrema = BRepExtrema_DistShapeShape(vertex, topo.to_topods(shape))
    if not extrema.IsDone() or extrema.NbSolution() == 0:
        raise KernelError("BRepExtrema_DistShapeShape", "no distance solution")
    return float(extrema.Value())


def face_distances(shape, points: np.ndarray) -> np.ndarray:
    """Distances (N,) of ``points`` (N, 3) to the faces of ``shape``; NaN where the query failed.

    Against a solid a point inside is at distance 0, so the faces are gathered into a compound
    and measured instead. One ``BRepExtrema_DistShapeShape`` per point: OCP has no batched query.
    """
    compound = topo.compound(topo.faces(shape))
    out = np.full(len(points), np.nan)
    for i, p in enumerate(points):
        vertex = BRepBuilderAPI_MakeVertex(_point(p)).Vertex()
        extrema = BRepExtrema_DistShapeShape(vertex, compound)
        if extrema.IsDone():
            out[i] = extrema.Value()
    return out
