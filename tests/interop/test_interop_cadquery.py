"""to_cadquery: parasurf's B-rep as a CadQuery shape that works in a Workplane; and the other way."""
from __future__ import annotations

import math

import cadquery as cq
import numpy as np
import pytest

import parasurf as ps
from parasurf.check import cross_check
from parasurf.interop import measure, to_cadquery

#: a 2 x 1 rectangle (x in [1, 3], y in [1, 2]) turned about x: a ring of inner radius 1, outer 2, length 2
RING = ps.Revolution(ps.Polyline([[1, 1, 0], [3, 1, 0], [3, 2, 0], [1, 2, 0]], closed=True))
RING_VOLUME = math.pi * (2.0 ** 2 - 1.0 ** 2) * 2.0


@pytest.fixture(scope="module")
def ring():
    return to_cadquery(RING)


def test_a_closed_surface_is_a_solid(ring):
    assert isinstance(ring, cq.Solid) and ring.isValid()
    assert measure(ring).volume == pytest.approx(RING_VOLUME, rel=1e-12)


def test_an_open_surface_is_a_shell():
    shell = to_cadquery(ps.Cylinder(1.0, 2.0))
    assert isinstance(shell, cq.Shell) and len(shell.Faces()) == 1


def test_union_with_a_box(ring):
    # the box [2.5, 3.5] x [-0.5, 0.5] x [1.5, 2.5] overlaps the ring's corner region
    box = cq.Workplane("XY").box(1.0, 1.0, 1.0).translate((3.0, 0.0, 2.0))
    fused = cq.Workplane("XY").add(ring).union(box)
    solid = fused.val()
    assert solid.isValid()
    assert RING_VOLUME < measure(solid).volume < RING_VOLUME + 1.0


def test_fillet_an_edge_and_step_round_trip(ring, tmp_path):
    # the outer circle at x = 3 (radius 2, the larger of the two circles there): a fillet of radius
    # 0.2 removes a (1 - pi/4) 0.2^2 corner of the section, between radius 1.8 and 2 (Pappus bounds)
    filleted = (cq.Workplane("XY").add(ring).edges(">X").edges(cq.selectors.RadiusNthSelector(1)).fillet(0.2))
    solid = filleted.val()
    assert solid.isValid()
    removed = (1 - math.pi / 4) * 0.2 ** 2
    v = measure(solid).volume
    assert RING_VOLUME - 2 * math.pi * 2.0 * removed < v < RING_VOLUME - 2 * math.pi * 1.8 * removed
    path = tmp_path / "ring.step"
    cq.exporters.export(filleted, str(path))
    back = cq.importers.importStep(str(path)).val()
    assert measure(back).volume == pytest.approx(v, rel=1e-9)


def test_a_cadquery_solid_cross_checked_the_other_way():
    solid = cq.Solid.makeCylinder(1.5, 4.0, cq.Vector(0, 0, 0), cq.Vector(1, 0, 0))
    report = cross_check(ps.Cylinder(1.5, 4.0), shape=solid.wrapped, samples=(17, 17))
    assert report.max_distance < 1e-12
    assert report.passed, report.reasons


def test_build_options_are_passed_on():
    # the cylinder's normal Q_t x Q_phi = (0, -L r cos phi, -L r sin phi) points to the axis: a
    # positive thickness puts the material inside, radii 0.9 to 1; the offset side is a B-spline
    # fitted within 1e-9 of the size (brep.build.OFFSET_FIT), so the volume is good to ~1e-8, not 1e-12
    thick = to_cadquery(ps.Cylinder(1.0, 2.0), thickness=0.1)
    assert isinstance(thick, cq.Solid)
    assert measure(thick).volume == pytest.approx(math.pi * (1.0 - 0.9 ** 2) * 2.0, rel=1e-7)
    np.testing.assert_allclose(measure(thick).centroid, (1.0, 0.0, 0.0), atol=1e-7)
