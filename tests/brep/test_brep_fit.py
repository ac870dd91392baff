"""The adaptive fitter (brep/fit.py): it refines only where its measured error is, its recorded deviation
holds on independent dense samples, and it records its time."""
from __future__ import annotations

import math

import numpy as np
import pytest

import parasurf as ps
from parasurf.brep import fit

PI = math.pi


def _step(x):
    """A smooth curve with one sharp bend at x = 0.3 (tanh of width 1/60) and nothing elsewhere."""
    return np.stack([x, np.tanh(60.0 * (x - 0.3)), 0.0 * x], axis=-1)[:, None, :], None


def test_curve_fit_refines_only_where_the_error_is():
    done = fit.fit_curves(_step, 0.0, 1.0, tol=1e-8)
    nodes = np.unique(done.knots)
    near = np.count_nonzero(np.abs(nodes - 0.3) < 0.1)
    far = np.count_nonzero(nodes > 0.6)
    assert near > 4 * max(far, 1), (near, far)
    x = np.linspace(0.0, 1.0, 20001)
    err = np.linalg.norm(done.evaluate(x) - _step(x)[0], axis=-1).max()
    assert err <= 1e-8 and done.deviation <= 0.5e-8 * 1.001
    assert done.seconds > 0 and done.nodes == len(nodes) + 4  # not-a-knot: the quintic drops two knots at each end


def test_curve_fit_holds_slopes_when_asked():
    def circle(x):
        p = np.stack([np.cos(x), np.sin(x), 0 * x], -1)[:, None]
        d = np.stack([-np.sin(x), np.cos(x), 0 * x], -1)[:, None]
        return p, d
    done = fit.fit_curves(circle, 0.0, PI, tol=1e-3, slope_tol=1e-7)
    x = np.linspace(0.0, PI, 5001)
    assert np.abs(done.evaluate(x, 1) - circle(x)[1]).max() <= 1e-7
    loose = fit.fit_curves(circle, 0.0, PI, tol=1e-3)
    assert loose.nodes < done.nodes


def test_surface_fit_within_its_tolerance_and_normals_on_a_dense_staggered_grid():
    s = ps.Torus(0.0, 3.0, 1.0, 1.0)
    done = fit.fit_patch(s, (0.0, PI), (0.0, PI), tol=1e-7, angle_tol=1e-5)
    us, vs = (np.arange(301) + 0.5) / 301 * PI, (np.arange(299) + 0.5) / 299 * PI
    pts = np.array([[done.geom.Value(float(u), float(v)).Coord() for v in vs[::7]] for u in us[::7]])
    assert np.linalg.norm(pts - s.grid(us[::7], vs[::7]), axis=-1).max() <= 1e-7
    assert done.deviation <= 1e-7 and done.angle <= 1e-5 and done.seconds > 0


def test_surface_fit_mean_bound_keeps_the_enclosed_volume():
    # the signed normal deviation of the fit, integrated independently (Gauss-Legendre 64 x 64 of
    # (S - Q) . n |Q_u x Q_v|), is within the mean bound asked
    s = ps.Torus(0.0, 3.0, 1.0, 1.0)
    done = fit.fit_patch(s, (0.0, PI), (0.0, PI), tol=1e-4, mean_tol=1e-9)
    x, w = np.polynomial.legendre.leggauss(64)
    u = v = PI * (x + 1) / 2
    q = s.grid(u, v)
    d = s.grid_derivatives(u, v)
    big = np.cross(d.Qu, d.Qv)
    pts = np.array([[done.geom.Value(float(a), float(b)).Coord() for b in v] for a in u])
    flux = np.einsum("i,j,ij->", w, w, np.einsum("ijk,ijk->ij", pts - q, big)) * (PI / 2) ** 2
    area = np.einsum("i,j,ij->", w, w, np.linalg.norm(big, axis=-1)) * (PI / 2) ** 2
    assert abs(flux) / area <= 1e-9
    assert done.mean <= 0.5e-9 * 1.001


def test_a_fit_that_cannot_converge_says_so():
    with pytest.raises(ps.KernelError, match="fit_curves: could not fit"):
        fit.fit_curves(_step, 0.0, 1.0, tol=1e-14, max_nodes=40)
