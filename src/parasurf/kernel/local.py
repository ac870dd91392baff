"""Point, normal and curvature of a face at many feet, in numpy, spot-checked by the kernel.

The cross-check measures every sample from a point on the B-rep face. Asking
``GeomLProp_SLProps`` for each foot costs ~5 µs of Python-to-OCP calls a point, more than the
rest of the check together, so here the face's own geometry (the evaluator of
:mod:`parasurf.kernel.evaluate`, reading the face's poles, knots, weights, frame and radii) gives
point, unit normal, K and H for every foot at once:

    n = S_u x S_v / |S_u x S_v|,  L, M, N = n . (S_uu, S_uv, S_vv),
    K = (L N - M^2) / (E G - F^2),  H = (E N - 2 F M + G L) / (2 (E G - F^2)),

which are ``GeomLProp_SLProps``'s own definitions (the normal of the parametrisation, H signed
with it). The kernel stays the judge:

* on every face, a spread of feet and the farthest ones are evaluated by ``GeomLProp_SLProps``
  too; if numpy and the kernel disagree there beyond rounding (point beyond ``POINT`` times the
  size, normal beyond ``ANGLE`` radians, curvature beyond ``CURVATURE`` of the curvature scale),
  the whole face is evaluated by the kernel instead, and counted;
* feet where the parametrisation is (nearly) singular (a pole, an apex: |S_u x S_v| below
  ``SINGULAR`` of |S_u|^2 + |S_v|^2) are always the kernel's, so "normal undefined" means what
  the kernel says;
* faces without a numpy evaluator are the kernel's.

So the largest distances, and the figures of every face whose evaluator is not exactly the
kernel's geometry, are the kernel's own.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _vec as v3
from . import distance as kernel_distance

__all__ = ["LocalCheck", "SPREAD", "FARTHEST", "local_props"]

#: feet per face evaluated by the kernel as well, evenly spread over the face's feet
SPREAD = 24
#: the farthest feet of each face (from their samples), evaluated by the kernel as well
FARTHEST = 8
#: agreement required of the numpy point with the kernel's, relative to the part size
POINT = 1e-11
#: agreement required of the numpy normal with the kernel's (radians)
ANGLE = 1e-9
#: agreement required of K / kappa^2 and H / kappa (kappa: the curvature scale, >= 1 / size)
CURVATURE = 1e-8
#: relative |S_u x S_v| below which a foot is left to the kernel (pole, apex)
SINGULAR = 1e-6


@dataclass
class LocalCheck:
    """How the feet of one cross-check were evaluated.

    Attributes
    ----------
    numpy, kernel : int
        Feet evaluated in numpy, and by ``GeomLProp_SLProps`` (singular feet, faces without an
        evaluator, faces that failed the spot check).
    verified : int
        Feet evaluated both ways and compared.
    disagreed : list of int
        Faces whose spot check failed (evaluated wholly by the kernel).
    max_difference : float
        Largest point difference over the verified feet, relative to the size.
    """

    numpy: int = 0
    kernel: int = 0
    verified: int = 0
    disagreed: list = field(default_factory=list)
    max_difference: float = 0.0


def _numpy_props(d: list[np.ndarray]) -> tuple[kernel_distance.LocalProps, np.ndarray]:
    """LocalProps from [S, S_u, S_v, S_uu, S_uv, S_vv] (each (N, 3)) and the singular mask (N,)."""
    s, su, sv, suu, suv, svv = d
    cross = v3.cross(su, sv)
    w = np.sqrt(v3.dot(cross, cross))
    e = v3.dot(su, su)
    f = v3.dot(su, sv)
    g = v3.dot(sv, sv)
    singular = ~(w > SINGULAR * (e + g))
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = cross / w[:, None]
        lm = v3.dot(normal, suu)
        mm = v3.dot(normal, suv)
        nm = v3.dot(normal, svv)
        det = e * g - f * f
        gaussian = (lm * nm - mm * mm) / det
        mean = (e * nm - 2.0 * f * mm + g * lm) / (2.0 * det)
    normal[singular] = np.nan
    gaussian[singular] = np.nan
    mean[singular] = np.nan
    return kernel_distance.LocalProps(s, normal, gaussian, mean), singular


def _derivatives(face, u: np.ndarray, v: np.ndarray, jet) -> list[np.ndarray]:
    """[S, S_u, S_v, S_uu, S_uv, S_vv] at the feet: the projection's where it has them, else evaluated."""
    if jet is None:
        return face.derivatives(u, v, 2)
    have, mask = jet
    if mask.all():
        return list(have)
    out = [x.copy() for x in have]
    rest = np.nonzero(~mask)[0]
    for x, y in zip(out, face.derivatives(u[rest], v[rest], 2)):
        x[rest] = y
    return out


def _chosen(n: int, far: np.ndarray) -> np.ndarray:
    """Indices (into the face's feet) to verify: an even spread and the ``FARTHEST`` farthest."""
    spread = np.linspace(0, n - 1, min(SPREAD, n)).astype(int)
    farthest = np.argpartition(-far, FARTHEST)[:FARTHEST] if n > FARTHEST else np.arange(n)
    return np.unique(np.concatenate([spread, farthest]))


def _differences(mine: kernel_distance.LocalProps, kernel: kernel_distance.LocalProps, size: float):
    """(largest point difference / size, agrees) of numpy against the kernel at the same feet."""
    point = float(np.max(v3.norm(mine.points - kernel.points))) / size
    both = ~np.isnan(kernel.normals[:, 0])
    if np.any(np.isnan(mine.normals[both, 0])) or np.any(~np.isnan(mine.normals[~both, 0])):
        return point, False
    dot = np.abs(v3.dot(mine.normals[both], kernel.normals[both]))
    turn = v3.norm(v3.cross(mine.normals[both], kernel.normals[both]))
    angle = float(np.max(np.arctan2(turn, dot), initial=0.0))
    curved = both & ~np.isnan(kernel.gaussian)
    if np.any(np.isnan(mine.gaussian[curved])):
        return point, False
    kappa = max(1.0 / size, float(np.max(np.sqrt(np.abs(kernel.gaussian[curved])), initial=0.0)),
                float(np.max(np.abs(kernel.mean[curved]), initial=0.0)))
    dk = float(np.max(np.abs(mine.gaussian[curved] - kernel.gaussian[curved]), initial=0.0)) / kappa ** 2
    dh = float(np.max(np.abs(mine.mean[curved] - kernel.mean[curved]), initial=0.0)) / kappa
    return point, point <= POINT and angle <= ANGLE and max(dk, dh) <= CURVATURE


def _store(out: kernel_distance.LocalProps, index: np.ndarray, local: kernel_distance.LocalProps) -> None:
    out.points[index], out.normals[index] = local.points, local.normals
    out.gaussian[index], out.mean[index] = local.gaussian, local.mean


def local_props(face, u: np.ndarray, v: np.ndarray, far: np.ndarray, size: float, check: LocalCheck,
                index: int = -1, jet: tuple[np.ndarray, np.ndarray] | None = None) -> kernel_distance.LocalProps:
    """Point, normal, K and H of ``face`` (a FaceGeom, face ``index`` of the shape) at the feet (u, v).

    ``far`` (N,) ranks the feet for the spot check (their numpy distances); ``size`` is the part
    size; ``check`` is updated with what was evaluated how (see the module docstring). ``jet``,
    the derivatives (6, N, 3) the projection already has at the feet where its mask (N,) is
    True (``kernel.project.project``), spares evaluating those again; the spot check covers
    them as it covers the rest.
    """
    n = u.shape[0]
    if face.evaluate is None:
        check.kernel += n
        return kernel_distance.local_props(face.surface, u, v)
    mine, singular = _numpy_props(_derivatives(face, u, v, jet))
    regular = np.nonzero(~singular)[0]
    chosen = regular[_chosen(regular.size, far[regular])] if regular.size else regular
    if chosen.size:
        kernel = kernel_distance.local_props(face.surface, u[chosen], v[chosen])
        point, agrees = _differences(_take(mine, chosen), kernel, size)
        check.verified += int(chosen.size)
        check.max_difference = max(check.max_difference, point)
        if not agrees:
            check.disagreed.append(index)
            check.kernel += n
            return kernel_distance.local_props(face.surface, u, v)
        _store(mine, chosen, kernel)
    rest = np.nonzero(singular)[0]
    if rest.size:
        _store(mine, rest, kernel_distance.local_props(face.surface, u[rest], v[rest]))
    check.kernel += int(rest.size)
    check.numpy += n - int(rest.size)
    return mine


def _take(local: kernel_distance.LocalProps, index: np.ndarray) -> kernel_distance.LocalProps:
    return kernel_distance.LocalProps(local.points[index], local.normals[index], local.gaussian[index],
                                      local.mean[index])
