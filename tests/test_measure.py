"""Tests of parasurf.analytic.measure against closed forms.

Expected values are closed forms (or, for the bilinear patch, an independent high-order
single-panel quadrature with hand-written derivatives); the surfaces used first are small
private ones written here, so the tests do not depend on the other analytic modules.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic import measure
from parasurf.analytic import transforms as T
from parasurf.analytic.base import Derivatives, Surface

REL = 1e-12


class _Sphere(Surface):
    """Eq. 6-2, Q(theta, phi) = [r cos theta, r sin theta cos phi, r sin theta sin phi]."""

    param_names = ("theta", "phi")

    def __init__(self, r):
        self.r = r

    @property
    def domain(self):
        return (0.0, math.pi), (0.0, 2 * math.pi)

    def _evaluate(self, t, p):
        r = self.r
        return np.stack([r * np.cos(t), r * np.sin(t) * np.cos(p), r * np.sin(t) * np.sin(p)], -1)

    def _derivatives(self, t, p):
        r = self.r
        ct, st, cp, sp = np.cos(t), np.sin(t), np.cos(p), np.sin(p)
        z = np.zeros_like(t)
        return Derivatives(
            np.stack([-r * st, r * ct * cp, r * ct * sp], -1),
            np.stack([z, -r * st * sp, r * st * cp], -1),
            np.stack([-r * ct, -r * st * cp, -r * st * sp], -1),
            np.stack([z, -r * ct * sp, r * ct * cp], -1),
            np.stack([z, -r * st * cp, -r * st * sp], -1),
        )


class _Spheroid(Surface):
    """Eq. 6-3 ellipsoid of revolution about x, or a triaxial ellipsoid when c is given."""

    param_names = ("theta", "phi")

    def __init__(self, a, b, c=None):
        self.a, self.b, self.c = a, b, (b if c is None else c)

    @property
    def domain(self):
        return (0.0, math.pi), (0.0, 2 * math.pi)

    def _evaluate(self, t, p):
        a, b, c = self.a, self.b, self.c
        return np.stack([a * np.cos(t), b * np.sin(t) * np.cos(p), c * np.sin(t) * np.sin(p)], -1)

    def _derivatives(self, t, p):
        a, b, c = self.a, self.b, self.c
        ct, st, cp, sp = np.cos(t), np.sin(t), np.cos(p), np.sin(p)
        z = np.zeros_like(t)
        return Derivatives(
            np.stack([-a * st, b * ct * cp, c * ct * sp], -1),
            np.stack([z, -b * st * sp, c * st * cp], -1),
            np.stack([-a * ct, -b * st * cp, -c * st * sp], -1),
            np.stack([z, -b * ct * sp, c * ct * cp], -1),
            np.stack([z, -b * st * cp, -c * st * sp], -1),
        )


class _Torus(Surface):
    """Eq. 6-4 with a = b: [h + a cos theta, (k + a sin theta) cos phi, (k + a sin theta) sin phi]."""

    param_names = ("theta", "phi")

    def __init__(self, h, k, a):
        self.h, self.k, self.a = h, k, a

    @property
    def domain(self):
        return (0.0, 2 * math.pi), (0.0, 2 * math.pi)

    def _evaluate(self, t, p):
        rho = self.k + self.a * np.sin(t)
        return np.stack([self.h + self.a * np.cos(t), rho * np.cos(p), rho * np.sin(p)], -1)

    def _derivatives(self, t, p):
        a = self.a
        rho = self.k + a * np.sin(t)
        ct, st, cp, sp = np.cos(t), np.sin(t), np.cos(p), np.sin(p)
        z = np.zeros_like(t)
        return Derivatives(
            np.stack([-a * st, a * ct * cp, a * ct * sp], -1),
            np.stack([z, -rho * sp, rho * cp], -1),
            np.stack([-a * ct, -a * st * cp, -a * st * sp], -1),
            np.stack([z, -a * ct * sp, a * ct * cp], -1),
            np.stack([z, -rho * cp, -rho * sp], -1),
        )


class _Frustum(Surface):
    """Line from (0, r1) to (L, r2) revolved about x: [L t, r(t) cos phi, r(t) sin phi]."""

    param_names = ("t", "phi")

    def __init__(self, r1, r2, length):
        self.r1, self.r2, self.L = r1, r2, length

    @property
    def domain(self):
        return (0.0, 1.0), (0.0, 2 * math.pi)

    def _evaluate(self, t, p):
        r = self.r1 + (self.r2 - self.r1) * t
        return np.stack([self.L * t, r * np.cos(p), r * np.sin(p)], -1)

    def _derivatives(self, t, p):
        r = self.r1 + (self.r2 - self.r1) * t
        dr = self.r2 - self.r1
        cp, sp = np.cos(p), np.sin(p)
        z = np.zeros_like(t)
        return Derivatives(
            np.stack([np.full_like(t, self.L), dr * cp, dr * sp], -1),
            np.stack([z, -r * sp, r * cp], -1),
            np.stack([z, z, z], -1),
            np.stack([z, -dr * sp, dr * cp], -1),
            np.stack([z, -r * cp, -r * sp], -1),
        )


class _Bilinear(Surface):
    """Q(u, w) = p00 (1-u)(1-w) + p01 (1-u) w + p10 u (1-w) + p11 u w."""

    param_names = ("u", "w")

    def __init__(self, p00, p01, p10, p11):
        self.p = [np.asarray(x, float) for x in (p00, p01, p10, p11)]

    @property
    def domain(self):
        return (0.0, 1.0), (0.0, 1.0)

    def _evaluate(self, u, w):
        p00, p01, p10, p11 = self.p
        u, w = u[..., None], w[..., None]
        return p00 * (1 - u) * (1 - w) + p01 * (1 - u) * w + p10 * u * (1 - w) + p11 * u * w

    def _derivatives(self, u, w):
        p00, p01, p10, p11 = self.p
        u, w = u[..., None], w[..., None]
        qu = (p10 - p00) * (1 - w) + (p11 - p01) * w
        qw = (p01 - p00) * (1 - u) + (p11 - p10) * u
        z = np.zeros_like(qu)
        return Derivatives(qu, qw, z, (p00 - p01 - p10 + p11) + z, z)


def _rel(a, b):
    return abs(a - b) / abs(b)


# -- area ----------------------------------------------------------------------
@pytest.mark.parametrize("r", [0.5, 1.0, 7.25])
def test_sphere_area_and_volume(r):
    s = _Sphere(r)
    assert _rel(measure.area(s), 4 * math.pi * r**2) < REL
    assert measure.is_closed(s)
    assert _rel(measure.volume(s), 4 / 3 * math.pi * r**3) < REL


@pytest.mark.parametrize("h,k,a", [(0.0, 3.0, 1.0), (2.0, 5.0, 0.5)])
def test_torus_area_and_volume(h, k, a):
    s = _Torus(h, k, a)
    assert _rel(measure.area(s), 4 * math.pi**2 * k * a) < REL
    assert measure.is_closed(s)
    assert _rel(measure.volume(s), 2 * math.pi**2 * k * a**2) < REL


@pytest.mark.parametrize("a,b", [(5.0, 2.0), (2.0, 5.0), (3.0, 2.999)])
def test_ellipsoid_of_revolution(a, b):
    # Surface of revolution of x = a cos t, y = b sin t about x.
    if a > b:   # prolate: A = 2 pi b^2 + 2 pi a b asin(e) / e, e^2 = 1 - b^2/a^2
        e = math.sqrt(1 - b * b / (a * a))
        expected = 2 * math.pi * b * b + 2 * math.pi * a * b * math.asin(e) / e
    else:       # oblate: A = 2 pi b^2 + pi a^2 ln((1 + e)/(1 - e)) / e, e^2 = 1 - a^2/b^2
        e = math.sqrt(1 - a * a / (b * b))
        expected = 2 * math.pi * b * b + math.pi * a * a * math.log((1 + e) / (1 - e)) / e
    s = _Spheroid(a, b)
    assert _rel(measure.area(s), expected) < REL
    assert _rel(measure.volume(s), 4 / 3 * math.pi * a * b * b) < REL


def test_triaxial_ellipsoid_volume():
    s = _Spheroid(3.0, 2.0, 1.5)
    assert measure.is_closed(s)
    assert _rel(measure.volume(s), 4 / 3 * math.pi * 3.0 * 2.0 * 1.5) < REL


@pytest.mark.parametrize("r1,r2,L", [(2.0, 2.0, 7.0), (3.0, 1.0, 4.0), (0.0, 2.5, 3.0)])
def test_cylinder_and_frustum_lateral_area(r1, r2, L):
    s = _Frustum(r1, r2, L)
    expected = math.pi * (r1 + r2) * math.hypot(r1 - r2, L)
    assert _rel(measure.area(s), expected) < REL
    assert not measure.is_closed(s)
    assert measure.volume(s) is None


def _bilinear_reference(p00, p01, p10, p11, order=240):
    """Independent reference: one high-order Gauss panel per direction, derivatives by hand."""
    x, w = np.polynomial.legendre.leggauss(order)
    u = 0.5 * (x + 1)
    wt = 0.5 * w
    p00, p01, p10, p11 = map(np.asarray, (p00, p01, p10, p11))
    U, W = np.meshgrid(u, u, indexing="ij")
    qu = (p10 - p00)[None, None] * (1 - W[..., None]) + (p11 - p01)[None, None] * W[..., None]
    qw = (p01 - p00)[None, None] * (1 - U[..., None]) + (p11 - p10)[None, None] * U[..., None]
    return float(wt @ np.linalg.norm(np.cross(qu, qw), axis=-1) @ wt)


def test_bilinear_area_against_independent_quadrature():
    pts = ([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1])   # the hyperbolic paraboloid z = u w
    s = _Bilinear(*pts)
    assert _rel(measure.area(s), _bilinear_reference(*pts)) < REL
    # a strongly twisted one
    pts = ([0, 0, 0], [0, 2, 3], [4, 0, 2], [1, 1, -3])
    assert _rel(measure.area(_Bilinear(*pts)), _bilinear_reference(*pts)) < REL


def test_bilinear_area_scipy_cross_check():
    from scipy.integrate import dblquad

    def f(w, u):
        return math.sqrt(1 + u * u + w * w)   # |Q_u x Q_w| for z = u w

    ref, _ = dblquad(f, 0, 1, 0, 1, epsabs=1e-14, epsrel=1e-13)
    assert _rel(measure.area(_Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 1])), ref) < 1e-11


def test_planar_square_is_open():
    s = _Bilinear([0, 0, 0], [0, 2, 0], [3, 0, 0], [3, 2, 0])
    assert _rel(measure.area(s), 6.0) < 1e-14
    assert not measure.is_closed(s)
    assert measure.volume(s) is None


def test_fixed_panels_and_a_too_coarse_rule_is_visible():
    s = _Spheroid(10.0, 0.5)
    auto = measure.area(s)
    assert _rel(measure.area(s, n=(8, 2)), auto) < REL
    # one 16-node panel per direction is not enough for this elongated spheroid: the result must differ
    assert _rel(measure.area(s, n=1), auto) > 1e-12


def test_transformed_surface_volume_scales_with_determinant():
    s = _Sphere(1.5).transform(T.scale(2.0, 1.0, 0.5) @ T.translate(3, -1, 2))
    assert measure.is_closed(s)
    assert _rel(measure.volume(s), 4 / 3 * math.pi * 1.5**3 * 1.0) < REL
    r = _Sphere(1.5).transform(T.rotate_z(0.3) @ T.translate(1, 2, 3))
    assert _rel(measure.area(r), 4 * math.pi * 1.5**2) < REL


def test_half_sphere_is_open():
    class Half(_Sphere):
        @property
        def domain(self):
            return (0.0, math.pi), (0.0, math.pi)
    assert not measure.is_closed(Half(1.0))
    assert measure.volume(Half(1.0)) is None
    assert _rel(measure.area(Half(1.0)), 2 * math.pi) < REL


@pytest.mark.parametrize("bad", [None, 3.0, "sphere", np.zeros(3)])
def test_bad_surface_is_value_error(bad):
    with pytest.raises(ValueError, match="surface"):
        measure.area(bad)
    with pytest.raises(ValueError, match="surface"):
        measure.volume(bad)


@pytest.mark.parametrize("n", [0, -1, (1, 2, 3), 1.5, (2, 0)])
def test_bad_n_is_value_error(n):
    with pytest.raises(ValueError, match="n"):
        measure.area(_Sphere(1.0), n=n)


# -- with the real analytic classes, once they exist --------------------------------
def _real(name):
    import parasurf.analytic as an
    obj = getattr(an, name, None)
    if obj is None:
        pytest.skip(f"parasurf.analytic.{name} not written yet")
    return obj


def test_real_sphere_torus_ellipsoid():
    Sphere, Torus, Ellipsoid = _real("Sphere"), _real("Torus"), _real("Ellipsoid")
    s = Sphere(1.75, center=(1.0, -2.0, 0.5))
    assert _rel(measure.area(s), 4 * math.pi * 1.75**2) < REL
    assert _rel(measure.volume(s), 4 / 3 * math.pi * 1.75**3) < REL
    t = Torus(0.5, 4.0, 1.25, 1.25)
    assert _rel(measure.area(t), 4 * math.pi**2 * 4.0 * 1.25) < REL
    assert _rel(measure.volume(t), 2 * math.pi**2 * 4.0 * 1.25**2) < REL
    # elliptic section: Pappus, V = 2 pi k (pi a b)
    te = Torus(0.0, 4.0, 1.5, 0.5)
    assert _rel(measure.volume(te), 2 * math.pi * 4.0 * math.pi * 1.5 * 0.5) < REL
    e = Ellipsoid(5.0, 2.0)
    ecc = math.sqrt(1 - 4 / 25)
    assert _rel(measure.area(e), 2 * math.pi * 4 + 2 * math.pi * 10 * math.asin(ecc) / ecc) < REL
    assert _rel(measure.volume(e), 4 / 3 * math.pi * 5 * 4) < REL


def test_revolved_closed_polygon_uses_vertex_breaks():
    Polyline, Revolution = _real("Polyline"), _real("Revolution")
    # unit square centred 3 from the x axis: Pappus V = 2 pi 3 * 1, A = 2 pi sum(len_i * rbar_i)
    sq = Polyline([[-0.5, 2.5, 0], [0.5, 2.5, 0], [0.5, 3.5, 0], [-0.5, 3.5, 0]], closed=True)
    s = Revolution(sq)
    assert measure.is_closed(s)
    assert _rel(measure.volume(s), 6 * math.pi) < REL
    assert _rel(measure.area(s), 2 * math.pi * (2.5 + 3.0 + 3.5 + 3.0)) < REL
    half = Revolution(sq, angle=math.pi)
    assert not measure.is_closed(half) and measure.volume(half) is None
    assert _rel(measure.area(half), math.pi * 12.0) < REL


@pytest.mark.parametrize("far", [0.0, 1e4])
def test_revolution_far_along_its_axis_keeps_its_figures(far):
    # the square of side 1 at 2.5..3.5 from the axis, placed `far` along it: V = 6 pi and
    # A = 24 pi wherever it sits (the radius taken as |w|^2 - z^2 lost 1e-8 of V at far = 1e4)
    from parasurf.analytic import solids

    Polyline, Revolution = _real("Polyline"), _real("Revolution")
    d = np.array([2.0, -1.0, 2.0]) / 3.0
    e1 = np.array([1.0, 2.0, 0.0]) / math.sqrt(5.0)          # perpendicular to d
    a = np.array([1.0, 2.0, -3.0])
    corners = [(-0.5, 2.5), (0.5, 2.5), (0.5, 3.5), (-0.5, 3.5)]
    sq = Polyline([a + (far + z) * d + r * e1 for z, r in corners], closed=True)
    s = Revolution(sq, axis_point=a, axis_direction=d)
    assert _rel(measure.volume(s), 6 * math.pi) < REL
    assert _rel(measure.area(s), 24 * math.pi) < REL
    assert _rel(solids.solid_measures(s).volume, 6 * math.pi) < REL


def test_ex63_area_with_axis_crossings_against_scipy():
    # Ex. 6-3: ellipse a = 5, b = 1 inclined pi/4 to the axis through its centre. The radius
    # rho(t) = |y(t)| has kinks where the ellipse crosses the axis; reference A = 2 pi ∫ |y| |P'| dt
    # by scipy.quad split at the crossings (found by brentq), independent of measure's breaks.
    from scipy.integrate import quad
    from scipy.optimize import brentq
    Ellipse, Revolution = _real("Ellipse"), _real("Revolution")
    i = math.pi / 4
    s = Revolution(Ellipse(5.0, 1.0).transform(T.rotate_z(i)))

    def y(t):
        return 5 * math.cos(t) * math.sin(i) + math.sin(t) * math.cos(i)

    def speed(t):
        return math.hypot(-5 * math.sin(t) * math.cos(i) - math.cos(t) * math.sin(i),
                          -5 * math.sin(t) * math.sin(i) + math.cos(t) * math.cos(i))

    roots = [brentq(y, 1.0, 2.5), brentq(y, 4.0, 5.5)]
    edges = [0.0, *roots, 2 * math.pi]
    ref = sum(quad(lambda t: 2 * math.pi * abs(y(t)) * speed(t), a, b, epsabs=0, epsrel=1e-13, limit=200)[0]
              for a, b in zip(edges[:-1], edges[1:]))
    assert _rel(measure.area(s), ref) < 1e-12
    assert measure.is_closed(s)
    # its two halves enclose equal and opposite signed volumes: the algebraic volume is ~0
    assert measure.volume(s) <= 1e-12 * 4 / 3 * math.pi * 125



@settings(max_examples=25, deadline=None)
@given(k=st.floats(1.0, 10.0), frac=st.floats(0.05, 0.95), h=st.floats(-5.0, 5.0),
       angle=st.floats(0.0, 6.28), shift=st.tuples(*[st.floats(-10.0, 10.0)] * 3))
def test_torus_measures_are_invariant_under_rigid_motion(k, frac, h, angle, shift):
    a = frac * k
    s = _Torus(h, k, a).transform(T.rotate_x(angle) @ T.rotate_z(0.5 * angle) @ T.translate(*shift))
    assert _rel(measure.area(s), 4 * math.pi**2 * k * a) < REL
    assert _rel(measure.volume(s), 2 * math.pi**2 * k * a * a) < REL


@settings(max_examples=25, deadline=None)
@given(r1=st.floats(0.0, 5.0), r2=st.floats(0.0, 5.0), L=st.floats(0.1, 10.0))
def test_frustum_area_property(r1, r2, L):
    if r1 + r2 < 1e-3:
        return
    s = _Frustum(r1, r2, L)
    assert _rel(measure.area(s), math.pi * (r1 + r2) * math.hypot(r1 - r2, L)) < REL


def test_cusped_ruled_surface_area_converges():
    # Sec. 6-8's ruled surface: |Q_u x Q_w| has a conical zero at (u, w) = (0, 1/2), a cusp of
    # P(0, w). The automatic rule must agree with a 4x finer graded rule to 1e-13, and with an
    # independent plain (ungraded) 512 x 512 Gauss rule to that rule's algebraic accuracy.
    BezierCurve, Ruled = _real("BezierCurve"), _real("Ruled")
    c0 = BezierCurve([[0, 0, 0], [2.5, 2, 0], [-0.5, 0, 0], [3, 2, 0]])
    c1 = BezierCurve([[0, 0, 6], [1, 2, 6], [2, 0, 6], [3, 2, 6]])
    s = Ruled(c0, c1)
    auto = measure.area(s)
    assert _rel(measure.area(s, n=(4, 4)), auto) < 1e-13
    # plain tensor Gauss-Legendre, 512 x 512 nodes on uniform panels split at w = 1/2
    x, w = np.polynomial.legendre.leggauss(16)
    cu = np.linspace(0, 1, 33)
    nodes = (0.5 * (cu[:-1, None] + cu[1:, None]) + 0.5 * (cu[1:, None] - cu[:-1, None]) * x).ravel()
    wts = np.repeat(0.5 * np.diff(cu), 16) * np.tile(w, 32)
    q = s.grid_derivatives(nodes, nodes)
    plain = float(wts @ np.linalg.norm(np.cross(q.Qu, q.Qv), axis=-1) @ wts)
    assert _rel(plain, auto) < 1e-8
