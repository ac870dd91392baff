"""Curve/Surface.breakpoints() and extent(): expected values written from the constructions."""
from __future__ import annotations

import math

import numpy as np
import pytest

from parasurf.analytic import extent
from parasurf.analytic.curves import Ellipse, Line, Polyline
from parasurf.analytic.splines import BezierCurve, BSplineCurve
from parasurf.analytic.surfaces.coons import LinearCoons
from parasurf.analytic.surfaces.patches import BezierSurface, BSplineSurface
from parasurf.analytic.surfaces.quadrics import Cylinder, Sphere, Torus
from parasurf.analytic.surfaces.revolution import Revolution
from parasurf.analytic.surfaces.ruled import Bilinear, Ruled
from parasurf.analytic.surfaces.sweep import PathSweep, Sweep


def test_curve_breakpoints():
    assert np.array_equal(Polyline([[0, 0], [1, 0], [1, 1], [0, 1]]).breakpoints(), [1.0, 2.0])
    assert np.array_equal(Polyline([[0, 0], [1, 0], [1, 1]], closed=True).breakpoints(), [1.0, 2.0])
    assert Line([0, 0, 0], [1, 0, 0]).breakpoints().size == 0
    assert Ellipse(2, 1).breakpoints().size == 0
    # a double knot at 1 (C1 there) and a simple one at 2 (C2): each once
    spl = BSplineCurve(np.arange(21.0).reshape(7, 3), 3, [0, 0, 0, 0, 1, 1, 2, 3, 3, 3, 3])
    assert np.array_equal(spl.breakpoints(), [1.0, 2.0])
    assert BezierCurve([[0, 0], [1, 2], [3, 0]]).breakpoints().size == 0
    moved = Polyline([[0, 0], [1, 0], [1, 1]]).transform(np.diag([2.0, 1, 1, 1])).transform(np.eye(4))
    assert np.array_equal(moved.breakpoints(), [1.0])
    ellipse_moved = Ellipse(1, 1).transform(np.eye(4))
    assert ellipse_moved.breakpoints().size == 0


def test_surface_breakpoints():
    net = np.zeros((6, 5, 3))
    net[..., 0], net[..., 1] = np.meshgrid(np.arange(6.0), np.arange(5.0), indexing="ij")
    bs = BSplineSurface(net, 2, 2, [0, 0, 0, 1, 1, 2, 3, 3, 3], [0, 0, 0, 0.5, 0.5, 1, 1, 1])
    bu, bv = bs.breakpoints()
    assert np.array_equal(bu, [1.0, 2.0]) and np.array_equal(bv, [0.5])
    assert all(b.size == 0 for b in BezierSurface(net[:3, :3]).breakpoints())
    assert all(b.size == 0 for b in Sphere(1.0).breakpoints())
    # revolution: the polyline profile's vertices, and where it crosses the axis (t = 1.5)
    prof = Polyline([[0, 1, 0], [1, 1, 0], [2, -1, 0]])
    bu, bv = Revolution(prof).breakpoints()
    assert np.allclose(bu, [1.0, 1.5], rtol=0, atol=1e-12) and bv.size == 0
    # sweeps: the profile's in t; a path sweep adds the path's in s
    sq = Polyline([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], closed=True)
    assert np.array_equal(Sweep.translation(sq, [1, 0, 0]).breakpoints()[0], [1.0, 2.0, 3.0])
    path = Polyline([[0, 0.5, 0.5], [2, 0.5, 0.5], [3, 0.5, 0.5]])
    bt, bs_ = PathSweep(sq, path).breakpoints()
    assert np.array_equal(bt, [1.0, 2.0, 3.0]) and np.array_equal(bs_, [1.0])
    # ruled and Coons: the curves' breakpoints mapped onto [0, 1]
    c0 = Polyline([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])          # domain [0, 3]: 1/3, 2/3
    c1 = Polyline([[0, 1, 0], [1.5, 1, 0], [3, 1, 0]])                   # domain [0, 2]: 1/2
    bu, bv = Ruled(c0, c1).breakpoints()
    assert bu.size == 0 and np.allclose(bv, [1 / 3, 1 / 2, 2 / 3], rtol=0, atol=1e-15)
    lc = LinearCoons(c0, c1.transform(np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])),
                     Line([0, 0, 0], [0, 1, 0]), Line([3, 0, 0], [3, 1, 0]))
    bu, bv = lc.breakpoints()
    assert np.allclose(bu, [1 / 3, 1 / 2, 2 / 3], rtol=0, atol=1e-15) and bv.size == 0
    # a moved surface keeps its base's
    assert np.allclose(Revolution(prof).transform(np.eye(4)).breakpoints()[0], [1.0, 1.5], atol=1e-12)


def _bezier(points):
    return BezierCurve(np.asarray(points, dtype=float))


@pytest.mark.parametrize("t0", [0.3, 0.5, 0.7182818284590452])
def test_axis_touch_of_a_line_through_the_axis(t0):
    # y(t) = t - t0 about the x axis: rho = |t - t0| is zero at t0 alone
    rev = Revolution(_bezier([[0, -t0, 0], [1, 1 - t0, 0]]))
    touches = rev.axis_touches()
    assert touches.shape == (1,) and abs(touches[0] - t0) <= 4e-16


def test_axis_touch_off_the_profile_plane_and_a_tilted_axis():
    # the axis through a = (1, 2, 3) along d; the profile passes through a + 2 d at t = 0.25
    # (a cubic whose other points keep away from the axis)
    a, d = np.array([1.0, 2.0, 3.0]), np.array([1.0, -2.0, 0.5]) / math.sqrt(5.25)
    e = np.cross(d, [0.0, 0.0, 1.0])
    e /= np.linalg.norm(e)
    t = np.array([0.0, 1 / 3, 2 / 3, 1.0])
    # a curve with P(0.25) = a + 2 d and rho(t) = 3 |t - 0.25| along e (a cubic Bezier for it)
    line = [a + 2 * d + (ti - 0.25) * (3 * e + d) for ti in t]   # a straight profile, as a cubic
    rev = Revolution(_bezier(line), axis_point=a, axis_direction=d)
    touches = rev.axis_touches()
    assert touches.shape == (1,) and abs(touches[0] - 0.25) <= 1e-15
    # a profile that stays 0.5 away from the same axis: no touch
    far = [a + (ti - 0.25) * d + 0.5 * e + ti * (1 - ti) * np.cross(d, e) for ti in t]
    assert Revolution(_bezier(far), axis_point=a, axis_direction=d).axis_touches().size == 0


def test_axis_touch_where_the_profile_is_tangent_to_the_axis():
    # y(t) = (t - 0.3)^2: rho^2 = (t - 0.3)^4, a triple zero of d(rho^2)/dt; found to the
    # precision such a zero allows (rho itself is (t - 0.3)^2 <= 1e-9 of the size)
    rev = Revolution(_bezier([[0, 0.09, 0], [0.5, -0.21, 0], [1, 0.49, 0]]))
    touches = rev.axis_touches()
    assert touches.shape == (1,) and abs(touches[0] - 0.3) <= 1e-5


def test_axis_touches_are_found_once_and_again_for_a_new_profile():
    rev = Revolution(_bezier([[0, -0.3, 0], [1, 0.7, 0]]))
    first = rev.axis_touches()
    first[:] = -1.0                                   # the caller's copy, not the kept one
    assert np.allclose(rev.axis_touches(), [0.3], rtol=0, atol=4e-16)
    rev.profile = _bezier([[0, -0.6, 0], [1, 0.4, 0]])
    assert np.allclose(rev.axis_touches(), [0.6], rtol=0, atol=4e-16)
    rev.axis_point = np.array([0.0, 0.1, 0.0])        # the axis moved up: y - 0.1 = t - 0.7
    assert np.allclose(rev.axis_touches(), [0.7], rtol=0, atol=4e-16)


def test_extent_is_the_bounding_box_diagonal():
    assert Sphere(2.0).extent() == pytest.approx(4 * math.sqrt(3), rel=1e-15)
    # torus about x: x in [h - a, h + a], y, z in [-(k + b), k + b]
    assert Torus(1.0, 3.0, 0.5, 1.0).extent() == pytest.approx(math.sqrt(1.0 + 2 * 8.0 ** 2), rel=1e-15)
    assert Cylinder(1.0, 4.0).extent() == pytest.approx(math.sqrt(16 + 8), rel=1e-15)
    assert extent(Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0])) == pytest.approx(math.sqrt(2), rel=1e-15)
    assert Line([0, 0, 0], [3, 4, 0]).extent() == 5.0
    with pytest.raises(ValueError, match="shape: expected a parasurf Curve or Surface"):
        extent(np.zeros(3))


def test_extent_sees_a_corner_off_the_uniform_grid():
    # the spike vertex sits at t = 1 of [0, 3]: not on 65 uniform samples, but a breakpoint
    spike = Polyline([[0, 0, 0], [1, 10, 0], [2, 0, 0], [3, 0, 0]])
    sw = Sweep.translation(spike, [0, 0, 1])
    assert sw.extent() == pytest.approx(math.sqrt(9 + 100 + 1), rel=1e-15)
    assert spike.extent() == pytest.approx(math.sqrt(9 + 100), rel=1e-15)


@pytest.mark.parametrize("surface", [Sphere(1.5), Torus(0.0, 2.0, 1.0, 0.5), Cylinder(0.5, 2.0),
                                     Revolution(Polyline([[0, 1, 0], [1, 2, 0], [2, 0.5, 0]]), angle=2.0),
                                     Bilinear([0, 0, 0], [0, 1, 1], [1, 0, 1], [1, 1, -1])],
                         ids=["sphere", "torus", "cylinder", "polyline-revolution", "bilinear"])
def test_extent_is_at_least_the_coarser_grids_used_before(surface):
    """brep's 33 x 33 and differential's 17 x 17 grids lie inside extent()'s, so it is never smaller."""
    (u0, u1), (v0, v1) = surface.domain
    for n in (17, 33):
        p = surface.grid(np.linspace(u0, u1, n), np.linspace(v0, v1, n)).reshape(-1, 3)
        assert surface.extent() >= float(np.linalg.norm(p.max(0) - p.min(0)))
