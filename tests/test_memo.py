"""kernel.memo: one part's figures computed once inside a block, and the Boolean check started early.

The shared figures must be the figures computed afresh (checked against closed forms), made once
per shape inside a block and never kept outside one; a file read back is another shape and is
measured again. The self-interference check forked at the build must give the verdict a fresh
check gives, and a check nobody collects must not outlive its block.
"""
from __future__ import annotations

import math

import pytest

import parasurf as ps
from _procs import gone, runs  # shared with the helper-process tests
from parasurf.brep import build
from parasurf.kernel import memo, props, topo
from parasurf.kernel import validity as kernel_validity


@pytest.fixture(scope="module")
def ellipsoid():
    return topo.to_topods(build(ps.Ellipsoid(3.0, 2.0, 1.5), solid=True).shape)


def _counting(monkeypatch):
    calls = []
    real = props._props

    def counted(shape):
        calls.append(shape)
        return real(shape)
    monkeypatch.setattr(props, "_props", counted)
    return calls


def test_props_once_per_shape_inside_a_block_and_every_time_outside(monkeypatch, ellipsoid):
    calls = _counting(monkeypatch)
    with memo.shared():
        first = props.props(ellipsoid)
        again = props.props(ellipsoid)
        assert again is first and len(calls) == 1
        # a copy is another shape (a file read back is measured again)
        from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
        copy = BRepBuilderAPI_Copy(ellipsoid).Shape()
        assert props.props(copy) is not first and len(calls) == 2
    props.props(ellipsoid)
    props.props(ellipsoid)
    assert len(calls) == 4
    exact = 4 / 3 * math.pi * 3.0 * 2.0 * 1.5
    assert abs(first.volume - exact) <= 1e-9 * exact


def test_block_ends_even_on_error_and_keeps_nothing(ellipsoid):
    with pytest.raises(RuntimeError), memo.shared():
        props.props(ellipsoid)
        assert memo.active()
        raise RuntimeError("stage failed")
    assert not memo.active()
    assert memo.recalled("props", ellipsoid) is None


@pytest.fixture(scope="module")
def helix():
    """A square swept 1.5 turns along a helix of pitch 0.5: its Boolean check runs for seconds."""
    sq = ps.Polyline([[-0.5, 2.5, 0], [0.5, 2.5, 0], [0.5, 3.5, 0], [-0.5, 3.5, 0]], closed=True)
    return topo.to_topods(build(ps.Sweep.helical(sq, (0, 0, 0), (1, 0, 0), 0.5, 1.5)).shape)


def _overlapping_boxes():
    """Two 2 mm cubes overlapping by a 1 mm cube, in one compound: self-interfering at once."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.gp import gp_Pnt

    return topo.compound([BRepPrimAPI_MakeBox(2.0, 2.0, 2.0).Shape(),
                          BRepPrimAPI_MakeBox(gp_Pnt(1, 1, 1), 2.0, 2.0, 2.0).Shape()])


def test_started_check_gives_the_fresh_verdict_and_is_collected_once(ellipsoid):
    boxes = _overlapping_boxes()
    with memo.shared():
        started = kernel_validity.start_self_intersection(boxes)
        assert kernel_validity.start_self_intersection(boxes) is started    # not forked twice
        clean = kernel_validity.start_self_intersection(ellipsoid)
        got = kernel_validity.self_intersection(boxes, 120.0)
        assert got is started.result(120.0)
        ok = kernel_validity.self_intersection(ellipsoid, 120.0)
        assert clean.result(120.0) is ok
    fresh = kernel_validity.self_intersection(boxes, 120.0)             # no block: a check of its own
    assert got.ok is False and fresh.ok is False and got.statuses == fresh.statuses == ["BOPAlgo_SelfIntersect"]
    assert ok.ok is True


def test_uncollected_check_is_stopped_at_the_block_end(helix):
    with memo.shared():
        pending = kernel_validity.start_self_intersection(helix)
        assert pending.running and runs(pending._job.pid)
    assert not pending.running and gone(pending._job.pid)
    got = pending.result(120.0)
    assert got.ok is None and "stopped before" in got.error


def test_time_limit_counts_from_the_start(helix):
    pending = kernel_validity.start_self_intersection(helix)   # no block: the caller collects
    got = pending.result(0.0)
    assert got.timed_out and got.ok is None
    assert not pending.running and gone(pending._job.pid)       # the child was stopped
