"""Foot points of the samples on the B-rep: found in bulk, then measured by the kernel.

:func:`bulk` finds the nearest foot of every sample over the faces (:mod:`parasurf.kernel.project`:
closed forms on elementary surfaces, a vectorized Newton iteration on B-spline, Bézier, revolution
and extrusion faces, seeded by the build's ``face_param`` or a grid on the face; faces without a
bulk evaluator projected per point by OCP). :func:`evaluate_feet` evaluates point, normal and
curvature there (the face's numpy evaluator, spot-checked against the kernel's ``GeomLProp_SLProps``
on every face, the kernel's own at singular feet and wherever the spot check fails:
:mod:`parasurf.kernel.local`) and measures from that point. Then :func:`reproject` redoes by
OCP's unseeded projection a foot whose residual is not along the kernel normal; :func:`measure_failing`
measures each point still over the bound against the whole shape, worst first, at most
``MAX_FALLBACK`` (the rest keep an upper bound, counted); :func:`subsample` re-projects
``OCP_SUBSAMPLE`` points by OCP as an independent check. Every distance is thus one to a point of
the face's own geometry, evaluated by a numpy evaluator that the kernel confirmed on that face
(the farthest feet among the confirmed ones).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import _vec as v3
from ..kernel import distance as kernel_distance
from ..kernel import evaluate, topo
from ..kernel import local as kernel_local
from ..kernel import project as kernel_project
from ..tolerances import Tolerances
from .sample import Samples

__all__ = ["OCP_SUBSAMPLE", "MAX_FALLBACK", "Feet", "read_faces", "bulk", "evaluate_feet", "reproject",
           "measure_failing", "subsample"]

#: points sent to OCP's unseeded projection as an independent check of the bulk projection
OCP_SUBSAMPLE = 16
#: at most this many points get a per-point kernel fallback; the rest keep their upper bounds
MAX_FALLBACK = 200


@dataclass
class Feet:
    """The foot point of every sample (N of them) on the B-rep; each stage refines it in place.

    Attributes
    ----------
    faces : list of FaceGeom
        The B-rep's faces, read once.
    face : (N,) int ndarray
        Index of the face the foot lies on.
    u, v : (N,) ndarray
        The foot's parameters on that face.
    clipped : (N,) bool ndarray
        The foot was clipped to the face's boundary.
    distance : (N,) ndarray
        |Q - P|: after :func:`bulk` the numpy figure, from :func:`evaluate_feet` on the kernel's.
    points, normals : (N, 3) ndarray
        The kernel's point and unit normal at the foot (NaN normal where undefined); (0, 3)
        until :func:`evaluate_feet`, as are the next three (0,).
    gaussian, mean : (N,) ndarray
        The kernel's K and H at the foot.
    shape_measured : (N,) bool ndarray
        The distance was measured against the whole shape (or a nearer OCP foot), not at the foot.
    unsupported : list of int
        Faces without a bulk evaluator, projected per point by OCP.
    fallback, upper_bound, subsample, closer : int
        Per-point kernel fallbacks made; points left with an upper bound; size of the OCP
        subsample; subsample points where OCP found a nearer foot.
    subsample_difference : float
        Largest |OCP distance - distance| over the subsample.
    local : LocalCheck
        How :func:`evaluate_feet` evaluated the feet (numpy, kernel, spot-checked).
    jet, has_jet : (6, N, 3) ndarray, (N,) bool ndarray
        The derivatives [S, S_U, S_V, S_UU, S_UV, S_VV] that :func:`bulk`'s projection already
        has at a foot (``kernel.project.project``'s ``jet``), where ``has_jet``; (0, 0, 3) and
        all False when none has.
    """

    faces: list
    face: np.ndarray
    u: np.ndarray
    v: np.ndarray
    clipped: np.ndarray
    distance: np.ndarray
    # the kernel's figures are empty until evaluate_feet fills them, one row per foot
    points: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    normals: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    gaussian: np.ndarray = field(default_factory=lambda: np.empty(0))
    mean: np.ndarray = field(default_factory=lambda: np.empty(0))
    shape_measured: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=bool))
    unsupported: list = field(default_factory=list)
    fallback: int = 0
    upper_bound: int = 0
    subsample: int = 0
    closer: int = 0
    subsample_difference: float = 0.0
    local: kernel_local.LocalCheck = field(default_factory=kernel_local.LocalCheck)
    jet: np.ndarray = field(default_factory=lambda: np.empty((6, 0, 3)))
    has_jet: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=bool))

    def set_local(self, index: np.ndarray, local: kernel_distance.LocalProps) -> None:
        """Store the kernel's point, normal and curvature at the feet ``index``."""
        self.points[index], self.normals[index] = local.points, local.normals
        self.gaussian[index], self.mean[index] = local.gaussian, local.mean


def read_faces(shape) -> list:
    """Every face of ``shape`` read for bulk evaluation (``evaluate.face_geometry``)."""
    faces = [evaluate.face_geometry(face) for face in topo.faces(shape)]
    if not faces:
        raise ValueError("shape: the shape has no faces")
    return faces


#: analytic samples on which :func:`_seeds` finds the face ``face_param`` parametrizes
_SEED_PROBES = 25


def _seed_face(samples: Samples, faces: list, face_param: Callable, bound: float) -> int | None:
    """The face whose (U, V) ``face_param`` gives: the one face without a closed-form foot whose
    geometry at ``face_param(u, v)`` is within the distance ``bound`` of the analytic point Q(u, v)
    on probes over the grid (a capped solid's lateral face beside its planar caps), else None."""
    candidates = [k for k, f in enumerate(faces) if f.foot is None and f.evaluate is not None]
    if not candidates or len(faces) == 1:
        return candidates[0] if candidates else None
    n = samples.points.shape[0]
    probes = np.unique(np.linspace(0, n - 1, _SEED_PROBES).round().astype(int))
    u, v = samples.parameters()
    uv = np.asarray(face_param(u[probes], v[probes]), dtype=float).reshape(-1, 2)
    tol = max(bound, 1e-9 * samples.size)
    found = [k for k in candidates
             if np.all(v3.norm(faces[k].derivatives(uv[:, 0], uv[:, 1], 0)[0] - samples.points[probes]) <= tol)]
    return found[0] if len(found) == 1 else None


def _seeds(samples: Samples, faces: list, face_param: Callable | None, bound: float):
    """(face index, (U, V) of every sample) from the build's ``face_param``, for the face it
    parametrizes when that face has no closed-form foot (:func:`_seed_face`); else None."""
    if face_param is None:
        return None
    k = _seed_face(samples, faces, face_param, bound)
    if k is None:
        return None
    seeds = np.asarray(face_param(*samples.parameters()), dtype=float)
    return k, (seeds[..., 0].ravel(), seeds[..., 1].ravel())


def _project_per_point(face: evaluate.FaceGeom, points: np.ndarray):
    """(distance, U, V, clipped) of OCP's projection of each point; inf where OCP finds no foot."""
    found = [face.ocp_foot(p) or (np.inf, 0.0, 0.0) for p in points]
    return (np.array([f[0] for f in found]), np.array([f[1] for f in found]), np.array([f[2] for f in found]),
            np.zeros(len(found), dtype=bool))


def _first_faces(points: np.ndarray, faces: list, boxes: np.ndarray, bound: float, size: float) -> np.ndarray:
    """The face each point (N, 3) is projected onto first: the one with the nearest box, and among
    faces whose boxes it lies in (or as near, within ``bound``) the nearest by a quick measure:
    the closed-form foot's distance, or the nearest node of the face's search grid (the k-d
    tree the unseeded projection starts from anyway)."""
    first = np.argmin(boxes, axis=0)
    near = boxes <= boxes[first, np.arange(points.shape[0])] + bound
    tied = np.count_nonzero(near, axis=0) > 1
    if not np.any(tied):
        return first
    best = np.full(points.shape[0], np.inf)
    for k, face in enumerate(faces):
        index = np.nonzero(tied & near[k])[0]
        if index.size == 0 or face.evaluate is None:
            continue
        if face.foot is not None:
            d = kernel_project.project(face, points[index], None, size)[2]
        else:
            d, _ = kernel_project._face_grid(face)[0].query(points[index])
        better = d < best[index]
        best[index[better]], first[index[better]] = d[better], k
    return first


def bulk(samples: Samples, faces: list, face_param: Callable | None, bound: float) -> Feet:
    """The nearest foot of every sample over all faces (numpy distances).

    Each sample is projected first onto the face it was built on (``face_param``'s, all of them)
    or else its likeliest face (:func:`_first_faces`), then onto every other face whose box is
    within its distance so far (plus ``bound``): a nearer face always passes that test, and a
    sample on its face sees few others: only faces whose box holds it and whose search grid
    comes near enough (:func:`parasurf.kernel.project.grid_lower_bound`).
    """
    points, n = samples.points, samples.points.shape[0]
    seeded = _seeds(samples, faces, face_param, bound)
    seed_face, seeds = seeded if seeded is not None else (None, None)
    feet = Feet(faces, np.full(n, -1), np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool), np.full(n, np.inf))
    feet.has_jet = np.zeros(n, dtype=bool)
    if len(faces) == 1:
        _onto(feet, samples, 0, np.arange(n), seeds, bound)
        return feet
    boxes = np.stack([kernel_project.box_distance(points, f.box) for f in faces])      # (faces, N)
    if seed_face is not None:
        first = np.full(n, seed_face)
        _onto(feet, samples, seed_face, np.arange(n), seeds, bound)
    else:
        first = _first_faces(points, faces, boxes, bound, samples.size)
        for k in np.unique(first):
            _onto(feet, samples, int(k), np.nonzero(first == k)[0], None, bound)
    for k in np.argsort(boxes.min(axis=1)):
        candidates = np.nonzero((boxes[k] <= feet.distance + bound) & (first != k))[0]
        if candidates.size and faces[k].evaluate is not None and faces[k].foot is None:
            # (a Newton face) inside its box but far from every node of its grid: not nearer than the foot had
            near = kernel_project.grid_lower_bound(faces[k], points[candidates]) <= feet.distance[candidates] + bound
            candidates = candidates[near]
        if candidates.size:
            _onto(feet, samples, int(k), candidates, None, bound)
    return feet


def _onto(feet: Feet, samples: Samples, k: int, candidates: np.ndarray, seeds, bound: float) -> None:
    """Project the samples ``candidates`` onto face ``k`` (``seeds``: the build's (U, V) of every
    sample); keep each foot nearer than the sample's so far."""
    face, points, n = feet.faces[k], samples.points, samples.points.shape[0]
    if face.evaluate is None:
        # per-point OCP calls are slow: skip points already within the bound on another face
        # (their verdict cannot change; the nearest face stays the one they lie on)
        candidates = candidates[~(feet.distance[candidates] <= bound)]
        if k not in feet.unsupported:
            feet.unsupported.append(int(k))
        if candidates.size == 0:
            return
        d, u, v, clip = _project_per_point(face, points[candidates])
        jet, has_jet = None, np.zeros(candidates.size, dtype=bool)
    else:
        seed = None
        if seeds is not None:
            seed = seeds if candidates.size == n else (seeds[0][candidates], seeds[1][candidates])
        u, v, d, clip, _, jet, has_jet = kernel_project.project(face, points[candidates], seed, samples.size, jet=True)
    nearer = d < feet.distance[candidates]
    index = candidates[nearer]
    feet.distance[index], feet.face[index] = d[nearer], k
    feet.u[index], feet.v[index], feet.clipped[index] = u[nearer], v[nearer], clip[nearer]
    feet.has_jet[index] = has_jet[nearer]
    if jet is not None and np.any(has_jet[nearer]):
        if index.size == n:       # every point: the arrays as they are
            feet.jet = jet
        else:
            if feet.jet.shape[1] != n:
                feet.jet = np.empty((6, n, 3))
            feet.jet[:, index] = jet[:, nearer]


def evaluate_feet(feet: Feet, samples: Samples) -> Feet:
    """Point, normal and curvature at every foot (:func:`parasurf.kernel.local.local_props`: numpy
    spot-checked by the kernel, the kernel's at singular feet); distances from those points."""
    lost = feet.face < 0
    if np.any(lost):
        # no face produced a foot (unsupported faces where OCP found none): evaluate face 0 at
        # its parameter centre, so that the distance is large and the global fallback decides
        bounds = feet.faces[0].bounds
        feet.face[lost] = 0
        feet.u[lost], feet.v[lost] = 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3])
        feet.clipped[lost] = True
    n = feet.face.size
    used = np.nonzero(np.bincount(feet.face, minlength=len(feet.faces)))[0]
    if used.size == 1:
        # one face carries every foot: its arrays are taken as they are (copying them into fresh
        # arrays, the loop below with a slice, measured 13 ms more of the 256 x 256 sphere's 78 ms)
        k = int(used[0])
        local = kernel_local.local_props(feet.faces[k], feet.u, feet.v, feet.distance, samples.size, feet.local, k,
                                         jet=_jet(feet, slice(None)))
        feet.points, feet.normals, feet.gaussian, feet.mean = local.points, local.normals, local.gaussian, local.mean
    else:
        feet.points, feet.normals = np.empty((n, 3)), np.full((n, 3), np.nan)
        feet.gaussian, feet.mean = np.full(n, np.nan), np.full(n, np.nan)
        for j in used:
            index = np.nonzero(feet.face == j)[0]
            feet.set_local(index, kernel_local.local_props(feet.faces[j], feet.u[index], feet.v[index],
                                                           feet.distance[index], samples.size, feet.local, int(j),
                                                           jet=_jet(feet, index)))
    r = samples.points - feet.points
    feet.distance = np.sqrt(v3.dot(r, r))
    feet.shape_measured = np.zeros(n, dtype=bool)
    return feet


def _jet(feet: Feet, index) -> tuple[np.ndarray, np.ndarray] | None:
    """The projection's derivatives at the feet ``index`` and where they are had, or None."""
    if feet.jet.shape[1] != feet.face.size:
        return None
    mask = feet.has_jet[index]
    return (feet.jet[:, index], mask) if np.any(mask) else None


def reproject(feet: Feet, samples: Samples, tolerances: Tolerances) -> Feet:
    """Re-project by OCP, on its face, every foot that is not a true foot point and not clipped."""
    residual = samples.points - feet.points
    with np.errstate(invalid="ignore"):
        across = v3.norm(residual - v3.dot(residual, feet.normals)[:, None] * feet.normals)
    # a NaN normal counts as not verified
    not_foot = ~(across <= tolerances.foot_residual * feet.distance + tolerances.rounding * samples.size)
    for i in np.nonzero(not_foot & ~feet.clipped)[0]:
        if feet.fallback >= MAX_FALLBACK:
            break
        feet.fallback += 1
        face = feet.faces[feet.face[i]]
        found = face.ocp_foot(samples.points[i])
        if found is not None and found[0] < feet.distance[i]:
            feet.u[i], feet.v[i] = found[1], found[2]
            feet.set_local(np.array([i]), kernel_distance.local_props(face.surface, feet.u[i:i + 1], feet.v[i:i + 1]))
            feet.distance[i] = float(np.linalg.norm(samples.points[i] - feet.points[i]))
    return feet


def measure_failing(feet: Feet, samples: Samples, shape, bound: float, tolerances: Tolerances) -> Feet:
    """Measure every point over ``bound`` against the shape's faces, worst first (a boundary foot or
    a local minimum may be too far); beyond ``MAX_FALLBACK`` fallbacks a point keeps its upper bound."""
    failing = np.nonzero(feet.distance > bound)[0]
    failing = failing[np.argsort(-feet.distance[failing], kind="stable")]
    room = max(0, MAX_FALLBACK - feet.fallback)
    chosen, feet.upper_bound = failing[:room], feet.upper_bound + max(0, failing.size - room)
    if chosen.size == 0:
        return feet
    feet.fallback += int(chosen.size)
    # to the faces, never into a solid (a point inside one is at distance 0 from the solid)
    d = kernel_distance.face_distances(shape, samples.points[chosen])
    nearer = d < feet.distance[chosen] - tolerances.rounding * samples.size
    feet.distance[chosen[nearer]] = d[nearer]
    feet.shape_measured[chosen[nearer]] = True
    return feet


def subsample(feet: Feet, samples: Samples, tolerances: Tolerances) -> Feet:
    """OCP's unseeded projection of an evenly spread subsample: an independent check of the feet."""
    n = feet.face.size
    chosen = np.unique(np.linspace(0, n - 1, min(OCP_SUBSAMPLE, n)).astype(int))
    feet.subsample = int(chosen.size)
    for i in chosen:
        face = feet.faces[feet.face[i]]
        found = face.ocp_foot(samples.points[i])
        if found is None:
            continue
        if found[0] < feet.distance[i] - tolerances.rounding * samples.size:
            feet.closer += 1
            feet.distance[i] = found[0]
            feet.shape_measured[i] = True
        feet.subsample_difference = max(feet.subsample_difference, abs(found[0] - feet.distance[i]))
    return feet
