"""Every bound parasurf applies (check, export, fit), in one frozen dataclass.

Bounds are relative to the part's size wherever they are lengths; ``extent`` in the analytic
layer gives that size. Tolerances are passed explicitly, never set globally.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerances", "DEFAULT_TOLERANCES"]


@dataclass(frozen=True)
class Tolerances:
    """Every tolerance parasurf uses, in one immutable place.

    Attributes
    ----------
    parameter : float
        Relative slack on a parameter domain; values this close outside are clipped in.
    curvature : float
        Dimensionless zero test of Table 6-2 (see ``differential.classify``): K counts as zero
        when |K| <= curvature * k**2 with k = max(|k_min|, |k_max|, 1/size) the local curvature
        scale; a point is planar when also max(|k_min|, |k_max|) * size <= curvature.
    distance : float
        Cross-check distance bound for exact constructions, relative to the part size.
    approximation : float
        Fitting tolerance for approximated B-rep constructions, relative to the part size.
    angle : float
        Normal-angle bound (radians) in cross-checks.
    """

    parameter: float = 1e-12
    curvature: float = 1e-9
    distance: float = 1e-9
    approximation: float = 1e-6
    angle: float = 1e-6


DEFAULT_TOLERANCES = Tolerances()
