"""Surfaces of revolution: Eq. 6-1, exact derivatives (Eq. 6-11, 6-12), grids, partial angles,
arbitrary axes (Eq. 6-9) and the text's matrix form, bad input."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from parasurf.analytic import transforms as T
from parasurf.analytic.curves import Ellipse, HermiteCubic, Line, ParabolicBlend, Polyline
from parasurf.analytic.surfaces.revolution import Revolution, axis_alignment, matrix_form_point, s_matrix

_FD1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])


def fd(f, x, h=1e-3):
    """8th-order central difference of f at x (f returns (..., 3))."""
    return np.tensordot(_FD1, np.stack([f(x + k * h) for k in range(-4, 5)]), axes=(0, 0)) / h


def rodrigues(point, axis_point, axis_direction, phi):
    """Naive reference: rotate one point right-handed about the axis (column-vector Rodrigues)."""
    n = np.asarray(axis_direction, float) / np.linalg.norm(axis_direction)
    v = np.asarray(point, float) - axis_point
    c, s = np.cos(phi), np.sin(phi)
    return axis_point + v * c + np.cross(n, v) * s + n * np.dot(n, v) * (1 - c)


rng = np.random.default_rng(11)
SURFACES = {
    "cone_x": Revolution(Line([1, 1, 0], [6, 2, 0])),
    "blend_x": Revolution(ParabolicBlend([0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0])),
    "hermite_skew": Revolution(HermiteCubic(*rng.normal(size=(4, 3))), axis_point=rng.normal(size=3),
                               axis_direction=rng.normal(size=3), angle=4.0),
    "ellipse_tilted": Revolution(Ellipse(5, 1).transform(T.rotate_z(np.pi / 4) @ T.translate(3, 7, -2)),
                                 axis_point=(1, 2, 3), axis_direction=(1, 0, -1)),
    "arc_y": Revolution(Ellipse(1, 2, t_range=(-1.0, 1.0), center=(3, 0, 0)), axis_direction=(0, 1, 0),
                        angle=np.pi / 2),
}


def params(s, n_t=5, n_phi=6, margin=0.01):
    (t0, t1), (p0, p1) = s.domain
    return np.linspace(t0 + margin, t1 - margin, n_t), np.linspace(p0 + margin, p1 - margin, n_phi)


def test_eq_6_1_closed_form_about_x():
    prof = Ellipse(2.0, 0.5, t_range=(0.0, np.pi), center=(1, 3, 0))
    s = Revolution(prof)
    t = np.linspace(0, np.pi, 7)[:, None]
    phi = np.linspace(0, 2 * np.pi, 9)[None, :]
    x, y = 1 + 2.0 * np.cos(t), 3 + 0.5 * np.sin(t)
    expected = np.stack(np.broadcast_arrays(x, y * np.cos(phi), y * np.sin(phi)), axis=-1)
    np.testing.assert_allclose(s.evaluate(t, phi), expected, rtol=0, atol=1e-14)


def test_phi_zero_is_the_profile_and_right_handed():
    prof = Line([1, 0, 0], [1, 0, 2])
    s = Revolution(prof, axis_direction=(0, 0, 1))
    np.testing.assert_allclose(s.evaluate(0.5, 0.0), prof.evaluate(0.5), atol=1e-15)
    # right-handed about +z: +x goes to +y after a quarter turn
    np.testing.assert_allclose(s.evaluate(0.0, np.pi / 2), [0, 1, 0], atol=1e-15)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_points_match_naive_rodrigues(name):
    s = SURFACES[name]
    ts, phis = params(s)
    got = s.grid(ts, phis)
    for i, t in enumerate(ts):
        p = s.profile.evaluate(t)
        for j, phi in enumerate(phis):
            np.testing.assert_allclose(got[i, j], rodrigues(p, s.axis_point, s.axis_direction, phi),
                                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_derivatives_match_finite_differences(name):
    s = SURFACES[name]
    ts, phis = params(s, margin=0.02)
    t, phi = np.meshgrid(ts, phis, indexing="ij")
    d = s.derivatives(t, phi)
    scale = max(1.0, float(np.max(np.abs(s.evaluate(t, phi)))))
    tol = 1e-8 * scale
    np.testing.assert_allclose(d.Qu, fd(lambda x: s.evaluate(x, phi), t), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Qv, fd(lambda x: s.evaluate(t, x), phi), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Quu, fd(lambda x: s.derivatives(x, phi).Qu, t), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Quv, fd(lambda x: s.derivatives(t, x).Qu, phi), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Quv, fd(lambda x: s.derivatives(x, phi).Qv, t), rtol=0, atol=tol)
    np.testing.assert_allclose(d.Qvv, fd(lambda x: s.derivatives(t, x).Qv, phi), rtol=0, atol=tol)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_grid_equals_evaluate_on_meshgrid(name):
    s = SURFACES[name]
    ts, phis = params(s, 4, 7, margin=0.0)
    t, phi = np.meshgrid(ts, phis, indexing="ij")
    np.testing.assert_allclose(s.grid(ts, phis), s.evaluate(t, phi), rtol=0, atol=1e-13)
    g = s.grid_derivatives(ts, phis)
    d = s.derivatives(t, phi)
    for a, b in zip(g, d):
        assert a.shape == (4, 7, 3)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)


def test_normal_is_cross_product_eq_6_13():
    s = SURFACES["hermite_skew"]
    ts, phis = params(s)
    t, phi = np.meshgrid(ts, phis, indexing="ij")
    qt = fd(lambda x: s.evaluate(x, phi), t)
    qp = fd(lambda x: s.evaluate(t, x), phi)
    n = np.cross(qt, qp)
    np.testing.assert_allclose(s.normal(t, phi, unit=False), n, rtol=0, atol=1e-8 * np.abs(n).max())
    np.testing.assert_allclose(np.linalg.norm(s.normal(t, phi), axis=-1), 1.0, atol=1e-14)


def test_partial_angle_domain_and_end():
    prof = Line([0, 1, 0], [2, 1.5, 0])
    s = Revolution(prof, angle=np.pi / 3)
    assert s.domain == ((0.0, 1.0), (0.0, np.pi / 3))
    assert not s.is_full_turn and Revolution(prof).is_full_turn
    np.testing.assert_allclose(s.evaluate(1.0, np.pi / 3), [2, 1.5 * 0.5, 1.5 * np.sqrt(3) / 2], atol=1e-15)
    with pytest.raises(ValueError, match="^phi:"):
        s.evaluate(0.5, 1.1)
    with pytest.raises(ValueError, match="^t:"):
        s.grid([0.0, 1.5], [0.0])


def test_rotation_preserves_axial_coordinate_and_radius():
    s = SURFACES["hermite_skew"]
    ts, phis = params(s, 6, 8)
    q = s.grid(ts, phis)
    p = s.profile.evaluate(ts)
    n = s.axis_direction
    rel_q = q - s.axis_point
    rel_p = p - s.axis_point
    ax_q, ax_p = rel_q @ n, rel_p @ n
    np.testing.assert_allclose(ax_q, np.broadcast_to(ax_p[:, None], ax_q.shape), atol=1e-12)
    rad_q = np.linalg.norm(rel_q - ax_q[..., None] * n, axis=-1)
    rad_p = np.linalg.norm(rel_p - ax_p[..., None] * n, axis=-1)
    np.testing.assert_allclose(rad_q, np.broadcast_to(rad_p[:, None], rad_q.shape), atol=1e-12)


def test_arbitrary_axis_equals_moved_x_axis_revolution():
    prof = ParabolicBlend([0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0])
    base = Revolution(prof)
    m = T.rotate_x(0.3) @ T.rotate_y(-1.1) @ T.rotate_z(2.0) @ T.translate(4, -2, 7)
    assert T.is_rigid(m)
    moved = Revolution(prof.transform(m), axis_point=T.apply_points(np.zeros(3), m),
                       axis_direction=T.apply_vectors([1.0, 0, 0], m))
    ts, phis = np.linspace(0, 1, 6), np.linspace(0, 2 * np.pi, 7)
    np.testing.assert_allclose(moved.grid(ts, phis), base.transform(m).grid(ts, phis), atol=1e-12)
    for a, b in zip(moved.grid_derivatives(ts, phis), base.transform(m).grid_derivatives(ts, phis)):
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_s_matrix_and_derivatives():
    phi = np.array([0.0, 0.4, 2.0])
    s = s_matrix(phi)
    assert s.shape == (3, 4, 4)
    np.testing.assert_allclose(s[1], [[1, 0, 0, 0], [0, np.cos(0.4), np.sin(0.4), 0], [0, 0, 0, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(s_matrix(phi, 1), fd(lambda x: s_matrix(x), phi, 1e-3),
                               atol=1e-11)
    np.testing.assert_allclose(s_matrix(phi, 2), fd(lambda x: s_matrix(x, 1), phi, 1e-3), atol=1e-11)
    # Eq. 6-7 with [S]: the homogeneous profile row times [S] is Eq. 6-1
    prof = Line([1, 1, 0], [6, 2, 0])
    row = np.concatenate([prof.evaluate(0.3), [1.0]])
    np.testing.assert_allclose(matrix_form_point(row, 1.2)[:3], Revolution(prof).evaluate(0.3, 1.2), atol=1e-15)


@pytest.mark.parametrize("direction", [(1, 0, -1), (0.2, -0.7, 0.4), (1, 0, 0), (-1, 0, 0), (0, 0, 1)])
def test_axis_alignment_chain(direction):
    a0 = np.array([0.5, 10, -3])
    al = axis_alignment(a0, direction)
    n = np.asarray(direction, float) / np.linalg.norm(direction)
    for m in (al.Tr @ al.Rx @ al.Ry, al.M1, al.M2, al.M2_inv):
        assert np.allclose(m[:, 3], [0, 0, 0, 1])
    assert T.is_rigid(al.M1) and T.is_rigid(al.M2)
    np.testing.assert_allclose(T.apply_points(a0, al.M2), 0.0, atol=1e-14)
    np.testing.assert_allclose(T.apply_vectors(n, al.M1), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(T.apply_vectors(n, al.M2), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(al.M2 @ al.M2_inv, np.eye(4), atol=1e-14)
    # the chain form of Eq. 6-9 and the direct Rodrigues form give the same surface
    prof_local = Ellipse(2, 0.5, center=(3, 4, 0))
    h = 1.7
    placement = al.placement(h)
    direct = Revolution(prof_local.transform(placement), axis_point=a0, axis_direction=direction)
    t = np.linspace(0, 2 * np.pi, 5)[:, None]
    phi = np.linspace(0, 2 * np.pi, 6)[None, :]
    pts = prof_local.evaluate(t)
    row = np.concatenate([pts, np.ones(pts.shape[:-1] + (1,))], axis=-1)
    chain = matrix_form_point(row, phi, placement)
    np.testing.assert_allclose(chain[..., 3], 1.0, atol=1e-15)
    np.testing.assert_allclose(chain[..., :3], direct.evaluate(t, phi), atol=1e-12)


def test_polyline_profile_grid():
    s = Revolution(Polyline([[0, 0], [1, 0], [1, 2], [0, 2]]), axis_direction=(0, 1, 0))
    q = s.grid([0.0, 1.0, 1.5, 3.0], np.linspace(0, 2 * np.pi, 5))
    np.testing.assert_allclose(np.hypot(q[..., 0], q[..., 2]), np.array([0, 1, 1, 0])[:, None] * np.ones(5),
                               atol=1e-15)


def test_inputs_not_mutated():
    ap = np.array([1.0, 2.0, 3.0])
    ad = np.array([0.0, 0.0, 2.0])
    s = Revolution(Line([2, 0, 0], [2, 0, 1]), axis_point=ap, axis_direction=ad)
    assert ap.tolist() == [1.0, 2.0, 3.0] and ad.tolist() == [0.0, 0.0, 2.0]
    np.testing.assert_allclose(s.axis_direction, [0, 0, 1])


@pytest.mark.parametrize("kwargs, name", [
    (dict(profile="not a curve"), "profile"),
    (dict(axis_direction=(0, 0, 0)), "axis_direction"),
    (dict(axis_direction=(1, np.nan, 0)), "axis_direction"),
    (dict(axis_point=(1, np.inf, 0)), "axis_point"),
    (dict(angle=0.0), "angle"),
    (dict(angle=-1.0), "angle"),
    (dict(angle=7.0), "angle"),
    (dict(angle=np.nan), "angle"),
    (dict(angle="2pi"), "angle"),
])
def test_bad_input_names_parameter(kwargs, name):
    args = dict(profile=Line([0, 1, 0], [1, 1, 0]))
    args.update(kwargs)
    with pytest.raises(ValueError, match=rf"^{name}:"):
        Revolution(**args)


def test_bad_helper_input():
    with pytest.raises(ValueError, match="^derivative:"):
        s_matrix(0.1, 3)
    with pytest.raises(ValueError, match="^phi:"):
        s_matrix(np.nan)
    with pytest.raises(ValueError, match="^axis_direction:"):
        axis_alignment((0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError, match="^tng:"):
        matrix_form_point([1, 2, 3], 0.1)


# ---------------------------------------------------------------- properties (hypothesis)
_coords = arrays(np.float64, 3, elements=st.floats(-10, 10, allow_nan=False, allow_infinity=False))


@settings(max_examples=60, deadline=None)
@given(p=arrays(np.float64, (4, 3), elements=st.floats(-10, 10)), a0=_coords, n=_coords,
       phi1=st.floats(0, np.pi), phi2=st.floats(0, np.pi), t=st.floats(0, 1))
def test_rotation_group_and_isometry(p, a0, n, phi1, phi2, t):
    if np.linalg.norm(n) < 1e-3 or np.linalg.norm(p[1] - p[0]) < 1e-6:
        return
    s = Revolution(HermiteCubic(*p), axis_point=a0, axis_direction=n)
    q1 = s.evaluate(t, phi1)
    q12 = s.evaluate(t, phi1 + phi2)
    # turning Q(t, phi1) by phi2 (naive reference) lands on Q(t, phi1 + phi2)
    np.testing.assert_allclose(rodrigues(q1, s.axis_point, s.axis_direction, phi2), q12, rtol=0, atol=1e-10)
    # rigid: distances between surface points on one circle of latitude are chords 2 r sin(dphi / 2)
    base = s.profile.evaluate(t) - s.axis_point
    r = np.linalg.norm(base - (base @ s.axis_direction) * s.axis_direction)
    assert np.linalg.norm(q12 - s.evaluate(t, phi2)) == pytest.approx(2 * r * np.sin(phi1 / 2), abs=1e-10)
