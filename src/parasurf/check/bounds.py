"""The bound of every criterion of the cross-check, from :class:`~parasurf.tolerances.Tolerances`.

    ======================  ====================  ==============================================
    criterion               exact construction    approximated construction (tol, size)
    ======================  ====================  ==============================================
    max_distance            distance * size       the recorded tol (default approximation * size)
    area, volume (relative) distance              max(distance, measure_per_tolerance tol / size)
    max_normal_angle        angle (rad)           max(angle, angle_per_tolerance tol / size)
    max_curvature_error     curvature_error       curvature_error_approximated
    ======================  ====================  ==============================================

Defaults: 1e-9 size, 1e-9, 1e-6 rad, 1e-6 exact; 1e-6 size, max(1e-9, 10 tol / size), max(1e-6,
1e3 tol / size), 0.05 approximated. A given ``tolerance`` replaces the distance bound and makes the
check approximated. The approximated bounds are heuristics: a deviation e of wavelength L tilts
the normal by ~2 pi e / L and changes the curvature by ~(2 pi / L)^2 e.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from ..tolerances import Tolerances

__all__ = ["Bounds", "bounds"]


@dataclass(frozen=True)
class Bounds:
    """The bounds a check applies (see the module's table).

    Attributes
    ----------
    distance : float
        Absolute, model units.
    area_rel, volume_rel : float
        Relative to the analytic area and volume.
    normal_angle : float
        Radians.
    curvature : float
        Relative to the curvature scale.
    exact : bool
        Whether the exact bounds applied.
    """

    distance: float
    area_rel: float
    volume_rel: float
    normal_angle: float
    curvature: float
    exact: bool

    def to_dict(self) -> dict:
        """The bounds by criterion (``exact`` is reported apart)."""
        out = asdict(self)
        del out["exact"]
        return out


def bounds(tolerances: Tolerances, size: float, exact: bool, recorded: float | None = None,
           given: float | None = None) -> Bounds:
    """The bounds for a part of ``size``.

    Parameters
    ----------
    tolerances : Tolerances
    size : float
        The part size, ``Surface.extent()``.
    exact : bool
        Whether the build says it is exact.
    recorded : float, optional
        The fitting tolerance an approximated build recorded (absolute).
    given : float, optional
        The caller's absolute distance bound; replaces the others and makes the check approximated.
    """
    if given is not None:
        exact, distance = False, given
    elif exact:
        distance = tolerances.distance * size
    else:
        distance = recorded if recorded else tolerances.approximation * size
    if exact:
        return Bounds(distance, tolerances.distance, tolerances.distance, tolerances.angle,
                      tolerances.curvature_error, True)
    relative = distance / size
    measure = max(tolerances.distance, tolerances.measure_per_tolerance * relative)
    return Bounds(distance, measure, measure, max(tolerances.angle, tolerances.angle_per_tolerance * relative),
                  tolerances.curvature_error_approximated, False)
