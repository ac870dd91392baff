"""Coverage: which samples the B-rep still carries, and which of its faces are checked.

An edited part (a boolean cut, a fillet, a hole) carries only some of the analytic surface. Every
sample is matched to its nearest face, over all the faces of the shape or the caller's selection
(:func:`select_faces`: indices in exploration order, or a predicate on build123d Faces). A sample
is *covered* when that distance is within the distance bound; ``fraction`` is the covered share
and the (u, v) map (:attr:`Coverage.mask`) shows the surviving faces beside what was cut away.
With ``min_coverage`` below 1 (an edited part accepted) the deviation is judged on the covered
samples: the distance criterion becomes ``fraction >= min_coverage``, normals and curvature are
compared at covered samples only, and area and volume are judged only when every sample is
covered (a cut changes them). With the default 1 the verdict is the plain cross-check's.
A face of a shape the user brings may be trimmed (its surface reaches beyond its edges): a foot
point outside the trimmed face is measured again against the checked faces (:func:`trim`).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..analytic import _validate
from ..kernel import classify, topo
from ..kernel import distance as kernel_distance
from .project import Feet
from .sample import Samples

__all__ = ["FaceSelection", "select_faces", "Coverage", "coverage", "trim", "min_coverage_arg",
           "distance_reason", "notes"]


@dataclass(frozen=True)
class FaceSelection:
    """The faces a check looks at.

    Attributes
    ----------
    faces : list of FaceGeom
        The selected faces, read for bulk evaluation (``Feet.face`` indexes this list).
    indices : list of int
        Their positions among all the faces of the shape (exploration order).
    total : int
        Faces of the shape.
    """

    faces: list
    indices: list
    total: int

    @property
    def restricted(self) -> bool:
        """Not every face of the shape is checked."""
        return len(self.indices) < self.total

    def compound(self):
        """The selected faces as one compound (a sample's true distance to them, trimming and all)."""
        return topo.compound([face.face for face in self.faces])


def _chosen_indices(selector, faces: list) -> list[int]:
    if callable(selector):
        return [k for k, face in enumerate(faces) if selector(topo.to_build123d(face.face))]
    try:
        chosen = sorted({_validate.integer("faces[i]", k, minimum=0) for k in selector})
    except TypeError:
        raise ValueError(f"faces: expected face indices or a predicate on build123d Faces, "
                         f"got {type(selector).__name__}") from None
    if chosen and chosen[-1] >= len(faces):
        raise ValueError(f"faces: the shape has {len(faces)} faces (indices 0 to {len(faces) - 1}), "
                         f"got index {chosen[-1]}")
    return chosen


def select_faces(faces: list, selector: Callable | list | None = None) -> FaceSelection:
    """The faces of ``faces`` (all of a shape's, in exploration order) that ``selector`` keeps.

    Parameters
    ----------
    faces : list of FaceGeom
    selector : None, sequence of int, or callable
        None keeps every face; indices keep those faces; a predicate is called with each face as
        a build123d ``Face`` and keeps those for which it is true.

    Raises
    ------
    ValueError
        An index out of range, a selector of another kind, or nothing selected.
    """
    indices = list(range(len(faces))) if selector is None else _chosen_indices(selector, faces)
    if not indices:
        raise ValueError(f"faces: no face of the shape's {len(faces)} was selected")
    return FaceSelection([faces[k] for k in indices], indices, len(faces))


def min_coverage_arg(value) -> float | None:
    """``min_coverage`` checked: None, or a number in (0, 1]."""
    if value is None:
        return None
    value = _validate.scalar("min_coverage", value, positive=True)
    if value > 1.0:
        raise ValueError(f"min_coverage: expected a fraction in (0, 1], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Coverage:
    """Which samples the checked faces carry within the distance bound.

    Attributes
    ----------
    fraction : float
        covered / total.
    covered, total : int
        Samples within the bound, and all samples.
    bound : float
        The distance bound (absolute, model units).
    min_coverage : float
        The verdict's threshold (1 unless the caller accepted an edited part).
    judged : bool
        The deviation is judged on the covered samples (``min_coverage`` < 1).
    faces : list of int
        The checked faces (positions in the shape's exploration order).
    max_distance, rms_distance : float or None
        Over the covered samples (None when none is).
    farthest : float
        The largest distance over every sample.
    trimmed : int
        Samples whose foot point lay outside its trimmed face and were measured again.
    mask : (n_u, n_v) bool ndarray
        The coverage map over the sample grid (``CheckReport.us``, ``vs``).
    """

    fraction: float
    covered: int
    total: int
    bound: float
    min_coverage: float
    judged: bool
    faces: list
    max_distance: float | None
    rms_distance: float | None
    farthest: float = float("nan")
    trimmed: int = 0
    mask: np.ndarray | None = field(default=None, repr=False)

    @property
    def complete(self) -> bool:
        """Every sample is covered."""
        return self.covered == self.total

    @property
    def sufficient(self) -> bool:
        """The fraction meets ``min_coverage``."""
        return self.fraction >= self.min_coverage


def coverage(samples: Samples, feet: Feet, bound: float, min_coverage: float | None, selection: FaceSelection,
             trimmed: int = 0) -> Coverage:
    """The coverage of ``samples`` by the feet found on ``selection`` (see :class:`Coverage`)."""
    within = feet.distance <= bound
    d = feet.distance[within]
    threshold = 1.0 if min_coverage is None else float(min_coverage)
    return Coverage(
        fraction=float(np.count_nonzero(within)) / within.size, covered=int(np.count_nonzero(within)),
        total=int(within.size), bound=float(bound), min_coverage=threshold, judged=threshold < 1.0,
        faces=list(selection.indices), max_distance=float(np.max(d)) if d.size else None,
        rms_distance=float(np.sqrt(np.mean(d ** 2))) if d.size else None,
        farthest=float(np.max(feet.distance)), trimmed=int(trimmed),
        mask=within.reshape(samples.shape).copy())


def trim(feet: Feet, samples: Samples, selection: FaceSelection) -> int:
    """Measure again, against the selected faces, every sample whose foot lies outside its trimmed face.

    The bulk foot search stays within a face's UV rectangle, which on a trimmed face (an edited
    part) reaches over what was cut away; OCP's own re-projections in :mod:`.project` work on the
    untrimmed surface as well, so samples they measured (``shape_measured``) are measured again too.
    ``BRepExtrema_DistShapeShape`` against the compound of the faces honours every trim.
    Returns how many samples were measured again (they are then ``shape_measured``).
    """
    measured = np.asarray(feet.shape_measured, dtype=bool)   # set by evaluate_feet
    outside = measured.copy()
    for k in np.unique(feet.face):
        index = np.nonzero(feet.face == k)[0]
        outside[index] |= ~classify.inside_face(feet.faces[k].face, feet.u[index], feet.v[index])
    redo = np.nonzero(outside)[0]
    if redo.size == 0:
        return 0
    feet.distance[redo] = kernel_distance.face_distances(selection.compound(), samples.points[redo])
    measured[redo] = True
    feet.shape_measured = measured
    return int(redo.size)


def distance_reason(cover: Coverage, names, samples: Samples, distances: np.ndarray) -> str | None:
    """The verdict's distance line when the deviation is judged on the covered samples, None when met."""
    if cover.sufficient:
        return None
    i, j = divmod(int(np.argmax(distances)), samples.shape[1])
    return (f"coverage {cover.fraction:.4g} is below the required {cover.min_coverage:.4g}: "
            f"{cover.total - cover.covered} of {cover.total} samples are farther than {cover.bound:.3g} from "
            f"every checked face (farthest {float(np.max(distances)):.3g} at {names[0]}={samples.us[i]:.6g}, "
            f"{names[1]}={samples.vs[j]:.6g})")


def notes(cover: Coverage, selection: FaceSelection) -> list[str]:
    """What the check says of its coverage (appended to the report's notes)."""
    out = []
    if selection.restricted:
        out.append(f"faces {selection.indices} of {selection.total} checked (faces=); the report's face indices "
                   "count among them")
    if cover.trimmed:
        out.append(f"{cover.trimmed} samples measured again against the faces (a foot outside its trimmed face, "
                   "or found by OCP on the untrimmed surface)")
    if not cover.complete:
        judged = (f"judged on the {cover.covered} covered samples (min_coverage {cover.min_coverage:.4g}); area "
                  "and volume not judged" if cover.judged else "the part is held to all of them")
        out.append(f"coverage {cover.fraction:.4g}: {cover.total - cover.covered} of {cover.total} samples are "
                   f"farther than {cover.bound:.3g} from every checked face; {judged}")
    return out
