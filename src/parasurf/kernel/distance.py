"""The kernel's own distances and local properties, one OCP call per point.

The cross-check chooses foot parameters in bulk (:mod:`parasurf.kernel.evaluate`) and then asks
the kernel here: ``local_props`` re-evaluates point, normal and curvature at those parameters
(``GeomLProp_SLProps``), ``project_on_face`` is OCP's unseeded projection onto one face's surface
(``GeomAPI_ProjectPointOnSurf``), ``shape_distance`` and ``face_distances`` measure against a whole
shape's faces (``BRepExtrema_DistShapeShape``'s own face, edge and vertex searches, each set up
once: :class:`FaceSetDistance`). These are per-point loops on purpose: they are the independent
kernel figures the bulk numpy evaluation is checked against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_ExtPC, BRepExtrema_ExtPF
from OCP.Extrema import Extrema_ExtAlgo_Grad, Extrema_ExtFlag_MIN
from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
from OCP.GeomLProp import GeomLProp_SLProps
from OCP.gp import gp_Pnt

from .. import _vec as v3
from . import convert, topo

__all__ = ["LocalProps", "local_props", "project_on_face", "SurfaceProjection", "shape_distance", "FaceSetDistance",
           "face_distances"]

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
    return SurfaceProjection(surface, bounds)(point)


class SurfaceProjection:
    """:func:`project_on_face` for many points on one surface: ``GeomAPI_ProjectPointOnSurf``
    initialised once (its sampling of the surface kept between points: 16 points on the mug's
    face 3.8 ms against 9.8 ms with one projector a point, the same figures)."""

    def __init__(self, surface, bounds) -> None:
        umin, umax, vmin, vmax = (float(x) for x in bounds)
        self._projection = GeomAPI_ProjectPointOnSurf()
        self._projection.Init(surface, umin, umax, vmin, vmax)

    def __call__(self, point: np.ndarray) -> tuple[float, float, float] | None:
        """(distance, U, V) of the nearest solution for one point (3,), or None when OCP finds none."""
        projection = self._projection
        projection.Perform(_point(point))
        if projection.NbPoints() == 0:
            return None
        u, v = projection.LowerDistanceParameters()
        return float(projection.LowerDistance()), float(u), float(v)


def shape_distance(shape, point: np.ndarray) -> float:
    """Distance from one point (3,) to the faces of ``shape``, as ``BRepExtrema_DistShapeShape`` measures it.

    Always to the faces, never to a solid's inside: against a solid ``DistShapeShape`` gives 0
    for a point inside it, which would hide a B-rep that bulges out over the analytic surface.
    """
    return float(face_distances(shape, np.asarray(point, dtype=float).reshape(1, 3))[0])


class FaceSetDistance:
    """Exact distances from points to a set of faces: their interiors, edges and vertices.

    What ``BRepExtrema_DistShapeShape`` does for a vertex against the compound of the faces (the
    least of the vertex-face, vertex-edge and vertex-vertex distances, each by the same
    ``BRepExtrema_ExtPF`` / ``BRepExtrema_ExtPC`` searches it uses), with each face's and edge's
    search initialised once for all points instead of once per point, and a face or edge skipped
    for a point already nearer than its bounding box. A face's extremum counts only inside the
    face (its classifier), an edge's only inside the edge's range; a foot on the boundary is
    found on the edge or at the vertex.
    """

    def __init__(self, shape) -> None:
        self.faces = topo.faces(shape)
        self.edges = [e for e in topo.edges(shape, unique=True) if not BRep_Tool.Degenerated_s(e)]
        vertices = topo.entities(shape, "vertex", unique=True)
        self.vertices = np.array([convert.xyz(BRep_Tool.Pnt_s(v)) for v in vertices]).reshape(-1, 3)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Distances (N,) of ``points`` (N, 3); NaN only for a set without faces, edges or vertices."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        best = np.full(len(points), np.inf)
        if self.vertices.size:
            d = points[:, None, :] - self.vertices[None, :, :]
            best = np.sqrt(np.min(np.einsum("ijk,ijk->ij", d, d), axis=1))
        made = [BRepBuilderAPI_MakeVertex(_point(p)).Vertex() for p in points]
        for edge in self.edges:
            search = BRepExtrema_ExtPC()
            search.Initialize(edge)
            best = self._least(edge, search, lambda i, s=search: s.Perform(made[i]), points, best)
        for face in self.faces:
            search = BRepExtrema_ExtPF()
            search.Initialize(face, Extrema_ExtFlag_MIN, Extrema_ExtAlgo_Grad)
            best = self._least(face, search, lambda i, s=search, f=face: s.Perform(made[i], f), points, best)
        return np.where(np.isfinite(best), best, np.nan)

    @staticmethod
    def _least(item, search, perform, points: np.ndarray, best: np.ndarray) -> np.ndarray:
        box = topo.bbox(item)
        near = np.arange(len(points)) if box is None else np.nonzero(_box_distance(points, box) < best)[0]
        for i in near:
            perform(i)
            if search.IsDone() and search.NbExt() > 0:
                d2 = min(search.SquareDistance(k) for k in range(1, search.NbExt() + 1))
                best[i] = min(best[i], math.sqrt(max(d2, 0.0)))
        return best


def _box_distance(P: np.ndarray, box: np.ndarray) -> np.ndarray:
    d = np.maximum(np.maximum(box[0] - P, P - box[1]), 0.0)
    return np.sqrt(v3.dot(d, d))


def face_distances(shape, points: np.ndarray) -> np.ndarray:
    """Distances (N,) of ``points`` (N, 3) to the faces of ``shape`` (:class:`FaceSetDistance`); NaN where none.

    Against a solid a point inside is at distance 0, so the distance is always to the faces.
    """
    return FaceSetDistance(shape)(points)
