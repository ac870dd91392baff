"""Differential geometry of parametric surfaces: Eq. 6-45 to 6-48 and Table 6-2 of the text.

With n = Q_u x Q_w (Eq. 6-13) and Dill's coefficients (A B C) = n . [Q_uu Q_uw Q_ww]:
H = (A |Q_w|^2 - 2 B Q_u . Q_w + C |Q_u|^2) / (2 |n|^3) (Eq. 6-47), K = (A C - B^2) / |n|^4
(Eq. 6-48); the principal curvatures k_min <= k_max (signed, Eq. 6-45 / 6-46) and their
directions come from the shape operator in an orthonormal tangent basis, in closed form.

Curvatures are signed with respect to the unit normal n/|n| of the parametrisation: a surface
bending towards n has positive curvature (a sphere with outward normal has H = -1/r). Where
|n| <= ``degenerate`` (|Q_u|^2 + |Q_w|^2) (a pole, an apex) every curvature is NaN and
:func:`classify` says ``"degenerate"``. The sign convention, the principal directions and the
degenerate points are set out in ``docs/analytic.md`` ("Curvature").
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..tolerances import DEFAULT_TOLERANCES
from . import _validate as V
from ._types import BoolArray, FloatArray
from .base import Derivatives, Surface

__all__ = ["Curvature", "FundamentalForms", "curvature", "grid_curvature", "fundamental_forms",
           "grid_fundamental_forms", "classify", "is_developable", "curvature_from_derivatives",
           "mean_gaussian"]

_DEGENERATE = 1e-12
_UMBILIC = 1e-9


class Curvature(NamedTuple):
    """Curvatures at a set of points; scalars have the points' shape, directions (..., 3)."""

    H: FloatArray
    K: FloatArray
    k_min: FloatArray
    k_max: FloatArray
    dir_min: FloatArray
    dir_max: FloatArray


class FundamentalForms(NamedTuple):
    """First (E, F, G) and second (L, M, N) fundamental form coefficients, with the unit normal.

    E = Q_u.Q_u, F = Q_u.Q_w, G = Q_w.Q_w; L, M, N = n_hat . (Q_uu, Q_uw, Q_ww), n_hat the unit
    normal (..., 3) of Q_u x Q_w. NaN second form and normal at degenerate points.
    """

    E: FloatArray
    F: FloatArray
    G: FloatArray
    L: FloatArray
    M: FloatArray
    N: FloatArray
    normal: FloatArray


def _check_surface(surface: object) -> None:
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")


def _basics(d: Derivatives, degenerate: float) -> tuple[tuple[FloatArray, ...], FloatArray, FloatArray, FloatArray,
                                                       FloatArray, FloatArray, FloatArray, FloatArray]:
    """Components, E F G, n, |n|^2 (NaN where degenerate) and Dill's A B C."""
    qu, qv, quu, quv, qvv = d
    ux, uy, uz = qu[..., 0], qu[..., 1], qu[..., 2]
    vx, vy, vz = qv[..., 0], qv[..., 1], qv[..., 2]
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    E = ux * ux + uy * uy + uz * uz
    F = ux * vx + uy * vy + uz * vz
    G = vx * vx + vy * vy + vz * vz
    W2 = nx * nx + ny * ny + nz * nz
    A = nx * quu[..., 0] + ny * quu[..., 1] + nz * quu[..., 2]
    B = nx * quv[..., 0] + ny * quv[..., 1] + nz * quv[..., 2]
    C = nx * qvv[..., 0] + ny * qvv[..., 1] + nz * qvv[..., 2]
    lim = degenerate * (E + G)
    W2 = np.where(W2 <= lim * lim, np.nan, W2)
    return (ux, uy, uz, vx, vy, vz, nx, ny, nz), E, F, G, W2, A, B, C


def curvature_from_derivatives(d: Derivatives, *, degenerate: float = _DEGENERATE) -> Curvature:
    """H, K, principal curvatures and directions from exact derivatives (Eq. 6-45 to 6-48).

    H and K are Eq. 6-47 and 6-48 as printed. The principal curvatures are the eigenvalues of
    the second form written in the orthonormal tangent basis e1 = Q_u/|Q_u|, e2 = n_hat x e1,

        l = A / (W E),  m = (B E - A F) / (W^2 E),  n = (A F^2 - 2 B F E + C E^2) / (W^3 E)

    (W = |Q_u x Q_w|; l + n = 2H), k = (l + n)/2 -/+ hypot((l - n)/2, m): a sum of squares
    under the root, so k_min and k_max keep full precision at umbilics where the textbook
    route sqrt(H^2 - K) loses half the digits. The eigenvector of k_min in (e1, e2) is
    (m, k_min - l) when l >= n, else (k_min - n, m) (the better conditioned of the two kernel
    vectors of [[l - k, m], [m, n - k]]); at (near-)umbilics, k_max - k_min <= 2e-9 max(|l|, |n|),
    where it is rounding noise, dir_min is e1, i.e. along Q_u.

    The work is done in blocks of 8192 points (a loop over blocks, not points), small enough
    for every temporary to stay in cache and be recycled by the allocator: measured 2-3x faster
    than whole-array numpy. On a 300 x 300 grid of a bicubic B-spline surface this function
    took ~11 ms (~8 M points/s) and ``grid_curvature`` ~13 ms (~7 M points/s, the surface's
    ``grid_derivatives`` included) on the shared 2-core development machine (informal
    measurement; the benchmark proper lives in ``benchmarks/``).

    Parameters
    ----------
    d : Derivatives
        Q_u, Q_w, Q_uu, Q_uw, Q_ww, each (..., 3).
    degenerate : float
        Relative threshold on |Q_u x Q_w| / (|Q_u|^2 + |Q_w|^2) below which a point is degenerate (NaN).

    Returns
    -------
    Curvature
        Scalars of shape (...), directions (..., 3).
    """
    shape = np.broadcast_shapes(*(x.shape for x in d))
    flat = [np.broadcast_to(x, shape).reshape(-1, 3) for x in d]
    n = flat[0].shape[0]
    out_s = np.empty((4, n))
    out_d = np.empty((2, n, 3))
    step = 8192
    for i in range(0, n, step):
        j = min(n, i + step)
        _curvature_block(Derivatives(*(x[i:j] for x in flat)), degenerate, out_s[:, i:j], out_d[:, i:j])
    sc = out_s.reshape((4,) + shape[:-1])
    dd = out_d.reshape((2,) + shape)
    return Curvature(sc[0], sc[1], sc[2], sc[3], dd[0], dd[1])


def mean_gaussian(d: Derivatives, *, degenerate: float = _DEGENERATE) -> tuple[FloatArray, FloatArray]:
    """H and K alone (Eq. 6-47, 6-48) from exact derivatives, NaN where degenerate; shape (...).

    The same figures as :func:`curvature_from_derivatives` without the principal curvatures and
    directions (the cross-check's samples need only these two).
    """
    shape = np.broadcast_shapes(*(x.shape for x in d))
    flat = [np.broadcast_to(x, shape).reshape(-1, 3) for x in d]
    n = flat[0].shape[0]
    out = np.empty((2, n))
    step = 8192
    for i in range(0, n, step):
        j = min(n, i + step)
        _, E, F, G, W2, A, B, C = _basics(Derivatives(*(x[i:j] for x in flat)), degenerate)
        with np.errstate(invalid="ignore", divide="ignore"):
            inv_w2 = 1.0 / W2
            np.multiply(A * C - B * B, inv_w2 * inv_w2, out=out[1, i:j])
            np.multiply(A * G - 2.0 * B * F + C * E, (0.5 * np.sqrt(inv_w2)) * inv_w2, out=out[0, i:j])
    return out[0].reshape(shape[:-1]), out[1].reshape(shape[:-1])


def _curvature_block(d: Derivatives, degenerate: float, out_s: FloatArray, out_d: FloatArray) -> None:
    """Fill out_s (4, n) with H, K, k_min, k_max and out_d (2, n, 3) with dir_min, dir_max."""
    (ux, uy, uz, vx, vy, vz, nx, ny, nz), E, F, G, W2, A, B, C = _basics(d, degenerate)
    with np.errstate(invalid="ignore", divide="ignore"):
        inv_w = 1.0 / np.sqrt(W2)
        inv_w2 = inv_w * inv_w
        np.multiply(A * C - B * B, inv_w2 * inv_w2, out=out_s[1])                   # K, Eq. 6-48
        np.multiply(A * G - 2.0 * B * F + C * E, (0.5 * inv_w) * inv_w2, out=out_s[0])  # H, Eq. 6-47
        inv_e = 1.0 / E
        aw = A * inv_w
        l_ = aw * inv_e
        m_ = (B * E - A * F) * (inv_w2 * inv_e)
        n_ = (aw * F * F - 2.0 * (B * inv_w) * F * E + (C * inv_w) * E * E) * (inv_w2 * inv_e)
        disc = np.hypot(0.5 * (l_ - n_), m_)
        mean = 0.5 * (l_ + n_)
        kmin = np.subtract(mean, disc, out=out_s[2])                                # Eq. 6-45, 6-46
        np.add(mean, disc, out=out_s[3])
        lbig = l_ >= n_
        c1 = np.where(lbig, m_, kmin - n_)
        c2 = np.where(lbig, kmin - l_, m_)
        norm = np.hypot(c1, c2)
        umb = ~(disc > _UMBILIC * np.maximum(np.abs(l_), np.abs(n_)))
        norm[umb] = 1.0
        c1[umb] = 1.0
        c2[umb] = 0.0
        inv_n = 1.0 / norm
        rs = np.sqrt(inv_e)
        # dir = c1 e1 + c2 e2 with e1 = Q_u / sqrt(E), e2 = (E Q_w - F Q_u) / (W sqrt(E))
        a = (c1 - c2 * F * inv_w) * (rs * inv_n)
        b = c2 * E * inv_w * (rs * inv_n)
        dx, dy, dz = a * ux + b * vx, a * uy + b * vy, a * uz + b * vz
        mx, my, mz = nx * inv_w, ny * inv_w, nz * inv_w
        dmin, dmax = out_d[0], out_d[1]
        dmin[:, 0], dmin[:, 1], dmin[:, 2] = dx, dy, dz
        dmax[:, 0] = my * dz - mz * dy
        dmax[:, 1] = mz * dx - mx * dz
        dmax[:, 2] = mx * dy - my * dx


def curvature(surface: Surface, u: Any, v: Any) -> Curvature:
    """Curvatures of ``surface`` at broadcast (u, v) (Eq. 6-45 to 6-48); NaN at degenerate points.

    Parameters
    ----------
    surface : Surface
    u, v : array_like
        Parameters, broadcasting like numpy, inside ``surface.domain``.

    Returns
    -------
    Curvature
        H, K, k_min, k_max of the broadcast shape; dir_min, dir_max unit vectors (..., 3).
    """
    _check_surface(surface)
    return curvature_from_derivatives(surface.derivatives(u, v))


def grid_curvature(surface: Surface, us: Any, vs: Any) -> Curvature:
    """Curvatures on the tensor grid ``us x vs`` (the fast path): scalars (len(us), len(vs))."""
    _check_surface(surface)
    return curvature_from_derivatives(surface.grid_derivatives(us, vs))


def _forms(d: Derivatives) -> FundamentalForms:
    (_, _, _, _, _, _, nx, ny, nz), E, F, G, W2, A, B, C = _basics(d, _DEGENERATE)
    with np.errstate(invalid="ignore", divide="ignore"):
        inw = 1.0 / np.sqrt(W2)
        normal = np.stack([nx * inw, ny * inw, nz * inw], axis=-1)
        return FundamentalForms(E, F, G, A * inw, B * inw, C * inw, normal)


def fundamental_forms(surface: Surface, u: Any, v: Any) -> FundamentalForms:
    """First and second fundamental forms at broadcast (u, v); see :class:`FundamentalForms`."""
    _check_surface(surface)
    return _forms(surface.derivatives(u, v))


def grid_fundamental_forms(surface: Surface, us: Any, vs: Any) -> FundamentalForms:
    """:func:`fundamental_forms` on the tensor grid ``us x vs``."""
    _check_surface(surface)
    return _forms(surface.grid_derivatives(us, vs))


def _zero_masks(c: Curvature, size: float, tol: float) -> tuple[BoolArray, BoolArray]:
    """K = 0 and H = 0 decisions, scale-aware (see :func:`classify`)."""
    kscale = np.maximum(np.maximum(np.abs(c.k_min), np.abs(c.k_max)), 1.0 / size)
    kzero = np.abs(c.K) <= tol * kscale * kscale
    flat = kzero & (np.maximum(np.abs(c.k_min), np.abs(c.k_max)) * size <= tol)
    return kzero, flat


def classify(surface: Surface, u: Any, v: Any, tol: float | None = None) -> Any:
    """Local surface type of Table 6-2 at broadcast (u, v).

    Returns an array of str: ``"elliptic"`` (K > 0: bump or hollow), ``"hyperbolic"`` (K < 0:
    saddle), ``"parabolic"`` (K = 0 with H != 0: cylindrical / conical ridge or hollow),
    ``"planar"`` (K = 0 and H = 0), and ``"degenerate"`` where the normal is undefined
    (|Q_u x Q_w| = 0; not a row of Table 6-2).

    Tolerance (scale-aware, dimensionless ``tol``, default ``DEFAULT_TOLERANCES.curvature`` = 1e-9):
    with s the part size (``surface.extent()``, the bounding-box diagonal) and the local
    curvature scale k = max(|k_min|, |k_max|, 1/s),

    * K counts as zero when |K| <= tol k^2, i.e. the smaller principal curvature is below
      tol times the larger one (or below tol / s): rounding in K scales with k^2, not with 1/s^2;
    * the point is planar when, in addition, max(|k_min|, |k_max|) s <= tol.
    """
    _check_surface(surface)
    tol = DEFAULT_TOLERANCES.curvature if tol is None else V.scalar("tol", tol, positive=True)
    c = curvature(surface, u, v)
    kzero, flat = _zero_masks(c, surface.extent(), tol)
    out = np.where(c.K > 0, "elliptic", "hyperbolic").astype("<U10")
    out = np.where(kzero, "parabolic", out)
    out = np.where(flat, "planar", out)
    out = np.where(np.isnan(c.K), "degenerate", out)
    return out


def is_developable(surface: Surface, samples: Any = (32, 32), tol: float | None = None) -> bool:
    """True when K = 0 at every non-degenerate sample point (Ex. 6-11).

    Parameters
    ----------
    surface : Surface
    samples : (int, int)
        Grid size (each >= 2); the grid spans the whole domain, edges included.
    tol : float, optional
        Dimensionless; K counts as zero as in :func:`classify` (|K| <= tol k^2 with the local
        curvature scale k). Default ``DEFAULT_TOLERANCES.curvature``.

    Notes
    -----
    Degenerate sample points (|Q_u x Q_w| = 0, e.g. the apex u = 0 of the elliptic cone of
    Ex. 6-11, where the text takes K = 0 by L'Hopital's rule) are skipped; if more than half
    of the samples are degenerate the answer would rest on too little and ``ValueError`` is raised.
    """
    _check_surface(surface)
    try:
        nu, nv = samples
    except (TypeError, ValueError):
        raise ValueError(f"samples: expected a pair of integers (nu, nv), got {samples!r}") from None
    nu = V.integer("samples[0]", nu, minimum=2)
    nv = V.integer("samples[1]", nv, minimum=2)
    tol = DEFAULT_TOLERANCES.curvature if tol is None else V.scalar("tol", tol, positive=True)
    (u0, u1), (v0, v1) = surface.domain
    c = grid_curvature(surface, np.linspace(u0, u1, nu), np.linspace(v0, v1, nv))
    ok = ~np.isnan(c.K)
    if ok.sum() * 2 < ok.size:
        raise ValueError(f"surface: {ok.size - ok.sum()} of {ok.size} sample points are degenerate "
                         "(|Q_u x Q_w| = 0); cannot decide developability")
    kzero, _ = _zero_masks(Curvature(*(x[ok] for x in c)), surface.extent(), tol)
    return bool(np.all(kzero))
