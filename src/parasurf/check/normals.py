"""Normals and curvature of the analytic surface against the kernel's at the foot points.

The normal angle is between the analytic unit normal (Eq. 6-13) and the kernel's at the foot,
orientation-insensitive. The curvature error compares K and H (Eq. 6-45 to 6-48) with the
kernel's, H after aligning the normals: max(|dH| / kappa, |dK| / kappa^2) with kappa = max(1 /
size, max |principal curvature| of the samples), dimensionless, relative to the part's curvature.

Skipped, with counts: points where either normal is undefined (poles, apices; ``degenerate``),
points on a possible crease (``creases``), points measured against the whole shape. A point on an
edge shared by two faces (a cap meeting the surface) is as near to either face; its normal is
compared with the nearer-tangent one among the faces within the distance bound (``edge_switched``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _vec as v3
from ..kernel import distance as kernel_distance
from ..kernel import project as kernel_project
from .bounds import Bounds
from .project import Feet
from .sample import Samples

__all__ = ["NormalComparison", "compare", "angle"]


@dataclass(frozen=True)
class NormalComparison:
    """What :func:`compare` found.

    Attributes
    ----------
    max_angle : float or None
        Largest normal angle (radians) over the usable points; None when there is none.
    max_curvature : float or None
        Largest relative curvature error; None when no point had both curvatures.
    degenerate, creases, edge_switched : int
        Points skipped for an undefined normal, points on a possible crease, points compared with
        the normal of a neighbouring face.
    """

    max_angle: float | None
    max_curvature: float | None
    degenerate: int
    creases: int
    edge_switched: int


@dataclass
class _KernelSide:
    """The kernel's normal, curvature and angle to the analytic normal at each sample (N,)."""

    angle: np.ndarray
    normals: np.ndarray
    gaussian: np.ndarray
    mean: np.ndarray


def angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Orientation-insensitive angle between unit vectors (N, 3), accurate near 0."""
    cross = v3.norm(v3.cross(a, b))
    dot = np.abs(v3.dot(a, b))
    return np.arctan2(cross, dot)


def _switch_edges(samples: Samples, feet: Feet, side: _KernelSide, usable: np.ndarray, bounds: Bounds) -> int:
    """Compare points over the angle bound with the other faces near them; returns how many switched."""
    points = samples.points
    bad = np.nonzero(usable & (side.angle > bounds.normal_angle))[0]
    switched = 0
    for k, face in enumerate(feet.faces):
        if bad.size == 0:
            break
        near = kernel_project.box_distance(points[bad], face.box) <= feet.distance[bad] + bounds.distance
        chosen = bad[(feet.face[bad] != k) & near]
        if chosen.size == 0 or face.evaluate is None:
            continue
        u, v, _, _, _ = kernel_project.project(face, points[chosen], None, samples.size)
        local = kernel_distance.local_props(face.surface, u, v)
        d = v3.norm(points[chosen] - local.points)
        with np.errstate(invalid="ignore"):
            a = angle(samples.normals[chosen], local.normals)
        take = (d <= feet.distance[chosen] + bounds.distance) & (a < side.angle[chosen])
        index = chosen[take]
        side.angle[index], side.normals[index] = a[take], local.normals[take]
        side.gaussian[index], side.mean[index] = local.gaussian[take], local.mean[take]
        switched += int(index.size)
        bad = bad[side.angle[bad] > bounds.normal_angle]
    return switched


def _curvature_error(samples: Samples, side: _KernelSide, usable: np.ndarray) -> float | None:
    """max(|dH| / kappa, |dK| / kappa^2) over the points with both curvatures (see the module)."""
    both = usable & np.isfinite(side.gaussian) & np.isfinite(side.mean)
    both &= np.isfinite(samples.gaussian) & np.isfinite(samples.mean)
    if not np.any(both):
        return None
    h, k, normals, side_normals, side_h, side_k = (_where(x, both) for x in (
        samples.mean, samples.gaussian, samples.normals, side.normals, side.mean, side.gaussian))
    sign = np.sign(v3.dot(normals, side_normals))
    principal = np.abs(h) + np.sqrt(np.maximum(h ** 2 - k, 0.0))
    kappa = max(1.0 / samples.size, float(np.max(principal)))
    error_h = np.abs(h - sign * side_h) / kappa
    error_k = np.abs(k - side_k) / kappa ** 2
    return float(max(np.max(error_h), np.max(error_k)))


def _where(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``x[mask]``, or ``x`` itself when the mask is all True (no copy of the common case)."""
    return x if mask.all() else x[mask]


def compare(samples: Samples, feet: Feet, bounds: Bounds, covered: np.ndarray | None = None) -> NormalComparison:
    """Normal angles and curvature errors at the usable samples (``feet`` is left as it is).

    ``covered`` (N,) bool, when given, keeps only those samples (an edited part judged on the
    samples its faces still carry, :mod:`parasurf.check.coverage`).
    """
    kernel_defined = np.all(np.isfinite(feet.normals), axis=-1)
    usable = ~samples.degenerate & kernel_defined & ~feet.shape_measured & ~samples.creases
    if covered is not None:
        usable &= np.asarray(covered, dtype=bool).ravel()
    side = _KernelSide(np.full(feet.face.size, np.nan), feet.normals.copy(), feet.gaussian.copy(), feet.mean.copy())
    if usable.all():
        side.angle = angle(samples.normals, side.normals)
    else:
        side.angle[usable] = angle(samples.normals[usable], side.normals[usable])
    switched = _switch_edges(samples, feet, side, usable, bounds) if len(feet.faces) > 1 else 0
    return NormalComparison(
        max_angle=float(np.max(_where(side.angle, usable))) if np.any(usable) else None,
        max_curvature=_curvature_error(samples, side, usable),
        degenerate=int(np.count_nonzero(samples.degenerate | ~kernel_defined)),
        creases=int(np.count_nonzero(samples.creases)),
        edge_switched=switched)
