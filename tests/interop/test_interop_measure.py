"""measure(shape): accurate figures of any shape beside the kernel default build123d and CadQuery report."""
from __future__ import annotations

import math

import cadquery as cq
import pytest

import parasurf as ps
from parasurf.interop import measure
from parasurf.interop.measure import DEFAULT_OFF

#: the mug of Fig. 6-10, by the disc integral of its profile (tests/analytic/test_mug.py)
MUG_VOLUME = 6.41435268753667


@pytest.fixture(scope="module")
def mug_shape():
    return ps.to_brep(ps.mug())


def test_mug_volume_is_exact_and_the_default_is_not(mug_shape):
    m = measure(mug_shape)
    assert m.volume == pytest.approx(MUG_VOLUME, rel=1e-9)
    assert m.volume_error < 1e-9
    # what build123d and CadQuery report: both call BRepGProp with its default arguments
    assert m.default_volume == pytest.approx(mug_shape.volume, rel=1e-12)
    assert m.default_volume == pytest.approx(cq.Shape.cast(mug_shape.wrapped).Volume(), rel=1e-12)
    assert 0.15 < m.default_volume_off < 0.17          # 5.3959: 16 % low
    assert m.default_off


def test_any_wrapper_is_accepted(mug_shape):
    # a CadQuery Workplane holding the solid, and the bare TopoDS_Shape
    wp = cq.Workplane("XY").add(cq.Shape.cast(mug_shape.wrapped))
    a, b = measure(wp), measure(mug_shape.wrapped)
    assert a.volume == b.volume and a.area == b.area


def test_box_closed_forms():
    box = cq.Workplane("XY").box(2.0, 3.0, 5.0)
    m = measure(box)
    assert m.volume == pytest.approx(30.0, rel=1e-13)
    assert m.area == pytest.approx(2 * (6 + 10 + 15), rel=1e-13)
    assert m.centroid == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert not m.default_off and m.default_volume_off <= DEFAULT_OFF


def test_open_shape_has_no_volume():
    m = measure(ps.to_brep(ps.Cylinder(1.0, 2.0)))
    assert m.volume is None and m.volume_error is None and m.default_volume is None
    assert m.area == pytest.approx(2 * math.pi * 2.0, rel=1e-12)


def test_refuses_what_is_no_shape():
    with pytest.raises(ValueError, match="shape"):
        measure(42)
    with pytest.raises(ValueError, match="Workplane"):
        measure(cq.Workplane("XY"))


def test_a_step_file_is_measured(tmp_path):
    """A STEP path (str or Path): the mug written by CadQuery's own exporter, and two solids in one file."""
    path = tmp_path / "mug.step"
    cq.exporters.export(cq.Workplane("XY").add(cq.Shape.cast(ps.to_brep(ps.mug()).wrapped)), str(path))
    m = measure(path)
    assert m.volume == pytest.approx(MUG_VOLUME, rel=1e-9) and m.default_off
    two = tmp_path / "two.stp"
    # a 2 x 3 x 5 box and a cylinder r = 1, h = 2 beside it: 30 + 2 pi
    pair = cq.Workplane("XY").box(2.0, 3.0, 5.0).union(cq.Workplane("XY").center(10, 0).circle(1.0).extrude(2.0))
    cq.exporters.export(pair, str(two), exportType="STEP")
    assert measure(str(two)).volume == pytest.approx(30.0 + 2 * math.pi, rel=1e-12)


def test_a_missing_step_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="no STEP file at"):
        measure(tmp_path / "nothing.step")
