"""Tests of parasurf.analytic.surfaces.sweep: Sweep (Eq. 6-14 to 6-16), its named constructors, PathSweep frames.

Expected values come from closed forms written here (scipy rotations, the helix's Frenet frame
and its rotation-minimizing frame alpha' = -tau |C'|), never from the code under test.
"""
import warnings

import numpy as np
import pytest
from _fd import assert_derivatives_match_fd
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from parasurf.analytic.base import Curve
from parasurf.analytic.curves import Ellipse, HermiteCubic, Line, Polyline
from parasurf.analytic.surfaces.sweep import PathSweep, Sweep


class Helix(Curve):
    """C(s) = [a cos s, a sin s, b s]; exact derivatives to order 2 only (so the sweep uses the complex step)."""

    max_derivative = 2

    def __init__(self, a, b, s_max=4.0):
        self.a, self.b, self.s_max = a, b, s_max

    @property
    def domain(self):
        return (0.0, self.s_max)

    def _evaluate(self, s):
        return self._derivative(s, 0)

    def _derivative(self, s, n):
        a, b = self.a, self.b
        c, sn = np.cos(s), np.sin(s)
        xy = [(c, sn), (-sn, c), (-c, -sn)][n]
        z = [b * s, b + 0 * s, 0 * s][n]
        return np.stack([a * xy[0], a * xy[1], z], -1)


class FloatOnlyHelix(Helix):
    """Same helix but its code casts to float: the complex step cannot pass through it."""

    def _derivative(self, s, n):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = np.asarray(s, dtype=np.float64)
        return super()._derivative(s, n)


def helix_frames(h, s):
    a, b = h.a, h.b
    v = np.hypot(a, b)
    c, sn = np.cos(s), np.sin(s)
    T = np.stack([-a * sn, a * c, b + 0 * s], -1) / v
    N = np.stack([-c, -sn, 0 * s], -1)
    B = np.stack([b * sn, -b * c, a + 0 * s], -1) / v
    return T, N, B


def normal_plane_circle(h, rho):
    """Circle of radius rho centred on the helix start, in the plane normal to the start tangent."""
    T0, N0, B0 = (x[0] for x in helix_frames(h, np.array([0.0])))
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3], m[3, :3] = N0, B0, T0, h._evaluate(np.array(0.0))
    return Ellipse(rho, rho).transform(m)


def helical_T(s):
    """Ex. 6-4's [T(s)] with l = 10, written with ufuncs and np.stack only (complex / hyper-dual safe)."""
    c, sn = np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)
    z, o = np.zeros_like(s), np.ones_like(s)
    return np.stack([np.stack([o, z, z, z], -1), np.stack([z, c, sn, z], -1),
                     np.stack([z, -sn, c, z], -1), np.stack([10 * s, z, z, o], -1)], -2)


PROFILE = HermiteCubic([0, 3, 0], [3, 0, 1], [3, 0, 0], [3, 1, 0])


# -- Sweep: general callable ------------------------------------------------------
def test_general_sweep_is_eq_6_16():
    sw = Sweep(PROFILE, helical_T)
    t, s = np.array([0.1, 0.5, 0.9]), np.array([0.2, 0.5, 0.75])
    p = PROFILE.evaluate(t)
    th = 2 * np.pi * s
    # [x y z 1][T]: x' = x + 10 s, y' = y cos - z sin, z' = y sin + z cos
    expect = np.stack([p[:, 0] + 10 * s, p[:, 1] * np.cos(th) - p[:, 2] * np.sin(th),
                       p[:, 1] * np.sin(th) + p[:, 2] * np.cos(th)], -1)
    assert np.allclose(sw.evaluate(t, s), expect, rtol=0, atol=1e-13)
    assert sw.param_names == ("t", "s") and sw.kind == "general" and sw.params == {}
    assert sw.domain == ((0.0, 1.0), (0.0, 1.0))


def test_automatic_derivatives_are_exact_against_closed_form():
    """complex step (n = 1) and hyper-duals (n = 2) against the hand-differentiated [T(s)]."""
    sw = Sweep(PROFILE, helical_T)
    t, s = np.linspace(0, 1, 5), np.linspace(0, 1, 7)
    tt, ss = np.meshgrid(t, s, indexing="ij")
    p, p1 = PROFILE.evaluate(tt), PROFILE.derivative(tt, 1)
    w = 2 * np.pi
    th = w * ss
    qs = np.stack([10 + 0 * ss, w * (-p[..., 1] * np.sin(th) - p[..., 2] * np.cos(th)),
                   w * (p[..., 1] * np.cos(th) - p[..., 2] * np.sin(th))], -1)
    qss = np.stack([0 * ss, -w * w * (p[..., 1] * np.cos(th) - p[..., 2] * np.sin(th)),
                    -w * w * (p[..., 1] * np.sin(th) + p[..., 2] * np.cos(th))], -1)
    qts = np.stack([0 * ss, w * (-p1[..., 1] * np.sin(th) - p1[..., 2] * np.cos(th)),
                    w * (p1[..., 1] * np.cos(th) - p1[..., 2] * np.sin(th))], -1)
    d = sw.grid_derivatives(t, s)
    assert np.allclose(d.Qv, qs, rtol=0, atol=1e-12)
    assert np.allclose(d.Qvv, qss, rtol=0, atol=1e-11)
    assert np.allclose(d.Quv, qts, rtol=0, atol=1e-12)
    dp = sw.derivatives(tt, ss)
    for a, b in zip(d, dp):
        assert np.allclose(a, b, rtol=0, atol=1e-13)
    assert np.allclose(sw.grid(t, s), sw.evaluate(tt, ss), rtol=0, atol=1e-14)


def test_general_sweep_derivatives_match_fd():
    assert_derivatives_match_fd(Sweep(PROFILE, helical_T), 0.4, 0.45)


def test_transform_derivative_is_used_when_given():
    calls = []

    def dT(s, n):
        calls.append(n)
        return Sweep.helical(Line([0, 0, 0], [0, 1, 0]), (0, 0, 0), (1, 0, 0), 10, 1).transform_derivative(s, n)

    sw = Sweep(PROFILE, helical_T, transform_derivative=dT)
    ref = Sweep(PROFILE, helical_T)
    for a, b in zip(sw.derivatives(0.3, 0.6), ref.derivatives(0.3, 0.6)):
        assert np.allclose(a, b, rtol=0, atol=1e-12)
    assert 1 in calls and 2 in calls


def test_s_range_other_than_unit():
    sw = Sweep(PROFILE, lambda s: helical_T(s / 4.0), s_range=(0.0, 4.0))
    ref = Sweep(PROFILE, helical_T)
    assert np.allclose(sw.evaluate(0.5, 2.0), ref.evaluate(0.5, 0.5), atol=1e-14)
    assert np.allclose(sw.derivatives(0.5, 2.0).Qv, ref.derivatives(0.5, 0.5).Qv / 4.0, atol=1e-13)
    assert np.allclose(sw.derivatives(0.5, 2.0).Qvv, ref.derivatives(0.5, 0.5).Qvv / 16.0, atol=1e-12)
    with pytest.raises(ValueError, match="s: expected values in the domain"):
        sw.evaluate(0.5, 4.5)


# -- bad input -------------------------------------------------------------------
def test_bad_inputs():
    with pytest.raises(ValueError, match="profile"):
        Sweep("line", helical_T)
    with pytest.raises(ValueError, match="transform: expected a callable"):
        Sweep(PROFILE, np.eye(4))
    with pytest.raises(ValueError, match="transform_derivative"):
        Sweep(PROFILE, helical_T, transform_derivative=3)
    with pytest.raises(ValueError, match="s_range"):
        Sweep(PROFILE, helical_T, s_range=(1.0, 0.0))
    with pytest.raises(ValueError, match=r"transform: expected an array of shape \(5, 4, 4\)"):
        Sweep(PROFILE, lambda s: np.eye(4))
    with pytest.raises(ValueError, match="transform: expected affine"):
        Sweep(PROFILE, lambda s: np.broadcast_to(np.ones((4, 4)), s.shape + (4, 4)))
    with pytest.raises(ValueError, match="non-finite"):
        Sweep(PROFILE, lambda s: np.full(s.shape + (4, 4), np.nan))


def float_only_T(s):
    m = np.zeros(np.shape(s) + (4, 4))
    m[..., 0, 0] = m[..., 3, 3] = 1.0
    m[..., 1, 1] = m[..., 2, 2] = np.cos(s)
    m[..., 1, 2] = np.sin(s)
    m[..., 2, 1] = -np.sin(s)
    return m


def asarray_T(s):
    s = np.asarray(s)
    return helical_T(s)


def test_transform_that_drops_complex_part_is_reported_when_exact_is_required():
    sw = Sweep(PROFILE, float_only_T, require_exact=True)
    assert np.all(np.isfinite(sw.evaluate(0.5, 0.5)))
    with pytest.raises(ValueError, match="complex-step.*transform_derivative"):
        sw.derivatives(0.5, 0.5)


def test_transform_that_rejects_hyper_duals_is_reported_when_exact_is_required():
    sw = Sweep(PROFILE, asarray_T, require_exact=True)
    # the first derivative still works (complex step passes through np.asarray) ...
    with pytest.raises(ValueError, match="second derivative.*hyper-dual.*transform_derivative"):
        sw.derivatives(0.5, 0.5)


# -- named constructors ----------------------------------------------------------
def test_translation_sweep():
    sw = Sweep.translation(PROFILE, [1.0, -2.0, 10.0])
    t, s = np.array([0.0, 0.3, 1.0]), np.array([0.0, 0.6, 1.0])
    assert np.allclose(sw(t, s), PROFILE(t) + s[:, None] * [1.0, -2.0, 10.0], atol=1e-14)
    d = sw.derivatives(t, s)
    assert np.allclose(d.Qu, PROFILE.derivative(t), atol=1e-14)
    assert np.allclose(d.Qv, [1.0, -2.0, 10.0]) and np.all(d.Qvv == 0) and np.all(d.Quv == 0)
    assert sw.kind == "translation" and np.allclose(sw.params["vector"], [1, -2, 10])
    with pytest.raises(ValueError, match="vector: expected a non-zero"):
        Sweep.translation(PROFILE, [0, 0, 0])
    with pytest.raises(ValueError, match="vector"):
        Sweep.translation(PROFILE, [0, 1, 2, 3])


@settings(max_examples=25, deadline=None)
@given(point=st.lists(st.floats(-5, 5), min_size=3, max_size=3),
       direction=st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda d: np.linalg.norm(d) > 0.1),
       pitch=st.floats(-5, 5), turns=st.floats(0.25, 3))
def test_helical_sweep_against_scipy_rotation(point, direction, pitch, turns):
    sw = Sweep.helical(PROFILE, point, direction, pitch, turns)
    n = np.asarray(direction) / np.linalg.norm(direction)
    t = np.linspace(0, 1, 4)
    for s in (0.0, 0.37, 1.0):
        rot = Rotation.from_rotvec(2 * np.pi * turns * s * n)
        expect = point + rot.apply(PROFILE(t) - point) + pitch * turns * s * n
        assert np.allclose(sw(t, np.full(4, s)), expect, rtol=0, atol=1e-11)
    assert sw.kind == "helical" and sw.params["pitch"] == pitch and sw.params["turns"] == turns
    assert_derivatives_match_fd(sw, 0.5, 0.5, h=1e-3, rtol=1e-6)


def test_helical_bad_inputs():
    with pytest.raises(ValueError, match="axis_direction"):
        Sweep.helical(PROFILE, (0, 0, 0), (0, 0, 0), 1.0, 1.0)
    with pytest.raises(ValueError, match="turns"):
        Sweep.helical(PROFILE, (0, 0, 0), (1, 0, 0), 1.0, 0.0)
    with pytest.raises(ValueError, match="pitch"):
        Sweep.helical(PROFILE, (0, 0, 0), (1, 0, 0), "one", 1.0)


# -- PathSweep -------------------------------------------------------------------
HELIX = Helix(2.0, 0.5)


def test_frenet_frame_on_helix():
    prof = normal_plane_circle(HELIX, 0.3)
    ps = PathSweep(prof, HELIX, "frenet")
    t, s = np.linspace(0, 2 * np.pi, 5), np.linspace(0, 4, 6)
    T0, N0, B0 = (x[0] for x in helix_frames(HELIX, np.array([0.0])))
    T, N, B = helix_frames(HELIX, s)
    d = prof(t) - HELIX(0.0)
    expect = (HELIX(s)[None] + (d @ T0)[:, None, None] * T[None] + (d @ N0)[:, None, None] * N[None]
              + (d @ B0)[:, None, None] * B[None])
    assert np.allclose(ps.grid(t, s), expect, rtol=0, atol=1e-12)
    assert ps.kind == "path" and ps.frame == "frenet" and ps.path is HELIX and ps.profile is prof
    assert_derivatives_match_fd(ps, 1.0, 2.0, h=1e-3, rtol=1e-7)


def test_rmf_on_helix_matches_closed_form():
    """RMF along a helix: the normal turns against the Frenet normal at alpha' = -tau |C'| = -b / v."""
    prof = normal_plane_circle(HELIX, 0.3)
    ps = PathSweep(prof, HELIX, "rmf")
    t, s = np.linspace(0, 2 * np.pi, 5), np.linspace(0, 4, 13) + 0.0011
    s = s[s <= 4]
    T0, N0, B0 = (x[0] for x in helix_frames(HELIX, np.array([0.0])))
    T, N, B = helix_frames(HELIX, s)
    beta = -HELIX.b / np.hypot(HELIX.a, HELIX.b) * s
    cb, sb = np.cos(beta)[:, None], np.sin(beta)[:, None]
    d = prof(t) - HELIX(0.0)
    n_img, b_img = cb * N + sb * B, -sb * N + cb * B
    expect = (HELIX(s)[None] + (d @ T0)[:, None, None] * T[None] + (d @ N0)[:, None, None] * n_img[None]
              + (d @ B0)[:, None, None] * b_img[None])
    assert np.allclose(ps.grid(t, s), expect, rtol=0, atol=1e-12)
    assert_derivatives_match_fd(ps, 1.0, 2.0, h=1e-3, rtol=1e-7)


def test_tangent_frame_is_minimal_rotation_from_start_tangent():
    prof = normal_plane_circle(HELIX, 0.3)
    ps = PathSweep(prof, HELIX, "tangent")
    t = np.linspace(0, 2 * np.pi, 5)
    e0 = helix_frames(HELIX, np.array([0.0]))[0][0]
    for s in (0.3, 1.7, 3.9):
        e = helix_frames(HELIX, np.array([s]))[0][0]
        axis = np.cross(e0, e)
        rot = Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.arccos(np.clip(e0 @ e, -1, 1)))
        expect = HELIX(s) + rot.apply(prof(t) - HELIX(0.0))
        assert np.allclose(ps(t, np.full(5, s)), expect, rtol=0, atol=1e-12)
    assert_derivatives_match_fd(ps, 1.0, 2.0, h=1e-3, rtol=1e-7)


@pytest.mark.parametrize("frame", ["tangent", "frenet", "rmf"])
def test_profile_stays_normal_to_path_tangent(frame):
    prof = normal_plane_circle(HELIX, 0.3)
    ps = PathSweep(prof, HELIX, frame)
    t, s = np.linspace(0, 2 * np.pi, 9), np.linspace(0, 4, 17)
    e = helix_frames(HELIX, s)[0]
    q = ps.grid(t, s)
    d = ps.grid_derivatives(t, s)
    # section points lie in the plane through C(s) normal to e(s); section tangents are normal to e(s)
    assert np.abs(np.einsum("tsi,si->ts", q - HELIX(s)[None], e)).max() < 1e-12
    assert np.abs(np.einsum("tsi,si->ts", d.Qu, e)).max() < 1e-12
    # rigid frame: distance from the path point is the profile radius
    assert np.allclose(np.linalg.norm(q - HELIX(s)[None], axis=-1), 0.3, atol=1e-12)


def test_third_path_derivative_fallback_when_path_is_not_complex_safe():
    prof = normal_plane_circle(HELIX, 0.3)
    exact = PathSweep(prof, HELIX, "tangent")
    approx = PathSweep(prof, FloatOnlyHelix(2.0, 0.5), "tangent")
    t, s = np.linspace(0, 6, 4), np.array([0.0, 1.3, 4.0])
    for a, b in zip(exact.grid_derivatives(t, s), approx.grid_derivatives(t, s)):
        assert np.allclose(a, b, rtol=0, atol=1e-6)
    # everything except Q_ss is exact in both
    da, db = exact.grid_derivatives(t, s), approx.grid_derivatives(t, s)
    assert np.allclose(da.Qv, db.Qv, rtol=0, atol=1e-13)


def test_rmf_sample_count_controls_accuracy():
    prof = normal_plane_circle(HELIX, 0.3)
    coarse = PathSweep(prof, HELIX, "rmf", rmf_samples=9)
    fine = PathSweep(prof, HELIX, "rmf")
    t, s = np.array([0.0, 1.0]), np.array([3.9])
    err_c = np.abs(coarse.grid(t, s) - fine.grid(t, s)).max()
    # the coarse table is visibly less accurate, but the constraint (plane normal = tangent) holds exactly
    assert 1e-9 < err_c < 1e-3
    e = helix_frames(HELIX, s)[0]
    assert np.abs((coarse.grid(t, s) - HELIX(s)[None]) @ e[0]).max() < 1e-13


# -- PathSweep bad input -----------------------------------------------------------
class CubicPath(Curve):
    """C(s) = [s^3, 0, 0]: the tangent vanishes at s = 0."""

    max_derivative = 3

    @property
    def domain(self):
        return (0.0, 1.0)

    def _evaluate(self, s):
        return np.stack([s ** 3, 0 * s, 0 * s], -1)

    def _derivative(self, s, n):
        return np.stack([[3 * s ** 2, 6 * s, 6 + 0 * s][n - 1], 0 * s, 0 * s], -1)


SQUARE_X0 = Polyline([[0, -1, 1], [0, -1, -1], [0, 1, -1], [0, 1, 1]], closed=True)


def test_path_sweep_bad_inputs():
    with pytest.raises(ValueError, match="frame"):
        PathSweep(SQUARE_X0, Line([0, 0, 0], [1, 0, 0]), "bishop")
    with pytest.raises(ValueError, match="path: expected a parasurf Curve"):
        PathSweep(SQUARE_X0, [[0, 0, 0], [1, 0, 0]])
    with pytest.raises(ValueError, match="profile: expected a parasurf Curve"):
        PathSweep("square", Line([0, 0, 0], [1, 0, 0]))
    with pytest.raises(ValueError, match="path: expected a non-vanishing tangent"):
        PathSweep(SQUARE_X0, CubicPath())
    with pytest.raises(ValueError, match="frenet.*non-zero curvature"):
        PathSweep(SQUARE_X0, Line([0, 0, 0], [5, 0, 0]), "frenet")
    # a planar profile in the wrong plane (normal y, path tangent x)
    with pytest.raises(ValueError, match="profile: expected a curve in the plane through the path start point"):
        PathSweep(Polyline([[-1, 0, 1], [-1, 0, -1], [1, 0, -1]]), Line([0, 0, 0], [5, 0, 0]))
    # right normal, but the plane misses the start point
    with pytest.raises(ValueError, match="profile: expected a curve in the plane through the path start point"):
        PathSweep(SQUARE_X0, Line([1, 0, 0], [5, 0, 0]))
    # not planar at all
    with pytest.raises(ValueError, match="profile: expected a planar curve"):
        PathSweep(Polyline([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]]), Line([0, 0, 0], [5, 0, 0]))
    # the tangent frame cannot follow a U-turn
    u_turn = Ellipse(1.0, 1.0, t_range=(0.0, 1.1 * np.pi))
    with pytest.raises(ValueError, match="tangent reverses"):
        PathSweep(Line([1.0, 0.0, -0.5], [1.5, 0.0, 0.5]), u_turn, "tangent")
    with pytest.raises(ValueError, match="rmf_samples"):
        PathSweep(SQUARE_X0, Line([0, 0, 0], [5, 0, 0]), "rmf", rmf_samples=2)


def test_rmf_and_tangent_follow_a_straight_path():
    line = Line([0, 0, 0], [5, 0, 0])
    for frame in ("tangent", "rmf"):
        ps = PathSweep(SQUARE_X0, line, frame)
        t, s = np.linspace(0, 4, 9), np.linspace(0, 1, 5)
        expect = SQUARE_X0(t)[:, None] + 5 * s[None, :, None] * [1, 0, 0]
        assert np.allclose(ps.grid(t, s), expect, rtol=0, atol=1e-13)


def test_path_sweeps_along_project_curves_match_fd():
    """Paths of the curves module: an elliptic arc (2 exact orders) and a cubic B-spline (3)."""
    from parasurf.analytic.splines import BSplineCurve

    arc = Ellipse(3.0, 2.0, t_range=(0.0, 2.0))                  # start [3 0 0], tangent +y
    circle_xz = Ellipse(0.4, 0.4).transform(np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, 1, 0, 0], [3, 0, 0, 1]]))
    for frame in ("tangent", "frenet", "rmf"):
        ps = PathSweep(circle_xz, arc, frame)
        assert_derivatives_match_fd(ps, 1.0, 1.0, h=1e-3, rtol=1e-7)
    spl = BSplineCurve([[0, 0, 0], [1, 0, 0], [2, 1, 0.5], [3, 1, 2], [4, 0, 2]])   # start tangent +x
    square = SQUARE_X0.transform(np.diag([1.0, 0.2, 0.2, 1.0]))
    for frame in ("tangent", "rmf"):
        ps = PathSweep(square, spl, frame)
        assert_derivatives_match_fd(ps, 0.5, 0.9, h=1e-3, rtol=1e-7)
        assert ps.domain == (square.domain, spl.domain)


def test_translation_sweep_derivatives_match_fd():
    assert_derivatives_match_fd(Sweep.translation(PROFILE, [1.0, 2.0, 3.0]), 0.5, 0.5)


# -- the hyper-dual numbers behind the exact second derivative ------------------------
def _hd_cases():
    s2 = lambda s: 1 - s * s / 4  # noqa: E731
    return [
        (lambda s: np.sin(2 * s), lambda s: 2 * np.cos(2 * s), lambda s: -4 * np.sin(2 * s)),
        (lambda s: np.cos(s), lambda s: -np.sin(s), lambda s: -np.cos(s)),
        (lambda s: np.tan(s), lambda s: 1 / np.cos(s) ** 2, lambda s: 2 * np.tan(s) / np.cos(s) ** 2),
        (lambda s: np.arctan(s), lambda s: 1 / (1 + s * s), lambda s: -2 * s / (1 + s * s) ** 2),
        (lambda s: np.arcsin(s / 2), lambda s: 0.5 / np.sqrt(s2(s)), lambda s: s / 8 / s2(s) ** 1.5),
        (lambda s: np.arccos(s / 2), lambda s: -0.5 / np.sqrt(s2(s)), lambda s: -s / 8 / s2(s) ** 1.5),
        (lambda s: np.exp(3 * s), lambda s: 3 * np.exp(3 * s), lambda s: 9 * np.exp(3 * s)),
        (lambda s: np.log(s + 2), lambda s: 1 / (s + 2), lambda s: -1 / (s + 2) ** 2),
        (lambda s: np.sqrt(s + 2), lambda s: 0.5 / np.sqrt(s + 2), lambda s: -0.25 / (s + 2) ** 1.5),
        (lambda s: (s + 2) ** 2.5, lambda s: 2.5 * (s + 2) ** 1.5, lambda s: 3.75 * (s + 2) ** 0.5),
        (lambda s: 1 / (1 + s * s), lambda s: -2 * s / (1 + s * s) ** 2, lambda s: (6 * s * s - 2) / (1 + s * s) ** 3),
        (lambda s: np.hypot(s, 2.0), lambda s: s / np.sqrt(s * s + 4), lambda s: 4 / (s * s + 4) ** 1.5),
        (lambda s: np.square(s) - s / 3, lambda s: 2 * s - 1 / 3, lambda s: 2 + 0 * s),
        (lambda s: np.tanh(s), lambda s: 1 - np.tanh(s) ** 2, lambda s: -2 * np.tanh(s) * (1 - np.tanh(s) ** 2)),
        (lambda s: np.cosh(s) * np.sinh(s), lambda s: np.cosh(2 * s), lambda s: 2 * np.sinh(2 * s)),
    ]


@pytest.mark.parametrize("case", range(15))
def test_hyper_dual_functions_are_exact(case):
    from parasurf.analytic._autodiff import HyperDual

    f, f1, f2 = _hd_cases()[case]
    s = np.linspace(-1.2, 1.2, 11)
    out = f(HyperDual(s, np.ones_like(s), np.ones_like(s), np.zeros_like(s)))
    assert np.allclose(out.a, f(s), rtol=1e-14, atol=1e-14)
    assert np.allclose(out.b, f1(s), rtol=1e-13, atol=1e-13) and np.array_equal(out.b, out.c)
    assert np.allclose(out.d, f2(s), rtol=1e-12, atol=1e-12)


def test_hyper_dual_arctan2_in_every_quadrant():
    from parasurf.analytic._autodiff import HyperDual

    s = np.linspace(-3.1, 3.1, 25)
    x = HyperDual(s, np.ones_like(s), np.ones_like(s), np.zeros_like(s))
    out = np.arctan2(2 * np.sin(x), 2 * np.cos(x))      # = s
    assert np.allclose(out.a, s, atol=1e-14) and np.allclose(out.b, 1.0, atol=1e-14)
    assert np.allclose(out.d, 0.0, atol=1e-13)
    # item assignment, stacking and broadcasting helpers used by transforms
    m = np.zeros_like(x)
    m[3:5] = x[3:5] * 2
    assert np.allclose(m.b[3:5], 2.0) and np.all(m.b[:3] == 0)
    st_ = np.stack([x, np.ones_like(x)], -1)
    assert st_.shape == (25, 2) and np.all(st_.d == 0)
    assert np.moveaxis(np.expand_dims(x, 0), 0, -1).shape == (25, 1)
    with pytest.raises(TypeError):
        float(x)


def circle_in_normal_plane(path, rho):
    c0 = path.evaluate(path.domain[0])
    e0 = path.derivative(path.domain[0])
    e0 = e0 / np.linalg.norm(e0)
    x = np.cross(e0, np.eye(3)[int(np.argmin(np.abs(e0)))])
    x /= np.linalg.norm(x)
    y = np.cross(e0, x)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3], m[3, :3] = x, y, e0, c0
    return Ellipse(rho, rho).transform(m)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from(["tangent", "frenet", "rmf"]))
def test_random_spline_paths_keep_the_profile_normal_on_the_tangent(seed, frame):
    from parasurf.analytic.splines import BSplineCurve

    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.normal(size=(6, 3)) + [1.5, 0, 0], axis=0)   # a wandering, mostly forward path
    path = BSplineCurve(pts)
    prof = circle_in_normal_plane(path, 0.1)
    try:
        ps = PathSweep(prof, path, frame)
    except ValueError as exc:   # tangent reversal (tangent frame) or an inflection (frenet): documented refusals
        assert "tangent reverses" in str(exc) or "non-zero curvature" in str(exc)
        return
    (t0, t1), (s0, s1) = ps.domain
    ts, ss = np.linspace(t0, t1, 7), np.linspace(s0, s1, 23)
    e = path.derivative(ss)
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    off = ps.grid(ts, ss) - path(ss)[None]
    assert np.abs(np.einsum("tsi,si->ts", off, e)).max() < 1e-12
    assert np.allclose(np.linalg.norm(off, axis=-1), 0.1, atol=1e-12)
    assert np.allclose(ps.grid(ts, ss[:1])[:, 0], prof(ts), atol=1e-12)   # s0: the profile itself


@pytest.mark.parametrize("frame", ["tangent", "frenet", "rmf"])
def test_path_sweep_grid_equals_pointwise(frame):
    ps = PathSweep(normal_plane_circle(HELIX, 0.3), HELIX, frame)
    ts, ss = np.linspace(0, 2 * np.pi, 6), np.linspace(0, 4, 9)
    tt, sg = np.meshgrid(ts, ss, indexing="ij")
    assert np.allclose(ps.grid(ts, ss), ps(tt, sg), rtol=0, atol=1e-13)
    for a, b in zip(ps.grid_derivatives(ts, ss), ps.derivatives(tt, sg)):
        assert a.shape == (6, 9, 3)
        assert np.allclose(a, b, rtol=0, atol=1e-12)
