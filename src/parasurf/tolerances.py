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
    curvature_error : float
        Cross-check bound on the curvature error (relative to the part's curvature scale, see
        :mod:`parasurf.check.normals`) for exact constructions.
    curvature_error_approximated : float
        The same for approximated constructions: a deviation e of wavelength L changes the
        curvature by ~(2 pi / L)^2 e, so a fit within its tolerance may still bend visibly.
    measure_per_tolerance : float
        Approximated constructions: the relative area and volume bounds are
        max(distance, measure_per_tolerance * tolerance / size).
    angle_per_tolerance : float
        Approximated constructions: the normal-angle bound is max(angle, angle_per_tolerance *
        tolerance / size) radians (a deviation e of wavelength L tilts the normal by ~2 pi e / L).
    degenerate_normal : float
        A sample's analytic normal counts as undefined (a pole, an apex) when |Q_u x Q_v| is at
        most this fraction of its largest value over the samples.
    foot_residual : float
        A foot point is a true one when the part of the residual Q - P across the kernel normal
        is at most ``foot_residual`` times the distance (plus ``rounding`` times the size).
    rounding : float
        Relative to the size: two distances closer than this are the same distance.
    crease : float
        Relative to the parameter range (at least 1): a sample this near a breakpoint lies on it;
        relative to the extent of the boundary samples, the domain's two ends coincide (the
        surface closes up there, so a crease may sit on the seam) when this near.
    """

    parameter: float = 1e-12
    curvature: float = 1e-9
    distance: float = 1e-9
    approximation: float = 1e-6
    angle: float = 1e-6
    curvature_error: float = 1e-6
    curvature_error_approximated: float = 0.05
    measure_per_tolerance: float = 10.0
    angle_per_tolerance: float = 1e3
    degenerate_normal: float = 1e-10
    foot_residual: float = 1e-7
    rounding: float = 1e-12
    crease: float = 1e-9


DEFAULT_TOLERANCES = Tolerances()
