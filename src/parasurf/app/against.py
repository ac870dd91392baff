"""The B-reps beside parasurf's own: the user's (``--against``, ``Part.against``), the libraries', the measures.

A user's B-rep: :func:`match_files` gives ``check --against FILE...`` to the run's parts (one file
per part by product name or file name, or one file for a one-part run) as :class:`AgainstFiles`;
:func:`attach` makes it the part's ``against``; :func:`foreign_build` reads it
(:mod:`parasurf.interop.foreign`) in place of parasurf's build, so every figure of the part's
record is the user's B-rep's. Stages of :func:`parasurf.app.pipeline.process_part`, after the
independent projection: :func:`coverage_stage` (the check's coverage, and for a user's B-rep the
coverage measured again at a subsample of the check's own samples by ``BRepExtrema``);
:func:`operations_stage` (build123d / CadQuery operations and the sweeps' frame diagnosis,
:mod:`parasurf.interop`, opt-out); :func:`measures_stage` (accurate measures beside the kernel
default). The last two record what went wrong and never fail a part. :func:`pictures_stage` draws
the coverage map and the frame-angle plot; :func:`html_sections` puts all of it on the page.
"""
from __future__ import annotations

import argparse
import dataclasses
import html
import io
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import KernelError, UserError
from .scripts import one_line

__all__ = ["AgainstFiles", "match_files", "add_arguments", "add_operations_argument", "operations_wanted",
           "attach", "foreign_build", "judged_on_coverage", "IndependentCoverage", "AgainstSummary",
           "coverage_stage", "operations_stage", "measures_stage", "pictures_stage", "render_coverage",
           "render_frames", "html_sections", "INDEPENDENT_SAMPLES"]

#: samples of the check measured again by BRepExtrema for a user's B-rep: up to this many covered
#: and as many not covered, evenly spread
INDEPENDENT_SAMPLES = 128
#: sample grid of the operations' cross-checks (interop's default)
OPERATION_SAMPLES = (33, 33)
#: seconds allowed for each operation's Boolean self-interference check
OPERATION_TIMEOUT = 60.0


def _json_safe(d: dict) -> dict:
    from ..check.report import json_safe  # the check package loads the kernel: only when a record is made

    return json_safe(d)


# ---------------------------------------------------------------------------
# --against: files to parts
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class AgainstFiles:
    """The user's STEP files of a run, matched to its parts (the same for every part: sent to workers).

    Attributes
    ----------
    matches : tuple of (str, str)
        (part name, absolute path of its file).
    min_coverage : float or None
        ``--min-coverage``: the coverage required (None: the part's own, default all).
    """

    matches: tuple = ()
    min_coverage: float | None = None

    def path_for(self, name: str) -> str | None:
        """The file matched to the part ``name``, None when none is."""
        return dict(self.matches).get(name)


def _products(path) -> list:
    from ..interop.foreign import step_products

    try:
        return step_products(path, name="--against")
    except ValueError as exc:
        raise UserError(str(exc)) from None
    except KernelError as exc:
        raise UserError(f"--against: cannot read {path} ({exc})") from None


def _sole(path: str, products: list, name: str) -> dict:
    """A one-part run and one file: the file's only product, or the one named as the part."""
    if len(products) > 1 and name not in products:
        raise UserError(f"--against: {Path(path).name} holds {len(products)} products {products} and none is named "
                        f"{name!r} like the part")
    return {name: path}


def _by_name(files: list, names: list) -> dict:
    """Each file to the parts named like one of its products (or, for a file of one product, like the file)."""
    matches: dict = {}
    for path, products in files:
        stem = Path(path).stem
        hit = [n for n in names if n in products] or ([n for n in names if n == stem] if len(products) == 1 else [])
        if not hit:
            raise UserError(f"--against: no part is named like the products {products} of {Path(path).name} "
                            f"or like the file (parts: {', '.join(names)})")
        for n in hit:
            if n in matches:
                raise UserError(f"--against: part {n!r} is in both {Path(matches[n]).name} and {Path(path).name}")
            matches[n] = path
    return matches


def match_files(paths, parts, min_coverage: float | None = None) -> AgainstFiles:
    """The user's STEP files matched to ``parts`` (before anything is processed).

    Parameters
    ----------
    paths : sequence of path
        The ``--against`` files.
    parts : sequence of Part
        The run's parts.
    min_coverage : float, optional
        ``--min-coverage``, in (0, 1].

    Raises
    ------
    UserError
        A file cannot be read, matches no part, a part is in two files, or ``min_coverage`` is
        not a fraction (one line each, naming the file).
    """
    from ..check.coverage import min_coverage_arg

    try:
        min_coverage = min_coverage_arg(min_coverage)
    except ValueError as exc:
        raise UserError(f"--min-coverage: {exc}") from None
    names = [part.name for part in parts]
    files = [(str(Path(p).expanduser().resolve()), _products(p)) for p in paths]
    if len(files) == 1 and len(names) == 1:
        matches = _sole(files[0][0], files[0][1], names[0])
    else:
        matches = _by_name(files, names)
    return AgainstFiles(tuple(matches.items()), min_coverage)


def add_arguments(check) -> None:
    """``--against`` and ``--min-coverage`` on the ``check`` command's parser."""
    check.add_argument("--against", nargs="+", default=(), metavar="FILE.step",
                       help="check these STEP files (one per part by product or file name, or one for a "
                            "one-part script) against the formulas instead of parasurf's build; give it "
                            "after the scripts")
    check.add_argument("--min-coverage", type=float, default=None, metavar="F",
                       help="with --against: the share of the samples the file must carry, in (0, 1] "
                            "(below 1, an edited part judged on what it still carries; default 1)")


def add_operations_argument(parser) -> None:
    """``--operations`` / ``--no-operations`` on a command's parser."""
    parser.add_argument("--operations", action=argparse.BooleanOptionalAction, default=None,
                        help="also check the build123d and CadQuery operations of every revolution, sweep "
                             "and ruled part (default: on for gallery, off for build and check)")


def operations_wanted(command: str, flag: bool | None) -> bool:
    """Whether a run checks the library operations: ``flag``, by default only for ``gallery``.

    ``build`` makes a part's files: the operations comparison imports build123d and CadQuery and
    revolves or sweeps the part twice more (3 s and 280 MB on the mug, twice the rest of the
    build), so it is asked for there with ``--operations``; the gallery shows it for every part.
    """
    return command == "gallery" if flag is None else bool(flag)


def attach(part, files: AgainstFiles | None):
    """``part`` checked against its file of ``files`` (``Part.against``), or as it is when it has none."""
    if files is None or files.path_for(part.name) is None:
        return part
    path = files.path_for(part.name)
    min_coverage = part.min_coverage if files.min_coverage is None else files.min_coverage
    return dataclasses.replace(part, against=path, min_coverage=min_coverage)


def foreign_build(part):
    """The part's ``against`` read as the B-rep under check (:class:`parasurf.interop.foreign.ForeignShape`).

    A STEP file of several products gives the one named as the part.
    """
    from ..interop.foreign import foreign_shape

    shape = foreign_shape(part.against, part.name, name="against")
    return dataclasses.replace(shape, min_coverage=part.min_coverage)


def judged_on_coverage(report) -> bool:
    """The check judged the deviation on the covered samples (an edited part accepted)."""
    return report.coverage is not None and bool(report.coverage.judged)


# ---------------------------------------------------------------------------
# coverage
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class IndependentCoverage:
    """The check's coverage measured again by OpenCascade alone at some of its own samples.

    Attributes
    ----------
    method : str
    measured : int
        Samples measured (up to :data:`INDEPENDENT_SAMPLES` covered and as many not).
    max_difference : float or None
        Largest |BRepExtrema distance - the check's distance| over them.
    covered_max_distance : float or None
        Largest BRepExtrema distance over the covered ones.
    disagree : int
        Samples on the other side of the bound than the check says (beyond rounding).
    """

    method: str
    measured: int
    max_difference: float | None
    covered_max_distance: float | None
    disagree: int


@dataclass(frozen=True)
class AgainstSummary:
    """What was checked when the B-rep is the user's, and how.

    Attributes
    ----------
    source, file, product : str, str or None, str or None
        :class:`parasurf.interop.foreign.ForeignShape`'s (``file`` relative to the report when written).
    products : list
        Every product of the file.
    faces : int
        Faces of the user's B-rep.
    min_coverage : float
        The coverage required.
    judged : bool
        The deviation was judged on the covered samples.
    covered_max_distance, covered_rms_distance : float or None
    farthest : float or None
        The largest distance over every sample (the part's ``max_distance`` when not judged on
        the covered samples).
    trimmed : int
        Samples whose foot lay outside its trimmed face (measured again against the faces).
    independent : IndependentCoverage
    us, vs : list of float
        The check's sample parameters: the axes of the record's ``coverage_map`` (and of
        ``parasurf.check.sample.sample_params``), so that the samples can be measured again.
    """

    source: str
    file: str | None
    product: str | None
    products: list
    faces: int
    min_coverage: float
    judged: bool
    covered_max_distance: float | None
    covered_rms_distance: float | None
    farthest: float | None
    trimmed: int
    independent: IndependentCoverage
    us: list = field(default_factory=list)
    vs: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return _json_safe(asdict(self))


def _spread(index: np.ndarray, n: int) -> np.ndarray:
    """At most ``n`` of ``index``, evenly spread."""
    return index if index.size <= n else index[np.unique(np.linspace(0, index.size - 1, n).astype(int))]


def _independent_coverage(surface, built, report) -> IndependentCoverage:
    """BRepExtrema distances at a spread of the check's covered and uncovered samples (see the class)."""
    from ..kernel import distance as kernel_distance

    mask = np.asarray(report.coverage.mask).ravel()
    chosen = np.concatenate([_spread(np.nonzero(mask)[0], INDEPENDENT_SAMPLES),
                             _spread(np.nonzero(~mask)[0], INDEPENDENT_SAMPLES)])
    points = surface.grid(np.asarray(report.us), np.asarray(report.vs)).reshape(-1, 3)[chosen]
    theirs = kernel_distance.face_distances(built, points)
    ours = np.asarray(report.distances).ravel()[chosen]
    bound, slack = report.coverage.bound, 1e-12 * report.size
    outside = theirs > bound + slack
    inside = theirs < bound - slack
    disagree = int(np.count_nonzero((mask[chosen] & outside) | (~mask[chosen] & inside)))
    covered = theirs[mask[chosen]]
    return IndependentCoverage(
        "BRepExtrema to the faces (DistShapeShape's searches, set up once), at the check's samples", int(chosen.size),
        float(np.nanmax(np.abs(theirs - ours))) if chosen.size else None,
        float(np.nanmax(covered)) if covered.size else None, disagree)


def _summary(work) -> AgainstSummary:
    from ..kernel import topo

    built, cover = work.built, work.report.coverage
    independent = _independent_coverage(work.part.surface, built, work.report)
    return AgainstSummary(built.source, built.path, built.product, list(built.products),
                          topo.count(built, "face"), cover.min_coverage, cover.judged, cover.max_distance,
                          cover.rms_distance, cover.farthest, cover.trimmed, independent,
                          [float(u) for u in work.report.us], [float(v) for v in work.report.vs])


def coverage_stage(work) -> None:
    """The check's coverage into the record; for a user's B-rep, its summary and the independent coverage.

    The map is kept when the B-rep is the user's or some sample is not covered (an all-true map
    of parasurf's own build says nothing). Independent disagreements are the part's problems.
    """
    record, cover = work.record, work.report.coverage
    if cover is None:
        return
    record.coverage, record.covered = float(cover.fraction), int(cover.covered)
    record.covered_max_distance = cover.max_distance
    foreign = work.part.against is not None
    if foreign or not cover.complete:
        record.coverage_map = np.asarray(cover.mask, dtype=bool).tolist()
    if not foreign:
        return
    record.against = _summary(work)
    independent = record.against.independent
    if independent.disagree:
        record.problems.append(f"independent coverage ({independent.method}): {independent.disagree} of "
                               f"{independent.measured} samples lie on the other side of the bound "
                               f"{cover.bound:.3g} than the check found")


# ---------------------------------------------------------------------------
# operations and measures: never a problem of the part
# ---------------------------------------------------------------------------
def _operation_entry(op) -> dict:
    out = op.to_dict()
    out.pop("frames", None)
    out["seconds"] = None if op.report is None else op.report.timings.get("total")
    return out


def _frame_entry(op) -> dict:
    return {"library": op.library, "call": op.call, "options": dict(op.options), **op.frames.to_dict()}


def operations_stage(work) -> None:
    """Every library operation for the part, checked (:func:`parasurf.interop.check_operations`).

    Runs when the run asks for it (``work.operations``, off with ``--no-operations``) and the
    part is parasurf's own build; what the libraries do is information, never the part's problem.
    """
    if not work.operations or work.part.against is not None:
        return
    try:
        from ..interop import check_operations, operations

        ops = operations(work.part.surface)
        if not ops:
            return
        checked = check_operations(work.part.surface, ops, OPERATION_SAMPLES,
                                   self_intersection_timeout=OPERATION_TIMEOUT)
    except Exception as exc:  # noqa: BLE001 - a comparison that cannot be made is said, not fatal
        work.record.interop_problems.append(f"operations: {one_line(exc)}")
        return
    work.record.operations = [_operation_entry(op) for op in checked]
    work.record.frame_diagnosis = [_frame_entry(op) for op in checked if op.frames is not None]


@dataclass(frozen=True)
class MeasureSummary:
    """The B-rep's accurate measures beside the kernel default (:class:`parasurf.interop.measure.Measures`).

    ``note`` says, when ``default_off``, what build123d ``.volume`` / CadQuery ``Volume()`` give
    against the accurate figure.
    """

    area: float
    volume: float | None
    centroid: list
    area_error: float
    volume_error: float | None
    default_area: float
    default_volume: float | None
    default_area_off: float
    default_volume_off: float | None
    default_off: bool
    note: str | None

    def to_dict(self) -> dict:
        return _json_safe(asdict(self))


def _default_note(m, bound: float) -> str | None:
    """What build123d and CadQuery report beside the accurate figure, where they are off by more than ``bound``."""
    parts = []
    if m.default_volume_off is not None and m.default_volume_off > bound:
        parts.append(f"build123d .volume / CadQuery Volume() gives {m.default_volume:.10g}, accurate "
                     f"{m.volume:.10g} ({m.default_volume_off:.2g} relative)")
    if m.default_area_off > bound:
        parts.append(f"build123d .area / CadQuery Area() gives {m.default_area:.10g}, accurate {m.area:.10g} "
                     f"({m.default_area_off:.2g} relative)")
    return "; ".join(parts) or None


def measures_stage(work) -> None:
    """Accurate area, volume and centroid of the B-rep under check, beside the kernel default.

    A user's STEP file was measured accurately when it was read: those figures are taken.
    """
    try:
        from ..interop.measure import DEFAULT_OFF, measure

        m = measure(work.built, accurate=work.built.props if work.part.against is not None else None)
    except Exception as exc:  # noqa: BLE001 - a measure that cannot be made is said, not fatal
        work.record.interop_problems.append(f"measures: {one_line(exc)}")
        return
    summary = MeasureSummary(m.area, m.volume, list(m.centroid), m.area_error, m.volume_error, m.default_area,
                             m.default_volume, m.default_area_off, m.default_volume_off, m.default_off,
                             _default_note(m, DEFAULT_OFF))
    # beside how the check measured (``measures`` of the cross-check: scope, methods)
    work.record.measures = {**work.record.measures, **summary.to_dict()}


# ---------------------------------------------------------------------------
# pictures
# ---------------------------------------------------------------------------
#: colours of the coverage map: covered, not covered
COVERAGE_COLOURS = ("#2b8a3e", "#e8590c")


def _figure(size=(3.2, 2.4)):
    # the frame plot (lines and a legend): matplotlib's object API on an Agg canvas, never pyplot
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def render_coverage(us: np.ndarray, vs: np.ndarray, mask: np.ndarray, *, param_names=("u", "v")) -> bytes:
    """The coverage map over the (u, v) domain: samples the B-rep carries, and those it does not.

    Parameters
    ----------
    us, vs : (n,), (m,) array
        The sample parameters.
    mask : (n, m) bool array
        Covered samples.
    param_names : (str, str)
    """
    from . import pictures

    us, vs, covered = np.asarray(us, float), np.asarray(vs, float), np.asarray(mask, bool)
    if covered.shape != (us.size, vs.size):
        raise ValueError(f"mask: expected shape (len(us), len(vs)) = ({us.size}, {vs.size}), got {covered.shape}")
    n = covered.size
    title = f"coverage {np.count_nonzero(covered) / n:.1%} ({np.count_nonzero(covered)} of {n})"
    return pictures.render_classes(us, vs, (~covered).astype(int), list(COVERAGE_COLOURS), ["carried", "not carried"],
                                   title, param_names=param_names)


#: sweep options the frame plot's legend leaves out at these values (the libraries' defaults)
_DEFAULT_OPTIONS = {"transition": "transformed"}


def _label(entry: dict) -> str:
    options = {k: v for k, v in (entry.get("options") or {}).items() if _DEFAULT_OPTIONS.get(k) != v}
    return ", ".join([str(entry.get("library"))] + [f"{k}={v}" for k, v in options.items()])


def render_frames(diagnoses: list[dict]) -> bytes:
    """The roll of each kernel sweep's section frame against the formula's, along s (radians).

    Parameters
    ----------
    diagnoses : list of dict
        ``frame_diagnosis`` entries of a record (``s``, ``formula``, ``inflections``, library and mode).
    """
    fig = _figure((4.8, 2.4))
    ax = fig.add_axes((0.11, 0.18, 0.52, 0.68))
    for entry in diagnoses:
        roll = np.array([np.nan if x is None else x for x in entry["formula"]], dtype=float)
        # dashed for CadQuery: the two libraries share the kernel's sweep, so their lines often coincide
        ax.plot(np.asarray(entry["s"], float), roll, linewidth=1.2, label=_label(entry),
                linestyle=(0, (4, 2)) if entry.get("library") == "cadquery" else "-")
    for s in sorted({s for entry in diagnoses for s in entry.get("inflections") or []}):
        ax.axvline(s, color="#868e96", linestyle="--", linewidth=0.8)
    ax.set_xlabel("s", fontsize=8)
    ax.set_ylabel("roll against the formula (rad)", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_title("section frame of the kernel's sweep" + (" (dashed: inflections)" if any(
        entry.get("inflections") for entry in diagnoses) else ""), fontsize=8)
    fig.legend(loc="center left", bbox_to_anchor=(0.64, 0.52), fontsize=6, frameon=False)
    return _png(fig)


def _coverage_picture(work) -> bytes | None:
    cover = work.report.coverage if work.report is not None else None
    if cover is None or work.record.coverage_map is None:
        return None
    return render_coverage(work.report.us, work.report.vs, cover.mask,
                           param_names=tuple(work.part.surface.param_names))


def _frames_picture(work) -> bytes | None:
    return render_frames(work.record.frame_diagnosis) if work.record.frame_diagnosis else None


#: the pictures of this module: kind -> (work -> PNG bytes, or None when the part has nothing to show)
_PICTURES = {"coverage": _coverage_picture, "frames": _frames_picture}


def pictures_stage(work, folder: Path) -> None:
    """Draw the coverage map and the frame-angle plot where the part has them (``NAME-KIND.png``)."""
    from ..io import atomic

    record = work.record
    started = time.perf_counter()
    for kind, draw in _PICTURES.items():
        try:
            data = draw(work)
        except Exception as exc:  # noqa: BLE001 - a picture must not sink the part; say why instead
            record.picture_problems.append(f"{kind} picture: {one_line(exc)}")
            continue
        if data is None:
            continue
        path = Path(folder) / f"{work.part.name}-{kind}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic.write_bytes(path, data)
        record.pictures[kind] = str(path)
    record.timings["pictures_interop"] = time.perf_counter() - started


# ---------------------------------------------------------------------------
# the page
# ---------------------------------------------------------------------------
def _e(x) -> str:
    return html.escape("" if x is None else str(x), quote=True)


def _num(x, fmt: str = "{:.3e}") -> str:
    return "–" if x is None else fmt.format(x)


def _mark(value) -> str:
    return {True: '<span class="ok">yes</span>', False: '<span class="bad">no</span>'}.get(value, "–")


def _figure_html(p: dict, root: Path | None, kind: str, caption: str, width: int = 320) -> str:
    import base64

    rel = (p.get("pictures") or {}).get(kind)
    if rel is None:
        return ""
    try:
        data = (Path(rel) if root is None else root / rel).read_bytes()
    except OSError:
        return ""
    uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return (f'<figure style="width:{width + 6}px"><img alt="{_e(p["name"])} {kind}" width="{width}" height="240" '
            f'style="width:{width}px" src="{uri}"><figcaption>{_e(caption)}</figcaption></figure>')


def _relative(a, b) -> float | None:
    if a is None or b is None or not a:
        return None
    return abs(b - a) / abs(a)


def _figures_cells(distance, angle, area, volume, valid, passed, seconds) -> str:
    return (f'<td class="num">{_num(distance)}</td><td class="num">{_num(angle)}</td>'
            f'<td class="num">{_num(area, "{:.1e}")}</td><td class="num">{_num(volume, "{:.1e}")}</td>'
            f'<td>{_mark(valid)}</td><td>{_mark(passed)}</td><td class="num">{_num(seconds, "{:.1f}")}</td>')


def _call_row(call: str, why: str = "") -> str:
    """The call as a user writes it, under its figures (and why it did not pass)."""
    reason = f'<br><small class="bad">{_e(why)}</small>' if why else ""
    return f'<tr class="errrow"><td colspan="8"><code>{_e(call)}</code>{reason}</td></tr>'


def _parasurf_rows(p: dict) -> list[str]:
    cells = _figures_cells(p.get("max_distance"), p.get("max_normal_angle"),
                           _relative(p.get("area_analytic"), p.get("area_brep")),
                           _relative(p.get("volume_analytic"), p.get("volume_brep")), p.get("valid"),
                           p.get("check_passed"), (p.get("timings") or {}).get("check"))
    return [f'<tr><td class="nowrap"><b>parasurf</b><br><small>{_e(p.get("kind"))}</small></td>{cells}</tr>',
            _call_row("parasurf.to_brep(surface)")]


def _operation_rows(op: dict) -> list[str]:
    mode = ", ".join(f"{k}={v}" for k, v in (op.get("options") or {}).items())
    cells = _figures_cells(op.get("max_distance"), op.get("max_normal_angle"), op.get("area_error"),
                           op.get("volume_error"), op.get("valid"), op.get("passed"), op.get("seconds"))
    why = "" if op.get("passed") else "; ".join(op.get("reasons") or [])
    return [f'<tr><td class="nowrap">{_e(op.get("library"))}<br><small>{_e(mode)}</small></td>{cells}</tr>',
            _call_row(str(op.get("call")), why)]


def _operations_html(p: dict, root: Path | None) -> list[str]:
    ops = p.get("operations") or []
    if not ops:
        return []
    head = ("<tr><th>B-rep</th><th>max distance</th><th>max normal angle (rad)</th><th>area error</th>"
            "<th>volume error</th><th>valid</th><th>passed</th><th>check (s)</th></tr>")
    rows = _parasurf_rows(p) + [row for op in ops for row in _operation_rows(op)]
    out = ["<h3>parasurf beside the libraries' operations</h3>",
           f'<div class="scroll"><table class="operations">{head}{"".join(rows)}</table></div>']
    frames = _figure_html(p, root, "frames", "roll of each sweep's section frame against the formula's, along s",
                          480)
    if frames:
        out.append(f'<div class="pics">{frames}</div>')
    return out


def _against_rows(a: dict, p: dict) -> list[tuple[str, str]]:
    ind = a.get("independent") or {}
    rows = [("B-rep", f'{_e(a.get("source"))} {_e(a.get("file"))}'
                      + (f' <small>(product {_e(a.get("product"))} of {len(a.get("products") or [])})</small>'
                         if len(a.get("products") or []) > 1 else "")),
            ("faces", str(a.get("faces"))),
            ("coverage required", f'{a.get("min_coverage"):.4g}' + (" (judged on the covered samples)"
                                                                    if a.get("judged") else "")),
            ("covered max distance", _num(a.get("covered_max_distance"))),
            ("max distance over every sample", _num(a.get("farthest"))),
            ("feet outside a trimmed face", str(a.get("trimmed")))]
    if ind:
        rows.append(("independent coverage", f'{ind.get("measured")} samples, max difference '
                     f'{_num(ind.get("max_difference"))}, {ind.get("disagree")} disagree '
                     f'<small>({_e(ind.get("method"))})</small>'))
    return rows


def _coverage_html(p: dict, root: Path | None) -> list[str]:
    if p.get("coverage") is None or (p.get("coverage_map") is None and not p.get("against")):
        return []
    total = p.get("samples") and int(np.prod(p["samples"]))
    rows = [("coverage", f'{p["coverage"]:.4g} <small>({p.get("covered")} of {total} samples within '
                         f'{_num(p.get("distance_bound"), "{:.1e}")})</small>')]
    rows += _against_rows(p["against"], p) if p.get("against") else []
    table = "<table>" + "".join(f"<tr><th>{_e(k)}</th><td>{v}</td></tr>" for k, v in rows) + "</table>"
    picture = _figure_html(p, root, "coverage", "samples the B-rep carries within the bound, over (u, v)")
    return ["<h3>Coverage</h3>", f'<div class="cols"><div>{table}</div><div class="pics">{picture}</div></div>']


def _measures_html(p: dict) -> list[str]:
    m = p.get("measures") or {}
    if m.get("area") is None:  # the check's own entries only (how it measured): no accurate figures
        return []
    volume = "" if m.get("volume") is None else (f'volume {m["volume"]:.10g} <small>(± {m["volume_error"]:.1e} '
                                                  f'relative; kernel default {m["default_volume"]:.10g})</small>, ')
    text = (f'{volume}area {m["area"]:.10g} <small>(± {m["area_error"]:.1e}; kernel default '
            f'{m["default_area"]:.10g})</small>, centroid ({", ".join(f"{c:.6g}" for c in m["centroid"])})')
    out = ["<h3>Measures of the B-rep</h3>", f'<p class="desc">{text}</p>']
    if m.get("note"):
        out.append(f'<div class="reason"><b>kernel default off:</b> {_e(m["note"])}</div>')
    return out


def html_sections(p: dict, root: Path | None = None) -> list[str]:
    """The part's coverage, measures and operations table as HTML (nothing for what the part has not)."""
    out = _coverage_html(p, root) + _measures_html(p) + _operations_html(p, root)
    if p.get("interop_problems"):
        out.append('<p class="bad">' + _e("; ".join(p["interop_problems"])) + "</p>")
    return out
