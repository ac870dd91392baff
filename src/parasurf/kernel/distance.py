"""The kernel's own distances and local properties, one OCP call per point.

The cross-check chooses foot parameters in bulk (:mod:`parasurf.kernel.evaluate`) and then asks
the kernel here: ``local_props`` re-evaluates point, normal and curvature at those parameters
(``GeomLProp_SLProps``), ``project_on_face`` is OCP's unseeded projection onto one face's surface
(``GeomAPI_ProjectPointOnSurf``), ``shape_distance`` and ``face_distances`` measure against a whole
shape (``BRepExtrema_DistShapeShape``). These are per-point loops on purpose: they are the
independent kernel figures the bulk numpy evaluation is checked against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
from OCP.BRepExtrema import BRepExtrema_DistShapeShape, BRepExtrema_ExtPF
from OCP.Extrema import Extrema_ExtAlgo_Grad, Extrema_ExtFlag_MIN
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


def _extremum_distances(faces, points: np.ndarray) -> np.ndarray:
    """Per point (N,), the least distance to an interior extremum on any of ``faces`` (inf where none).

    One ``BRepExtrema_ExtPF`` per face, initialised once (its search grid) and performed per
    point; a face whose bounding box is farther than the best distance so far is skipped. An
    extremum is a point of the face (inside it or on its boundary, by the face classifier), so
    each figure is at least the true distance; a foot on an edge that no face has as an interior
    extremum makes it too large, never too small.
    """
    best = np.full(len(points), np.inf)
    vertices = [BRepBuilderAPI_MakeVertex(_point(p)).Vertex() for p in points]
    for face in faces:
        box = topo.bbox(face)
        near = np.arange(len(points)) if box is None else np.nonzero(_box_distance(points, box) < best)[0]
        if near.size == 0:
            continue
        extremum = BRepExtrema_ExtPF()
        extremum.Initialize(face, Extrema_ExtFlag_MIN, Extrema_ExtAlgo_Grad)
        for i in near:
            extremum.Perform(vertices[i], face)
            if extremum.IsDone() and extremum.NbExt() > 0:
                d2 = min(extremum.SquareDistance(k) for k in range(1, extremum.NbExt() + 1))
                best[i] = min(best[i], math.sqrt(max(d2, 0.0)))
    return best


def _box_distance(P: np.ndarray, box: np.ndarray) -> np.ndarray:
    d = np.maximum(np.maximum(box[0] - P, P - box[1]), 0.0)
    return np.sqrt(np.einsum("ij,ij->i", d, d))


def face_distances(shape, points: np.ndarray, bound: float | None = None) -> np.ndarray:
    """Distances (N,) of ``points`` (N, 3) to the faces of ``shape``; NaN where the query failed.

    Against a solid a point inside is at distance 0, so the faces are gathered into a compound
    and measured instead: one ``BRepExtrema_DistShapeShape`` per point (OCP has no batched query).

    With ``bound`` the faces are first searched for interior extrema (``BRepExtrema_ExtPF`` per
    face, initialised once: :func:`_extremum_distances`); a point with one within ``bound`` keeps
    it (a distance to a point of the face: never below the true distance), the others are
    measured by ``BRepExtrema_DistShapeShape``. So every figure over ``bound`` is exact and none
    under it is understated.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    faces = topo.faces(shape)
    out = np.full(len(points), np.nan)
    rest = np.arange(len(points))
    if bound is not None and faces:
        best = _extremum_distances(faces, points)
        within = best <= float(bound)
        out[within] = best[within]
        rest = np.nonzero(~within)[0]
    if rest.size:
        compound = topo.compound(faces)
        for i in rest:
            vertex = BRepBuilderAPI_MakeVertex(_point(points[i])).Vertex()
            extrema = BRepExtrema_DistShapeShape(vertex, compound)
            if extrema.IsDone():
                out[i] = extrema.Value()
    return out
