"""Bernstein and B-spline bases against closed forms, a naive recursion and finite differences."""
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic.basis import bernstein, bspline_basis, open_uniform_knots


# ---------------------------------------------------------------------------
# independent references
# ---------------------------------------------------------------------------
def naive_cox_de_boor(i, p, t, knots, last_span):
    """Textbook recursion N_{i,p}(t), written out per point (Eq. 5-84 with order k = p + 1).

    ``last_span`` is the index of the last non-empty span; t at the right end of the
    domain is put in that span (limit from the left).
    """
    if p == 0:
        if t == knots[last_span + 1]:  # right end of the domain
            return 1.0 if i == last_span else 0.0
        return 1.0 if knots[i] <= t < knots[i + 1] else 0.0
    out = 0.0
    d1 = knots[i + p] - knots[i]
    d2 = knots[i + p + 1] - knots[i + 1]
    if d1 > 0:
        out += (t - knots[i]) / d1 * naive_cox_de_boor(i, p - 1, t, knots, last_span)
    if d2 > 0:
        out += (knots[i + p + 1] - t) / d2 * naive_cox_de_boor(i + 1, p - 1, t, knots, last_span)
    return out


def last_span_of(knots, p, n):
    return max(s for s in range(p, n) if knots[s] < knots[s + 1])


def fd1(f, x, h):
    """6th-order central first difference."""
    return (-f(x - 3 * h) + 9 * f(x - 2 * h) - 45 * f(x - h) + 45 * f(x + h) - 9 * f(x + 2 * h)
            + f(x + 3 * h)) / (60 * h)


def fd2(f, x, h):
    """6th-order central second difference."""
    return (2 * f(x - 3 * h) - 27 * f(x - 2 * h) + 270 * f(x - h) - 490 * f(x) + 270 * f(x + h)
            - 27 * f(x + 2 * h) + 2 * f(x + 3 * h)) / (180 * h * h)


@st.composite
def knot_vectors(draw):
    p = draw(st.integers(1, 5))
    n = draw(st.integers(p + 1, p + 8))
    n_inner = n - p - 1
    inner = sorted(draw(st.lists(st.floats(0.01, 0.99), min_size=n_inner, max_size=n_inner)))
    # clamp multiplicities at p so that every knot vector is valid
    knots = [0.0] * (p + 1) + inner + [1.0] * (p + 1)
    vals, counts = np.unique(knots[p + 1:-(p + 1)], return_counts=True) if n_inner else ([], [])
    if len(counts) and max(counts) > p:
        knots = [0.0] * (p + 1) + list(np.linspace(0.1, 0.9, n_inner)) + [1.0] * (p + 1)
    return np.array(knots), p, n


# ---------------------------------------------------------------------------
# open uniform knot vector (Eq. 5-84)
# ---------------------------------------------------------------------------
def test_open_uniform_knots_text_form():
    # the text's k = 4, n + 1 = 6 example: [0 0 0 0 1 2 3 3 3 3]
    np.testing.assert_array_equal(open_uniform_knots(6, 3), [0, 0, 0, 0, 1, 2, 3, 3, 3, 3])
    np.testing.assert_array_equal(open_uniform_knots(3, 2), [0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(open_uniform_knots(4, 1), [0, 0, 1, 2, 3, 3])
    k = open_uniform_knots(25, 3)
    assert k.shape == (29,) and k[3] == 0 and k[25] == 22


@pytest.mark.parametrize("n, p, name", [(3, 3, "n_points"), (3, 0, "degree"), (1, 1, "n_points"), (4, 1.5, "degree")])
def test_open_uniform_knots_bad(n, p, name):
    with pytest.raises(ValueError, match=name):
        open_uniform_knots(n, p)


# ---------------------------------------------------------------------------
# Bernstein
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("degree", [0, 1, 2, 3, 5, 8])
def test_bernstein_closed_form(degree):
    t = np.linspace(0, 1, 23)
    b = bernstein(degree, t)
    assert b.shape == (1, 23, degree + 1)
    ref = np.stack([comb(degree, i) * t**i * (1 - t) ** (degree - i) for i in range(degree + 1)], axis=-1)
    np.testing.assert_allclose(b[0], ref, rtol=0, atol=1e-14)


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_bernstein_derivatives_closed_form(degree):
    # d/dt J_{n,i} = n (J_{n-1,i-1} - J_{n-1,i}), applied twice, from the closed form
    t = np.linspace(0, 1, 17)

    def J(n, i):
        if i < 0 or i > n:
            return np.zeros_like(t)
        return comb(n, i) * t**i * (1 - t) ** (n - i)

    d = bernstein(degree, t, derivatives=2)
    assert d.shape == (3, 17, degree + 1)
    n = degree
    for i in range(n + 1):
        d1 = n * (J(n - 1, i - 1) - J(n - 1, i))
        d2 = n * (n - 1) * (J(n - 2, i - 2) - 2 * J(n - 2, i - 1) + J(n - 2, i)) if n >= 2 else 0 * t
        np.testing.assert_allclose(d[1, :, i], d1, atol=1e-12)
        np.testing.assert_allclose(d[2, :, i], d2, atol=1e-11)


def test_bernstein_shape_broadcast_and_high_derivative_zero():
    t = np.full((2, 3), 0.3)
    b = bernstein(2, t, derivatives=4)
    assert b.shape == (5, 2, 3, 3)
    np.testing.assert_array_equal(b[3:], 0.0)


@given(st.integers(0, 12), st.floats(0, 1))
@settings(deadline=None)
def test_bernstein_partition_of_unity(degree, t):
    b = bernstein(degree, t)[0]
    assert np.all(b >= 0)
    assert abs(b.sum() - 1) < 1e-13


@pytest.mark.parametrize("kwargs, name", [
    (dict(degree=-1, t=0.5), "degree"),
    (dict(degree=2.0, t=0.5), "degree"),
    (dict(degree=2, t=1.5), "t"),
    (dict(degree=2, t=np.nan), "t"),
    (dict(degree=2, t=0.5, derivatives=-1), "derivatives"),
])
def test_bernstein_bad(kwargs, name):
    with pytest.raises(ValueError, match=name):
        bernstein(**kwargs)


# ---------------------------------------------------------------------------
# B-spline basis
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("knots, p", [
    (open_uniform_knots(6, 3), 3),
    (open_uniform_knots(5, 2), 2),
    (open_uniform_knots(4, 1), 1),
    (np.array([0, 0, 0, 1, 1, 2.5, 2.5, 2.5]), 2),          # interior double knot (C0)
    (np.array([0, 1, 2, 3, 4, 5, 6, 7.0]), 3),              # periodic-style uniform, unclamped
    (np.array([0, 0, 0, 0, 0.2, 0.2, 0.7, 1, 1, 1, 1]), 3),  # non-uniform, repeated
])
def test_bspline_basis_matches_naive_recursion(knots, p):
    n = len(knots) - p - 1
    lo, hi = knots[p], knots[n]
    t = np.concatenate([np.linspace(lo, hi, 41), knots[p:n + 1]])
    b = bspline_basis(knots, p, t)
    assert b.shape == (1, t.size, n)
    ls = last_span_of(knots, p, n)
    ref = np.array([[naive_cox_de_boor(i, p, x, knots, ls) for i in range(n)] for x in t])
    np.testing.assert_allclose(b[0], ref, rtol=0, atol=1e-14)


@given(knot_vectors(), st.floats(0, 1))
@settings(max_examples=200, deadline=None)
def test_bspline_basis_partition_of_unity(kv, t):
    knots, p, n = kv
    b = bspline_basis(knots, p, t)[0]
    assert np.all(b >= -1e-15)
    assert abs(b.sum() - 1) < 1e-13
    # local support: at most p + 1 functions are non-zero
    assert np.count_nonzero(b) <= p + 1


@pytest.mark.parametrize("knots, p", [
    (open_uniform_knots(7, 3), 3),
    (np.array([0, 0, 0, 0, 0.3, 0.45, 1, 1, 1, 1.0]), 3),
    (np.array([0, 0, 0, 0, 0, 0.4, 1, 1, 1, 1, 1.0]), 4),
    (open_uniform_knots(5, 2), 2),
])
def test_bspline_basis_derivatives_vs_finite_differences(knots, p):
    n = len(knots) - p - 1
    h, h2 = 1e-3, 1e-2
    # points kept 3 h2 away from every knot so each stencil lies in one polynomial piece
    cand = np.linspace(knots[p], knots[n], 97)[1:-1]
    t = np.array([x for x in cand if np.min(np.abs(knots - x)) > 3.5 * h2])
    d = bspline_basis(knots, p, t, derivatives=2)

    def f(x):
        return bspline_basis(knots, p, x)[0]

    scale = np.max(np.abs(d[1]))
    np.testing.assert_allclose(d[1], fd1(f, t, h), rtol=0, atol=1e-9 * scale)
    scale2 = np.max(np.abs(d[2]))
    np.testing.assert_allclose(d[2], fd2(f, t, h2), rtol=0, atol=1e-8 * scale2)


def test_bspline_basis_derivative_sums_vanish_and_high_orders_zero():
    knots = open_uniform_knots(8, 3)
    t = np.linspace(0, 5, 31)
    d = bspline_basis(knots, 3, t, derivatives=5)
    assert d.shape == (6, 31, 8)
    np.testing.assert_allclose(d[1:].sum(-1), 0.0, atol=1e-12)
    np.testing.assert_array_equal(d[4:], 0.0)


def test_bspline_basis_end_values_interpolate():
    knots = open_uniform_knots(6, 3)
    b = bspline_basis(knots, 3, [0.0, 3.0])[0]
    np.testing.assert_array_equal(b[0], [1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(b[1], [0, 0, 0, 0, 0, 1])


def test_bspline_basis_nd_parameters():
    knots = open_uniform_knots(5, 2)
    t = np.linspace(0, 3, 12).reshape(3, 4)
    b = bspline_basis(knots, 2, t, derivatives=1)
    assert b.shape == (2, 3, 4, 5)
    flat = bspline_basis(knots, 2, t.ravel(), derivatives=1)
    np.testing.assert_array_equal(b.reshape(2, 12, 5), flat)


def test_bspline_basis_does_not_mutate_inputs():
    knots = open_uniform_knots(5, 2)
    t = np.linspace(0, 3, 5)
    k0, t0 = knots.copy(), t.copy()
    bspline_basis(knots, 2, t, derivatives=2)
    np.testing.assert_array_equal(knots, k0)
    np.testing.assert_array_equal(t, t0)


@pytest.mark.parametrize("knots, p, t, name", [
    ([0, 0, 1, 0.5, 1, 1], 1, 0.5, "knots"),            # decreasing
    ([0, 0, 0, 1, 1], 1, 0.5, "knots"),                 # multiplicity 3 > degree + 1
    ([0, 0, 1, 1], 2, 0.5, "knots"),                    # too few knots for the degree
    ([0, 0, np.nan, 1, 1], 1, 0.5, "knots"),            # NaN
    ([0, 0, np.inf, 1, 1], 1, 0.5, "knots"),            # inf
    ([[0, 0, 1, 1]], 1, 0.5, "knots"),                  # not 1-D
    ([0, 0, 0, 1, 1, 1], 0, 0.5, "degree"),
    ([0, 0, 0, 1, 1, 1], 2.5, 0.5, "degree"),
    ([0, 0, 0, 1, 1, 1], 2, 1.5, "t"),
    ([0, 0, 0, 1, 1, 1], 2, -0.1, "t"),
    ([0, 0, 0, 1, 1, 1], 2, np.inf, "t"),
    ([1, 1, 1, 1, 1, 1], 2, 1.0, "knots"),              # empty domain (also multiplicity)
    ([0, 1, 1, 1, 1, 2], 1, 1.0, "knots"),              # empty domain knots[1] == knots[4]
])
def test_bspline_basis_bad(knots, p, t, name):
    with pytest.raises(ValueError, match=name):
        bspline_basis(knots, p, t)


def test_bspline_basis_bad_derivatives():
    with pytest.raises(ValueError, match="derivatives"):
        bspline_basis(open_uniform_knots(4, 2), 2, 0.5, derivatives=-2)
