"""The verdict: every criterion against its bound, one line of reason per failure.

``passed`` needs a valid B-rep and every bound met (:mod:`parasurf.check.bounds`). The reasons
come in a fixed order: validity, distance, area, volume, normal angle, curvature.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analytic.base import Surface
from . import coverage
from .bounds import Bounds
from .coverage import Coverage
from .measures import Areas, Volumes
from .normals import NormalComparison
from .project import MAX_FALLBACK, Feet
from .reference import Reference, Scope
from .sample import Samples
from .validity import Validity

__all__ = ["Verdict", "verdict", "check_notes"]


@dataclass(frozen=True)
class Verdict:
    """``passed``, and the reasons when not."""

    passed: bool
    reasons: list = field(default_factory=list)


def _distance_reason(surface: Surface, samples: Samples, distances: np.ndarray, bound: float) -> str | None:
    worst = float(np.max(distances))
    if worst <= bound:
        return None
    i, j = divmod(int(np.argmax(distances)), samples.shape[1])
    names = surface.param_names
    return (f"max_distance {worst:.3g} exceeds {bound:.3g} ({worst / samples.size:.3g} of the size "
            f"{samples.size:.6g}; worst at {names[0]}={samples.us[i]:.6g}, {names[1]}={samples.vs[j]:.6g})")


def _faces(areas: Areas, reference: Reference) -> str:
    if reference.scope is Scope.CARRYING:
        return f"faces {areas.carrying}"
    return f"all {len(areas.measured)} faces"


def _measure_reasons(areas: Areas, volumes: Volumes, bounds: Bounds, reference: Reference) -> list[str]:
    """Area and volume against their bounds, widened by the reference's own estimated error."""
    out = []
    what = "the solid's formulas" if reference.scope is Scope.SOLID else "analytic"
    area_bound, volume_bound = bounds.area_rel + reference.error, bounds.volume_rel + reference.error
    if areas.error is not None and not areas.error <= area_bound:
        out.append(f"area: {what} {areas.analytic:.12g}, B-rep {areas.brep:.12g} ({_faces(areas, reference)}): "
                   f"relative error {areas.error:.3g} exceeds {area_bound:.3g}")
    if volumes.error is not None and not volumes.error <= volume_bound:
        out.append(f"volume: {what} {volumes.analytic:.12g}, B-rep {volumes.brep:.12g}: "
                   f"relative error {volumes.error:.3g} exceeds {volume_bound:.3g}")
    return out


def _normal_reasons(normals: NormalComparison, bounds: Bounds) -> list[str]:
    out = []
    if normals.max_angle is not None and not normals.max_angle <= bounds.normal_angle:
        out.append(f"max_normal_angle {normals.max_angle:.3g} rad exceeds {bounds.normal_angle:.3g}")
    if normals.max_curvature is not None and not normals.max_curvature <= bounds.curvature:
        out.append(f"max_curvature_error {normals.max_curvature:.3g} exceeds {bounds.curvature:.3g}")
    return out


def verdict(surface: Surface, samples: Samples, feet: Feet, bounds: Bounds, normals: NormalComparison,
            areas: Areas, volumes: Volumes, validity: Validity, reference: Reference,
            cover: Coverage | None = None) -> Verdict:
    """Every criterion against its bound.

    Judged on the covered samples (``cover.judged``, an edited part accepted): the distance line
    is the coverage's, and area and volume count only when every sample is covered.
    """
    reasons = list(validity.reasons)
    judged = cover if cover is not None and cover.judged else None
    if judged is not None:
        distance = coverage.distance_reason(judged, surface.param_names, samples, feet.distance)
    else:
        distance = _distance_reason(surface, samples, feet.distance, bounds.distance)
    reasons += [distance] if distance is not None else []
    if judged is None or judged.complete:
        reasons += _measure_reasons(areas, volumes, bounds, reference)
    reasons += _normal_reasons(normals, bounds)
    return Verdict(bool(validity.valid and not reasons), reasons)


def check_notes(feet: Feet) -> list[str]:
    """What the check has to say about how it measured (appended to the build's notes)."""
    notes = []
    if feet.unsupported:
        kinds = ", ".join(sorted({feet.faces[k].kind for k in feet.unsupported}))
        notes.append(f"faces {feet.unsupported} have no bulk evaluator ({kinds}): projected per point by OCP")
    if feet.upper_bound:
        notes.append(f"{feet.upper_bound} points kept an upper-bound distance (more than {MAX_FALLBACK} "
                     "needed a per-point kernel fallback)")
    return notes
