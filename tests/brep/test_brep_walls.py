"""Walls (issue 8): both sides of a thickened sheet from the analytic offset Q + tau n, the rims, one
solid whose accurate volume (kernel.props) agrees with Steiner's (analytic.solids) to 1e-7, and with
closed forms derived by hand where there are some."""
from __future__ import annotations

import math

import numpy as np
import pytest
from OCP.BRep import BRep_Tool

import parasurf as ps
from parasurf.analytic import transforms
from parasurf.analytic.solids import solid_measures
from parasurf.brep import build
from parasurf.kernel import guard, props, topo

PI = math.pi
STEINER = 1e-7


def _volume(b):
    return props.props(b.shape).volume


def _solid(b):
    return type(b.shape).__name__ == "Solid" and guard.analyzer_ok(b.shape.wrapped)


def _steiner(surface, b, **kw):
    ref = solid_measures(surface, **kw).volume
    return abs(_volume(b) - ref) / ref


@pytest.mark.parametrize("side, radii", [("outside", (0.9, 1.0)), ("inside", (1.0, 1.1)), ("both", (0.95, 1.05))])
def test_cylinder_wall_sides_are_exact(side, radii):
    # Q_t x Q_phi of a Cylinder points to the axis: "outside" (along n) is inward
    b = build(ps.Cylinder(1.0, 2.0), thickness=0.1, side=side)
    assert _solid(b) and b.exact and b.tolerance == 0.0
    kinds = sorted(type(BRep_Tool.Surface_s(f)).__name__ for f in topo.faces(b.shape))
    assert kinds == ["Geom_CylindricalSurface"] * 2 + ["Geom_Plane"] * 2
    assert _volume(b) == pytest.approx(PI * (radii[1] ** 2 - radii[0] ** 2) * 2.0, rel=1e-12)


def test_a_negative_thickness_takes_the_other_side():
    a = build(ps.Cylinder(1.0, 2.0), thickness=-0.1)
    b = build(ps.Cylinder(1.0, 2.0), thickness=0.1, side="inside")
    assert _volume(a) == pytest.approx(_volume(b), rel=1e-14)


def test_partial_cone_wall_by_pappus():
    # the segment [20 0 0] -> [12 0 15] about z through 2 rad, 1.5 thick along the unit normal: the
    # meridian region is the slant x t rectangle, its centroid at radius 16 + 0.75 n_r
    s = ps.Revolution(ps.Line([20, 0, 0], [12, 0, 15]), axis_direction=(0, 0, 1), angle=2.0)
    n_r = s.normal(0.5, 0.0)[0]
    b = build(s, thickness=1.5)
    assert _solid(b) and b.exact
    assert _volume(b) == pytest.approx(2.0 * 17.0 * 1.5 * (16 + 0.75 * n_r), rel=1e-12)


def test_spline_revolution_wall_is_fitted_per_span_within_steiner():
    prof = ps.BSplineCurve([(75, 0, 120), (55, 0, 100), (35, 0, 80), (15, 0, 58), (9.5, 0, 45), (7, 0, 0)])
    s = ps.Revolution(prof, axis_direction=(0, 0, 1))
    b = build(s, thickness=1.5)
    assert _solid(b) and not b.exact and 0 < b.tolerance < 1e-6 * s.extent()
    assert _steiner(s, b, thickness=1.5) <= STEINER
    assert b.fit_seconds > 0


def test_hollow_sphere_and_torus():
    b = build(ps.Sphere(2.0), thickness=0.25, side="both")
    assert _solid(b) and b.exact
    assert _volume(b) == pytest.approx(4 / 3 * PI * (2.125 ** 3 - 1.875 ** 3), rel=1e-12)
    b = build(ps.Torus(0.0, 3.0, 1.0, 1.0), thickness=-0.25)
    assert _volume(b) == pytest.approx(2 * PI ** 2 * 3.0 * (1.0 - 0.75 ** 2), rel=1e-12)  # n points out


def _quarter_cylinder(r, length):
    w = math.sqrt(0.5)
    net = np.array([[[r, 0, 0], [r, 0, length]], [[r, r, 0], [r, r, length]], [[0, r, 0], [0, r, length]]], float)
    return ps.BSplineSurface(net, degree_u=2, degree_v=1, weights=np.array([[1, 1], [w, w], [1, 1]]))


@pytest.mark.parametrize("side, inner, outer", [("outside", 10.0, 11.5), ("inside", 8.5, 10.0), ("both", 9.25, 10.75)])
def test_nurbs_patch_wall_keeps_the_patch_and_fits_its_offsets(side, inner, outer):
    # a NURBS quarter cylinder (its normal points outward): the wall is a quarter tube, pi/4 (R^2 - r^2) L
    b = build(_quarter_cylinder(10.0, 20.0), thickness=1.5, side=side)
    assert _solid(b) and not b.exact and topo.count(b.shape, "face") == 6
    volume = PI / 4 * (outer ** 2 - inner ** 2) * 20.0
    assert abs(_volume(b) - volume) <= STEINER * volume
    assert any("offset face(s) fitted" in n for n in b.notes)


def test_tube_wall_sweeps_both_sheets_together():
    # a circle r = 1 swept along a quarter circle of radius 6 (rmf): the offsets are circles too, so
    # both sheets are exact across the profile; V = pi ((r + t)^2 - r^2) x 6 pi / 2
    prof = ps.Ellipse(1, 1).transform(transforms.rotate_y(PI / 2))
    path = ps.Ellipse(6, 6, t_range=(-PI / 2, 0)).transform(transforms.translate(0, 6, 0))
    s = ps.PathSweep(prof, path, "rmf")
    b = build(s, thickness=0.2)
    assert _solid(b) and not b.exact
    assert any("both sheets swept" in n for n in b.notes)
    volume = PI * (1.2 ** 2 - 1.0) * 6 * PI / 2
    assert abs(_volume(b) - volume) <= STEINER * volume


def test_ruled_wall_within_steiner():
    circle = ps.Ellipse(1.5, 1.5, t_range=(0.5, 0.5 + 2 * PI), center=(0, 0, 3))
    s = ps.Ruled(ps.Ellipse(2.0, 1.0, t_range=(0.5, 0.5 + 2 * PI)), circle)
    b = build(s, thickness=0.1, side="inside")
    assert _solid(b) and not b.exact
    assert _steiner(s, b, thickness=0.1, side="inside") <= STEINER


def test_moved_walls():
    base = ps.Cylinder(1.0, 2.0)
    rigid = transforms.rotate_z(0.4) @ transforms.translate(1, 2, 3)
    b = build(base.transform(rigid), thickness=0.1)
    assert _volume(b) == pytest.approx(PI * (1 - 0.81) * 2.0, rel=1e-12)
    # a mirror turns Q_u x Q_v over: the same thickness now goes outward
    b = build(base.transform(transforms.scale(1.0, 1.0, -1.0)), thickness=0.1)
    assert _volume(b) == pytest.approx(PI * (1.21 - 1) * 2.0, rel=1e-12)
    # a similarity scales the thickness with it only through the analytic normal: here the wall is 0.1
    b = build(base.transform(transforms.scale(2.0, 2.0, 2.0)), thickness=0.1)
    assert _volume(b) == pytest.approx(PI * (4 - 1.9 ** 2) * 4.0, rel=1e-12)
    # any other affine map: the moved surface is thickened itself (fitted), held to Steiner
    stretched = ps.Cone(1.0, 2.0, 3.0).transform(transforms.scale(1.0, 1.5, 1.0))
    b = build(stretched, thickness=0.05)
    assert _solid(b) and _steiner(stretched, b, thickness=0.05) <= STEINER
