"""The analytic side of the cross-check: sample points, unit normals and curvature on a grid.

Interior samples sit an irrational fraction of a cell off the uniform grid: a fitted B-rep
interpolates the analytic surface at uniform (often dyadic) nodes, where it is exact by
construction, so samples on those nodes would hide the fit's error between them. Samples on a
possible crease (a breakpoint, or the seam of a direction that closes up) are marked: there the
one-sided derivatives need not give the normal of the B-rep face the point lands on.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import _vec as v3
from ..analytic import _validate
from ..analytic.base import Surface
from ..analytic.differential import mean_gaussian
from ..tolerances import Tolerances

__all__ = ["Samples", "sample", "sample_params", "samples_arg", "creases", "offset", "limit_normals"]

#: golden-section offset of the interior samples, -0.118 of a cell
STAGGER = (3.0 - 5.0 ** 0.5) / 2.0 - 0.5
#: samples per boundary line when testing whether a direction closes up
_SEAM_SAMPLES = 17


@dataclass(frozen=True)
class Samples:
    """The analytic surface at the check's N = n_u * n_v samples (flattened in C order).

    Attributes
    ----------
    us, vs : (n_u,), (n_v,) ndarray
        The sample parameters (:func:`sample_params`).
    points : (N, 3) ndarray
        Q(u, v).
    normals : (N, 3) ndarray
        Unit normals Q_u x Q_v / |Q_u x Q_v| (Eq. 6-13); not finite where degenerate.
    degenerate : (N,) bool ndarray
        The normal is undefined there (a pole, an apex).
    mean, gaussian : (N,) ndarray
        H and K (Eq. 6-45 to 6-48).
    interior : (N,) bool ndarray
        Not on the boundary of the parameter domain.
    creases : (N,) bool ndarray
        On a possible crease (:func:`creases`).
    size : float
        The part size, ``Surface.extent()`` (the one definition every relative bound uses).
    """

    us: np.ndarray
    vs: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    degenerate: np.ndarray
    mean: np.ndarray
    gaussian: np.ndarray
    interior: np.ndarray
    creases: np.ndarray
    size: float

    @property
    def shape(self) -> tuple[int, int]:
        """(n_u, n_v)."""
        return self.us.size, self.vs.size

    def parameters(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of every sample, each (N,)."""
        uu, vv = np.meshgrid(self.us, self.vs, indexing="ij")
        return uu.ravel(), vv.ravel()


def sample_params(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` parameters over [lo, hi]: both ends, and interior points staggered off the uniform grid."""
    t = np.linspace(0.0, 1.0, n)
    t[1:-1] += STAGGER / (n - 1)
    return lo + (hi - lo) * t


def samples_arg(samples) -> tuple[int, int]:
    """The grid ``samples`` as (n_u, n_v), each an integer >= 2, or ValueError naming ``samples``."""
    if not isinstance(samples, (tuple, list)) or len(samples) != 2:
        raise ValueError(f"samples: expected a pair (n_u, n_v) of integers >= 2, got {samples!r}")
    return (_validate.integer("samples[0]", samples[0], minimum=2),
            _validate.integer("samples[1]", samples[1], minimum=2))


def creases(surface: Surface, us: np.ndarray, vs: np.ndarray, tolerances: Tolerances) -> np.ndarray:
    """Samples (flat, n_u * n_v) where the analytic surface may have a crease.

    Those on a breakpoint (``Surface.breakpoints()``: polyline vertices, knots) and, in a
    direction that closes up, on the domain boundary (a closed polygon's first vertex).
    """
    bu, bv = surface.breakpoints()
    (u0, u1), (v0, v1) = surface.domain
    eu, ev = tolerances.crease * max(1.0, u1 - u0), tolerances.crease * max(1.0, v1 - v0)
    cu = np.zeros(us.shape, dtype=bool)
    cv = np.zeros(vs.shape, dtype=bool)
    for b in bu:
        cu |= np.abs(us - b) <= eu
    for b in bv:
        cv |= np.abs(vs - b) <= ev
    q_u = surface.grid(np.array([u0, u1]), np.linspace(v0, v1, _SEAM_SAMPLES))
    q_v = surface.grid(np.linspace(u0, u1, _SEAM_SAMPLES), np.array([v0, v1]))
    boundary = np.concatenate([q_u.reshape(-1, 3), q_v.reshape(-1, 3)])
    tol = tolerances.crease * float(np.linalg.norm(np.ptp(boundary, axis=0)))
    if np.max(v3.norm(q_u[0] - q_u[1])) <= tol:
        cu[[0, -1]] = True
    if np.max(v3.norm(q_v[:, 0] - q_v[:, 1])) <= tol:
        cv[[0, -1]] = True
    return (cu[:, None] | cv[None, :]).ravel()


def sample(surface: Surface, grid: tuple[int, int], tolerances: Tolerances) -> Samples:
    """The analytic surface on the staggered ``grid`` (n_u, n_v), with normals and curvature."""
    (u0, u1), (v0, v1) = surface.domain
    us, vs = sample_params(u0, u1, grid[0]), sample_params(v0, v1, grid[1])
    points = surface.grid(us, vs).reshape(-1, 3)
    derivatives = surface.grid_derivatives(us, vs)
    normals = v3.cross(derivatives.Qu, derivatives.Qv).reshape(-1, 3)
    length = v3.norm(normals)
    if length.max() > 0:
        degenerate = ~(length > tolerances.degenerate_normal * length.max())
    else:
        degenerate = np.ones(length.shape, bool)
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = normals / length[:, None]
        mean, gaussian = mean_gaussian(derivatives)
    interior = np.zeros(grid, dtype=bool)
    interior[1:-1, 1:-1] = True
    size = surface.extent()
    if not size > 0:
        raise ValueError("surface: all samples coincide; the surface has no size to check against")
    return Samples(us, vs, points, normals, degenerate, mean.ravel(), gaussian.ravel(), interior.ravel(),
                   creases(surface, us, vs, tolerances), size)


#: how far (a share of the domain) a degenerate sample's parameters move towards the domain's
#: centre for its limit normal (extrapolated from there and twice as far)
_NUDGE = 1e-8


def limit_normals(surface: Surface, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit normals (N, 3) at (u, v) (N,), with the limit normal where Q_u x Q_v vanishes (a pole).

    The limit is extrapolated (Richardson, error O(h^2)) from the normals ``_NUDGE`` and twice
    that of the domain towards its centre: a pole's normal is the direction its neighbourhood
    tends to.
    """
    normals = surface.normal(u, v).reshape(-1, 3)
    bad = ~np.all(np.isfinite(normals), axis=-1)
    if np.any(bad):
        (u0, u1), (v0, v1) = surface.domain
        step_u = _NUDGE * (u1 - u0) * np.where(u[bad] < 0.5 * (u0 + u1), 1.0, -1.0)
        step_v = _NUDGE * (v1 - v0) * np.where(v[bad] < 0.5 * (v0 + v1), 1.0, -1.0)
        near = surface.normal(u[bad] + step_u, v[bad] + step_v).reshape(-1, 3)
        far = surface.normal(u[bad] + 2 * step_u, v[bad] + 2 * step_v).reshape(-1, 3)
        limit = 2.0 * near - far
        normals[bad] = limit / np.linalg.norm(limit, axis=-1, keepdims=True)
    return normals


def offset(samples: Samples, surface: Surface, tau: float) -> Samples:
    """The samples moved onto the offset sheet Q + tau n (n the unit normal of Eq. 6-13).

    A wall with material on both sides of the surface (``side="both"``) has no face on the
    surface itself: its faces are the sheets at tau0 and tau1. The offset keeps the normal;
    its principal curvatures are k / (1 - k tau), so H' = (H - K tau) / (1 - 2 H tau + K tau^2)
    and K' = K / (1 - 2 H tau + K tau^2) (Eq. 6-45 to 6-48 on the parallel surface).
    """
    u, v = samples.parameters()
    normals = np.where(np.isfinite(samples.normals), samples.normals, limit_normals(surface, u, v))
    with np.errstate(invalid="ignore", divide="ignore"):
        area = 1.0 - 2.0 * samples.mean * tau + samples.gaussian * tau * tau
        mean = (samples.mean - samples.gaussian * tau) / area
        gaussian = samples.gaussian / area
    return replace(samples, points=samples.points + tau * normals, mean=mean, gaussian=gaussian)
