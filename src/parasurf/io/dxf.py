"""DXF and SVG of a flat pattern (:mod:`parasurf.analytic.develop`), for cutting and for the page.

The DXF carries the cut contour on layer ``CUT`` (exact LINE and ARC entities where the developed
edge is straight or circular, otherwise an LWPOLYLINE within a stated chord tolerance or, on
request, a SPLINE through the same points), the rulings to roll or bend along on layer ``BEND``
(dashed), the part's name, material and sheet data as TEXT on layer ``TEXT``, and the length unit
in ``$INSUNITS``. It is written whole or not at all: the temporary file is re-read with ezdxf and
verified (the CUT entities chain into one closed loop whose area and perimeter match the developed
figures within their bound) before it is renamed into place. ezdxf is imported on first use.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple
from xml.etree import ElementTree

from ..analytic.develop import DEFAULT_FLAT_TOLERANCES, ArcSegment, CurveSegment, FlatPattern, LineSegment
from ..errors import CheckFailed
from . import atomic

__all__ = ["INSUNITS", "DxfCheck", "DxfOutline", "write_dxf", "read_outline", "write_svg"]

#: $INSUNITS codes of the DXF header
INSUNITS = {"mm": 4, "inch": 1, "m": 6}
#: relative bound on what writing and reading back may change in exact entities (17-digit floats)
EXACT = 1e-9
#: width of the SVG on the page, pixels (the drawing scales with its viewBox)
_PAGE_WIDTH = 800
_LAYERS = (("CUT", 1, "CONTINUOUS"), ("BEND", 5, "DASHED"), ("TEXT", 7, "CONTINUOUS"))


@dataclass(frozen=True)
class DxfCheck:
    """What the written DXF was verified to hold (read back with ezdxf, independently of the writer).

    Attributes
    ----------
    path : str
    unit : str
    insunits : int
        The header's $INSUNITS as read back.
    cut_entities : dict
        Entity counts on layer CUT by type (LINE, ARC, LWPOLYLINE, SPLINE).
    bend_lines : int
    texts : tuple of str
    closed : bool
        The CUT entities chain into one closed loop.
    area, perimeter : float
        Measured on the file: exact for LINE and ARC, shoelace on polylines and flattened splines.
    area_expected, perimeter_expected : float
        The developed figures (:attr:`FlatPattern.area`, :attr:`FlatPattern.perimeter`).
    area_error, perimeter_error : float
        Relative differences.
    area_bound, perimeter_bound : float
        Relative bounds: ``EXACT`` plus what the chords may lose (zero when every edge is exact).
    chord : float
        Chord tolerance of the polylines (model units).
    max_sagitta : float
        Largest chord-to-curve distance measured while sampling the curves.
    curves : str
        "polyline" or "spline".
    """

    path: str
    unit: str
    insunits: int
    cut_entities: dict[str, int]
    bend_lines: int
    texts: tuple[str, ...]
    closed: bool
    area: float
    perimeter: float
    area_expected: float
    perimeter_expected: float
    area_error: float
    perimeter_error: float
    area_bound: float
    perimeter_bound: float
    chord: float
    max_sagitta: float
    curves: str

    @property
    def passed(self) -> bool:
        return self.closed and self.area_error <= self.area_bound and self.perimeter_error <= self.perimeter_bound


class _Budget(NamedTuple):
    """What the approximated entities may lose: area, length, largest sagitta."""

    area: float
    length: float
    sagitta: float


# ---------------------------------------------------------------------------
# writing: one function per segment type
# ---------------------------------------------------------------------------
@functools.singledispatch
def _add_cut(segment: Any, msp: Any, chord: float, spline: bool) -> _Budget:
    raise TypeError(f"no DXF entity for a {type(segment).__name__}")


@_add_cut.register
def _(segment: LineSegment, msp: Any, chord: float, spline: bool) -> _Budget:
    msp.add_line(segment.start, segment.end, dxfattribs={"layer": "CUT"})
    return _Budget(0.0, 0.0, 0.0)


@_add_cut.register
def _(segment: ArcSegment, msp: Any, chord: float, spline: bool) -> _Budget:
    if abs(segment.end_angle - segment.start_angle) >= 2.0 * math.pi * (1.0 - 1e-12):
        msp.add_circle(segment.center, segment.radius, dxfattribs={"layer": "CUT"})   # a whole loop
        return _Budget(0.0, 0.0, 0.0)
    # a DXF arc runs counter-clockwise from its start angle: a clockwise piece is written reversed
    a0, a1 = sorted((segment.start_angle, segment.end_angle))
    msp.add_arc(segment.center, segment.radius, math.degrees(a0), math.degrees(a1), dxfattribs={"layer": "CUT"})
    return _Budget(0.0, 0.0, 0.0)


@_add_cut.register
def _(segment: CurveSegment, msp: Any, chord: float, spline: bool) -> _Budget:
    fit = segment.points(chord)
    pts = [(float(x), float(y)) for x, y in fit.points]
    if spline:
        msp.add_cad_spline_control_frame(pts, dxfattribs={"layer": "CUT"})
    else:
        msp.add_lwpolyline(pts, format="xy", dxfattribs={"layer": "CUT"})
    return _Budget(fit.area_bound, fit.length_bound, fit.max_sagitta)


def _new_document(unit: str) -> Any:
    import ezdxf

    # the standard linetypes (DASHED for the bend lines); TEXT uses the default style
    doc = ezdxf.new("R2010", setup=["linetypes"])  # type: ignore[attr-defined]
    doc.header["$INSUNITS"] = INSUNITS[unit]
    doc.header["$MEASUREMENT"] = 0 if unit == "inch" else 1
    for name, color, linetype in _LAYERS:
        doc.layers.add(name, color=color, linetype=linetype)
    return doc


def _text_lines(pattern: FlatPattern, name: str, material: str, unit: str) -> list[str]:
    lines = [name, f"material: {material or 'not given'}"]
    if pattern.thickness > 0:
        lines.append(f"t = {pattern.thickness:g} {unit}, K-factor {pattern.kfactor:g}: neutral surface developed")
    return lines


def _add_texts(msp: Any, pattern: FlatPattern, lines: list[str]) -> None:
    xmin, ymin, xmax, ymax = pattern.bbox
    height = max(0.025 * max(xmax - xmin, ymax - ymin), 1e-6)
    for i, line in enumerate(lines):
        msp.add_text(line, height=height, dxfattribs={"layer": "TEXT"}).set_placement(
            (xmin, ymin - (1.6 * i + 2.0) * height))


def _document(pattern: FlatPattern, name: str, material: str, unit: str, chord: float,
              spline: bool) -> tuple[Any, _Budget]:
    doc = _new_document(unit)
    msp = doc.modelspace()
    budget = [_add_cut(s, msp, chord, spline) for s in pattern.outline]
    for r in pattern.rulings:
        msp.add_line(r.start, r.end, dxfattribs={"layer": "BEND"})
    _add_texts(msp, pattern, _text_lines(pattern, name, material, unit))
    return doc, _Budget(sum(b.area for b in budget), sum(b.length for b in budget),
                        max((b.sagitta for b in budget), default=0.0))


def write_dxf(pattern: FlatPattern, path: Any, *, name: str, material: str = "", unit: str = "mm",
              chord: float | None = None, spline: bool = False) -> DxfCheck:
    """Write the pattern as DXF (atomically, verified on the re-read file) and return the check.

    Parameters
    ----------
    pattern : FlatPattern
    path : str or os.PathLike
    name, material : str
        Written as TEXT on layer TEXT.
    unit : {"mm", "inch", "m"}
        The unit the model is in, recorded in $INSUNITS (nothing is scaled).
    chord : float, optional
        Chord tolerance of curved edges, model units; default ``FlatTolerances.chord`` (0.01).
    spline : bool
        Write curved edges as SPLINE through the polyline's points instead of LWPOLYLINE.

    Raises
    ------
    CheckFailed
        The file read back is not one closed loop or its area or perimeter is off; nothing is written.
    """
    if unit not in INSUNITS:
        raise ValueError(f"unit: expected one of {', '.join(INSUNITS)}, got {unit!r}")
    chord = DEFAULT_FLAT_TOLERANCES.chord if chord is None else float(chord)
    if not chord > 0:
        raise ValueError(f"chord: expected a positive chord tolerance, got {chord!r}")
    doc, budget = _document(pattern, name, material, unit, chord, spline)
    target = Path(path)

    def check(tmp: str) -> DxfCheck:
        return _verify(tmp, target, pattern, unit, chord, budget, spline)

    result: DxfCheck = atomic.atomic_write(target, lambda tmp: doc.saveas(tmp), check)
    return result


# ---------------------------------------------------------------------------
# reading back: one closed loop, its area and perimeter
# ---------------------------------------------------------------------------
class _Piece(NamedTuple):
    start: tuple[float, float]
    end: tuple[float, float]
    green: float
    length: float
    vertices: tuple[tuple[float, float], ...]   # points along it, for the nesting test of loops


def _polyline_piece(pts: list[tuple[float, float]]) -> _Piece:
    green = sum(0.5 * (x0 * y1 - x1 * y0) for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:]))
    length = sum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:]))
    return _Piece(pts[0], pts[-1], green, length, tuple(pts))


def _arc_piece(cx: float, cy: float, r: float, a0: float, a1: float) -> _Piece:
    arc = ArcSegment((cx, cy), r, a0, a1)
    return _Piece(arc.start, arc.end, arc.green, arc.length, tuple(arc.points(1e-3 * r).points.tolist()))


def _entity_piece(e: Any, flatten: float) -> _Piece:
    """Start, end, area share and length of one CUT entity as the file states it."""
    kind = e.dxftype()
    if kind == "LINE":
        return _polyline_piece([(e.dxf.start.x, e.dxf.start.y), (e.dxf.end.x, e.dxf.end.y)])
    if kind in ("ARC", "CIRCLE"):
        c, r = e.dxf.center, e.dxf.radius
        if kind == "CIRCLE":
            return _arc_piece(c.x, c.y, r, 0.0, 2.0 * math.pi)
        a0 = math.radians(e.dxf.start_angle)
        sweep = math.radians((e.dxf.end_angle - e.dxf.start_angle) % 360.0) or 2.0 * math.pi
        return _arc_piece(c.x, c.y, r, a0, a0 + sweep)
    if kind == "LWPOLYLINE":
        pts = [(float(x), float(y)) for x, y in e.get_points("xy")]
        return _polyline_piece(pts + pts[:1] if e.closed else pts)
    if kind == "SPLINE":
        return _polyline_piece([(v.x, v.y) for v in e.flattening(flatten)])
    raise CheckFailed(f"layer CUT holds a {kind} entity, which the outline never uses")


def _next(end: tuple[float, float], todo: list[_Piece], tol: float) -> tuple[int, bool] | None:
    """Index of a piece that starts (False) or ends (True: to be reversed) at ``end``."""
    for i, p in enumerate(todo):
        if math.dist(end, p.start) <= tol:
            return i, False
        if math.dist(end, p.end) <= tol:
            return i, True
    return None


def _loops(pieces: list[_Piece], tol: float) -> tuple[list[tuple[float, list[tuple[float, float]]]], bool]:
    """Chain the pieces end to start (reversing where needed) into loops: ([(area, vertices)], all closed)."""
    todo = list(pieces)
    loops: list[tuple[float, list[tuple[float, float]]]] = []
    while todo:
        first = todo.pop(0)
        start, end, area, verts = first.start, first.end, first.green, list(first.vertices)
        while math.dist(start, end) > tol:
            found = _next(end, todo, tol)
            if found is None:
                return loops, False
            p = todo.pop(found[0])
            end, area = (p.start, area - p.green) if found[1] else (p.end, area + p.green)
            verts += list(reversed(p.vertices) if found[1] else p.vertices)
        loops.append((abs(area), verts))
    return loops, bool(loops)


def _inside(point: tuple[float, float], polygon: list[tuple[float, float]]) -> bool:
    x, y = point
    inside = False
    for (x0, y0), (x1, y1) in zip(polygon, polygon[1:] + polygon[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _enclosed_area(loops: list[tuple[float, list[tuple[float, float]]]]) -> float:
    """Area inside the loops: a loop inside an odd number of others is a hole."""
    total = 0.0
    for i, (area, verts) in enumerate(loops):
        depth = sum(_inside(verts[0], other) for j, (_, other) in enumerate(loops) if j != i)
        total += -area if depth % 2 else area
    return total


class DxfOutline(NamedTuple):
    """The CUT layer of a DXF file as read: every loop closed, enclosed area, perimeter, loops, entity counts."""

    closed: bool
    area: float
    perimeter: float
    loops: int
    counts: dict[str, int]


def read_outline(path: Any, *, flatten: float = 1e-4) -> DxfOutline:
    """Read a DXF file's CUT layer with ezdxf and measure it (splines flattened to ``flatten``).

    The entities are chained into loops (each must close); the area is that of the outer loops
    less their holes; the perimeter is the total length.
    """
    import ezdxf

    doc = ezdxf.readfile(str(path))  # type: ignore[attr-defined]
    cut = [e for e in doc.modelspace() if e.dxf.layer == "CUT"]
    pieces = [_entity_piece(e, flatten) for e in cut]
    size = max((p.length for p in pieces), default=0.0)
    loops, closed = _loops(pieces, 1e-9 * max(size, 1e-300))
    counts: dict[str, int] = {}
    for e in cut:
        counts[e.dxftype()] = counts.get(e.dxftype(), 0) + 1
    return DxfOutline(closed, _enclosed_area(loops), sum(p.length for p in pieces), len(loops), counts)


def _verify(tmp: str, target: Path, pattern: FlatPattern, unit: str, chord: float, budget: _Budget,
            spline: bool) -> DxfCheck:
    import ezdxf

    outline = read_outline(tmp, flatten=0.05 * chord)
    doc = ezdxf.readfile(tmp)  # type: ignore[attr-defined]
    msp = doc.modelspace()
    bends = sum(1 for e in msp if e.dxf.layer == "BEND" and e.dxftype() == "LINE")
    texts = tuple(e.dxf.text for e in msp if e.dxftype() == "TEXT")
    a, p = pattern.area, pattern.perimeter
    result = DxfCheck(str(target), unit, int(doc.header.get("$INSUNITS", 0)), outline.counts, bends, texts,
                      outline.closed, outline.area, outline.perimeter, a, p, abs(outline.area - a) / a,
                      abs(outline.perimeter - p) / p, EXACT + budget.area / a, EXACT + budget.length / p,
                      chord, budget.sagitta, "spline" if spline else "polyline")
    problems = []
    if not result.closed or outline.loops != pattern.loops:
        problems.append(f"the CUT entities do not chain into {pattern.loops} closed loop(s) (found {outline.loops}, "
                        f"{'all' if result.closed else 'not all'} closed)")
    if result.area_error > result.area_bound:
        problems.append(f"area {outline.area:.12g} against {a:.12g} (relative {result.area_error:.3g} "
                        f"> {result.area_bound:.3g})")
    if result.perimeter_error > result.perimeter_bound:
        problems.append(f"perimeter {outline.perimeter:.12g} against {p:.12g} (relative "
                        f"{result.perimeter_error:.3g} > {result.perimeter_bound:.3g})")
    if result.insunits != INSUNITS[unit] or bends != len(pattern.rulings):
        problems.append(f"$INSUNITS {result.insunits} (expected {INSUNITS[unit]}), {bends} BEND lines "
                        f"(expected {len(pattern.rulings)})")
    if problems:
        raise CheckFailed(f"{target}: the DXF read back fails its check: " + "; ".join(problems))
    return result


# ---------------------------------------------------------------------------
# SVG for the page
# ---------------------------------------------------------------------------
def _svg_path(segments: tuple[Any, ...], to_svg: Any, chord: float) -> str:
    """One SVG path for the outline: M at each loop's start, L for lines and polylines, A for arcs."""
    d: list[str] = []
    end = None
    for s in segments:
        if end is None or math.dist(end, s.start) > 1e-9 * max(s.length, 1e-300):
            x, y = to_svg(s.start)
            d += (["Z"] if d else []) + [f"M {x:.6g} {y:.6g}"]
        d += _svg_segment(s, to_svg, chord)
        end = s.end
    return " ".join(d + ["Z"])


@functools.singledispatch
def _svg_segment(segment: Any, to_svg: Any, chord: float) -> list[str]:
    """Lines and curves: L to each vertex after the first (curves within the chord tolerance)."""
    return [f"L {px:.6g} {py:.6g}" for px, py in (to_svg(q) for q in segment.points(chord).points[1:])]


@_svg_segment.register
def _(segment: ArcSegment, to_svg: Any, chord: float) -> list[str]:
    # an SVG arc cannot close on itself: split sweeps of pi or more in two
    s = segment
    n = 2 if abs(s.end_angle - s.start_angle) >= math.pi else 1
    out = []
    for k in range(1, n + 1):
        px, py = to_svg(s._at(s.start_angle + (s.end_angle - s.start_angle) * k / n))
        # the page's y points down, which turns a counter-clockwise arc into a clockwise one, and
        # SVG's sweep-flag 1 is the clockwise sense on the page
        sweep = 0 if s.end_angle > s.start_angle else 1
        out.append(f"A {s.radius:.6g} {s.radius:.6g} 0 0 {sweep} {px:.6g} {py:.6g}")
    return out


def write_svg(pattern: FlatPattern, path: Any, *, name: str, material: str = "", unit: str = "mm",
              chord: float | None = None) -> Path:
    """Write the pattern as a self-contained SVG (cut contour solid, bend lines dashed), atomically."""
    chord = DEFAULT_FLAT_TOLERANCES.chord if chord is None else float(chord)
    xmin, ymin, xmax, ymax = pattern.bbox
    span = max(xmax - xmin, ymax - ymin, 1e-300)
    margin, stroke = 0.04 * span, 0.003 * span
    text_h = 0.035 * span
    width, height = (xmax - xmin) + 2 * margin, (ymax - ymin) + 2 * margin + 3.2 * text_h

    def to_svg(p: Any) -> tuple[float, float]:
        return (p[0] - xmin + margin, ymax - p[1] + margin)

    bends = "".join(f'<line x1="{a[0]:.6g}" y1="{a[1]:.6g}" x2="{b[0]:.6g}" y2="{b[1]:.6g}"/>'
                    for a, b in ((to_svg(r.start), to_svg(r.end)) for r in pattern.rulings))
    label = _escape(f"{name} — {material or 'material not given'} — area {pattern.area:.6g} {unit}², "
                    f"perimeter {pattern.perimeter:.6g} {unit}")
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:.6g} {height:.6g}" '
           f'width="{_PAGE_WIDTH}" height="{_PAGE_WIDTH * height / width:.0f}">'
           f'<title>{_escape(name)}</title>'
           f'<path d="{_svg_path(pattern.outline, to_svg, chord)}" fill="#dfe6ee" stroke="#c0392b" '
           f'stroke-width="{stroke:.3g}" fill-rule="evenodd"/>'
           f'<g stroke="#2e5cb8" stroke-width="{0.6 * stroke:.3g}" '
           f'stroke-dasharray="{6 * stroke:.3g} {3 * stroke:.3g}">'
           f'{bends}</g>'
           f'<text x="{margin:.6g}" y="{height - margin:.6g}" font-size="{text_h:.3g}" '
           f'font-family="sans-serif">{label}</text></svg>')
    target = Path(path)
    atomic.atomic_write(target, atomic.bytes_producer(svg.encode("utf-8")), _check_svg)
    return target


def _check_svg(tmp: str) -> None:
    root = ElementTree.parse(tmp).getroot()
    if root.find("{http://www.w3.org/2000/svg}path") is None:
        raise CheckFailed(f"{tmp}: the SVG read back has no outline path")


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")
