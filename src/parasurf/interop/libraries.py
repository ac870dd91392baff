"""build123d 0.12 and CadQuery 2.8 as a CAD user calls them: one adapter class per library.

Each adapter turns a :class:`~parasurf.interop.curves.CurveInput` into the library's own edges
(``Line``, ``Polyline``, ``Edge.make_circle``, ``Bezier``, ``Spline`` in build123d;
``Edge.makeLine``, ``Wire.makePolygon``, ``Edge.makeCircle``, ``Edge.makeBezier``,
``Edge.makeSpline`` in CadQuery), writes it as code, and runs the four operations of the chapter's
constructions -- revolve, sweep, loft, extrude -- through the library's public API, returning the
library's result with the call written as the user would write it. Both libraries sit on the same
OpenCascade, so what differs is each library's choice of algorithm and defaults.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .curves import KINDS, CurveInput

__all__ = ["Call", "Build123d", "CadQuery", "LIBRARIES", "SweepMode"]


@dataclass(frozen=True)
class SweepMode:
    """One frame law of a sweep: Frenet or not, and the transition at a path's corners."""

    is_frenet: bool
    transition: str = "transformed"


@dataclass(frozen=True)
class Call:
    """One library call: its text as a user writes it, and ``run()`` making it (which may raise)."""

    text: str
    run: Callable[[], Any]


def _num(x: float) -> str:
    return f"{float(x):.6g}"


def _tup(p) -> str:
    return "(" + ", ".join(_num(x) for x in np.asarray(p, dtype=float).ravel()) + ")"


def _deg(t: float) -> float:
    return math.degrees(float(t))


def _points_code(spec: CurveInput, name: str) -> str:
    if spec.kind == "spline":
        return f"{name}_points"           # N points of the exact curve, listed separately
    return ", ".join(_tup(p) for p in spec.points)


class Build123d:
    """build123d 0.12.0 (algebra mode)."""

    name = "build123d"
    #: every input kind is exact (``BSpline`` takes poles, knots, degree and weights)
    kinds = KINDS

    def __init__(self):
        import build123d
        self.bd = build123d

    # -- curves ----------------------------------------------------------
    def edges(self, spec: CurveInput) -> list:
        bd = self.bd
        pts = [tuple(map(float, p)) for p in spec.points]
        if spec.kind == "segment":
            return [bd.Line(pts[0], pts[1])]
        if spec.kind == "polyline":
            return list(bd.Polyline(*pts, close=spec.closed).edges())
        if spec.kind == "conic":
            c = spec.arc()
            plane = bd.Plane(origin=c.center, x_dir=c.x_dir, z_dir=c.normal)
            a0, a1 = _deg(c.t0), _deg(c.t1)
            if c.is_circle:
                return [bd.Edge.make_circle(c.a, plane, a0, a1)]
            return [bd.Edge.make_ellipse(c.a, c.b, plane, a0, a1)]
        if spec.kind == "bezier":
            return [bd.Bezier(*pts)]
        if spec.kind == "bspline":
            weights = None if spec.weights is None else [float(w) for w in spec.weights]
            return [bd.BSpline(pts, [float(k) for k in spec.bspline_knots()], spec.degree, weights)]
        return [bd.Spline(*pts, periodic=spec.closed)]

    def code(self, spec: CurveInput, name: str) -> str:
        p = _points_code(spec, name)
        if spec.kind == "segment":
            return f"Line({p})"
        if spec.kind == "polyline":
            return f"Polyline({p}{', close=True' if spec.closed else ''})"
        if spec.kind == "conic":
            c = spec.arc()
            plane = f"Plane({_tup(c.center)}, {_tup(c.x_dir)}, {_tup(c.normal)})"
            if c.is_circle:
                return f"Edge.make_circle({_num(c.a)}, {plane}, {_num(_deg(c.t0))}, {_num(_deg(c.t1))})"
            return (f"Edge.make_ellipse({_num(c.a)}, {_num(c.b)}, {plane}, {_num(_deg(c.t0))}, "
                    f"{_num(_deg(c.t1))})")
        if spec.kind == "bezier":
            return f"Bezier({p})"
        if spec.kind == "bspline":
            weights = "" if spec.weights is None else f", {name}_weights"
            return f"BSpline({name}_poles, {name}_knots, {spec.degree}{weights})"
        return f"Spline(*{p}{', periodic=True' if spec.closed else ''})"

    def wire(self, specs: list[CurveInput]):
        return self.bd.Wire([e for s in specs for e in self.edges(s)])

    @staticmethod
    def _wire_code(codes: list[str]) -> str:
        return f"Wire([{', '.join(codes)}])" if len(codes) > 1 else f"Wire({codes[0]})"

    # -- operations ------------------------------------------------------
    def revolve(self, profile: list[CurveInput], codes: list[str], closed: bool, axis_point, axis_direction,
                angle: float) -> Call:
        bd = self.bd
        axis_code = f"Axis({_tup(axis_point)}, {_tup(axis_direction)})"

        def run():
            axis = bd.Axis(tuple(map(float, axis_point)), tuple(map(float, axis_direction)))
            wire = self.wire(profile)
            return bd.revolve(bd.Face(wire), axis, _deg(angle)) if closed else bd.Shell.revolve(wire, _deg(angle), axis)
        if closed:
            return Call(f"revolve(Face({self._wire_code(codes)}), {axis_code}, {_num(_deg(angle))})", run)
        return Call(f"Shell.revolve({self._wire_code(codes)}, {_num(_deg(angle))}, {axis_code})", run)

    def sweep_modes(self, path_edges: int, closed: bool) -> list[SweepMode]:
        """``is_frenet`` False / True; the three transitions too when the path has several edges."""
        transitions = ("transformed", "right", "round") if path_edges > 1 else ("transformed",)
        return [SweepMode(f, t) for t in transitions for f in (False, True)]

    def sweep(self, section: list[CurveInput], section_codes: list[str], path: list[CurveInput],
              path_codes: list[str], closed: bool, mode: SweepMode) -> Call:
        bd = self.bd
        sec_code = f"Face({self._wire_code(section_codes)})" if closed else self._wire_code(section_codes)
        extra = "" if mode.transition == "transformed" else f", transition=Transition.{mode.transition.upper()}"

        def run():
            sec = bd.Face(self.wire(section)) if closed else self.wire(section)
            return bd.sweep(sec, self.wire(path), is_frenet=mode.is_frenet,
                            transition=getattr(bd.Transition, mode.transition.upper()))
        return Call(f"sweep({sec_code}, {self._wire_code(path_codes)}, is_frenet={mode.is_frenet}{extra})", run)

    def loft(self, c0: list[CurveInput], codes0: list[str], c1: list[CurveInput], codes1: list[str],
             closed: bool) -> Call:
        bd = self.bd
        s0, s1 = self._wire_code(codes0), self._wire_code(codes1)
        if closed:
            return Call(f"loft([Face({s0}), Face({s1})], ruled=True)",
                        lambda: bd.loft([bd.Face(self.wire(c0)), bd.Face(self.wire(c1))], ruled=True))
        return Call(f"Shell.make_loft([{s0}, {s1}], ruled=True)",
                    lambda: bd.Shell.make_loft([self.wire(c0), self.wire(c1)], ruled=True))

    def extrude(self, profile: list[CurveInput], codes: list[str], closed: bool, vector) -> Call:
        bd = self.bd
        v = np.asarray(vector, dtype=float)
        length = float(np.linalg.norm(v))
        if closed:
            return Call(f"extrude(Face({self._wire_code(codes)}), amount={_num(length)}, dir={_tup(v / length)})",
                        lambda: bd.extrude(bd.Face(self.wire(profile)), amount=length, dir=tuple(v / length)))
        return Call(f"Shell.extrude({self._wire_code(codes)}, {_tup(v)})",
                    lambda: bd.Shell.extrude(self.wire(profile), tuple(v)))


class CadQuery:
    """CadQuery 2.8.0: the fluent ``Workplane`` where it takes the input, else its free functions."""

    name = "cadquery"
    #: no B-spline from poles in CadQuery 2.8 (``Edge.makeSpline`` interpolates): such a curve goes in as a spline
    kinds = KINDS - {"bspline"}

    def __init__(self):
        import cadquery
        import cadquery.func
        self.cq = cadquery
        self.func = cadquery.func

    # -- curves ----------------------------------------------------------
    def edges(self, spec: CurveInput) -> list:
        cq = self.cq
        vec = [cq.Vector(*map(float, p)) for p in spec.points]
        if spec.kind == "segment":
            return [cq.Edge.makeLine(vec[0], vec[1])]
        if spec.kind == "polyline":
            return list(cq.Wire.makePolygon(vec, close=spec.closed).Edges())
        if spec.kind == "conic":
            c = spec.arc()
            if c.is_circle and np.allclose(c.normal, (0, 0, 1)) and np.allclose(c.x_dir, (1, 0, 0)):
                return [cq.Edge.makeCircle(c.a, cq.Vector(*c.center), cq.Vector(*c.normal), _deg(c.t0), _deg(c.t1))]
            return [cq.Edge.makeEllipse(c.a, c.b, cq.Vector(*c.center), cq.Vector(*c.normal), cq.Vector(*c.x_dir),
                                        _deg(c.t0), _deg(c.t1))]
        if spec.kind == "bezier":
            return [cq.Edge.makeBezier(vec)]
        return [cq.Edge.makeSpline(vec, periodic=spec.closed)]

    def code(self, spec: CurveInput, name: str) -> str:
        p = _points_code(spec, name)
        if spec.kind == "segment":
            a, b = (_tup(q) for q in spec.points)
            return f"Edge.makeLine(Vector{a}, Vector{b})"
        if spec.kind == "polyline":
            return f"Wire.makePolygon([{p}]{', close=True' if spec.closed else ''})"
        if spec.kind == "conic":
            c = spec.arc()
            if c.is_circle and np.allclose(c.normal, (0, 0, 1)) and np.allclose(c.x_dir, (1, 0, 0)):
                return f"Edge.makeCircle({_num(c.a)}, {_tup(c.center)}, angle1={_num(_deg(c.t0))}, " \
                       f"angle2={_num(_deg(c.t1))})"
            return (f"Edge.makeEllipse({_num(c.a)}, {_num(c.b)}, {_tup(c.center)}, {_tup(c.normal)}, "
                    f"{_tup(c.x_dir)}, {_num(_deg(c.t0))}, {_num(_deg(c.t1))})")
        if spec.kind == "bezier":
            return f"Edge.makeBezier([{p}])"
        return f"Edge.makeSpline([Vector(*p) for p in {p}]{', periodic=True' if spec.closed else ''})"

    def wire(self, specs: list[CurveInput]):
        return self.cq.Wire.assembleEdges([e for s in specs for e in self.edges(s)])

    @staticmethod
    def _wire_code(codes: list[str]) -> str:
        return f"Wire.assembleEdges([{', '.join(codes)}])"

    # -- operations ------------------------------------------------------
    def revolve(self, profile, codes, closed, axis_point, axis_direction, angle) -> Call:
        cq = self.cq
        a0 = np.asarray(axis_point, dtype=float)
        a1 = a0 + np.asarray(axis_direction, dtype=float)
        if closed:
            return Call(f'Workplane("XY").add({self._wire_code(codes)}).toPending().revolve('
                        f'{_num(_deg(angle))}, {_tup(a0)}, {_tup(a1)})',
                        lambda: cq.Workplane("XY").add(self.wire(profile)).toPending().revolve(
                            _deg(angle), tuple(a0), tuple(a1)))
        return Call(f"cadquery.func.revolve({self._wire_code(codes)}, {_tup(a0)}, {_tup(axis_direction)}, "
                    f"{_num(_deg(angle))})",
                    lambda: self.func.revolve(self.wire(profile), tuple(a0), tuple(map(float, axis_direction)),
                                              _deg(angle)))

    def sweep_modes(self, path_edges: int, closed: bool) -> list[SweepMode]:
        """``isFrenet`` False / True; the three transitions too when the path has several edges."""
        transitions = ("transformed", "right", "round") if path_edges > 1 else ("transformed",)
        return [SweepMode(f, t) for t in transitions for f in (False, True)]

    def sweep(self, section, section_codes, path, path_codes, closed, mode: SweepMode) -> Call:
        cq = self.cq
        sc, pc = self._wire_code(section_codes), self._wire_code(path_codes)
        if closed:
            return Call(f'Workplane("XY").add({sc}).toPending().sweep(Workplane("XY").add({pc}), '
                        f'isFrenet={mode.is_frenet}, transition="{mode.transition}")',
                        lambda: cq.Workplane("XY").add(self.wire(section)).toPending().sweep(
                            cq.Workplane("XY").add(self.wire(path)), isFrenet=mode.is_frenet,
                            transition=mode.transition))
        return Call(f'Solid.sweep({sc}, [], {pc}, makeSolid=False, isFrenet={mode.is_frenet}, '
                    f'transitionMode="{mode.transition}")',
                    lambda: cq.Solid.sweep(self.wire(section), [], self.wire(path), makeSolid=False,
                                           isFrenet=mode.is_frenet, transitionMode=mode.transition))

    def loft(self, c0, codes0, c1, codes1, closed) -> Call:
        cq = self.cq
        s0, s1 = self._wire_code(codes0), self._wire_code(codes1)
        if closed:
            return Call(f'Workplane("XY").add({s0}).toPending().add({s1}).toPending().loft(ruled=True)',
                        lambda: cq.Workplane("XY").add(self.wire(c0)).toPending().add(self.wire(c1)).toPending()
                        .loft(ruled=True))
        return Call(f"cadquery.func.loft([{s0}, {s1}], ruled=True)",
                    lambda: self.func.loft([self.wire(c0), self.wire(c1)], ruled=True))

    def extrude(self, profile, codes, closed, vector) -> Call:
        v = tuple(map(float, vector))
        src = f"cadquery.func.face({self._wire_code(codes)})" if closed else self._wire_code(codes)

        def run():
            wire = self.wire(profile)
            return self.func.extrude(self.func.face(wire) if closed else wire, v)
        return Call(f"cadquery.func.extrude({src}, {_tup(v)})", run)


#: the libraries by name, in report order
LIBRARIES: dict[str, type[Build123d] | type[CadQuery]] = {"build123d": Build123d, "cadquery": CadQuery}
