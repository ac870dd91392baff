"""Sweep transforms written for one s, and the derivative fallback behind them (issue 8, item 7).

Expected values are closed forms written here by hand: a rotation about z by 2 pi s with a
rise of 3 s, T(s) = [[c, n, 0, 0], [-n, c, 0, 0], [0, 0, 1, 0], [0, 0, 3 s, 1]], c = cos 2 pi s,
n = sin 2 pi s, whose sweep of P = (x, y, z) is Q = (x c - y n, x n + y c, z + 3 s), so
Q_s = (w (-x n - y c), w (x c - y n), 3) and Q_ss = -w^2 (x c - y n, x n + y c, 0), w = 2 pi.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from parasurf.analytic._autodiff import HyperDual, ParameterFunction, richardson, stack_nested
from parasurf.analytic.curves import HermiteCubic, Line
from parasurf.analytic.surfaces.sweep import PathSweep, Sweep

PROFILE = HermiteCubic([0, 3, 0], [3, 0, 1], [3, 0, 0], [3, 1, 0])
W = 2 * math.pi


def rotation_math(s):
    """Written for one float s with plain math, returning a nested list."""
    c, n = math.cos(W * s), math.sin(W * s)
    return [[c, n, 0.0, 0.0], [-n, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 3.0 * s, 1.0]]


def rotation_numpy_one(s):
    """Written for one s with numpy scalars, returning a (4, 4) array (np.array of the entries)."""
    c, n = np.cos(W * s), np.sin(W * s)
    return np.array([[c, n, 0, 0], [-n, c, 0, 0], [0, 0, 1, 0], [0, 0, 3 * s, 1]])


def rotation_nested_numpy(s):
    """Written for one s with numpy ufuncs, returning a nested list (hyper-duals pass through)."""
    c, n = np.cos(W * s), np.sin(W * s)
    return [[c, n, 0, 0], [-n, c, 0, 0], [0, 0, 1, 0], [0, 0, 3 * s, 1]]


def rotation_asarray(s):
    """Vectorized numpy that starts with ``s = np.asarray(s)`` (rejects hyper-duals)."""
    s = np.asarray(s)
    c, n = np.cos(W * s), np.sin(W * s)
    z, o = np.zeros_like(s), np.ones_like(s)
    return np.stack([np.stack([c, n, z, z], -1), np.stack([-n, c, z, z], -1),
                     np.stack([z, z, o, z], -1), np.stack([z, z, 3 * s, o], -1)], -2)


def rotation_float_cast(s):
    """Vectorized numpy that casts to float (rejects complex numbers and hyper-duals)."""
    return rotation_asarray(np.asarray(s, dtype=np.float64))


def expected(t, s):
    p = PROFILE.evaluate(t)
    x, y = p[..., 0], p[..., 1]
    c, n = np.cos(W * s), np.sin(W * s)
    qs = np.stack([W * (-x * n - y * c), W * (x * c - y * n), 3.0 + 0 * s], -1)
    qss = np.stack([-W * W * (x * c - y * n), -W * W * (x * n + y * c), 0 * s], -1)
    p1 = PROFILE.derivative(t, 1)
    qts = np.stack([W * (-p1[..., 0] * n - p1[..., 1] * c), W * (p1[..., 0] * c - p1[..., 1] * n), 0 * s], -1)
    return qs, qss, qts


CASES = [
    (rotation_math, "elementwise", ("richardson", "richardson")),
    (rotation_numpy_one, "elementwise", ("complex-step", "richardson")),
    (rotation_nested_numpy, "elementwise", ("complex-step", "hyper-dual")),
    (rotation_asarray, "vectorized", ("complex-step", "richardson")),
    (rotation_float_cast, "vectorized", ("richardson", "richardson")),
]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_transforms_written_any_way_give_the_hand_derivatives(case):
    f, call, methods = CASES[case]
    sw = Sweep(PROFILE, f)
    assert sw.transform_call == call
    assert sw.derivative_method == methods
    t, s = np.linspace(0, 1, 5), np.array([0.0, 0.03, 0.4, 0.77, 1.0])
    tt, ss = np.meshgrid(t, s, indexing="ij")
    p = PROFILE.evaluate(tt)
    x, y = p[..., 0], p[..., 1]
    assert np.allclose(sw.evaluate(tt, ss)[..., :2],
                       np.stack([x * np.cos(W * ss) - y * np.sin(W * ss), x * np.sin(W * ss) + y * np.cos(W * ss)], -1),
                       rtol=0, atol=1e-13)
    qs, qss, qts = expected(tt, ss)
    d = sw.derivatives(tt, ss)
    err1, err2 = sw.derivative_error
    # each entry of Q_s is sum_i [p 1]_i dT_ij: its error is at most (sum |p_i| + 1) times the entries' bound
    reach = (np.abs(p).sum(-1) + 1.0)[..., None]
    assert np.all(np.abs(d.Qv - qs) <= reach * err1 + 1e-12)
    assert np.all(np.abs(d.Qvv - qss) <= reach * err2 + 1e-10)
    assert np.all(np.abs(d.Quv - qts) <= reach * err1 + 1e-12)
    assert err1 <= 1e-9 and err2 <= 1e-6                      # the fallback is an accurate one
    assert (err1 == 0.0) == (methods[0] != "richardson") and (err2 == 0.0) == (methods[1] != "richardson")
    g = sw.grid_derivatives(t, s)
    for a, b in zip(g, d):
        assert np.allclose(a, b, rtol=0, atol=1e-9)


def test_the_recorded_error_grows_with_the_evaluations_it_covers():
    sw = Sweep(PROFILE, rotation_math)
    before = sw.derivative_error
    sw.grid_derivatives(np.linspace(0, 1, 3), np.linspace(0, 1, 41))
    after = sw.derivative_error
    assert after[0] >= before[0] and after[1] >= before[1]


def test_a_complex_step_that_is_wrong_is_not_used():
    """np.abs passes the complex step silently wrong (|s + ih| is real); hyper-duals get it right."""
    def t_abs(s):
        a = np.abs(s)                       # s > 0 on the domain: |s| = s, d/ds = 1
        z, o = np.zeros_like(s), np.ones_like(s)
        return np.stack([np.stack([o, z, z, z], -1), np.stack([z, o, z, z], -1), np.stack([z, z, o, z], -1),
                         np.stack([a * a, z, z, o], -1)], -2)

    sw = Sweep(PROFILE, t_abs, s_range=(0.5, 1.5))
    assert sw.derivative_method[0] == "hyper-dual"
    d = sw.derivatives(0.25, 0.8)
    assert np.allclose(d.Qv, [1.6, 0.0, 0.0], rtol=0, atol=1e-14)       # d(s^2)/ds = 2 s
    assert np.allclose(d.Qvv, [2.0, 0.0, 0.0], rtol=0, atol=1e-14)


def test_a_transform_that_raises_is_a_value_error_naming_transform_and_s():
    def t_div(s):
        return [[1.0 / s, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]

    with pytest.raises(ValueError, match=r"transform: raised ZeroDivisionError .* at s = 0$"):
        Sweep(PROFILE, t_div)

    def t_gap(s):
        if 0.36 < s < 0.38:
            raise ArithmeticError("no transform here")
        return rotation_math(s)

    sw = Sweep(PROFILE, t_gap)              # the probe (s = 0, 0.25, ..., 1 and its differences) misses the gap
    with pytest.raises(ValueError, match=r"transform: raised ArithmeticError \(no transform here\) at s = 0.37"):
        sw.evaluate(0.5, 0.37)
    with pytest.raises(ValueError, match="transform: raised ArithmeticError"):
        sw.derivatives(0.5, 0.43)                     # the differences step into the gap


def test_wrong_shapes_for_one_s_are_reported():
    with pytest.raises(ValueError, match=r"transform: expected an array of shape \(4, 4\) for one s, got shape "
                                         r"\(3, 3\) at s = 0"):
        Sweep(PROFILE, lambda s: [[math.cos(s), 0, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="transform: expected affine"):
        Sweep(PROFILE, lambda s: [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, math.sin(s), 1]])


def test_named_and_path_sweeps_use_their_own_derivatives():
    helix = Sweep.helical(Line([0, 0, 0], [0, 1, 0]), (0, 0, 0), (1, 0, 0), 2.0, 1.0)
    assert helix.derivative_method == ("given", "given") and helix.derivative_error == (0.0, 0.0)
    assert helix.transform_call == "vectorized"
    path = Line([0, 0, 0], [0, 0, 5])
    ps = PathSweep(Line([1, 0, 0], [2, 0, 0]), path)
    assert ps.derivative_method == ("given", "given")


def test_richardson_against_closed_forms_and_inside_the_domain():
    lo, hi = 0.0, 2.0
    seen = []

    def f(x):
        seen.append(x.copy())
        return np.stack([np.sin(3 * x), np.exp(x)], -1)

    s = np.array([0.0, 1e-3, 0.7, 1.999, 2.0])
    d1, e1 = richardson(f, s, lo, hi, 1)
    d2, e2 = richardson(f, s, lo, hi, 2)
    exact1 = np.stack([3 * np.cos(3 * s), np.exp(s)], -1)
    exact2 = np.stack([-9 * np.sin(3 * s), np.exp(s)], -1)
    assert np.all(np.abs(d1 - exact1) <= np.maximum(10 * e1, 1e-13)) and np.max(np.abs(d1 - exact1)) < 1e-9
    assert np.all(np.abs(d2 - exact2) <= np.maximum(10 * e2, 1e-11)) and np.max(np.abs(d2 - exact2)) < 1e-6
    allx = np.concatenate(seen)
    assert allx.min() >= lo and allx.max() <= hi


def test_parameter_function_elementwise_hyper_duals():
    pf = ParameterFunction(lambda s: [np.sin(s), s * s], "f", (2,), (0.0, 1.0), np.linspace(0, 1, 5))
    assert pf.elementwise and pf.methods == ["complex-step", "hyper-dual"]
    s = np.array([[0.2, 0.4], [0.6, 0.8]])
    assert np.allclose(pf.derivative(s, 1), np.stack([np.cos(s), 2 * s], -1), rtol=0, atol=1e-15)
    assert np.allclose(pf.derivative(s, 2), np.stack([-np.sin(s), 2 + 0 * s], -1), rtol=0, atol=1e-15)
    hd = stack_nested([[HyperDual.seed(np.array(0.5)), 2.0]])
    assert hd.shape == (1, 2) and np.array_equal(hd.b, [[1.0, 0.0]])


def test_transform_at_evaluates_either_way_written():
    s = np.array([[0.0, 0.25], [0.5, 1.0]])
    for f in (rotation_math, rotation_asarray):
        m = Sweep(PROFILE, f).transform_at(s)
        assert m.shape == (2, 2, 4, 4)
        assert np.allclose(m[..., 0, 0], np.cos(W * s), rtol=0, atol=1e-15)
        assert np.allclose(m[..., 3, 2], 3 * s, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="s: expected values in the domain"):
        Sweep(PROFILE, rotation_math).transform_at(1.5)
