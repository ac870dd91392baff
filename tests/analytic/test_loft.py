"""Loft through N >= 2 sections (analytic/surfaces/loft.py): interpolation, Eq. 6-43 when ruled, exact
derivatives, breakpoints, the correspondence rule and its refusals; closed forms derived by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

import parasurf as ps
from parasurf.analytic.solids import solid_measures

PI = math.pi


def _circles(radii, step=1.0):
    return [ps.Ellipse(r, r, center=(0.0, 0.0, step * i)) for i, r in enumerate(radii)]


@pytest.mark.parametrize("n", [2, 3, 4, 5])
@pytest.mark.parametrize("ruled", [True, False])
def test_the_loft_passes_through_every_section_at_its_index(n, ruled):
    sections = [ps.Ellipse(1.0 + 0.3 * i, 0.5 + 0.1 * i * i, center=(0.1 * i, 0.0, float(i))) for i in range(n)]
    loft = ps.Loft(sections, ruled=ruled)
    assert loft.domain == ((0.0, n - 1.0), (0.0, 1.0))
    assert loft.degree == (1 if ruled else min(3, n - 1))
    w = np.linspace(0.0, 1.0, 13)
    for i, c in enumerate(sections):
        np.testing.assert_allclose(loft.evaluate(float(i), w), c.evaluate(2 * PI * w), rtol=0, atol=1e-13)


def test_two_ruled_sections_are_eq_6_43():
    c0 = ps.BezierCurve([[0, 0, 0], [1, 2, 0], [3, 1, 0]])
    c1 = ps.Line([0, 0, 2], [3, 0, 3])
    loft, ruled = ps.Loft([c0, c1]), ps.Ruled(c0, c1)
    u, w = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 9), indexing="ij")
    np.testing.assert_allclose(loft.evaluate(u, w), ruled.evaluate(u, w), rtol=0, atol=1e-14)
    # by hand at (0.5, 0.5): c0(0.5) = (P0 + 2 P1 + P2) / 4 = [1.25, 1.25, 0], c1(0.5) = [1.5, 0, 2.5]
    np.testing.assert_allclose(loft.evaluate(0.5, 0.5), [1.375, 0.625, 1.25], rtol=0, atol=1e-15)


def test_ruled_spans_are_ruled_between_neighbours():
    secs = _circles([2.0, 1.0, 3.0])
    loft = ps.Loft(secs, ruled=True)
    for u in (0.25, 0.5, 1.5, 1.75):
        i = int(u)
        f = u - i
        w = np.linspace(0, 1, 5)
        expected = (1 - f) * secs[i].evaluate(2 * PI * w) + f * secs[i + 1].evaluate(2 * PI * w)
        np.testing.assert_allclose(loft.evaluate(u, w), expected, rtol=0, atol=1e-14)


def test_three_circles_smooth_is_the_lagrange_quadratic():
    # radii 2, 1, 2 at z = 0, 1, 2: r(u) = 2 - 2u + u^2 (the quadratic through them), z(u) = u
    loft = ps.Loft(_circles([2.0, 1.0, 2.0]), ruled=False)
    u = np.linspace(0, 2, 11)
    p = loft.evaluate(u, 0.0)
    np.testing.assert_allclose(p[:, 0], 2 - 2 * u + u * u, rtol=0, atol=1e-14)
    np.testing.assert_allclose(p[:, 2], u, rtol=0, atol=1e-14)
    # V = pi int_0^2 (u^2 - 2u + 2)^2 du = pi (32/5 - 16 + 64/3 - 16 + 8) = 56 pi / 15
    m = solid_measures(loft, solid=True)
    assert m.volume == pytest.approx(56 * PI / 15, rel=1e-12)


def test_ruled_loft_volume_two_frusta():
    loft = ps.Loft(_circles([2.0, 1.0, 3.0]), ruled=True)
    frusta = PI / 3 * (4 + 2 + 1) + PI / 3 * (1 + 3 + 9)
    assert solid_measures(loft, solid=True).volume == pytest.approx(frusta, rel=1e-12)


def test_cubic_loft_through_five_sections_reproduces_a_cubic():
    # sections at heights z = i^3 / 8 with equal circles: the cubic interpolant reproduces z(u) = u^3 / 8
    # exactly only if z is in the spline space; with averaged knots the space holds all cubics
    secs = [ps.Ellipse(1.0, 1.0, center=(0.0, 0.0, i ** 3 / 8.0)) for i in range(5)]
    loft = ps.Loft(secs, ruled=False)
    assert loft.degree == 3 and loft.knots.tolist() == [0, 0, 0, 0, 2, 4, 4, 4, 4]
    u = np.linspace(0, 4, 17)
    np.testing.assert_allclose(loft.evaluate(u, 0.25)[:, 2], u ** 3 / 8, rtol=0, atol=1e-13)


@pytest.mark.parametrize("ruled", [True, False])
def test_derivatives_match_central_differences(ruled):
    secs = [ps.Ellipse(2.0, 1.0, t_range=(0, 1.5 * PI)), ps.BezierCurve([[1, 0, 1], [0, 2, 1.5], [-1, 0, 1]]),
            ps.Line([1, 0, 3], [-1, 0, 3]), ps.Ellipse(1.0, 2.0, t_range=(0, PI), center=(0, 0, 4))]
    loft = ps.Loft(secs, ruled=ruled)
    h = 1e-6
    for u, w in ((0.3, 0.2), (1.7, 0.55), (2.4, 0.9)):
        d = loft.derivatives(u, w)
        q = loft.evaluate
        np.testing.assert_allclose(d.Qu, (q(u + h, w) - q(u - h, w)) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(d.Qv, (q(u, w + h) - q(u, w - h)) / (2 * h), atol=1e-7)
        dd = loft.derivatives
        np.testing.assert_allclose(d.Quu, (dd(u + h, w).Qu - dd(u - h, w).Qu) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(d.Quv, (dd(u, w + h).Qu - dd(u, w - h).Qu) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(d.Qvv, (dd(u, w + h).Qv - dd(u, w - h).Qv) / (2 * h), atol=1e-6)
    g = loft.grid_derivatives([0.3, 2.4], [0.2, 0.9])
    np.testing.assert_allclose(g.Quv[1, 0], loft.derivatives(2.4, 0.2).Quv, rtol=0, atol=1e-12)
    np.testing.assert_allclose(loft.grid([0.3, 2.4], [0.2, 0.9])[0, 1], loft.evaluate(0.3, 0.9), rtol=0, atol=1e-14)


def test_breakpoints():
    square = ps.Polyline([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], closed=True)
    secs = [square, ps.Ellipse(1, 1, center=(0, 0, 1)), ps.Ellipse(1, 1, center=(0, 0, 2))]
    bu, bw = ps.Loft(secs, ruled=True).breakpoints()
    assert bu.tolist() == [1.0] and bw.tolist() == [0.25, 0.5, 0.75]
    bu, _ = ps.Loft(secs, ruled=False).breakpoints()
    assert bu.size == 0                       # one quadratic span: smooth in u
    bu, _ = ps.Loft(_circles([1, 2, 1, 2, 1]), ruled=False).breakpoints()
    assert bu.tolist() == [2.0]


def test_sections_must_be_all_closed_or_all_open():
    with pytest.raises(ValueError, match=r"sections: expected all closed or all open curves .*closed sections 0"):
        ps.Loft([ps.Ellipse(1, 1), ps.Line([0, 0, 1], [1, 0, 1])])
    with pytest.raises(ValueError, match=r"sections: expected at least 2"):
        ps.Loft([ps.Ellipse(1, 1)])
    with pytest.raises(ValueError, match=r"sections: expected parasurf Curves, got str at index 1"):
        ps.Loft([ps.Ellipse(1, 1), "circle"])
    with pytest.raises(ValueError, match=r"sections: expected a sequence"):
        ps.Loft(ps.Ellipse(1, 1))
    with pytest.raises(ValueError, match=r"ruled: expected True or False"):
        ps.Loft(_circles([1, 2]), ruled="yes")


def test_closed_loft_volume_by_its_sections_areas():
    # three ellipses over the same t: the section at u is the ellipse a(u) x b(u), V = h int pi a b du
    # with a, b the quadratics through the semi-axes; by the Gram matrix of the Lagrange basis
    a, b = np.array([3.0, 2.0, 1.5]), np.array([1.0, 1.5, 1.5])
    secs = [ps.Ellipse(a[i], b[i], center=(0, 0, 2.0 * i)) for i in range(3)]
    gram = np.array([[4, 2, -1], [2, 16, 2], [-1, 2, 4]]) / 15.0
    assert solid_measures(ps.Loft(secs, ruled=False), solid=True).volume == pytest.approx(
        2.0 * PI * a @ gram @ b, rel=1e-12)
