"""Quadrics (Eq. 6-2 to 6-6, Eq. 6-32): implicit equations, normals against gradients, areas by
Gauss-Legendre quadrature, exact derivatives, grids, class structure and bad input."""
from __future__ import annotations

import numpy as np
import pytest

from parasurf.analytic.base import Surface
from parasurf.analytic.surfaces.quadrics import (
    Cone,
    Cylinder,
    Ellipsoid,
    EllipticCone,
    Hyperboloid,
    HyperboloidOneSheet,
    Paraboloid,
    Sphere,
    Torus,
    TriaxialEllipsoid,
)
from parasurf.analytic.surfaces.revolution import Revolution

_FD1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])


def fd(f, x, h=1e-3):
    return np.tensordot(_FD1, np.stack([f(x + k * h) for k in range(-4, 5)]), axes=(0, 0)) / h


SURFACES = {
    "sphere": Sphere(2.5, center=(1, -2, 3)),
    "ellipsoid": Ellipsoid(3.0, 1.5),
    "triaxial": Ellipsoid(3.0, 2.0, 1.0),
    "torus": Torus(1.0, 3.0, 1.0, 1.0),
    "torus_elliptic": Torus(-0.5, 4.0, 2.0, 0.75),
    "paraboloid": Paraboloid(0.5, 2.0),
    "hyperboloid": Hyperboloid(1.0, 2.0, 1.2),
    "one_sheet": HyperboloidOneSheet([-2, 1, -1], [2, 1, 1]),
    "cylinder": Cylinder(1.5, 4.0),
    "cone": Cone(2.0, 0.5, 3.0),
    "elliptic_cone": EllipticCone(2.0, 1.0, 3.0, u_range=(0.2, 1.5)),
}


def interior(s, n_u=6, n_v=7, margin=0.03):
    (u0, u1), (v0, v1) = s.domain
    return np.meshgrid(np.linspace(u0 + margin, u1 - margin, n_u), np.linspace(v0 + margin, v1 - margin, n_v),
                       indexing="ij")


def implicit(name, s, q):
    """F(q) = 0 on the surface, each written from the quadric's own equation; returns (F, grad F)."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    if name == "sphere":
        d = q - s.center
        return (d ** 2).sum(-1) / s.r ** 2 - 1, 2 * d / s.r ** 2
    if name == "ellipsoid":
        a, b = s.a, s.b
        return (x / a) ** 2 + (y ** 2 + z ** 2) / b ** 2 - 1, np.stack([2 * x / a ** 2, 2 * y / b ** 2,
                                                                       2 * z / b ** 2], -1)
    if name == "triaxial":
        a, b, c = s.a, s.b, s.c
        return (x / a) ** 2 + (y / b) ** 2 + (z / c) ** 2 - 1, np.stack([2 * x / a ** 2, 2 * y / b ** 2,
                                                                        2 * z / c ** 2], -1)
    if name.startswith("torus"):
        rho = np.hypot(y, z)
        g = 2 * (rho - s.k) / s.b ** 2 / rho
        return (((x - s.h) / s.a) ** 2 + ((rho - s.k) / s.b) ** 2 - 1,
                np.stack([2 * (x - s.h) / s.a ** 2, g * y, g * z], -1))
    if name == "paraboloid":  # y^2 + z^2 = 4 a x
        return (y ** 2 + z ** 2 - 4 * s.a * x) / (4 * s.a), np.stack([-4 * s.a * np.ones_like(x), 2 * y, 2 * z], -1)
    if name == "hyperboloid":
        return (x / s.a) ** 2 - (y ** 2 + z ** 2) / s.b ** 2 - 1, np.stack([2 * x / s.a ** 2, -2 * y / s.b ** 2,
                                                                           -2 * z / s.b ** 2], -1)
    if name == "one_sheet":  # rho^2 along the line, x linear in t: rho^2 = |(p1 + d tau)_yz|^2, tau = (x - x1)/dx
        p1, d = s.p1, s.p2 - s.p1
        tau = (x - p1[0]) / d[0]
        ry, rz = p1[1] + d[1] * tau, p1[2] + d[2] * tau
        f = y ** 2 + z ** 2 - ry ** 2 - rz ** 2
        gx = -(2 * ry * d[1] + 2 * rz * d[2]) / d[0]
        return f, np.stack([gx, 2 * y, 2 * z], -1)
    if name == "cylinder":
        return (y ** 2 + z ** 2) / s.r ** 2 - 1, np.stack([np.zeros_like(x), 2 * y, 2 * z], -1)
    if name == "cone":
        rho_x = s.r1 + (s.r2 - s.r1) * x / s.length
        return y ** 2 + z ** 2 - rho_x ** 2, np.stack([-2 * rho_x * (s.r2 - s.r1) / s.length, 2 * y, 2 * z], -1)
    if name == "elliptic_cone":
        return ((x / s.a) ** 2 + (y / s.b) ** 2 - (z / s.c) ** 2,
                np.stack([2 * x / s.a ** 2, 2 * y / s.b ** 2, -2 * z / s.c ** 2], -1))
    raise KeyError(name)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_points_satisfy_implicit_equation(name):
    s = SURFACES[name]
    (u0, u1), (v0, v1) = s.domain
    q = s.grid(np.linspace(u0, u1, 9), np.linspace(v0, v1, 11))
    f, _ = implicit(name, s, q)
    np.testing.assert_allclose(f, 0.0, rtol=0, atol=1e-14 if name in ("sphere", "ellipsoid", "triaxial",
                                                                         "torus", "torus_elliptic", "cylinder",
                                                                         "hyperboloid", "paraboloid")
                               else 1e-13)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_normal_parallel_to_gradient(name):
    s = SURFACES[name]
    u, v = interior(s)
    n = s.normal(u, v)
    _, g = implicit(name, s, s.evaluate(u, v))
    g = g / np.linalg.norm(g, axis=-1, keepdims=True)
    cos = (n * g).sum(-1)
    np.testing.assert_allclose(np.abs(cos), 1.0, rtol=0, atol=1e-12)
    assert np.all(np.sign(cos) == np.sign(cos.flat[0]))  # one consistent orientation


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_derivatives_match_finite_differences(name):
    s = SURFACES[name]
    u, v = interior(s)
    d = s.derivatives(u, v)
    tol = 1e-8 * max(1.0, float(np.abs(s.evaluate(u, v)).max()))
    np.testing.assert_allclose(d.Qu, fd(lambda x: s.evaluate(x, v), u), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Qv, fd(lambda x: s.evaluate(u, x), v), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Quu, fd(lambda x: s.derivatives(x, v).Qu, u), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Quv, fd(lambda x: s.derivatives(u, x).Qu, v), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Qvv, fd(lambda x: s.derivatives(u, x).Qv, v), rtol=0, atol=tol)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_grid_equals_evaluate(name):
    s = SURFACES[name]
    (u0, u1), (v0, v1) = s.domain
    us, vs = np.linspace(u0, u1, 5), np.linspace(v0, v1, 6)
    u, v = np.meshgrid(us, vs, indexing="ij")
    np.testing.assert_allclose(s.grid(us, vs), s.evaluate(u, v), rtol=0, atol=1e-14)
    for a, b in zip(s.grid_derivatives(us, vs), s.derivatives(u, v)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-14)


def gauss_area(s, n=48):
    """Area by a tensor Gauss-Legendre rule of |Q_u x Q_v| over the whole domain (written here, not parasurf's)."""
    x, w = np.polynomial.legendre.leggauss(n)
    (u0, u1), (v0, v1) = s.domain
    u = 0.5 * (u1 - u0) * (x + 1) + u0
    v = 0.5 * (v1 - v0) * (x + 1) + v0
    d = s.grid_derivatives(u, v)
    j = np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1)
    return 0.25 * (u1 - u0) * (v1 - v0) * float(w @ j @ w)


def test_sphere_area():
    r = 2.5
    assert gauss_area(Sphere(r, center=(1, -2, 3))) == pytest.approx(4 * np.pi * r ** 2, rel=1e-13)


def test_torus_area():
    h, k, a = 1.0, 3.0, 1.0
    assert gauss_area(Torus(h, k, a, a)) == pytest.approx(4 * np.pi ** 2 * k * a, rel=1e-13)


def test_cylinder_cone_areas():
    assert gauss_area(Cylinder(1.5, 4.0), 8) == pytest.approx(2 * np.pi * 1.5 * 4.0, rel=1e-13)
    r1, r2, L = 2.0, 0.5, 3.0
    slant = np.hypot(L, r1 - r2)
    assert gauss_area(Cone(r1, r2, L), 16) == pytest.approx(np.pi * (r1 + r2) * slant, rel=1e-13)


def test_ellipsoid_of_revolution_area():
    # prolate spheroid (a > b along the axis): 2 pi b^2 (1 + a/(b e) asin e), e = sqrt(1 - b^2/a^2)
    a, b = 3.0, 1.5
    e = np.sqrt(1 - b ** 2 / a ** 2)
    assert gauss_area(Ellipsoid(a, b), 64) == pytest.approx(2 * np.pi * b ** 2 * (1 + a / (b * e) * np.arcsin(e)),
                                                           rel=1e-12)


def test_closed_form_points():
    s = Sphere(2.0)
    np.testing.assert_allclose(s.evaluate(np.pi / 3, np.pi / 4),
                               [1.0, np.sqrt(3) * np.cos(np.pi / 4), np.sqrt(3) * np.sin(np.pi / 4)], atol=1e-15)
    t = Torus(1.0, 3.0, 0.5, 0.25)
    np.testing.assert_allclose(t.evaluate(np.pi / 2, np.pi / 2), [1.0, 0.0, 3.25], atol=1e-15)
    p = Paraboloid(0.5, 2.0)
    np.testing.assert_allclose(p.evaluate(2.0, np.pi), [2.0, -2.0, 0.0], atol=1e-15)
    h = Hyperboloid(1.0, 2.0, 1.2)
    np.testing.assert_allclose(h.evaluate(np.pi / 4, 0.0), [np.sqrt(2), 2.0, 0.0], atol=1e-15)
    c = Cone(2.0, 0.5, 3.0)
    np.testing.assert_allclose(c.evaluate(0.5, np.pi / 2), [1.5, 0.0, 1.25], atol=1e-15)
    assert c.semi_angle == pytest.approx(np.arctan2(-1.5, 3.0))
    e = EllipticCone(2.0, 1.0, 3.0)
    np.testing.assert_allclose(e.evaluate(0.5, np.pi / 2), [0.0, 0.5, 1.5], atol=1e-15)


def test_one_sheet_waist():
    s = SURFACES["one_sheet"]  # line (-2,1,-1) -> (2,1,1): closest to x at t = 1/2, point (0,1,0)
    assert s.waist_radius == pytest.approx(1.0, rel=1e-15)
    q = s.grid(np.linspace(0, 1, 201), [0.0, 1.0])
    rho = np.hypot(q[..., 1], q[..., 2])
    assert rho.min() == pytest.approx(1.0, abs=1e-15)


def test_elliptic_cone_is_developable_ex_6_11():
    # Ex. 6-11: Q_uu = 0 and the normal is constant along a ruling, so K = 0
    s = EllipticCone(2.0, 1.0, 3.0)
    u = np.linspace(0.1, 1.0, 5)
    n = s.normal(u, np.full_like(u, 0.7))
    np.testing.assert_allclose(n, np.broadcast_to(n[0], n.shape), atol=1e-15)
    np.testing.assert_allclose(s.normal(0.5, 0.7, unit=False),
                               [-1 * 3 * 0.5 * np.cos(0.7), -2 * 3 * 0.5 * np.sin(0.7), 2 * 1 * 0.5], atol=1e-15)


def test_class_structure_and_attributes():
    for name in ("sphere", "ellipsoid", "torus", "paraboloid", "hyperboloid", "one_sheet", "cylinder", "cone"):
        assert isinstance(SURFACES[name], Revolution)
    for name in ("triaxial", "elliptic_cone"):
        assert isinstance(SURFACES[name], Surface) and not isinstance(SURFACES[name], Revolution)
    assert isinstance(Ellipsoid(1, 2, 3), TriaxialEllipsoid) and isinstance(Ellipsoid(1, 2), Ellipsoid)
    assert SURFACES["sphere"].param_names == ("theta", "phi")
    assert SURFACES["cone"].param_names == ("t", "phi")
    assert SURFACES["elliptic_cone"].param_names == ("u", "w")
    t = Torus(1, 3, 0.5, 0.25)
    assert (t.h, t.k, t.a, t.b) == (1.0, 3.0, 0.5, 0.25) and t.domain == ((0.0, 2 * np.pi), (0.0, 2 * np.pi))
    assert Sphere(2.0).domain == ((0.0, np.pi), (0.0, 2 * np.pi))
    assert Paraboloid(0.5, 2.0).domain[0] == (0.0, 2.0)
    e3 = Ellipsoid(1, 2, 3)
    assert (e3.a, e3.b, e3.c) == (1.0, 2.0, 3.0)
    ec = EllipticCone(1, 2, 3, u_range=(0.5, 2))
    assert (ec.a, ec.b, ec.c, ec.u_range) == (1.0, 2.0, 3.0, (0.5, 2.0))
    assert Cylinder(1.5, 4.0).length == 4.0 and Cone(1, 0, 2).r2 == 0.0


@pytest.mark.parametrize("make, name", [
    (lambda: Sphere(0), "r"),
    (lambda: Sphere(-1), "r"),
    (lambda: Sphere(1, center=(0, np.nan, 0)), "center"),
    (lambda: Ellipsoid(0, 1), "a"),
    (lambda: Ellipsoid(1, -1), "b"),
    (lambda: Ellipsoid(1, 1, 0), "c"),
    (lambda: Ellipsoid(1, 1, np.inf), "c"),
    (lambda: Torus(0, 1, 1, 1), "k"),
    (lambda: Torus(0, 3, 0, 1), "a"),
    (lambda: Torus(0, 3, 1, -1), "b"),
    (lambda: Torus(np.nan, 3, 1, 1), "h"),
    (lambda: Paraboloid(0, 1), "a"),
    (lambda: Paraboloid(1, 0), "theta_max"),
    (lambda: Hyperboloid(1, 1, np.pi / 2), "theta_max"),
    (lambda: Hyperboloid(1, 1, -0.1), "theta_max"),
    (lambda: Hyperboloid(1, 0, 1.0), "b"),
    (lambda: HyperboloidOneSheet([0, 1, 0], [2, 2, 0]), "p2"),  # coplanar with x (cone)
    (lambda: HyperboloidOneSheet([0, 1, 1], [2, 2, 2]), "p2"),  # coplanar with x, off the xy plane
    (lambda: HyperboloidOneSheet([0, 0, 0], [2, 1, 1]), "p2"),  # through the axis
    (lambda: HyperboloidOneSheet([0, 1, 0], [0, 1, 0]), "p2"),  # zero length
    (lambda: Cylinder(0, 1), "r"),
    (lambda: Cylinder(1, 0), "length"),
    (lambda: Cone(1, 1, 2), "r2"),
    (lambda: Cone(-1, 1, 2), "r1"),
    (lambda: Cone(1, 2, -2), "length"),
    (lambda: EllipticCone(0, 1, 1), "a"),
    (lambda: EllipticCone(1, 1, 1, u_range=(-1, 1)), "u_range"),
    (lambda: EllipticCone(1, 1, 1, u_range=(1, 1)), "u_range"),
])
def test_bad_input_names_parameter(make, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        make()


def test_parameter_out_of_domain():
    with pytest.raises(ValueError, match="^theta:"):
        Sphere(1).evaluate(3.5, 0.0)
    with pytest.raises(ValueError, match="^w:"):
        EllipticCone(1, 1, 1).evaluate(0.5, 7.0)
