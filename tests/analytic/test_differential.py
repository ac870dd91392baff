"""Tests of parasurf.analytic.differential: Eq. 6-45 to 6-48, principal directions, Table 6-2, developability.

Expected curvatures are closed forms derived here:

* sphere of radius r: k_min = k_max = -1/r with the outward normal, so K = 1/r^2 and H = -1/r
  (H = +1/r if the parametrisation's n = Q_u x Q_w points inwards; the test decides the
  orientation from n . (Q - c), independently of the code);
* torus Q = [h + r cos t, (k + r sin t) cos p, (k + r sin t) sin p] (Eq. 6-4 with a = b = r):
  the meridian circle has curvature 1/r; the parallel circle has radius rho = k + r sin t and,
  by Meusnier's theorem, normal curvature sin t / rho (the angle between the parallel's
  principal normal, towards the axis, and the surface normal has cosine sin t). Hence
  K = sin t / (r (k + r sin t)) and |H| = |1/r + sin t / rho| / 2;
* cylinder of radius r: k = 0 along the axis and 1/r around it: K = 0, |H| = 1/(2r);
* the bilinear saddle Q = [u, w, u w] is the graph z = x y: with f_x = y, f_y = x, f_xy = 1,
  K = (f_xx f_yy - f_xy^2)/(1 + f_x^2 + f_y^2)^2 = -1/(1 + u^2 + w^2)^2 and, with the upward
  normal [-w, -u, 1] = Q_u x Q_w, H = -f_x f_y f_xy / (1 + f_x^2 + f_y^2)^(3/2) = -u w/(1 + u^2 + w^2)^(3/2).
"""
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic.base import Curve
from parasurf.analytic.differential import (
    classify,
    curvature,
    fundamental_forms,
    grid_curvature,
    grid_fundamental_forms,
    is_developable,
    mean_gaussian,
)
from parasurf.analytic.splines import BezierCurve
from parasurf.analytic.surfaces.coons import BicubicCoons
from parasurf.analytic.surfaces.patches import BSplineSurface
from parasurf.analytic.surfaces.quadrics import Cone, Cylinder, EllipticCone, HyperboloidOneSheet, Sphere, Torus
from parasurf.analytic.surfaces.ruled import Bilinear, Ruled


def sphere_orientation(s, theta, phi):
    """+1 where n = Q_u x Q_w points away from the centre, computed from the surface itself."""
    d = s.derivatives(theta, phi)
    n = np.cross(d.Qu, d.Qv)
    return np.sign(np.einsum("...i,...i->...", n, s(theta, phi) - s.center))


@pytest.mark.parametrize("r", [0.01, 1.0, 250.0])
def test_sphere_curvature(r):
    s = Sphere(r, center=(1.0, -2.0, 3.0))
    th = np.array([0.2, 1.0, 2.5, np.pi / 2])
    ph = np.array([0.0, 1.3, 4.0, 6.0])
    c = curvature(s, th, ph)
    sign = sphere_orientation(s, th, ph)
    assert np.allclose(c.K, 1 / r ** 2, rtol=1e-12, atol=0)
    assert np.allclose(c.H, -sign / r, rtol=1e-12, atol=0)
    assert np.allclose(c.k_min, -sign / r, rtol=1e-12) and np.allclose(c.k_max, -sign / r, rtol=1e-12)
    # umbilic: dir_min along Q_u, dir_max completes the right-handed frame with the unit normal
    d = s.derivatives(th, ph)
    qu = d.Qu / np.linalg.norm(d.Qu, axis=-1, keepdims=True)
    nn = np.cross(d.Qu, d.Qv)
    nn /= np.linalg.norm(nn, axis=-1, keepdims=True)
    assert np.allclose(c.dir_min, qu, atol=1e-12)
    assert np.allclose(c.dir_max, np.cross(nn, qu), atol=1e-12)


def test_sphere_fundamental_forms():
    r = 2.0
    s = Sphere(r)
    th, ph = np.array([0.4, 2.0]), np.array([1.0, 5.0])
    f = fundamental_forms(s, th, ph)
    sign = sphere_orientation(s, th, ph)
    assert np.allclose(f.E, r ** 2) and np.allclose(f.F, 0, atol=1e-14)
    assert np.allclose(f.G, r ** 2 * np.sin(th) ** 2)
    assert np.allclose(f.L, -sign * r) and np.allclose(f.M, 0, atol=1e-14)
    assert np.allclose(f.N, -sign * r * np.sin(th) ** 2)
    assert np.allclose(f.normal, sign[:, None] * (s(th, ph) - s.center) / r)
    g = grid_fundamental_forms(s, th, ph)
    assert g.E.shape == (2, 2) and np.allclose(g.E[[0, 1], [0, 1]], f.E)


def test_torus_curvature_closed_form():
    k, r = 3.0, 1.0
    tor = Torus(0.5, k, r, r)
    t = np.linspace(0.05, 2 * np.pi - 0.05, 23)
    p = np.linspace(0.0, 2 * np.pi, 5)
    c = grid_curvature(tor, t, p)
    rho = k + r * np.sin(t)
    K = np.broadcast_to((np.sin(t) / (r * rho))[:, None], (23, 5))
    assert np.allclose(c.K, K, rtol=0, atol=1e-13)
    assert np.allclose(np.abs(c.H), np.abs(1 / r + np.sin(t) / rho)[:, None] / 2, rtol=0, atol=1e-13)
    # principal curvatures are 1/r and sin t / rho in absolute value
    got = np.sort(np.abs(np.stack([c.k_min, c.k_max])), axis=0)
    kpar = np.broadcast_to((np.sin(t) / rho)[:, None], K.shape)
    want = np.sort(np.abs(np.stack([np.full(K.shape, 1 / r), kpar])), axis=0)
    assert np.allclose(got, want, rtol=0, atol=1e-13)
    # the meridian direction (along Q_theta) carries |k| = 1/r
    d = tor.grid_derivatives(t, p)
    qt = d.Qu / np.linalg.norm(d.Qu, axis=-1, keepdims=True)
    kmer = np.where((np.abs(np.abs(c.k_min) - 1 / r) < 1e-9)[..., None], c.dir_min, c.dir_max)
    assert np.allclose(np.abs(np.einsum("...i,...i->...", kmer, qt)), 1.0,
                       atol=1e-9)


def test_mean_gaussian_alone_torus_closed_form_and_degenerate():
    k, r = 3.0, 1.0
    tor = Torus(0.5, k, r, r)
    t = np.linspace(0.05, 2 * np.pi - 0.05, 300)      # 1500 points: more than one block of the loop
    p = np.linspace(0.0, 2 * np.pi, 5)
    H, K = mean_gaussian(tor.grid_derivatives(t, p))
    rho = k + r * np.sin(t)
    assert H.shape == K.shape == (300, 5)
    assert np.allclose(K, (np.sin(t) / (r * rho))[:, None], rtol=0, atol=1e-13)
    assert np.allclose(np.abs(H), np.abs(1 / r + np.sin(t) / rho)[:, None] / 2, rtol=0, atol=1e-13)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H, K = mean_gaussian(Sphere(1.0).derivatives(np.array([0.0, 1.0]), np.array([0.5, 0.5])))
    assert np.isnan(H[0]) and np.isnan(K[0]) and K[1] == pytest.approx(1.0, abs=1e-14)


def test_cylinder_curvature():
    r = 2.5
    cyl = Cylinder(r, 4.0)
    t, p = np.array([0.1, 0.5, 0.9]), np.array([0.3, 2.0, 5.0])
    c = curvature(cyl, t, p)
    assert np.allclose(c.K, 0.0, atol=1e-15)
    assert np.allclose(np.abs(c.H), 1 / (2 * r), rtol=1e-13)
    kz = np.where((np.abs(c.k_min) < np.abs(c.k_max))[..., None], c.dir_min, c.dir_max)
    assert np.allclose(np.abs(kz[:, 0]), 1.0, atol=1e-12)  # zero curvature along the axis (x)
    assert np.allclose(np.maximum(np.abs(c.k_min), np.abs(c.k_max)), 1 / r, rtol=1e-13)


def test_bilinear_saddle_closed_form():
    sad = Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1])
    u, w = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 5), indexing="ij")
    c = curvature(sad, u, w)
    q = 1 + u ** 2 + w ** 2
    assert np.allclose(c.K, -1 / q ** 2, rtol=1e-13, atol=0)
    assert np.allclose(c.H, -u * w / q ** 1.5, rtol=0, atol=1e-14)
    assert np.all(c.K < 0)
    assert np.all(classify(sad, u, w) == "hyperbolic")
    assert not is_developable(sad)


def normal_curvature(surface, u, v, direction):
    """kappa_n = II(x, x) / I(x, x) for the tangent vector ``direction``, computed independently here."""
    d = surface.derivatives(u, v)
    n = np.cross(d.Qu, d.Qv)
    n /= np.linalg.norm(n)
    basis = np.stack([d.Qu, d.Qv], axis=1)
    (a, b), *_ = np.linalg.lstsq(basis, direction, rcond=None)
    ii = a * a * (n @ d.Quu) + 2 * a * b * (n @ d.Quv) + b * b * (n @ d.Qvv)
    x = a * d.Qu + b * d.Qv
    return ii / (x @ x), n


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.floats(0.05, 0.95), st.floats(0.05, 0.95))
def test_principal_curvatures_and_directions_on_random_patches(seed, u, v):
    rng = np.random.default_rng(seed)
    q = BicubicCoons(*(rng.normal(size=(2, 2, 3)) for _ in range(4)))
    c = curvature(q, u, v)
    if np.isnan(c.K):
        return
    assert np.isclose(c.k_min + c.k_max, 2 * c.H, rtol=1e-9, atol=1e-9 * abs(c.k_max - c.k_min) + 1e-12)
    assert np.isclose(c.k_min * c.k_max, c.K, rtol=1e-7, atol=1e-9 * max(c.k_min ** 2, c.k_max ** 2) + 1e-12)
    assert c.k_min <= c.k_max
    kmin, n = normal_curvature(q, u, v, c.dir_min)
    kmax, _ = normal_curvature(q, u, v, c.dir_max)
    scale = max(abs(c.k_min), abs(c.k_max), 1e-9)
    assert abs(kmin - c.k_min) < 1e-8 * scale and abs(kmax - c.k_max) < 1e-8 * scale
    assert np.isclose(np.linalg.norm(c.dir_min), 1) and np.isclose(np.linalg.norm(c.dir_max), 1)
    assert abs(c.dir_min @ c.dir_max) < 1e-10 and abs(c.dir_min @ n) < 1e-10
    assert np.allclose(np.cross(c.dir_min, c.dir_max), n, atol=1e-10)
    # Euler: every other direction lies between the extremes
    for ang in np.linspace(0, np.pi, 7):
        k, _ = normal_curvature(q, u, v, np.cos(ang) * c.dir_min + np.sin(ang) * c.dir_max)
        assert c.k_min - 1e-9 * scale <= k <= c.k_max + 1e-9 * scale


def test_grid_curvature_equals_pointwise_on_bspline_surface():
    rng = np.random.default_rng(3)
    net = np.stack(np.meshgrid(np.arange(6.0), np.arange(5.0), indexing="ij"), -1)
    net = np.concatenate([net, rng.normal(size=(6, 5, 1))], -1)
    s = BSplineSurface(net)
    (u0, u1), (v0, v1) = s.domain
    us, vs = np.linspace(u0, u1, 9), np.linspace(v0, v1, 7)
    g = grid_curvature(s, us, vs)
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    p = curvature(s, uu, vv)
    for a, b in zip(g, p):
        assert a.shape == b.shape
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12, equal_nan=True)
    assert g.H.shape == (9, 7) and g.dir_min.shape == (9, 7, 3)
    # larger than one internal block: blocks stitch correctly
    us, vs = np.linspace(u0, u1, 101), np.linspace(v0, v1, 97)
    g = grid_curvature(s, us, vs)
    p = curvature(s, us[[0, 50, 100]][:, None], vs[[0, 96]][None, :])
    assert np.allclose(g.K[[0, 50, 100]][:, [0, 96]], p.K, rtol=1e-12, atol=1e-14)


def test_degenerate_points_are_nan_without_warnings():
    s = Sphere(1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = curvature(s, np.array([0.0, np.pi, 1.0]), np.array([0.5, 0.5, 0.5]))
        cone = curvature(EllipticCone(1, 2, 3), 0.0, 1.0)
    for x in c:
        assert np.all(np.isnan(x[:2])) and np.all(np.isfinite(x[2]))
    assert all(np.all(np.isnan(x)) for x in cone)
    assert list(classify(s, [0.0, 1.0], [0.0, 0.0])) == ["degenerate", "elliptic"]


def test_classify_table_6_2():
    assert np.all(classify(Sphere(3.0), [0.5, 1.5, 2.5], [0.1, 3.0, 6.0]) == "elliptic")
    tor = Torus(0.0, 4.0, 1.0, 1.0)
    # theta = pi/2: outer equator (rho = k + r); 3 pi/2: inner equator; 0 and pi: the top/bottom circles
    assert list(classify(tor, [np.pi / 2, 3 * np.pi / 2, 0.0, np.pi], 1.0)) == \
        ["elliptic", "hyperbolic", "parabolic", "parabolic"]
    assert np.all(classify(Cylinder(1.0, 5.0), [0.2, 0.8], [1.0, 4.0]) == "parabolic")
    assert np.all(classify(Cone(1.0, 2.0, 3.0), [0.2, 0.8], [1.0, 4.0]) == "parabolic")
    plane = Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0])
    tilted = Bilinear([0, 0, 0], [0, 1, 1], [2, 0, 1], [2, 1, 2])
    assert np.all(classify(plane, [0.1, 0.9], [0.5, 0.3]) == "planar")
    assert np.all(classify(tilted, [0.1, 0.9], [0.5, 0.3]) == "planar")
    out = classify(Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1]), np.array([[0.2, 0.5]]), 0.5)
    assert out.shape == (1, 2) and np.all(out == "hyperbolic")


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e5])
def test_classify_is_scale_aware(scale):
    m = np.diag([scale, scale, scale, 1.0])
    assert np.all(classify(Cylinder(1.0, 5.0).transform(m), [0.2, 0.8], [1.0, 4.0]) == "parabolic")
    assert np.all(classify(Sphere(1.0).transform(m), [0.2, 0.8], [1.0, 4.0]) == "elliptic")
    assert np.all(classify(Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0]).transform(m), 0.3, 0.6) == "planar")
    # a very flat but curved saddle is still hyperbolic
    flat = Bilinear([0, 0, 0], [0, scale, 0], [scale, 0, 0], [scale, scale, 1e-3 * scale])
    assert classify(flat, 0.5, 0.5) == "hyperbolic"


# -- developability -----------------------------------------------------------------
class Offset(Curve):
    """c(t) + c'(t): with Ruled(c, Offset(c)) this is the tangent developable c(w) + u c'(w)."""

    def __init__(self, c):
        self.c = c

    @property
    def domain(self):
        return self.c.domain

    def _evaluate(self, t):
        return self.c._evaluate(t) + self.c._derivative(t, 1)

    def _derivative(self, t, n):
        return self.c._derivative(t, n) + self.c._derivative(t, n + 1)


def test_developable_quadrics_and_non_developable_ones():
    assert is_developable(Cylinder(1.0, 3.0))
    assert is_developable(Cone(0.0, 2.0, 3.0))          # apex row skipped
    assert is_developable(EllipticCone(1.0, 2.0, 3.0))  # Ex. 6-11, apex u = 0 skipped
    assert not is_developable(Sphere(1.0))
    assert not is_developable(HyperboloidOneSheet([0, 1, 0], [2, 0, 1]))
    assert not is_developable(Torus(0, 3, 1, 1))


pts = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_developable_ruled_surfaces_have_zero_K(seed):
    rng = np.random.default_rng(seed)
    c = BezierCurve(rng.normal(size=(4, 3)))
    v = rng.normal(size=3)
    apex = rng.normal(size=3)
    lam = rng.uniform(0.2, 0.8)
    general_cylinder = Ruled(c, BezierCurve(c.points + v))
    general_cone = Ruled(c, BezierCurve(apex + lam * (c.points - apex)))
    tangent_developable = Ruled(c, Offset(c))
    for s in (general_cylinder, general_cone, tangent_developable):
        g = grid_curvature(s, np.linspace(0, 1, 9), np.linspace(0, 1, 9))
        ok = ~np.isnan(g.K)
        kscale = np.maximum(np.abs(g.k_min), np.abs(g.k_max))[ok]
        assert np.all(np.abs(g.K[ok]) <= 1e-8 * kscale ** 2 + 1e-300)
        assert is_developable(s, samples=(12, 12), tol=1e-8)


@settings(max_examples=30, deadline=None)
@given(pts, pts, pts, pts)
def test_hyperbolic_paraboloids_are_not_developable(p00, p01, p10, p11):
    p00, p01, p10, p11 = map(np.array, (p00, p01, p10, p11))
    b, c, d = p10 - p00, p01 - p00, p11 - p10 - p01 + p00
    size = max(np.abs(np.stack([b, c, d])).max(), 1e-3)
    if abs(np.linalg.det(np.stack([b, c, d]))) < 1e-3 * size ** 3:
        return  # coplanar corners make a plane (K = 0)
    s = Bilinear(p00, p01, p10, p11)
    g = grid_curvature(s, np.linspace(0, 1, 6), np.linspace(0, 1, 6))
    # K = -(n . d)^2 / |n|^4 with n . d = det[b c d] constant: strictly negative everywhere
    assert np.all(g.K[~np.isnan(g.K)] < 0)
    assert not is_developable(s, samples=(6, 6))


def test_bad_inputs():
    with pytest.raises(ValueError, match="surface: expected a parasurf Surface"):
        curvature("sphere", 0.1, 0.1)
    with pytest.raises(ValueError, match="surface"):
        grid_curvature(None, [0.1], [0.1])
    with pytest.raises(ValueError, match="surface"):
        classify(np.eye(3), 0.1, 0.1)
    with pytest.raises(ValueError, match="surface"):
        fundamental_forms(3, 0.1, 0.1)
    s = Sphere(1.0)
    with pytest.raises(ValueError, match="theta: expected values in the domain"):
        curvature(s, 4.0, 0.0)
    with pytest.raises(ValueError, match="tol"):
        classify(s, 1.0, 1.0, tol=-1.0)
    with pytest.raises(ValueError, match="samples"):
        is_developable(s, samples=(1, 8))
    with pytest.raises(ValueError, match="samples"):
        is_developable(s, samples=8)
    with pytest.raises(ValueError, match="tol"):
        is_developable(s, tol=0.0)
    line = BezierCurve([[0, 0, 0], [1, 1, 0]])
    with pytest.raises(ValueError, match="degenerate"):
        is_developable(Ruled(line, line))   # Q_u = 0 everywhere
