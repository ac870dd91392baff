"""Tests of parasurf.analytic.solids: volume and area of capped, swept and thickened solids.

Every expected value is an independent closed form written here (sphere and torus shells,
cylinder walls, Pappus, the frustum formula, pi r^2 L for tubes, area x t for a plate), never
taken from the code under test. The side of a thickened sheet is decided in each test from
the surface's own normal, so the expectations do not assume the module's sign convention.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from parasurf.analytic import measure, transforms
from parasurf.analytic.base import Curve
from parasurf.analytic.curves import Ellipse, Line, Polyline
from parasurf.analytic.solids import SolidMeasures, solid_measures
from parasurf.analytic.splines import BSplineCurve
from parasurf.analytic.surfaces.quadrics import Cone, Cylinder, HyperboloidOneSheet, Sphere, Torus
from parasurf.analytic.surfaces.revolution import Revolution
from parasurf.analytic.surfaces.ruled import Bilinear, Ruled
from parasurf.analytic.surfaces.sweep import PathSweep, Sweep

PI = math.pi
REL = 1e-12


class Helix(Curve):
    """C(s) = [a cos s, a sin s, b s], s in [0, s_max], exact derivatives to order 4."""

    max_derivative = 4

    def __init__(self, a, b, s_max):
        self.a, self.b, self.s_max = a, b, s_max

    @property
    def domain(self):
        return (0.0, self.s_max)

    def _evaluate(self, s):
        return self._derivative(s, 0)

    def _derivative(self, s, n):
        c, sn = np.cos(s), np.sin(s)
        xy = [(c, sn), (-sn, c), (-c, -sn), (sn, -c), (c, sn)][n]
        z = self.b * s if n == 0 else (self.b + 0 * s if n == 1 else 0 * s)
        return np.stack([self.a * xy[0], self.a * xy[1], z], -1)


class Loop(Curve):
    """A closed non-planar loop; sin(k s + phase) terms, exact derivatives to order 3.

    [R cos s, R sin s + 0.15 R sin 2s, h sin 2s + g cos 3s]: curvature at most ~0.57 for
    R, h, g = 6, 2, 1, and a rotation-minimizing frame that comes back turned (holonomy).
    """

    max_derivative = 3

    def __init__(self, big, h, g):
        self.big, self.h, self.g = big, h, g

    @property
    def domain(self):
        return (0.0, 2 * PI)

    def _evaluate(self, s):
        return self._derivative(s, 0)

    def _derivative(self, s, n):
        def wave(k, phase):                      # d^n/ds^n sin(k s + phase)
            return k ** n * np.sin(k * s + phase + n * PI / 2)
        big = self.big
        return np.stack([big * wave(1, PI / 2), big * wave(1, 0) + 0.15 * big * wave(2, 0),
                         self.h * wave(2, 0) + self.g * wave(3, PI / 2)], -1)


def arc_length(path, breaks, panels=8):
    """∫ |C'| ds by 40-point Gauss-Legendre on ``panels`` panels per span between ``breaks``."""
    x, w = np.polynomial.legendre.leggauss(40)
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:]):
        cuts = np.linspace(a, b, panels + 1)
        for c, d in zip(cuts[:-1], cuts[1:]):
            s = 0.5 * (c + d) + 0.5 * (d - c) * x
            total += 0.5 * (d - c) * w @ np.linalg.norm(path.derivative(s, 1), axis=-1)
    return total


def tube_side(tube, path):
    """The side of a tube's normal that points away from its path."""
    d = tube.derivatives(0.3, 0.4)
    return "outside" if float(np.cross(d.Qu, d.Qv) @ (tube.evaluate(0.3, 0.4) - path.evaluate(0.4))) > 0 else "inside"


def circle(r, centre, e1, e2):
    """The circle of radius r about ``centre`` in the plane spanned by the unit vectors e1, e2."""
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3], m[3, :3] = e1, e2, np.cross(e1, e2), centre
    return Ellipse(r, r).transform(m)


def outward(surface, u, v, centre):
    """Whether the normal Q_u x Q_v points away from ``centre`` at (u, v)."""
    return float(surface.normal(u, v) @ (surface.evaluate(u, v) - centre)) > 0


def close(value, expected, rel=REL):
    return abs(value / expected - 1.0) <= rel


def check(m: SolidMeasures, volume, area):
    assert isinstance(m, SolidMeasures)
    assert close(m.volume, volume), (m.volume, volume, m.volume / volume - 1)
    assert close(m.area, area), (m.area, area, m.area / area - 1)
    assert math.isclose(m.area, math.fsum(p.area for p in m.parts), rel_tol=1e-15)
    assert 0 <= m.error_estimate < 1e-9


# -- capped revolutions -----------------------------------------------------------
def test_torus_by_pappus():
    big, small = 5.0, 1.25
    m = solid_measures(Torus(0.0, big, small, small))
    check(m, 2 * PI ** 2 * big * small ** 2, 4 * PI ** 2 * big * small)
    assert m.method == "pappus"


@pytest.mark.parametrize("angle", [PI / 2, 2.0, 5.5])
def test_partial_torus_is_its_share_of_the_torus(angle):
    big, small = 6.0, 1.5
    m = solid_measures(Revolution(Ellipse(small, small, center=(0, big, 0)), angle=angle), solid=True)
    # angle / 2 pi of 2 pi^2 R r^2; lateral angle R 2 pi r plus two circular caps
    check(m, angle * PI * big * small ** 2, angle * big * 2 * PI * small + 2 * PI * small ** 2)


def test_partial_revolution_of_an_open_profile_is_a_wedge():
    angle, r, length = 1.2, 2.0, 3.0
    m = solid_measures(Revolution(Line((0, r, 0), (length, r, 0)), angle=angle), solid=True)
    # a sector of the solid cylinder: two rectangles r x L on the meridian planes, two sectors
    check(m, angle / 2 * r * r * length, angle * r * length + 2 * r * length + angle * r * r)


@pytest.mark.parametrize("angle", [2 * PI, PI / 3])
def test_revolved_glass_with_a_hollow(angle):
    ro, height, bottom, wall = 3.0, 8.0, 1.0, 0.5
    ri = ro - wall
    profile = Polyline([[0, 0], [0, ro], [height, ro], [height, ri], [bottom, ri], [bottom, 0]])
    full_v = PI * ro ** 2 * height - PI * ri ** 2 * (height - bottom)
    # bottom disc, outer wall, rim annulus, inner wall, hollow's floor
    full_a = (PI * ro ** 2 + 2 * PI * ro * height + PI * (ro ** 2 - ri ** 2) + 2 * PI * ri * (height - bottom)
              + PI * ri ** 2)
    meridian = ro * height - ri * (height - bottom)
    caps = 0.0 if angle == 2 * PI else 2 * meridian
    check(solid_measures(Revolution(profile, angle=angle), solid=True),
          full_v * angle / (2 * PI), full_a * angle / (2 * PI) + caps)


def test_cone_frustum_closed_form_and_quadrature_agree():
    r1, r2, length = 1.0, 3.0, 4.0
    volume = PI * length * (r1 ** 2 + r1 * r2 + r2 ** 2) / 3
    area = PI * (r1 + r2) * math.hypot(length, r2 - r1) + PI * (r1 ** 2 + r2 ** 2)
    exact = solid_measures(Cone(r1, r2, length), solid=True)
    check(exact, volume, area)
    assert exact.method == "closed form"
    revolved = Revolution(Line((0, r1, 0), (length, r2, 0)))
    check(solid_measures(revolved, solid=True), volume, area)
    # about an inclined axis, and moved rigidly
    tilted = Revolution(Line((1, 1 + r1, 2), (1 + length, 1 + r2, 2)), axis_point=(0, 1, 2))
    check(solid_measures(tilted.transform(transforms.rotate_about((1, 2, 3), (1, 1, 0), 0.7)), solid=True),
          volume, area)


def test_cylinder_and_apex_cone_closed_forms():
    r, length = 2.0, 5.0
    check(solid_measures(Cylinder(r, length), solid=True), PI * r * r * length, 2 * PI * r * length + 2 * PI * r * r)
    m = solid_measures(Cone(0.0, r, length), solid=True)
    check(m, PI * r * r * length / 3, PI * r * math.hypot(r, length) + PI * r * r)
    assert [p.name for p in m.parts] == ["lateral", "end disc t = 1"]


def test_hyperboloid_of_one_sheet_gets_its_end_discs():
    # rho^2 = 1 + (x - 1)^2 on x in [0, 2]: V = pi (2 + 2/3), discs of rho^2 = 2 at both ends
    hyper = HyperboloidOneSheet((0, 1, -1), (2, 1, 1))
    m = solid_measures(hyper, solid=True)
    assert close(m.volume, PI * 8 / 3)
    assert close(m.area, measure.area(hyper) + 2 * PI * 2)


def test_similarity_and_affine_maps():
    s = 1.7
    m = solid_measures(Sphere(2.0).transform(transforms.scale(s, s, s)))
    check(m, 4 / 3 * PI * (2 * s) ** 3, 4 * PI * (2 * s) ** 2)
    stretched = solid_measures(Sphere(1.0).transform(transforms.scale(2.0, 3.0, 4.0)))
    assert close(stretched.volume, 4 / 3 * PI * 24) and stretched.method == "divergence"


# -- sweeps with end caps: the divergence theorem ----------------------------------------
def test_circle_along_a_straight_line():
    r, length = 1.5, 7.0
    expected = (PI * r * r * length, 2 * PI * r * length + 2 * PI * r * r)
    m = solid_measures(PathSweep(Ellipse(r, r), Line((0, 0, 0), (0, 0, length))))
    check(m, *expected)
    assert m.method == "divergence"
    check(solid_measures(Sweep.translation(Ellipse(r, r), (0, 0, length))), *expected)
    # Cavalieri: an oblique translation keeps the volume base area x height
    oblique = solid_measures(Sweep.translation(Ellipse(r, r), (1.0, 2.0, 4.0)))
    assert close(oblique.volume, PI * r * r * 4.0)


def test_circle_along_a_circular_arc_is_a_torus_piece():
    big, r, angle = 6.0, 1.5, 2.0
    sweep = PathSweep(circle(r, (big, 0, 0), (1, 0, 0), (0, 0, 1)), Ellipse(big, big, t_range=(0, angle)))
    check(solid_measures(sweep), angle * big * PI * r * r, angle * big * 2 * PI * r + 2 * PI * r * r)


@pytest.mark.parametrize("frame", ["frenet", "rmf"])
def test_helix_tube(frame):
    a, b, s_max, r = 5.0, 1.2, 9.0, 1.0
    length = s_max * math.hypot(a, b)           # r = 1 < 1 / curvature = (a^2 + b^2) / a
    e0 = np.array([0.0, a, b]) / math.hypot(a, b)
    e1 = np.array([1.0, 0.0, 0.0])
    sweep = PathSweep(circle(r, (a, 0, 0), e1, np.cross(e0, e1)), Helix(a, b, s_max), frame=frame)
    check(solid_measures(sweep), PI * r * r * length, 2 * PI * r * length + 2 * PI * r * r)


def test_ruled_loft_between_squares_is_a_pyramid_frustum():
    low = Polyline([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], closed=True)
    high = Polyline([[-2, -2, 3], [2, -2, 3], [2, 2, 3], [-2, 2, 3]], closed=True)
    a0, a1, h = 4.0, 16.0, 3.0
    lateral = 4 * (2 + 4) / 2 * math.hypot(h, 1.0)
    check(solid_measures(Ruled(low, high)), h * (a0 + a1 + math.sqrt(a0 * a1)) / 3, lateral + a0 + a1)


# -- thickened sheets: Steiner's formula ----------------------------------------------------
@pytest.mark.parametrize("side", ["outside", "inside", "both"])
def test_hollow_sphere_shell(side):
    r, t = 4.0, 0.7
    sphere = Sphere(r)
    assert outward(sphere, 1.0, 0.5, np.zeros(3))
    lo, hi = {"outside": (r, r + t), "inside": (r - t, r), "both": (r - t / 2, r + t / 2)}[side]
    m = solid_measures(sphere, thickness=t, side=side)
    check(m, 4 / 3 * PI * (hi ** 3 - lo ** 3), 4 * PI * (hi ** 2 + lo ** 2))
    assert m.method == "steiner" and np.allclose(m.offsets, (lo - r, hi - r), rtol=0, atol=1e-15)


def test_cylinder_wall():
    r, length, t = 3.0, 5.0, 0.7
    cyl = Cylinder(r, length)
    side = "outside" if outward(cyl, 0.5, 0.3, np.array([2.5, 0, 0])) else "inside"
    # material outwards: the offset sheet, the mid surface and two annular rims
    check(solid_measures(cyl, thickness=t, side=side), PI * ((r + t) ** 2 - r ** 2) * length,
          2 * PI * (r + t) * length + 2 * PI * r * length + 2 * PI * ((r + t) ** 2 - r ** 2))


def test_torus_thickened_outwards():
    big, r, t = 5.0, 1.0, 0.7
    torus = Torus(0.0, big, r, r)
    centre = np.array([0.0, big * math.cos(0.3), big * math.sin(0.3)])
    side = "outside" if outward(torus, 0.3, 0.3, centre) else "inside"
    # the offset of a torus is the torus of tube radius r + t (K < 0 on its inner half)
    check(solid_measures(torus, thickness=t, side=side), 2 * PI ** 2 * big * ((r + t) ** 2 - r ** 2),
          4 * PI ** 2 * big * (2 * r + t))


def test_flat_plate():
    plate = Bilinear([0, 0, 0], [0, 3, 0], [5, 1, 0], [5, 4, 0])     # a parallelogram of area 15
    t, area, perimeter = 0.7, 15.0, 2 * 3 + 2 * math.hypot(5, 1)
    for side in ("outside", "inside", "both"):
        check(solid_measures(plate, thickness=t, side=side), area * t, 2 * area + perimeter * t)


@pytest.mark.parametrize("side", ["outside", "inside"])
def test_hemisphere_cap_inside_and_outside(side):
    r, t = 4.0, 0.7
    cap = Revolution(Ellipse(r, r, t_range=(0, PI / 2)))
    out = outward(cap, 0.7, 0.3, np.zeros(3))
    lo, hi = (r, r + t) if (side == "outside") == out else (r - t, r)
    # two hemispheres and the flat annulus the equator's rim strip sweeps (the pole has none)
    m = solid_measures(cap, thickness=t, side=side)
    check(m, 2 / 3 * PI * (hi ** 3 - lo ** 3), 2 * PI * (hi ** 2 + lo ** 2) + PI * (hi ** 2 - lo ** 2))
    assert sum(p.name.startswith("rim") for p in m.parts) == 1


def test_negative_thickness_takes_the_other_side():
    sphere = Sphere(4.0)
    a, b = solid_measures(sphere, thickness=-0.7), solid_measures(sphere, thickness=0.7, side="inside")
    assert a.offsets == b.offsets == (-0.7, 0.0) and close(a.volume, b.volume, 1e-15)


def test_tube_along_a_3d_bspline_solid_and_walled():
    path = BSplineCurve([[0, 0, 0], [10, 0, 0], [20, 10, 5], [30, 10, 15], [40, 0, 20], [50, 0, 20]])
    length = arc_length(path, np.unique(path.knots))
    e0 = path.derivative(0.0, 1) / np.linalg.norm(path.derivative(0.0, 1))
    e1 = np.cross(e0, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    r, t = 2.0, 1.5
    tube = PathSweep(circle(r, path.evaluate(0.0), e1, np.cross(e0, e1)), path, frame="rmf")
    check(solid_measures(tube), PI * r * r * length, 2 * PI * r * length + 2 * PI * r * r)
    check(solid_measures(tube, thickness=t, side=tube_side(tube, path)), PI * ((r + t) ** 2 - r * r) * length,
          2 * PI * (2 * r + t) * length + 2 * PI * ((r + t) ** 2 - r * r))


def test_closed_tube_whose_frame_comes_back_turned_has_no_caps():
    path = Loop(6.0, 2.0, 1.0)
    length = arc_length(path, np.linspace(0, 2 * PI, 33), panels=1)
    e0 = path.derivative(0.0, 1) / np.linalg.norm(path.derivative(0.0, 1))
    e1 = np.cross(e0, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    r, t = 0.8, 0.3
    tube = PathSweep(circle(r, path.evaluate(0.0), e1, np.cross(e0, e1)), path, frame="rmf")
    ends = tube.grid(np.linspace(0, 2 * PI, 5), [0.0, 2 * PI])
    assert np.linalg.norm(ends[:, 0] - ends[:, 1], axis=-1).max() > 1e-3       # the section came back turned
    m = solid_measures(tube)
    check(m, PI * r * r * length, 2 * PI * r * length)
    assert [p.name for p in m.parts] == ["lateral"]
    check(solid_measures(tube, thickness=t, side=tube_side(tube, path)), PI * ((r + t) ** 2 - r * r) * length,
          2 * PI * (2 * r + t) * length)


# -- refusals and the solid decision ----------------------------------------------------------
@pytest.mark.parametrize("side, thickness, limit", [("inside", 4.5, "4"), ("both", 8.0, "8")])
def test_thickness_beyond_the_radius_of_curvature_is_refused(side, thickness, limit):
    with pytest.raises(ValueError, match=rf"^thickness: expected at most {limit} on side '{side}'.*theta = .*phi ="):
        solid_measures(Sphere(4.0), thickness=thickness, side=side)


def test_thickness_limit_depends_on_the_side():
    cyl = Cylinder(3.0, 5.0)
    towards_axis = "outside" if not outward(cyl, 0.5, 0.3, np.array([2.5, 0, 0])) else "inside"
    away = "inside" if towards_axis == "outside" else "outside"
    with pytest.raises(ValueError, match="thickness: expected at most 3 "):
        solid_measures(cyl, thickness=3.5, side=towards_axis)
    assert close(solid_measures(cyl, thickness=30.0, side=away).volume, PI * (33.0 ** 2 - 9.0) * 5.0)


def test_creased_sheet_is_refused_but_a_spline_knot_is_not():
    low = Polyline([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], closed=True)
    high = Polyline([[-2, -2, 3], [2, -2, 3], [2, 2, 3], [-2, 2, 3]], closed=True)
    with pytest.raises(ValueError, match=r"^thickness: the sheet has a crease along w = 0.25 "):
        solid_measures(Ruled(low, high), thickness=0.1)
    # a cubic B-spline on one line (interior knots, C2 there) revolved: a cylinder of radius r
    r, length, t = 2.0, 6.0, 0.4
    profile = BSplineCurve([[0, r], [1, r], [2.5, r], [4, r], [5, r], [length, r]])
    assert len(profile.breakpoints()) > 0
    wall = Revolution(profile)
    side = "outside" if outward(wall, 0.5, 0.5, np.array([1.0, 0, 0])) else "inside"
    check(solid_measures(wall, thickness=t, side=side), PI * ((r + t) ** 2 - r ** 2) * length,
          2 * PI * (2 * r + t) * length + 2 * PI * ((r + t) ** 2 - r ** 2))


def test_what_bounds_no_solid():
    open_sweep = Sweep.translation(Line((0, 0, 0), (1, 0, 0)), (0, 0, 2))
    with pytest.raises(ValueError, match="not a closed curve"):
        solid_measures(open_sweep, solid=True)
    assert solid_measures(open_sweep) is None                     # solid="auto"
    assert solid_measures(Sphere(1.0), solid=False) is None
    with pytest.raises(ValueError, match="caps=True"):
        solid_measures(Cylinder(1.0, 2.0), caps=False, solid=True)
    with pytest.raises(ValueError, match="caps=True"):
        solid_measures(Revolution(Ellipse(1, 1, center=(0, 3, 0)), angle=1.0), caps=False, solid=True)
    assert close(solid_measures(Sphere(1.0), caps=False).volume, 4 / 3 * PI)
    with pytest.raises(ValueError, match="crosses the axis"):
        solid_measures(Revolution(Ellipse(1, 2, center=(0, 1, 0))), solid=True)
    skew = Revolution(Line((0, 1, 0), (2, 1, 1)), angle=1.0)
    with pytest.raises(ValueError, match="half-plane"):
        solid_measures(skew, solid=True)


def test_arguments_are_validated():
    with pytest.raises(ValueError, match="^side:"):
        solid_measures(Sphere(1.0), thickness=0.1, side="up")
    with pytest.raises(ValueError, match="^solid, thickness:"):
        solid_measures(Sphere(1.0), thickness=0.1, solid=True)
    with pytest.raises(ValueError, match="^thickness: expected a non-zero"):
        solid_measures(Sphere(1.0), thickness=0.0)
    with pytest.raises(ValueError, match="^surface:"):
        solid_measures("sphere")
    with pytest.raises(ValueError, match="^solid:"):
        solid_measures(Sphere(1.0), solid="yes")


def test_numpy_only():
    code = ("import sys, parasurf.analytic.solids; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('OCP', 'build123d', 'cadquery', 'scipy')]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
