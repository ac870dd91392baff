"""What a CAD user sweeps along what: the placed section and the path of an analytic sweep.

A :class:`~parasurf.analytic.surfaces.sweep.PathSweep` names its path; the section is its
profile, already placed at the path's start. A general :class:`~parasurf.analytic.surfaces.sweep.Sweep`
(Eq. 6-16, Q(t, s) = [P(t) 1][T(s)]) names only its transformations, so the user's path is the
trajectory of the section's centre c (the arc-length mean of the placed section),
C(s) = [c 1][T(s)], and the section is the profile placed by T(s0). For Ex. 6-6 c is the
square's centre and C(s) the text's path x = 10 s, y = cos(pi s) - 1.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..analytic.base import Curve
from ..analytic.surfaces.sweep import PathSweep, Sweep
from .curves import trajectory

__all__ = ["SweepPath", "sweep_path"]

_CENTRE_SAMPLES = 2049


@dataclass(frozen=True)
class SweepPath:
    """The section placed at the start of the sweep, and the path it is swept along.

    Attributes
    ----------
    section : Curve
        Q(t, s0) as a curve in t.
    path : Curve
        The path, parameter s over the sweep's s-range.
    centre : (3,) ndarray
        The section point the path runs through at s0 (C(s0)).
    """

    section: Curve
    path: Curve
    centre: np.ndarray


def _centre(curve: Curve) -> np.ndarray:
    """Arc-length mean of the curve, ∫ P |P'| dt / ∫ |P'| dt (trapezoidal on a fine grid)."""
    t = np.linspace(*curve.domain, _CENTRE_SAMPLES)
    weight = np.linalg.norm(curve.derivative(t, 1), axis=-1)
    weight[[0, -1]] *= 0.5
    return (weight @ curve.evaluate(t)) / weight.sum()


@functools.singledispatch
def sweep_path(surface: Sweep) -> SweepPath:
    """The placed section and the path of a sweep (see the module docstring).

    Parameters
    ----------
    surface : Sweep or PathSweep

    Returns
    -------
    SweepPath

    Examples
    --------
    >>> import importlib, numpy as np
    >>> from parasurf.interop.paths import sweep_path
    >>> ex66 = importlib.import_module("parasurf.examples.ex6_06_square_sweep").PARTS[0].surface
    >>> np.round(sweep_path(ex66).path.evaluate(np.array([0.0, 0.5, 1.0])), 12) + 0.0
    array([[ 0.,  0.,  0.],
           [ 5., -1.,  0.],
           [10., -2.,  0.]])
    """
    s0, s1 = surface.s_range
    section = surface.profile.transform(np.asarray(surface.sweep_transform(np.asarray(s0, dtype=float))))
    centre = _centre(section)
    return SweepPath(section, trajectory(centre, surface.sweep_transform, (s0, s1)), centre)


@sweep_path.register
def _(surface: PathSweep) -> SweepPath:
    s0 = surface.path.domain[0]
    return SweepPath(surface.profile, surface.path, surface.path.evaluate(s0))
