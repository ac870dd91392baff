"""Tests of parasurf.analytic.surfaces.ruled: Bilinear (Sec. 6-7) and Ruled (Eq. 6-43)."""
import numpy as np
import pytest
from _fd import assert_derivatives_match_fd
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic.curves import Ellipse, HermiteCubic, Line, Parabola
from parasurf.analytic.splines import BezierCurve
from parasurf.analytic.surfaces.ruled import Bilinear, Ruled

coord = st.floats(-10, 10, allow_nan=False)
point = st.lists(coord, min_size=3, max_size=3).map(np.array)


# -- Bilinear --------------------------------------------------------------------
P00, P01, P10, P11 = np.array([0.0, 0, 1]), np.array([1.0, 1, 1]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])


def test_bilinear_formula_and_corners():
    b = Bilinear(P00, P01, P10, P11)
    u, w = np.array([0.0, 0.25, 0.5, 1.0]), np.array([0.0, 0.75, 0.5, 1.0])
    expect = (P00 * ((1 - u) * (1 - w))[:, None] + P01 * ((1 - u) * w)[:, None]
              + P10 * (u * (1 - w))[:, None] + P11 * (u * w)[:, None])
    assert np.allclose(b(u, w), expect, rtol=0, atol=1e-15)
    for (i, j), p in {(0, 0): P00, (0, 1): P01, (1, 0): P10, (1, 1): P11}.items():
        assert np.array_equal(b(float(i), float(j)), p)
        assert np.array_equal(b.corners[i, j], p)
    assert b.param_names == ("u", "w") and b.domain == ((0.0, 1.0), (0.0, 1.0))
    # the text's Fig. 6-26 surface: Q(0.5, 0.5) is the average of the corners
    assert np.allclose(b(0.5, 0.5), (P00 + P01 + P10 + P11) / 4)


def test_bilinear_derivatives_closed_form():
    b = Bilinear(P00, P01, P10, P11)
    u, w = 0.3, 0.8
    d = b.derivatives(u, w)
    assert np.allclose(d.Qu, (P10 - P00) * (1 - w) + (P11 - P01) * w)
    assert np.allclose(d.Qv, (P01 - P00) * (1 - u) + (P11 - P10) * u)
    assert np.array_equal(d.Quu, np.zeros(3)) and np.array_equal(d.Qvv, np.zeros(3))
    assert np.allclose(d.Quv, P11 - P10 - P01 + P00)
    assert_derivatives_match_fd(b, 0.4, 0.6)


@settings(max_examples=30, deadline=None)
@given(point, point, point, point)
def test_bilinear_grid_equals_pointwise(a, b_, c, d):
    s = Bilinear(a, b_, c, d)
    us, ws = np.linspace(0, 1, 4), np.linspace(0, 1, 3)
    uu, ww = np.meshgrid(us, ws, indexing="ij")
    assert np.allclose(s.grid(us, ws), s(uu, ww), rtol=0, atol=1e-12)
    for x, y in zip(s.grid_derivatives(us, ws), s.derivatives(uu, ww)):
        assert x.shape == (4, 3, 3)
        assert np.allclose(x, y, rtol=0, atol=1e-12)


def test_bilinear_bad_input_and_immutability():
    with pytest.raises(ValueError, match="p10"):
        Bilinear(P00, P01, [1, 2, 3, 4], P11)
    with pytest.raises(ValueError, match="p11: expected finite"):
        Bilinear(P00, P01, P10, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="p00: expected an array of numbers"):
        Bilinear("a", P01, P10, P11)
    src = [0.0, 0.0, 1.0]
    b = Bilinear(src, P01, P10, P11)
    src[0] = 99.0
    assert b.p00[0] == 0.0
    with pytest.raises(ValueError):
        b.p00[0] = 5.0
    with pytest.raises(ValueError, match="u: expected values in the domain"):
        b(1.5, 0.5)
    # 2-D corners get z = 0
    assert np.array_equal(Bilinear([0, 0], [0, 1], [1, 0], [1, 1]).p11, [1.0, 1.0, 0.0])


# -- Ruled -----------------------------------------------------------------------
ARC = Ellipse(2.0, 1.0, t_range=(0.0, np.pi))            # domain (0, pi)
PARA = Parabola(0.5, 2.0).transform(np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 3, 1]]))  # z = 3


def test_ruled_eq_6_43_with_domain_mapping():
    r = Ruled(ARC, PARA)
    u, w = np.array([0.0, 0.2, 0.7, 1.0]), np.array([0.1, 0.5, 0.9, 1.0])
    p0 = np.stack([2 * np.cos(np.pi * w), np.sin(np.pi * w), 0 * w], -1)
    tp = 2.0 * w
    p1 = np.stack([0.5 * tp ** 2, 2 * 0.5 * tp, 3 + 0 * w], -1)
    assert np.allclose(r(u, w), (1 - u)[:, None] * p0 + u[:, None] * p1, rtol=0, atol=1e-14)
    assert np.allclose(r(0.0, w), p0) and np.allclose(r(1.0, w), p1)
    assert r.c0 is ARC and r.c1 is PARA


def test_ruled_derivatives_chain_rule():
    r = Ruled(ARC, PARA)
    u, w = 0.3, 0.4
    d = r.derivatives(u, w)
    p0w = np.pi * np.array([-2 * np.sin(np.pi * w), np.cos(np.pi * w), 0])
    p1w = 2.0 * np.array([0.5 * 2 * (2 * w), 1.0, 0])
    assert np.allclose(d.Qv, (1 - u) * p0w + u * p1w)
    assert np.allclose(d.Quv, p1w - p0w)
    assert np.array_equal(d.Quu, np.zeros(3))
    assert_derivatives_match_fd(r, 0.5, 0.5)


@settings(max_examples=25, deadline=None)
@given(st.lists(point, min_size=4, max_size=4), st.lists(point, min_size=3, max_size=3))
def test_ruled_rulings_are_straight(bz0, bz1):
    r = Ruled(BezierCurve(np.array(bz0)), BezierCurve(np.array(bz1)))
    w = 0.37
    a, b = r(0.0, w), r(1.0, w)
    for u in (0.1, 0.5, 0.9):
        assert np.allclose(r(u, w), a + u * (b - a), rtol=0, atol=1e-11)
    us, ws = np.linspace(0, 1, 3), np.linspace(0, 1, 5)
    uu, ww = np.meshgrid(us, ws, indexing="ij")
    assert np.allclose(r.grid(us, ws), r(uu, ww), rtol=0, atol=1e-11)
    for x, y in zip(r.grid_derivatives(us, ws), r.derivatives(uu, ww)):
        assert np.allclose(x, y, rtol=0, atol=1e-10)


def test_bilinear_is_the_ruled_surface_of_two_lines():
    b = Bilinear(P00, P01, P10, P11)
    r = Ruled(Line(P00, P01), Line(P10, P11))
    us, ws = np.linspace(0, 1, 5), np.linspace(0, 1, 4)
    assert np.allclose(b.grid(us, ws), r.grid(us, ws), rtol=0, atol=1e-15)
    for x, y in zip(b.grid_derivatives(us, ws), r.grid_derivatives(us, ws)):
        assert np.allclose(x, y, rtol=0, atol=1e-15)


def test_ruled_bad_input():
    with pytest.raises(ValueError, match="c0: expected a parasurf Curve"):
        Ruled([[0, 0, 0], [1, 0, 0]], ARC)
    with pytest.raises(ValueError, match="c1: expected a parasurf Curve"):
        Ruled(ARC, None)
    with pytest.raises(ValueError, match="w: expected values in the domain"):
        Ruled(ARC, PARA)(0.5, np.pi)


def test_ruled_hermite_curves_grid_shapes():
    r = Ruled(HermiteCubic([0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0]),
              HermiteCubic([0, 0, 2], [1, 0, 2], [0, -1, 0], [0, -1, 0]))
    g = r.grid(np.linspace(0, 1, 7), np.linspace(0, 1, 11))
    assert g.shape == (7, 11, 3)
    assert all(x.shape == (7, 11, 3) for x in r.grid_derivatives(np.linspace(0, 1, 7), np.linspace(0, 1, 11)))
