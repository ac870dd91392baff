"""Area and volume of the analytic surface against the B-rep's.

The analytic area (:func:`parasurf.analytic.measure.area`) is compared with the area of the
B-rep faces that *carry* the surface: the faces nearest to at least one interior sample (not on
the boundary of the parameter domain). Cap faces a solid adds to an open surface carry no
interior sample, so like is compared with like. The B-rep figures come from the one accurate
integrator, :mod:`parasurf.kernel.props` (GProp's plain figures, good only to 1e-8 .. 1e-5 on
B-spline revolutions and NURBS faces, are reported beside them). Volumes exist for closed
analytic surfaces only (:func:`parasurf.analytic.measure.is_closed`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analytic import measure
from ..analytic.base import Surface
from ..kernel import props
from .project import Feet
from .sample import Samples
from .validity import Validity

__all__ = ["Areas", "Volumes", "areas", "volumes", "relative_error"]


@dataclass(frozen=True)
class Areas:
    """The analytic area beside the area of the carrying B-rep faces.

    Attributes
    ----------
    analytic, brep : float
    error : float or None
        |brep - analytic| / analytic; None when the analytic area is not positive.
    carrying : list of int
        The faces that carry the surface.
    methods : list of str
        How their areas were obtained (:class:`parasurf.kernel.props.FaceArea`).
    gprop : float
        GProp's plain figure for the same faces.
    """

    analytic: float
    brep: float
    error: float | None
    carrying: list = field(default_factory=list)
    methods: list = field(default_factory=list)
    gprop: float = 0.0


@dataclass(frozen=True)
class Volumes:
    """The analytic volume (None when the surface does not close) beside the B-rep solids' (None without).

    ``methods`` says how the solid volumes were obtained; ``gprop`` is GProp's quick figure
    (``VolumePropertiesGK``, None without solids).
    """

    analytic: float | None
    brep: float | None
    error: float | None
    methods: list = field(default_factory=list)
    gprop: float | None = None


def relative_error(value: float | None, reference: float | None) -> float | None:
    """|value - reference| / reference, or None when either is missing or the reference is not positive."""
    if value is None or reference is None or not reference > 0:
        return None
    return abs(value - reference) / reference


def carrying_faces(samples: Samples, feet: Feet) -> list[int]:
    """Faces nearest to an interior sample (all faces with a foot when no interior sample has one)."""
    found = feet.face >= 0
    carrying = sorted(int(k) for k in np.unique(feet.face[samples.interior & found]))
    return carrying or sorted(int(k) for k in np.unique(feet.face[found]))


def areas(surface: Surface, samples: Samples, feet: Feet) -> Areas:
    """The analytic area against the carrying faces' (:func:`parasurf.kernel.props.face_area`)."""
    analytic = measure.area(surface)
    carrying = carrying_faces(samples, feet)
    brep = gprop = 0.0
    methods = set()
    for k in carrying:
        face = props.face_area(feet.faces[k])
        brep += face.area
        gprop += face.gprop
        methods.add(face.method)
    return Areas(analytic, brep, relative_error(brep, analytic), carrying, sorted(methods), gprop)


def volumes(surface: Surface, validity: Validity, feet: Feet) -> Volumes:
    """The analytic volume against the solids' (:func:`parasurf.kernel.props.solid_volume`)."""
    analytic = measure.volume(surface)
    if not validity.solids:
        return Volumes(analytic, None, None)
    brep = 0.0
    methods = set()
    for solid, quick in zip(validity.solids, validity.solid_volumes):
        volume = props.solid_volume(solid, feet.faces, reference=quick)
        brep += volume.volume
        methods.add(volume.method)
    return Volumes(analytic, brep, relative_error(brep, analytic), sorted(methods),
                   float(sum(validity.solid_volumes)))
