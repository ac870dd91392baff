"""Elementary curves: closed forms, exact derivatives against finite differences, transforms, bad input.

Erratum (Ex. 6-5, the normalized cubic spline of Eq. 5-27 as printed there): the text prints the
second row of [N] as [-3 3 -2 1]; correct is [-3 3 -2 -1] because the fourth Hermite blending
function is F4(t) = t^3 - t^2 (so that F4'(1) = 1 and F4(0) = F4(1) = F4'(0) = 0). With the
printed row the curve of Ex. 6-5 has x(t) = 6 t^2 + 3 t and x(0.5) = 3; the correct segment has
x(t) = 3 t (P1' = P2' = [3 0 0] over a run of 3) and x(0.5) = 1.5.
"""
from __future__ import annotations

import numpy as np
import pytest

from parasurf.analytic import transforms as T
from parasurf.analytic.base import TransformedCurve
from parasurf.analytic.curves import Ellipse, HermiteCubic, Hyperbola, Line, Parabola, ParabolicBlend, Polyline

# 8th-order central difference of a function sampled at t + k h, k = -4..4
_FD1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])


def fd(f, t, h=1e-3):
    """High-order central difference of f (array -> (..., 3)) at the points t."""
    t = np.asarray(t, dtype=float)
    ks = np.arange(-4, 5)
    samples = np.stack([f(t + k * h) for k in ks])
    return np.tensordot(_FD1, samples, axes=(0, 0)) / h


def interior(curve, n=7, margin=0.01):
    lo, hi = curve.domain
    return np.linspace(lo + margin, hi - margin, n)


rng = np.random.default_rng(5)
CURVES = {
    "line": Line([1, 1, 0], [6, 2, 0]),
    "line3d": Line([0.5, -2, 3], [4, 1, -1]),
    "ellipse": Ellipse(5.0, 1.0, center=(10, 10, 0)),
    "arc": Ellipse(2.0, 2.0, t_range=(0.3, 2.0)),
    "parabola": Parabola(0.75, 2.0, t_min=-1.0),
    "hyperbola": Hyperbola(1.5, 0.5, 1.2, t_min=-1.0),
    "hermite": HermiteCubic([0, 3, 0], [3, 0, 0], [3, 0, 0], [3, 0, 0]),
    "hermite3d": HermiteCubic(rng.normal(size=3), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)),
    "blend": ParabolicBlend([0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0]),
    "moved_ellipse": Ellipse(3.0, 1.0).transform(T.rotate_z(0.4) @ T.translate(1, 2, 3)),
}


@pytest.mark.parametrize("name", sorted(CURVES))
def test_derivatives_match_finite_differences(name):
    c = CURVES[name]
    t = interior(c)
    scale = max(1.0, float(np.max(np.abs(c.evaluate(t)))))
    np.testing.assert_allclose(c.derivative(t, 1), fd(c.evaluate, t), rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(c.derivative(t, 2), fd(lambda s: c.derivative(s, 1), t), rtol=0, atol=1e-8 * scale)
    if c.max_derivative >= 3:
        np.testing.assert_allclose(c.derivative(t, 3), fd(lambda s: c.derivative(s, 2), t), rtol=0,
                                   atol=1e-8 * scale)


@pytest.mark.parametrize("name", sorted(CURVES))
def test_shapes_broadcast(name):
    c = CURVES[name]
    t = interior(c, 6).reshape(2, 3)
    assert c.evaluate(t).shape == (2, 3, 3)
    assert c.derivative(t, 2).shape == (2, 3, 3)
    assert c.evaluate(c.domain[0]).shape == (3,)
    assert c.derivative(c.domain[1], 1).shape == (3,)


def test_line_closed_form():
    c = Line([1, 1], [6, 2])  # 2-D points get z = 0
    np.testing.assert_array_equal(c.evaluate(0.5), [3.5, 1.5, 0.0])
    np.testing.assert_array_equal(c.derivative(0.2), [5.0, 1.0, 0.0])
    np.testing.assert_array_equal(c.derivative(0.2, 3), [0.0, 0.0, 0.0])


def test_polyline_segments_and_one_sided_derivatives():
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 3, 0], [0, 3, 1]], float)
    c = Polyline(pts)
    assert c.domain == (0.0, 3.0)
    np.testing.assert_allclose(c.evaluate([0, 0.5, 1, 1.5, 2, 2.5, 3]),
                               [[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1.5, 0], [2, 3, 0], [1, 3, 0.5], [0, 3, 1]])
    np.testing.assert_allclose(c.derivative(1.0), [0, 3, 0])  # right-hand at the vertex
    np.testing.assert_allclose(c.derivative(3.0), [-2, 0, 1])  # left-hand at the end
    closed = Polyline(pts, closed=True)
    assert closed.domain == (0.0, 4.0)
    np.testing.assert_allclose(closed.evaluate(4.0), pts[0])
    np.testing.assert_allclose(closed.evaluate(3.5), 0.5 * (pts[3] + pts[0]))


def test_ellipse_conics_closed_forms():
    e = Ellipse(5, 1, center=(10, 10, 0))
    t = np.linspace(0, 2 * np.pi, 11)
    p = e.evaluate(t)
    np.testing.assert_allclose(((p[:, 0] - 10) / 5) ** 2 + (p[:, 1] - 10) ** 2, 1.0, rtol=0, atol=1e-14)
    par = Parabola(0.5, 3.0)
    q = par.evaluate(np.linspace(0, 3, 7))
    np.testing.assert_allclose(q[:, 1] ** 2, 4 * 0.5 * q[:, 0], rtol=0, atol=1e-13)  # y^2 = 4 a x
    h = Hyperbola(2.0, 0.5, 1.3, t_min=-1.3)
    r = h.evaluate(np.linspace(-1.3, 1.3, 9))
    np.testing.assert_allclose((r[:, 0] / 2.0) ** 2 - (r[:, 1] / 0.5) ** 2, 1.0, rtol=0, atol=1e-12)


def test_ex65_hermite_segment():
    """Ex. 6-5's segment: P1 [0 3 0], P2 [3 0 0], P1' = P2' = [3 0 0]; Erratum: see module docstring."""
    c = HermiteCubic([0, 3, 0], [3, 0, 0], [3, 0, 0], [3, 0, 0])
    # independent: Hermite blending functions F1..F4 at t = 0.5 are 1/2, 1/2, 1/8, -1/8
    expected = 0.5 * np.array([0, 3, 0]) + 0.5 * np.array([3, 0, 0]) + 0.125 * np.array([3, 0, 0]) \
        - 0.125 * np.array([3, 0, 0])
    np.testing.assert_allclose(c.evaluate(0.5), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(c.evaluate(0.5), [1.5, 1.5, 0.0], rtol=0, atol=1e-15)
    # the printed [N] row [-3 3 -2 1] would give x(0.5) = 3: the erratum
    t = np.linspace(0, 1, 5)
    np.testing.assert_allclose(c.evaluate(t)[:, 0], 3 * t, rtol=0, atol=1e-14)


def test_hermite_end_conditions_and_bezier():
    p1, p2, t1, t2 = rng.normal(size=(4, 3))
    c = HermiteCubic(p1, p2, t1, t2)
    np.testing.assert_allclose(c.evaluate([0, 1]), [p1, p2], atol=1e-15)
    np.testing.assert_allclose(c.derivative(0.0), t1, atol=1e-14)
    np.testing.assert_allclose(c.derivative(1.0), t2, atol=1e-14)
    _check_bezier(c)


def _check_bezier(c):
    b = c.bezier_points()
    assert b.shape == (4, 3)
    t = np.linspace(0, 1, 13)[:, None]
    bern = np.concatenate([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t ** 2 * (1 - t), t ** 3], axis=1)
    np.testing.assert_allclose(bern @ b, c.evaluate(t[:, 0]), rtol=0, atol=1e-13)


def test_parabolic_blend_ends_tangents_and_bezier():
    p = np.array([[0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0]], float)
    c = ParabolicBlend(*p)
    np.testing.assert_allclose(c.evaluate(0.0), p[1], atol=1e-15)
    np.testing.assert_allclose(c.evaluate(1.0), p[2], atol=1e-15)
    np.testing.assert_allclose(c.derivative(0.0), (p[2] - p[0]) / 2, atol=1e-15)
    np.testing.assert_allclose(c.derivative(1.0), (p[3] - p[1]) / 2, atol=1e-15)
    # midpoint of the uniform parabolic blend: (-P1 + 9 P2 + 9 P3 - P4) / 16
    np.testing.assert_allclose(c.evaluate(0.5), (-p[0] + 9 * p[1] + 9 * p[2] - p[3]) / 16, atol=1e-15)
    _check_bezier(c)


@pytest.mark.parametrize("name", ["line3d", "hermite3d", "blend"])
def test_polynomial_transform_returns_same_class(name):
    c = CURVES[name]
    m = T.rotate_about([1, 2, 3], [1, -1, 2], 0.7) @ T.scale(2, 2, 2) @ T.translate(-3, 4, 5)
    moved = c.transform(m)
    assert type(moved) is type(c)
    t = np.linspace(0, 1, 9)
    np.testing.assert_allclose(moved.evaluate(t), T.apply_points(c.evaluate(t), m), atol=1e-12)
    np.testing.assert_allclose(moved.derivative(t), T.apply_vectors(c.derivative(t), m), atol=1e-12)
    assert c.evaluate(0.3).tolist() == CURVES[name].evaluate(0.3).tolist()  # original unchanged


def test_polyline_transform_and_conic_transform():
    pl = Polyline([[0, 0], [1, 0], [1, 1]], closed=True)
    m = T.translate(1, 2, 3) @ T.rotate_x(0.5)
    moved = pl.transform(m)
    assert isinstance(moved, Polyline) and moved.closed
    np.testing.assert_allclose(moved.evaluate(2.5), T.apply_points(pl.evaluate(2.5), m), atol=1e-15)
    e = Ellipse(2, 1).transform(m)
    assert isinstance(e, TransformedCurve)
    np.testing.assert_allclose(e.derivative(1.0, 2), T.apply_vectors(Ellipse(2, 1).derivative(1.0, 2), m))


def test_inputs_not_mutated_and_readonly():
    p1 = np.array([1.0, 2.0, 3.0])
    c = Line(p1, [4, 5, 6])
    p1[0] = 99.0
    assert c.p1[0] == 1.0
    with pytest.raises(ValueError):
        c.p1[0] = 5.0


@pytest.mark.parametrize("make, name", [
    (lambda: Line([1, 1, 0], [1, 1, 0]), "p2"),
    (lambda: Line([1, np.nan, 0], [1, 1, 0]), "p1"),
    (lambda: Line([1, 1, 0], [np.inf, 1, 0]), "p2"),
    (lambda: Line([1, 1, 0, 4], [1, 1, 0]), "p1"),
    (lambda: Polyline([[0, 0], [1, 1], [1, 1]]), "points"),
    (lambda: Polyline([[0, 0], [1, 1], [0, 0]], closed=True), "points"),
    (lambda: Polyline([[0, 0]]), "points"),
    (lambda: Polyline([[0, 0], [1, 0]], closed="yes"), "closed"),
    (lambda: Ellipse(0, 1), "a"),
    (lambda: Ellipse(1, -1), "b"),
    (lambda: Ellipse(1, 1, t_range=(0, 7)), "t_range"),
    (lambda: Ellipse(1, 1, t_range=(1, 0)), "t_range"),
    (lambda: Ellipse(1, 1, center=(0, np.nan)), "center"),
    (lambda: Parabola(-1, 2), "a"),
    (lambda: Parabola(1, 0), "t_max"),
    (lambda: Parabola(1, np.inf), "t_max"),
    (lambda: Hyperbola(1, 1, np.pi / 2), "t_max"),
    (lambda: Hyperbola(1, 1, 1.0, t_min=-1.6), "t_min"),
    (lambda: Hyperbola(0, 1, 1.0), "a"),
    (lambda: Hyperbola(1, 0, 1.0), "b"),
    (lambda: Hyperbola(1, 1, 0.5, t_min=0.5), "t_max"),
    (lambda: HermiteCubic([1, 1], [1, 1], [0, 0], [0, 0]), "p2"),
    (lambda: HermiteCubic([1, 1], [2, 1], [np.nan, 0], [0, 0]), "t1"),
    (lambda: ParabolicBlend([0, 0], [1, 1], [1, 1], [2, 0]), "p3"),
])
def test_bad_input_names_parameter(make, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        make()


def test_bad_parameter_and_order():
    c = Line([0, 0], [1, 0])
    with pytest.raises(ValueError, match="^t:"):
        c.evaluate(1.5)
    with pytest.raises(ValueError, match="^t:"):
        c.evaluate(np.nan)
    with pytest.raises(ValueError, match="^n:"):
        c.derivative(0.5, 4)
    with pytest.raises(ValueError, match="^n:"):
        Ellipse(1, 1).derivative(0.5, 4)
    with pytest.raises(ValueError, match="^m:"):
        c.transform(np.ones((4, 4)))
