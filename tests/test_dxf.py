"""DXF and SVG of flat patterns (parasurf.io.dxf), read back here with ezdxf by code of the test's own.

The reader below flattens every CUT entity with ezdxf (ARC and SPLINE to a stated sagitta),
chains the pieces into loops and measures them by the shoelace formula: the figures are compared
with the closed forms (annular sector (theta/2)(R2^2 - R1^2), the transition's hand sum), not with
what the writer computed.
"""
from __future__ import annotations

import dataclasses
import math
import runpy
from pathlib import Path
from xml.etree import ElementTree

import ezdxf
import numpy as np
import pytest
from scipy import integrate

import parasurf as ps
from parasurf.analytic.develop import develop
from parasurf.errors import CheckFailed
from parasurf.io import dxf

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SAGITTA = 1e-7


def _flat_pieces(path, sagitta=SAGITTA):
    doc = ezdxf.readfile(str(path))
    pieces = []
    for e in doc.modelspace().query("*[layer=='CUT']"):
        if e.dxftype() == "LINE":
            pts = [e.dxf.start, e.dxf.end]
        elif e.dxftype() == "LWPOLYLINE":
            pts = [ezdxf.math.Vec3(x, y, 0) for x, y in e.get_points("xy")]
        else:   # ARC, CIRCLE, SPLINE
            pts = list(e.flattening(sagitta))
        pieces.append(np.array([[p.x, p.y] for p in pts]))
    return doc, pieces


def _loops(pieces, tol):
    todo, loops = list(pieces), []
    while todo:
        loop = [todo.pop(0)]
        while np.linalg.norm(loop[-1][-1] - loop[0][0]) > tol:
            end = loop[-1][-1]
            i = next(i for i, p in enumerate(todo)
                     if min(np.linalg.norm(p[0] - end), np.linalg.norm(p[-1] - end)) <= tol)
            p = todo.pop(i)
            loop.append(p if np.linalg.norm(p[0] - end) <= tol else p[::-1])
        loops.append(np.concatenate(loop))
    return loops


def _shoelace(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def _measure(path, sagitta=SAGITTA):
    doc, pieces = _flat_pieces(path, sagitta)
    loops = _loops(pieces, 1e-9 * max(np.ptp(np.concatenate(pieces), axis=0)))
    areas = sorted((abs(_shoelace(p)) for p in loops), reverse=True)
    area = areas[0] - sum(areas[1:])   # the hole of an annulus
    perimeter = sum(float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=-1))) for p in pieces)
    return doc, area, perimeter, len(loops)


def rel(a, b):
    return abs(a - b) / abs(b)


@pytest.fixture(scope="module")
def cone_dxf(tmp_path_factory):
    p = develop(ps.Cone(1.0, 3.0, 5.0))
    path = tmp_path_factory.mktemp("dxf") / "cone.dxf"
    return p, path, dxf.write_dxf(p, path, name="cone-A1", material="S235JR 2 mm")


def test_cone_dxf_has_exact_arcs_lines_bends_text_and_units(cone_dxf):
    p, path, check = cone_dxf
    assert check.passed and check.cut_entities == {"LINE": 2, "ARC": 2}
    doc = ezdxf.readfile(str(path))
    msp = doc.modelspace()
    assert doc.header["$INSUNITS"] == 4
    s = math.hypot(5.0, 2.0)
    radii = sorted(e.dxf.radius for e in msp.query("ARC[layer=='CUT']"))
    assert np.allclose(radii, [s / 2, 3 * s / 2], rtol=1e-12)
    for e in msp.query("ARC"):
        sweep = (e.dxf.end_angle - e.dxf.start_angle) % 360
        assert sweep == pytest.approx(360 * 2 / s, rel=1e-12)
    assert len(msp.query("LINE[layer=='BEND']")) == len(p.rulings) > 0
    texts = [e.dxf.text for e in msp.query("TEXT")]
    assert "cone-A1" in texts and any("S235JR 2 mm" in t for t in texts)
    assert {layer.dxf.name for layer in doc.layers} >= {"CUT", "BEND", "TEXT"}
    assert doc.layers.get("BEND").dxf.linetype == "DASHED"


def test_cone_dxf_area_and_perimeter_by_shoelace(cone_dxf):
    _, path, _ = cone_dxf
    s = math.hypot(5.0, 2.0)
    R1, R2, theta = s / 2, 3 * s / 2, 2 * math.pi * 2 / s
    _, area, perimeter, loops = _measure(path)
    assert loops == 1
    # flattened arcs lose at most sagitta x length of area and 8 s^2 / (3 c) per chord of length
    assert rel(area, 0.5 * theta * (R2 ** 2 - R1 ** 2)) < 1e-6
    assert rel(perimeter, theta * (R1 + R2) + 2 * s) < 1e-6


def test_inch_units_and_the_file_alone(tmp_path):
    p = develop(ps.Cylinder(1.0, 3.0))
    check = dxf.write_dxf(p, tmp_path / "c.dxf", name="c", unit="inch")
    assert check.insunits == 1 and ezdxf.readfile(str(tmp_path / "c.dxf")).header["$INSUNITS"] == 1
    assert sorted(x.name for x in tmp_path.iterdir()) == ["c.dxf"]   # no temporary file left
    _, area, perimeter, _ = _measure(tmp_path / "c.dxf")
    assert rel(area, 2 * math.pi * 3.0) < 1e-12 and rel(perimeter, 2 * (2 * math.pi + 3.0)) < 1e-12


@pytest.fixture(scope="module")
def transition():
    return develop(runpy.run_path(str(EXAMPLES / "flat_transition.py"))["TRANSITION"])


def _transition_figures():
    A, B, R, H = 200.0, 150.0, 100.0, 250.0
    cone, _ = integrate.quad(lambda t: 0.5 * R * math.hypot(H, R - A * math.cos(t) - B * math.sin(t)),
                             0, math.pi / 2, epsabs=0, epsrel=1e-13)
    area = 2 * A * math.hypot(B - R, H) + 2 * B * math.hypot(A - R, H) + 4 * cone
    return area, 2 * (2 * A + 2 * B) + 2 * math.pi * R + 2 * math.hypot(B - R, H)


@pytest.mark.parametrize("spline", [False, True])
def test_transition_dxf_within_the_chord_tolerance(transition, tmp_path, spline):
    chord = 0.05
    check = dxf.write_dxf(transition, tmp_path / "t.dxf", name="transition", chord=chord, spline=spline)
    curve_entity = "SPLINE" if spline else "LWPOLYLINE"
    assert check.cut_entities == {"LINE": 7, curve_entity: 4} and check.curves == ("spline" if spline else "polyline")
    area, perimeter = _transition_figures()
    _, got_area, got_perimeter, loops = _measure(tmp_path / "t.dxf", sagitta=1e-4)
    assert loops == 1
    # a polyline within the chord tolerance c of a curve of length L misses at most c L of area
    curves = 2 * math.pi * 100.0 * 1.05   # the developed circle edge, a little longer than 2 pi r
    assert abs(got_area - area) <= chord * curves
    assert 0 <= perimeter - got_perimeter <= 1e-3 * perimeter
    assert check.max_sagitta <= chord and check.passed


def test_full_annulus_is_two_circles(tmp_path):
    p = develop(ps.Revolution(ps.Line([0, 1, 0], [0, 3, 0])))
    check = dxf.write_dxf(p, tmp_path / "ring.dxf", name="ring")
    assert check.cut_entities == {"CIRCLE": 2}
    _, area, perimeter, loops = _measure(tmp_path / "ring.dxf")
    assert loops == 2 and rel(area, 8 * math.pi) < 1e-6 and rel(perimeter, 8 * math.pi) < 1e-6


def test_a_file_that_fails_its_check_is_never_written(tmp_path, cone_dxf):
    p = cone_dxf[0]
    target = tmp_path / "bad.dxf"
    target.write_text("old")
    broken = dataclasses.replace(p, outline=p.outline[:-1])   # an open outline
    with pytest.raises(CheckFailed, match="closed loop"):
        dxf.write_dxf(broken, target, name="bad")
    assert target.read_text() == "old" and sorted(x.name for x in tmp_path.iterdir()) == ["bad.dxf"]


def test_read_outline_agrees_with_the_independent_reader(cone_dxf):
    _, path, check = cone_dxf
    outline = dxf.read_outline(path)
    _, area, perimeter, _ = _measure(path)
    assert outline.closed and outline.loops == 1
    assert rel(outline.area, area) < 1e-6 and rel(outline.perimeter, perimeter) < 1e-6
    assert outline.area == pytest.approx(check.area, rel=1e-15)


def test_svg_has_the_outline_and_the_bend_lines(tmp_path, cone_dxf):
    p = cone_dxf[0]
    path = dxf.write_svg(p, tmp_path / "cone.svg", name="cone", material="S235")
    root = ElementTree.parse(path).getroot()
    ns = {"s": "http://www.w3.org/2000/svg"}
    d = root.find("s:path", ns).get("d")
    assert d.startswith("M") and d.count("A ") == 2 and d.rstrip().endswith("Z")
    assert len(root.findall("s:g/s:line", ns)) == len(p.rulings)
    assert "cone" in root.find("s:title", ns).text
