"""Bézier and B-spline curves against de Casteljau / de Boor references written here."""
import numpy as np
import pytest

# ---------------------------------------------------------------------------
# independent references (per point, plain Python)
# ---------------------------------------------------------------------------
from _reference import de_boor, de_casteljau  # noqa: E402
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic import transforms as T
from parasurf.analytic.basis import open_uniform_knots
from parasurf.analytic.splines import BezierCurve, BSplineCurve


def de_boor_rational(points, weights, p, knots, t):
    hp = np.column_stack([np.asarray(points) * np.asarray(weights)[:, None], weights])
    h = de_boor(hp, p, knots, t)
    return h[:3] / h[3]


def fd1(f, x, h):
    return (-f(x - 3 * h) + 9 * f(x - 2 * h) - 45 * f(x - h) + 45 * f(x + h) - 9 * f(x + 2 * h)
            + f(x + 3 * h)) / (60 * h)


def fd2(f, x, h):
    return (2 * f(x - 3 * h) - 27 * f(x - 2 * h) + 270 * f(x - h) - 490 * f(x) + 270 * f(x + h)
            - 27 * f(x + 2 * h) + 2 * f(x + 3 * h)) / (180 * h * h)


def away_from_knots(knots, lo, hi, margin, num=60):
    cand = np.linspace(lo, hi, num)[1:-1]
    return np.array([x for x in cand if np.min(np.abs(np.asarray(knots) - x)) > margin])


MUG = np.array([[0, 0.684], [0.302, 0.684], [0.302, 0.684], [1.598, -0.288], [1.088, 0.405],
                [0.374, 0.773], [0.848, 0.993], [1.232, 1.446], [1.451, 1.875], [1.502, 2.631],
                [1.448, 3.308], [1.226, 4.076], [1.397, 4.449], [1.398, 4.592], [1.268, 4.572],
                [1.241, 4.485], [1.109, 4.170], [1.214, 3.669], [1.313, 2.889], [1.310, 2.280],
                [1.172, 1.575], [0.629, 1.119], [0.281, 0.882], [0.278, 0.891], [0, 0.897]])


# ---------------------------------------------------------------------------
# Bézier
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("n_pts", [2, 3, 4, 7, 12])
def test_bezier_equals_de_casteljau(n_pts):
    rng = np.random.default_rng(101)
    pts = rng.normal(size=(n_pts, 3))
    c = BezierCurve(pts)
    assert c.degree == n_pts - 1 and c.domain == (0.0, 1.0) and not c.is_rational
    t = np.linspace(0, 1, 31)
    ref = np.array([de_casteljau(pts, x) for x in t])
    np.testing.assert_allclose(c.evaluate(t), ref, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(c.evaluate(0.0), pts[0])
    np.testing.assert_array_equal(c.evaluate(1.0), pts[-1])


def test_bezier_end_tangents_and_third_derivative():
    # P'(0) = n (B1 - B0), P'(1) = n (Bn - Bn-1), P''(0) = n (n-1)(B2 - 2B1 + B0); cubic P''' constant
    pts = np.array([[0, 0, 0], [1, 2, 0], [3, 3, 1], [4, 0, 2.0]])
    c = BezierCurve(pts)
    np.testing.assert_allclose(c.derivative(0.0), 3 * (pts[1] - pts[0]), atol=1e-14)
    np.testing.assert_allclose(c.derivative(1.0), 3 * (pts[3] - pts[2]), atol=1e-14)
    np.testing.assert_allclose(c.derivative(0.0, 2), 6 * (pts[2] - 2 * pts[1] + pts[0]), atol=1e-13)
    third = 6 * (pts[3] - 3 * pts[2] + 3 * pts[1] - pts[0])
    np.testing.assert_allclose(c.derivative(np.linspace(0, 1, 5), 3), np.tile(third, (5, 1)), atol=1e-12)


def test_bezier_derivatives_vs_finite_differences():
    rng = np.random.default_rng(103)
    pts = rng.normal(size=(6, 3))
    c = BezierCurve(pts)
    t = np.linspace(0.05, 0.95, 19)
    np.testing.assert_allclose(c.derivative(t, 1), fd1(c.evaluate, t, 1e-3), rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.derivative(t, 2), fd2(c.evaluate, t, 1e-2), rtol=0, atol=1e-7)


def test_bezier_2d_points_and_shapes():
    c = BezierCurve([[0, 0], [1, 1], [2, 0]])
    assert c.points.shape == (3, 3)
    out = c.evaluate(np.full((2, 5), 0.5))
    assert out.shape == (2, 5, 3)
    np.testing.assert_allclose(out[1, 3], [1.0, 0.5, 0.0], atol=1e-15)
    assert c.evaluate(0.5).shape == (3,)


# ---------------------------------------------------------------------------
# B-spline
# ---------------------------------------------------------------------------
KNOT_CASES = [
    (8, 3, None),
    (5, 2, None),
    (4, 1, None),
    (7, 3, [0, 0, 0, 0, 0.1, 0.5, 0.5, 2, 2, 2, 2]),
    (6, 2, [0, 0.5, 1, 2, 3, 4.5, 5, 6, 7]),          # unclamped
    (5, 4, [0, 0, 0, 0, 0, 1, 1, 1, 1, 1]),            # the Bézier special case
]


@pytest.mark.parametrize("n, p, knots", KNOT_CASES)
def test_bspline_equals_de_boor(n, p, knots):
    rng = np.random.default_rng(105)
    pts = rng.normal(size=(n, 3))
    c = BSplineCurve(pts, degree=p, knots=knots)
    kn = open_uniform_knots(n, p) if knots is None else np.asarray(knots, float)
    np.testing.assert_array_equal(c.knots, kn)
    assert c.domain == (kn[p], kn[n])
    t = np.concatenate([np.linspace(kn[p], kn[n], 37), kn[p:n + 1]])
    ref = np.array([de_boor(pts, p, kn, x) for x in t])
    np.testing.assert_allclose(c.evaluate(t), ref, rtol=0, atol=1e-13)


@pytest.mark.parametrize("n, p, knots", KNOT_CASES)
def test_rational_bspline_equals_homogeneous_de_boor(n, p, knots):
    rng = np.random.default_rng(106)
    pts = rng.normal(size=(n, 3))
    w = rng.uniform(0.3, 3.0, size=n)
    c = BSplineCurve(pts, degree=p, knots=knots, weights=w)
    assert c.is_rational
    kn = c.knots
    t = np.linspace(kn[p], kn[n], 41)
    ref = np.array([de_boor_rational(pts, w, p, kn, x) for x in t])
    np.testing.assert_allclose(c.evaluate(t), ref, rtol=0, atol=1e-13)


def test_open_bspline_interpolates_end_points_and_end_tangents():
    # open uniform: P(0) = B1, P(end) = B_{n+1}; P'(0) = p / (x_{p+1} - x_1) (B2 - B1) = 3 (B2 - B1)
    c = BSplineCurve(MUG, degree=3)
    lo, hi = c.domain
    assert (lo, hi) == (0.0, 22.0)
    np.testing.assert_array_equal(c.evaluate(lo)[:2], MUG[0])
    np.testing.assert_array_equal(c.evaluate(hi)[:2], MUG[-1])
    np.testing.assert_allclose(c.derivative(lo)[:2], 3 * (MUG[1] - MUG[0]), atol=1e-14)
    np.testing.assert_allclose(c.derivative(hi)[:2], 3 * (MUG[-1] - MUG[-2]), atol=1e-14)


def test_bspline_degree1_is_the_polygon():
    rng = np.random.default_rng(108)
    pts = rng.normal(size=(5, 3))
    c = BSplineCurve(pts, degree=1)
    np.testing.assert_allclose(c.evaluate(np.arange(5.0)), pts, atol=1e-15)
    np.testing.assert_allclose(c.evaluate(1.25), 0.75 * pts[1] + 0.25 * pts[2], atol=1e-15)


@given(st.integers(1, 5), st.integers(0, 6), st.floats(0, 1))
@settings(max_examples=60, deadline=None)
def test_bspline_convex_hull_property(p, extra, s):
    rng = np.random.default_rng(109)
    # inside the span, P(t) lies in the convex hull of the p + 1 active points: checked on a
    # 1-D geometry where the hull is the interval [min, max] of the active x coordinates
    n = p + 1 + extra
    pts = np.column_stack([np.cumsum(rng.uniform(0.1, 1, n)), np.zeros(n), np.zeros(n)])
    c = BSplineCurve(pts, degree=p)
    lo, hi = c.domain
    x = c.evaluate(lo + s * (hi - lo))[0]
    assert pts[0, 0] - 1e-12 <= x <= pts[-1, 0] + 1e-12


# ---------------------------------------------------------------------------
# rational circle
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("r", [1.0, 2.5, 1e3])
def test_quadratic_nurbs_quarter_circle(r):
    s = np.sqrt(0.5)
    c = BSplineCurve(r * np.array([[1, 0], [1, 1], [0, 1.0]]), degree=2, weights=[1, s, 1])
    t = np.linspace(0, 1, 1001)
    p = c.evaluate(t)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), r, rtol=1e-14, atol=0)
    np.testing.assert_allclose(c.evaluate(0.5)[:2], r * np.array([s, s]), rtol=1e-15)
    # exact derivative identities of a circle: P.P' = 0, P.P'' + |P'|^2 = 0
    d1, d2 = c.derivative(t, 1), c.derivative(t, 2)
    np.testing.assert_allclose(np.einsum("ij,ij->i", p, d1), 0.0, atol=1e-13 * r * r)
    np.testing.assert_allclose(np.einsum("ij,ij->i", p, d2) + np.einsum("ij,ij->i", d1, d1), 0.0,
                               atol=1e-12 * r * r)
    # end tangent of a rational quadratic: P'(0) = 2 (w1 / w0) (B1 - B0)
    np.testing.assert_allclose(c.derivative(0.0), 2 * s * r * np.array([0, 1, 0]), atol=1e-14 * r)


def test_nurbs_full_circle_with_double_knots():
    s = np.sqrt(0.5)
    pts = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0.0]])
    w = [1, s, 1, s, 1, s, 1, s, 1]
    c = BSplineCurve(pts, degree=2, knots=[0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], weights=w)
    t = np.linspace(0, 4, 2001)
    np.testing.assert_allclose(np.linalg.norm(c.evaluate(t), axis=1), 1.0, rtol=1e-14, atol=0)


def test_rational_derivatives_vs_finite_differences():
    rng = np.random.default_rng(112)
    n, p = 7, 3
    pts = rng.normal(size=(n, 3))
    w = rng.uniform(0.5, 2.0, size=n)
    c = BSplineCurve(pts, degree=p, weights=w)
    t = away_from_knots(c.knots, *c.domain, margin=0.01)
    d1, d2 = c.derivative(t, 1), c.derivative(t, 2)
    np.testing.assert_allclose(d1, fd1(c.evaluate, t, 1e-3), rtol=0, atol=1e-9 * np.max(np.abs(d1)))
    np.testing.assert_allclose(d2, fd2(c.evaluate, t, 2.5e-3), rtol=0, atol=1e-8 * np.max(np.abs(d2)))
    # third derivative against a finite difference of the exact second
    d3 = c.derivative(t, 3)
    np.testing.assert_allclose(d3, fd1(lambda x: c.derivative(x, 2), t, 1e-3), rtol=0, atol=1e-8 * np.max(np.abs(d3)))


@pytest.mark.parametrize("n, p, knots", KNOT_CASES[:5])
def test_polynomial_derivatives_vs_finite_differences(n, p, knots):
    rng = np.random.default_rng(113)
    pts = rng.normal(size=(n, 3))
    c = BSplineCurve(pts, degree=p, knots=knots)
    t = away_from_knots(c.knots, *c.domain, margin=0.035)
    np.testing.assert_allclose(c.derivative(t, 1), fd1(c.evaluate, t, 1e-3), rtol=0, atol=1e-8)
    np.testing.assert_allclose(c.derivative(t, 2), fd2(c.evaluate, t, 1e-2), rtol=0, atol=2e-7)


def test_max_derivative():
    rng = np.random.default_rng(114)
    assert BSplineCurve(MUG, degree=3).max_derivative == 3
    assert BSplineCurve(MUG, degree=1).max_derivative == 2
    assert BezierCurve(rng.normal(size=(6, 3))).max_derivative == 5
    c = BSplineCurve(MUG, degree=1)
    np.testing.assert_array_equal(c.derivative(np.array([0.5, 3.5]), 2), 0.0)
    with pytest.raises(ValueError, match="n"):
        BSplineCurve(MUG, degree=3).derivative(0.5, 4)
    with pytest.raises(ValueError, match="n"):
        BSplineCurve(MUG, degree=3).derivative(0.5, 0)


# ---------------------------------------------------------------------------
# transforms
# ---------------------------------------------------------------------------
M = T.rotate_about([1, 2, 3], [1, -1, 2], 0.7) @ T.scale(2, 0.5, 3) @ T.translate(1, -2, 5)


@pytest.mark.parametrize("rational", [False, True])
def test_bspline_transform_exact(rational):
    rng = np.random.default_rng(115)
    n = 9
    pts = rng.normal(size=(n, 3))
    w = rng.uniform(0.5, 2, n) if rational else None
    c = BSplineCurve(pts, degree=3, knots=[0, 0, 0, 0, 0.2, 0.3, 0.5, 0.5, 0.9, 1, 1, 1, 1], weights=w)
    c2 = c.transform(M)
    assert type(c2) is BSplineCurve
    assert c2.degree == 3 and c2.is_rational == rational
    np.testing.assert_array_equal(c2.knots, c.knots)
    t = np.linspace(0, 1, 57)
    np.testing.assert_allclose(c2.evaluate(t), T.apply_points(c.evaluate(t), M), rtol=0, atol=1e-13)
    for k in (1, 2):
        np.testing.assert_allclose(c2.derivative(t, k), T.apply_vectors(c.derivative(t, k), M), rtol=1e-12, atol=1e-12)


def test_bezier_transform_exact():
    rng = np.random.default_rng(116)
    c = BezierCurve(rng.normal(size=(5, 3)))
    c2 = c.transform(M)
    assert type(c2) is BezierCurve
    t = np.linspace(0, 1, 21)
    np.testing.assert_allclose(c2.evaluate(t), T.apply_points(c.evaluate(t), M), rtol=0, atol=1e-13)


def test_inputs_not_mutated_and_attributes_read_only():
    rng = np.random.default_rng(117)
    pts = rng.normal(size=(6, 3))
    w = rng.uniform(0.5, 2, 6)
    kn = open_uniform_knots(6, 2)
    p0, w0, k0 = pts.copy(), w.copy(), kn.copy()
    c = BSplineCurve(pts, degree=2, knots=kn, weights=w)
    c.transform(M).evaluate(0.3)
    np.testing.assert_array_equal(pts, p0)
    np.testing.assert_array_equal(w, w0)
    np.testing.assert_array_equal(kn, k0)
    for arr in (c.points, c.knots, c.weights):
        with pytest.raises(ValueError):
            arr[0] = 42.0
    pts[0] = 100.0  # later changes of the caller's array do not reach the curve
    assert not np.any(c.points == 100.0)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------
GOOD = np.random.default_rng(5).normal(size=(5, 3))


@pytest.mark.parametrize("kwargs, name", [
    (dict(points=[]), "points"),
    (dict(points=[[0, 0, 0], [1, 1]]), "points"),                    # ragged
    (dict(points=[[0, 0, 0]]), "points"),                            # one point
    (dict(points=[[0, 0, 0], [1, np.nan, 0]]), "points"),
    (dict(points=[[0, 0, 0], [1, np.inf, 0]]), "points"),
    (dict(points=[[0, 0, 0, 0], [1, 1, 1, 1]]), "points"),           # 4-D points
    (dict(points=GOOD, degree=0), "degree"),
    (dict(points=GOOD, degree=-1), "degree"),
    (dict(points=GOOD, degree=2.0), "degree"),
    (dict(points=GOOD, degree=5), "points"),                         # too few points for the degree
    (dict(points=GOOD[:3], degree=3), "points"),
    (dict(points=GOOD, degree=2, knots=[0, 0, 0, 1, 2, 3, 3]), "knots"),          # count
    (dict(points=GOOD, degree=2, knots=[0, 0, 0, 2, 1, 3, 3, 3]), "knots"),       # decreasing
    (dict(points=GOOD, degree=2, knots=[0, 0, 0, 1, np.nan, 3, 3, 3]), "knots"),
    (dict(points=GOOD, degree=2, knots=[0, 0, 0, 1, 1, 1, 1, 3]), "knots"),       # multiplicity 4
    (dict(points=GOOD, degree=2, weights=[1, 1, 0, 1, 1]), "weights"),
    (dict(points=GOOD, degree=2, weights=[1, 1, -1, 1, 1]), "weights"),
    (dict(points=GOOD, degree=2, weights=[1, 1, 1, 1]), "weights"),
    (dict(points=GOOD, degree=2, weights=[1, 1, np.nan, 1, 1]), "weights"),
    (dict(points=GOOD, degree=2, weights=[[1, 1, 1, 1, 1]]), "weights"),
])
def test_bspline_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        BSplineCurve(**kwargs)


@pytest.mark.parametrize("pts", [[], [[1, 2, 3]], [[0, 0, 0], [np.nan, 0, 0]], [[0, 0], [1, 1, 1]]])
def test_bezier_bad_input(pts):
    with pytest.raises(ValueError, match="points"):
        BezierCurve(pts)


def test_parameter_outside_domain():
    c = BSplineCurve(GOOD, degree=2)
    with pytest.raises(ValueError, match="t"):
        c.evaluate(3.5)
    with pytest.raises(ValueError, match="t"):
        c.derivative(-0.1)
    with pytest.raises(ValueError, match="t"):
        BezierCurve(GOOD).evaluate(np.array([0.5, np.nan]))


@pytest.mark.parametrize("rational", [False, True])
def test_many_parameters_cross_blocks(rational):
    from parasurf.analytic import splines as splines_module
    rng = np.random.default_rng(77)
    n, p = 9, 3
    pts = rng.normal(size=(n, 3))
    w = rng.uniform(0.5, 2, n) if rational else None
    c = BSplineCurve(pts, degree=p, knots=[0, 0, 0, 0, 0.1, 0.3, 0.3, 0.6, 0.8, 1, 1, 1, 1], weights=w)
    t = rng.uniform(0, 1, 2 * splines_module._BLOCK + 31)
    out = c.evaluate(t)
    d2 = c.derivative(t, 2)
    idx = rng.choice(t.size, 40, replace=False)
    hp = pts if w is None else np.column_stack([pts * w[:, None], w])
    ref = np.array([de_boor(hp, p, c.knots, t[i]) for i in idx])
    if w is not None:
        ref = ref[:, :3] / ref[:, 3:]
    np.testing.assert_allclose(out[idx], ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d2[idx], c.derivative(t[idx], 2), rtol=0, atol=0)
