"""Tests of parasurf.analytic.surfaces.coons: LinearCoons (Sec. 6-9) and BicubicCoons (Sec. 6-10)."""
from math import comb

import numpy as np
import pytest
from _fd import assert_derivatives_match_fd
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic.curves import Ellipse, Line
from parasurf.analytic.splines import BezierCurve
from parasurf.analytic.surfaces.coons import BicubicCoons, LinearCoons
from parasurf.analytic.surfaces.ruled import Bilinear

coord = st.floats(-5, 5, allow_nan=False)
point = st.lists(coord, min_size=3, max_size=3).map(np.array)


def boundary(a, b, inner):
    """A cubic Bezier from a to b with the two given inner control points."""
    return BezierCurve(np.array([a, inner[0], inner[1], b]))


@st.composite
def coons_boundaries(draw):
    c00, c01, c10, c11 = (draw(point) for _ in range(4))
    inner = [[draw(point), draw(point)] for _ in range(4)]
    return (boundary(c00, c10, inner[0]), boundary(c01, c11, inner[1]),
            boundary(c00, c01, inner[2]), boundary(c10, c11, inner[3]))


# -- LinearCoons ----------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(coons_boundaries())
def test_linear_coons_reproduces_its_four_boundaries(curves):
    cu0, cu1, c0w, c1w = curves
    q = LinearCoons(cu0, cu1, c0w, c1w)
    x = np.linspace(0, 1, 9)
    scale = 1e-12 * max(1.0, float(np.abs(q.grid(x, x)).max()))
    assert np.allclose(q(x, 0.0), cu0(x), rtol=0, atol=scale)
    assert np.allclose(q(x, 1.0), cu1(x), rtol=0, atol=scale)
    assert np.allclose(q(0.0, x), c0w(x), rtol=0, atol=scale)
    assert np.allclose(q(1.0, x), c1w(x), rtol=0, atol=scale)
    # boundary tangents along each boundary are the curve's
    assert np.allclose(q.derivatives(x, 0.0).Qu, cu0.derivative(x), rtol=0, atol=10 * scale)
    assert np.allclose(q.derivatives(1.0, x).Qv, c1w.derivative(x), rtol=0, atol=10 * scale)


@settings(max_examples=30, deadline=None)
@given(point, point, point, point)
def test_bilinear_equals_linear_coons_of_its_straight_edges(p00, p01, p10, p11):
    if min(np.linalg.norm(p10 - p00), np.linalg.norm(p11 - p01), np.linalg.norm(p01 - p00),
           np.linalg.norm(p11 - p10)) < 1e-3:
        return  # a Line needs distinct end points
    b = Bilinear(p00, p01, p10, p11)
    q = LinearCoons(Line(p00, p10), Line(p01, p11), Line(p00, p01), Line(p10, p11))
    us, ws = np.linspace(0, 1, 5), np.linspace(0, 1, 4)
    assert np.allclose(b.grid(us, ws), q.grid(us, ws), rtol=0, atol=1e-12)
    for x, y in zip(b.grid_derivatives(us, ws), q.grid_derivatives(us, ws)):
        assert np.allclose(x, y, rtol=0, atol=1e-12)


def test_linear_coons_by_hand_and_domain_mapping():
    # quarter-circle boundaries with domain (0, pi/2) mapped onto [0, 1]
    arc_u0 = Ellipse(1.0, 1.0, t_range=(0.0, np.pi / 2))       # (1,0,0) -> (0,1,0)
    arc_u1 = arc_u0.transform(np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 2, 1]]))
    c0w = Line([1, 0, 0], [1, 0, 2])
    c1w = Line([0, 1, 0], [0, 1, 2])
    q = LinearCoons(arc_u0, arc_u1, c0w, c1w)
    # this patch is the quarter cylinder Q = [cos(pi u/2), sin(pi u/2), 2 w]
    u, w = np.array([0.1, 0.5, 0.9]), np.array([0.3, 0.5, 0.8])
    th = np.pi * u / 2
    assert np.allclose(q(u, w), np.stack([np.cos(th), np.sin(th), 2 * w], -1), rtol=0, atol=1e-14)
    d = q.derivatives(u, w)
    assert np.allclose(d.Qu, np.stack([-np.sin(th), np.cos(th), 0 * u], -1) * np.pi / 2, atol=1e-14)
    assert np.allclose(d.Quu, -np.stack([np.cos(th), np.sin(th), 0 * u], -1) * (np.pi / 2) ** 2, atol=1e-13)
    assert np.allclose(d.Qv, [0, 0, 2]) and np.allclose(d.Qvv, 0) and np.allclose(d.Quv, 0)
    assert q.param_names == ("u", "w") and q.domain == ((0.0, 1.0), (0.0, 1.0))
    assert np.allclose(q.corners[1, 1], [0, 1, 2])


@settings(max_examples=15, deadline=None)
@given(coons_boundaries())
def test_linear_coons_derivatives_match_fd_and_grid(curves):
    q = LinearCoons(*curves)
    assert_derivatives_match_fd(q, 0.45, 0.55, rtol=1e-6)
    us, ws = np.linspace(0, 1, 4), np.linspace(0, 1, 6)
    uu, ww = np.meshgrid(us, ws, indexing="ij")
    assert np.allclose(q.grid(us, ws), q(uu, ww), rtol=0, atol=1e-11)
    for x, y in zip(q.grid_derivatives(us, ws), q.derivatives(uu, ww)):
        assert np.allclose(x, y, rtol=0, atol=1e-10)


def test_linear_coons_corner_mismatch_names_the_corner_and_distance():
    a, b, c, d = [0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]
    good = dict(c_u0=Line(a, b), c_u1=Line(c, d), c_0w=Line(a, c), c_1w=Line(b, d))
    LinearCoons(**good)
    with pytest.raises(ValueError, match=r"corner P\(1, 1\).*0\.5 apart"):
        LinearCoons(good["c_u0"], good["c_u1"], good["c_0w"], Line(b, [1, 1, 0.5]))
    with pytest.raises(ValueError, match=r"corner P\(0, 0\).*0\.25 apart"):
        LinearCoons(Line([0, 0, 0.25], b), good["c_u1"], good["c_0w"], good["c_1w"])
    with pytest.raises(ValueError, match=r"corner P\(0, 1\)"):
        LinearCoons(good["c_u0"], Line([0, 1.1, 0], d), good["c_0w"], good["c_1w"])
    with pytest.raises(ValueError, match=r"corner P\(1, 0\)"):
        LinearCoons(good["c_u0"], good["c_u1"], good["c_0w"], Line([1, 0.01, 0], d))
    # a loose tolerance admits a small mismatch
    LinearCoons(good["c_u0"], good["c_u1"], good["c_0w"], Line([1, 1e-6, 0], d), tol=1e-5)
    with pytest.raises(ValueError, match="c_1w: expected a parasurf Curve"):
        LinearCoons(good["c_u0"], good["c_u1"], good["c_0w"], "edge")
    with pytest.raises(ValueError, match="tol"):
        LinearCoons(**good, tol=-1.0)


# -- BicubicCoons ---------------------------------------------------------------
vec4 = st.lists(st.lists(st.lists(coord, min_size=3, max_size=3), min_size=2, max_size=2),
                min_size=2, max_size=2).map(np.array)


@settings(max_examples=30, deadline=None)
@given(vec4, vec4, vec4, vec4)
def test_bicubic_coons_reproduces_corner_data(p, pu, pw, puw):
    q = BicubicCoons(p, pu, pw, puw)
    for i in (0, 1):
        for j in (0, 1):
            d = q.derivatives(float(i), float(j))
            assert np.allclose(q(float(i), float(j)), p[i, j], rtol=0, atol=1e-12)
            assert np.allclose(d.Qu, pu[i, j], rtol=0, atol=1e-12)
            assert np.allclose(d.Qv, pw[i, j], rtol=0, atol=1e-12)
            assert np.allclose(d.Quv, puw[i, j], rtol=0, atol=1e-12)


def bernstein_eval(net, u, w):
    bu = np.array([comb(3, i) * u ** i * (1 - u) ** (3 - i) for i in range(4)])
    bw = np.array([comb(3, j) * w ** j * (1 - w) ** (3 - j) for j in range(4)])
    return np.einsum("i...,ijc,j...->...c", bu, net, bw)


@settings(max_examples=30, deadline=None)
@given(vec4, vec4, vec4, vec4)
def test_bicubic_coons_bezier_net_is_exact(p, pu, pw, puw):
    q = BicubicCoons(p, pu, pw, puw)
    net = q.bezier_net()
    assert net.shape == (4, 4, 3)
    u, w = np.array([0.0, 0.2, 0.5, 0.77, 1.0]), np.array([0.3, 0.0, 0.5, 1.0, 0.9])
    assert np.allclose(bernstein_eval(net, u, w), q(u, w), rtol=0, atol=1e-11)
    # the Bezier <-> Hermite relations by hand
    assert np.allclose(net[0, 0], p[0, 0]) and np.allclose(net[3, 3], p[1, 1])
    assert np.allclose(net[1, 0], p[0, 0] + pu[0, 0] / 3)
    assert np.allclose(net[0, 2], p[0, 1] - pw[0, 1] / 3)
    assert np.allclose(net[1, 1], p[0, 0] + pu[0, 0] / 3 + pw[0, 0] / 3 + puw[0, 0] / 9)


def test_bicubic_coons_hand_example_and_fd():
    """F-patch of a flat square with zero twists and tangents = edge vectors is the bilinear square."""
    p = np.array([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]], dtype=float)
    pu = np.broadcast_to([1.0, 0, 0], (2, 2, 3))
    pw = np.broadcast_to([0.0, 1, 0], (2, 2, 3))
    q = BicubicCoons(p, pu, pw, np.zeros((2, 2, 3)))
    u, w = np.array([0.1, 0.6]), np.array([0.9, 0.3])
    assert np.allclose(q(u, w), np.stack([u, w, 0 * u], -1), rtol=0, atol=1e-15)
    rng = np.random.default_rng(7)
    q2 = BicubicCoons(*(rng.normal(size=(2, 2, 3)) for _ in range(4)))
    assert_derivatives_match_fd(q2, 0.35, 0.6)
    us, ws = np.linspace(0, 1, 5), np.linspace(0, 1, 3)
    uu, ww = np.meshgrid(us, ws, indexing="ij")
    assert np.allclose(q2.grid(us, ws), q2(uu, ww), rtol=0, atol=1e-13)
    for x, y in zip(q2.grid_derivatives(us, ws), q2.derivatives(uu, ww)):
        assert np.allclose(x, y, rtol=0, atol=1e-12)
    assert np.allclose(q2.geometry[2:, 2:], q2.twists)


def test_bicubic_coons_bad_input():
    z = np.zeros((2, 2, 3))
    with pytest.raises(ValueError, match=r"twists: expected shape \(2, 2, 3\)"):
        BicubicCoons(z, z, z, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="corners: expected finite"):
        BicubicCoons(np.full((2, 2, 3), np.inf), z, z, z)
    with pytest.raises(ValueError, match="tangents_w"):
        BicubicCoons(z, z, "x", z)
    # 2-D corner data get z = 0
    q = BicubicCoons(np.zeros((2, 2, 2)), z, z, z)
    assert q.corners.shape == (2, 2, 3)
    src = np.zeros((2, 2, 3))
    q = BicubicCoons(src, z, z, z)
    src[0, 0, 0] = 5.0
    assert q.corners[0, 0, 0] == 0.0
