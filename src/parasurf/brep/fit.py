"""B-spline surfaces fitted to an analytic surface, with a verified tolerance.

Used only where the kernel has no exact form that reproduces the analytic
parametrisation (helical and path sweeps, general sweeps, ruled surfaces between
curves whose rational parametrisations differ). The fit is a tensor-product
interpolation at the analytic parameters themselves (scipy ``make_interp_spline`` per
direction, not-a-knot), so the B-spline's (U, V) *is* the analytic (u, v) and the
parametric deviation |Q(u, v) - S(u, v)| -- an upper bound of the distance between
the surfaces -- is measured directly on the samples and the quarter points of every cell
of the interpolation grid (midpoints only above 257 samples per direction). The grid is
doubled until that bound is within the tolerance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.Geom import Geom_BSplineSurface

from ..errors import KernelError
from ..kernel import convert, guard

__all__: list[str] = []


@dataclass
class Fit:
    """A fitted B-spline surface, its measured parametric deviation and the samples per direction."""

    geom: object
    deviation: float
    samples: tuple[int, int]


def _interp(x, y, k, axis):
    from scipy.interpolate import make_interp_spline  # only a build that fits needs scipy
    if len(x) <= k:
        k = len(x) - 1
    s = make_interp_spline(x, y, k=k, axis=axis)
    return s.t, np.asarray(s.c), k  # scipy keeps the interpolated axis first in c


def _design(x, t, k):
    from scipy.interpolate import BSpline
    return BSpline.design_matrix(np.clip(x, t[k], t[-k - 1]), t, k).toarray()


def _check_points(x):
    """The samples and three interior points per interval (quarters; only the midpoint for very
    fine grids, to bound the work), where the interpolation error is largest."""
    fr = (0.25, 0.5, 0.75) if len(x) <= 257 else (0.5,)
    h = np.diff(x)
    return np.sort(np.concatenate([x] + [x[:-1] + f * h for f in fr]))


def fit_patch(surface, u_range, v_range, *, degree_u: int, degree_v: int, tol: float,
              start=(9, 9), max_samples: int = 1025) -> Fit:
    """Interpolating B-spline of ``surface`` over ``u_range x v_range`` within ``tol``.

    Parameters
    ----------
    surface : parasurf Surface
    u_range, v_range : (float, float)
        Sub-rectangle of the surface's domain (a smooth patch: no kinks inside).
    degree_u, degree_v : int
        1 where the surface is linear in that parameter (then 2 samples are exact), else 3.
    tol : float
        Bound on the parametric deviation, absolute.
    """
    nu = 2 if degree_u == 1 else start[0]
    nv = 2 if degree_v == 1 else start[1]
    while True:
        us = np.linspace(u_range[0], u_range[1], nu)
        vs = np.linspace(v_range[0], v_range[1], nv)
        q = surface.grid(us, vs)
        tu, c1, ku = _interp(us, q, degree_u, 0)
        tv, c2, kv = _interp(vs, c1, degree_v, 1)
        coef = np.swapaxes(c2, 0, 1)  # c2 has the v axis first; back to (u, v, 3)
        um, vm = _check_points(us), _check_points(vs)
        bu, bv = _design(um, tu, ku), _design(vm, tv, kv)
        s = np.einsum("ai,bj,ijk->abk", bu, bv, coef)
        err = np.linalg.norm(surface.grid(um, vm) - s, axis=-1)
        dev = float(np.max(err))
        if dev <= tol:
            break
        # the error between u samples along the v sample lines, and vice versa, says which
        # direction is under-resolved (interpolation is exact at the samples themselves)
        dev_u = float(np.max(err[:, np.isin(vm, vs)]))
        dev_v = float(np.max(err[np.isin(um, us), :]))
        grow_u = degree_u != 1 and nu < max_samples and (dev_u > 0.5 * tol or dev_u >= dev_v)
        grow_v = degree_v != 1 and nv < max_samples and (dev_v > 0.5 * tol or dev_v >= dev_u)
        if not (grow_u or grow_v):
            grow_u = degree_u != 1 and nu < max_samples
            grow_v = degree_v != 1 and nv < max_samples
        if not (grow_u or grow_v):
            raise KernelError("fit_patch", f"could not fit within {tol:.3g} (deviation {dev:.3g} at "
                                           f"{nu} x {nv} samples)")
        if grow_u:
            nu = 2 * nu - 1
        if grow_v:
            nv = 2 * nv - 1
    uk, um_ = convert.knots_and_mults(tu)
    vk, vm_ = convert.knots_and_mults(tv)
    with guard.kernel("Geom_BSplineSurface"):
        g = Geom_BSplineSurface(convert.array2_pnt(coef), convert.array1_real(uk), convert.array1_real(vk),
                                convert.array1_int(um_), convert.array1_int(vm_), ku, kv)
    return Fit(g, dev, (nu, nv))
