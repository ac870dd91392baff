"""The B-reps a CAD user makes of the chapter's constructions, cross-checked against the formulas.

:func:`operations` makes every build123d 0.12 / CadQuery 2.8 call a user would make for one
analytic surface: ``revolve`` of a revolution's profile about its axis, ``sweep`` of a sweep's
placed section along its path in every frame mode the library offers (``is_frenet`` False / True;
the ``transformed`` / ``right`` / ``round`` transitions for a path with corners), a ruled loft for
a ruled surface or a bilinear patch, ``extrude`` for a translational sweep; the curves go in as
the user would pass them (:mod:`.curves`). A library that raises gives an :class:`Operation`
holding its words: a result, not a crash. :func:`check_operations` cross-checks each result
(:func:`parasurf.check.cross_check`) with bounds derived from the cross-check's own and the
operation's error budget, measures its solid accurately (:func:`.measure.measure`) against the
capped analytic solid (:func:`.reference.reference_volume`) and, for sweeps, diagnoses its frame
(:func:`.frames.frame_diagnosis`).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..analytic.base import Surface
from ..analytic.curves import Line
from ..analytic.surfaces.revolution import Revolution
from ..analytic.surfaces.ruled import Bilinear, Ruled
from ..analytic.surfaces.sweep import Sweep
from ..check import cross_check
from ..errors import KernelError
from ..kernel import topo
from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from ._json import json_safe
from .curves import DEFAULT_POINTS, curve_input, deviation
from .frames import FrameDiagnosis, frame_diagnosis
from .libraries import LIBRARIES, Call
from .measure import measure
from .paths import sweep_path
from .reference import reference_volume
from .shapes import topods

__all__ = ["Operation", "InputRecord", "operations", "check_operations", "PIPE_TOLERANCE"]

#: BRepOffsetAPI_MakePipeShell's default 3-D approximation tolerance (Tol3d), which build123d's
#: and CadQuery's sweeps keep: the kernel's own promise for a swept surface (absolute, model units)
PIPE_TOLERANCE = 1e-4

#: sample grid of the cross-check of an operation
DEFAULT_SAMPLES = (33, 33)


@dataclass(frozen=True)
class InputRecord:
    """One curve an operation was given, and how far the library's edge is from the exact curve.

    Attributes
    ----------
    role : str
        "profile", "section", "path", "curve0" or "curve1".
    kind : str
        :attr:`.curves.CurveInput.kind`.
    description : str
    n_points : int or None
        N of a spline input; None when exact.
    distance, angle : float
        Measured deviation of the library edge (model units; radians).
    """

    role: str
    kind: str
    description: str
    n_points: int | None
    distance: float
    angle: float


@dataclass
class Operation:
    """One library call for one analytic surface, and (after :func:`check_operations`) its check.

    Attributes
    ----------
    library : str
        "build123d" or "cadquery".
    construction : str
        "revolve", "sweep", "loft" or "extrude".
    call : str
        The call as a user writes it (``*_points`` stand for a spline input's N points).
    options : dict
        The mode of a sweep (``is_frenet``, ``transition``); empty otherwise.
    shape : object
        What the library returned (build123d Part / Shell, CadQuery Workplane / Shape); None
        when it raised.
    inputs : tuple of InputRecord
    kernel_tolerance : float
        The kernel operation's own approximation tolerance (:data:`PIPE_TOLERANCE` for sweeps).
    reach : float
        Sweeps: largest distance of the section from the path's start point (lever arm of a
        frame tilt).
    error : str or None
        The library's exception, when it raised.
    checked : bool
        Set by :func:`check_operations`; the fields below are None before.
    tolerance : float or None
        The distance bound the check used.
    exact : bool or None
        Whether the exact bounds applied.
    max_distance, max_normal_angle, area_error : float or None
        From the cross-check (relative area error of the faces carrying the surface).
    volume_analytic, volume_brep, volume_error : float or None
        The capped analytic solid's volume, the operation's solid's accurate volume, their
        relative difference.
    valid, passed : bool or None
    bounds : dict
    reasons : list of str
    frames : FrameDiagnosis or None
        Sweeps: the roll of the kernel's section frame against the analytic frames along s
        (:func:`~parasurf.interop.frames.frame_diagnosis`).
    report : CheckReport or None
        The whole cross-check (not in :meth:`to_dict`).
    """

    library: str
    construction: str
    call: str
    options: dict = field(default_factory=dict)
    shape: Any = field(default=None, repr=False)
    inputs: tuple = ()
    kernel_tolerance: float = 0.0
    reach: float = 0.0
    error: str | None = None
    checked: bool = False
    tolerance: float | None = None
    exact: bool | None = None
    max_distance: float | None = None
    max_normal_angle: float | None = None
    area_error: float | None = None
    volume_analytic: float | None = None
    volume_brep: float | None = None
    volume_error: float | None = None
    valid: bool | None = None
    passed: bool | None = None
    bounds: dict = field(default_factory=dict)
    reasons: list = field(default_factory=list)
    frames: FrameDiagnosis | None = field(default=None, repr=False)
    report: Any = field(default=None, repr=False)

    _LEFT_OUT = ("shape", "report")

    @property
    def inputs_exact(self) -> bool:
        """Every input is the exact curve (no spline interpolation)."""
        return all(rec.n_points is None for rec in self.inputs)

    def budget(self) -> float:
        """The inputs' share of the distance bound (model units): the construction's rule in :data:`_BUDGETS`."""
        return _BUDGETS.get(self.construction, _largest_deviation)(self)

    def to_dict(self) -> dict:
        """JSON-ready: every field but the shape and the report, inputs as dicts."""
        out = {k: v for k, v in asdict(replace(self, shape=None, report=None)).items() if k not in self._LEFT_OUT}
        return json_safe(out)


def _largest_deviation(op: Operation) -> float:
    """Revolve, extrude, loft: the surface moves with its generating curves, by their largest deviation."""
    return max((rec.distance for rec in op.inputs), default=0.0)


def _sweep_deviation(op: Operation) -> float:
    """Sweep: the section's and the path's deviations, plus the frame's tilt (the path's tangent
    error) times the section's reach from the path."""
    path = next((rec for rec in op.inputs if rec.role == "path"), None)
    return sum(rec.distance for rec in op.inputs) + (op.reach * path.angle if path is not None else 0.0)


#: the error-budget rule of each construction (default: :func:`_largest_deviation`)
_BUDGETS: dict[str, Callable[[Operation], float]] = {"sweep": _sweep_deviation}

#: the diagnosis run beside the cross-check, by construction
_DIAGNOSES: dict[str, Callable] = {"sweep": frame_diagnosis}


# ---------------------------------------------------------------------------
# recipes: what a user hands to which operation, by surface type
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Recipe:
    """The inputs of one construction; :meth:`calls` gives the library's calls for them."""

    construction: str
    roles: dict                      # role -> list of CurveInput
    closed: bool
    params: dict
    kernel_tolerance: float = 0.0
    reach: float = 0.0

    def calls(self, library, codes: dict) -> list[tuple[dict, Call]]:
        return _CALLS[self.construction](self, library, codes)


def _revolve_calls(recipe, library, codes):
    p = recipe.params
    return [({}, library.revolve(recipe.roles["profile"], codes["profile"], recipe.closed, p["axis_point"],
                                 p["axis_direction"], p["angle"]))]


def _sweep_calls(recipe, library, codes):
    path = recipe.roles["path"]
    corners = sum(len(library.edges(spec)) for spec in path)
    return [({"is_frenet": mode.is_frenet, "transition": mode.transition},
             library.sweep(recipe.roles["section"], codes["section"], path, codes["path"], recipe.closed, mode))
            for mode in library.sweep_modes(corners, recipe.closed)]


def _loft_calls(recipe, library, codes):
    return [({}, library.loft(recipe.roles["curve0"], codes["curve0"], recipe.roles["curve1"], codes["curve1"],
                              recipe.closed))]


def _extrude_calls(recipe, library, codes):
    return [({}, library.extrude(recipe.roles["profile"], codes["profile"], recipe.closed, recipe.params["vector"]))]


_CALLS: dict[str, Callable] = {"revolve": _revolve_calls, "sweep": _sweep_calls, "loft": _loft_calls,
                               "extrude": _extrude_calls}


def _size_of(points: np.ndarray) -> float:
    pts = np.asarray(points).reshape(-1, 3)
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


def _ends(curve) -> np.ndarray:
    return curve.evaluate(np.array(curve.domain, dtype=float))


def _curve_closed(curve) -> bool:
    ends = _ends(curve)
    lo, hi = curve.domain
    size = _size_of(curve.evaluate(np.linspace(lo, hi, 65)))
    return bool(np.linalg.norm(ends[1] - ends[0]) <= DEFAULT_TOLERANCES.distance * max(size, 1e-300))


@functools.singledispatch
def _recipes(surface: Surface, convert: Callable) -> list[_Recipe]:
    """The constructions a CAD user would make for ``surface`` (none for patches and Coons surfaces).

    ``convert(curve)`` gives the library's :class:`~.curves.CurveInput` of a curve.
    """
    return []


@_recipes.register
def _(surface: Revolution, convert: Callable) -> list[_Recipe]:
    profile = surface.profile
    ends = _ends(profile)
    size = _size_of(surface.grid(np.linspace(*profile.domain, 33), np.linspace(0, surface.angle, 9)))
    tol = DEFAULT_TOLERANCES.distance * size
    radial = ends - surface.axis_point
    radial = radial - np.outer(radial @ surface.axis_direction, surface.axis_direction)
    specs = [convert(profile)]
    closed = _curve_closed(profile)
    if not closed and np.all(np.linalg.norm(radial, axis=-1) <= tol):
        # both ends on the axis: the profile and the axis bound the region a user revolves
        specs.append(convert(Line(ends[1], ends[0])))
        closed = True
    return [_Recipe("revolve", {"profile": specs}, closed,
                    {"axis_point": surface.axis_point, "axis_direction": surface.axis_direction,
                     "angle": surface.angle})]


@_recipes.register
def _(surface: Sweep, convert: Callable) -> list[_Recipe]:
    placed = sweep_path(surface)
    section = convert(placed.section)
    closed = _curve_closed(placed.section)
    if surface.kind == "translation":
        return [_Recipe("extrude", {"profile": [section]}, closed, {"vector": surface.vector})]
    reach = float(np.max(np.linalg.norm(placed.section.evaluate(np.linspace(*placed.section.domain, 257))
                                        - placed.centre, axis=-1)))
    return [_Recipe("sweep", {"section": [section], "path": [convert(placed.path)]}, closed, {},
                    PIPE_TOLERANCE, reach)]


@_recipes.register
def _(surface: Ruled, convert: Callable) -> list[_Recipe]:
    closed = _curve_closed(surface.c0) and _curve_closed(surface.c1)
    return [_Recipe("loft", {"curve0": [convert(surface.c0)],
                             "curve1": [convert(surface.c1)]}, closed, {})]


@_recipes.register
def _(surface: Bilinear, convert: Callable) -> list[_Recipe]:
    # ruled along u between its edges u = 0 and u = 1 (Sec. 6-7: a bilinear patch is a ruled surface)
    return [_Recipe("loft", {"curve0": [convert(Line(surface.p00, surface.p01))],
                             "curve1": [convert(Line(surface.p10, surface.p11))]}, False, {})]


# ---------------------------------------------------------------------------
# making the operations
# ---------------------------------------------------------------------------
def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".strip()


def _input_records(recipe: _Recipe, library) -> tuple[InputRecord, ...]:
    """Each role's inputs measured against the exact curves, on the library's own edges."""
    out = []
    for role, specs in recipe.roles.items():
        worst_d = worst_a = 0.0
        for spec in specs:
            dev = deviation(spec, library.wire([spec]))
            worst_d, worst_a = max(worst_d, dev.distance), max(worst_a, dev.angle)
        spline = next((s for s in specs if not s.exact), None)
        out.append(InputRecord(role, spline.kind if spline else specs[0].kind,
                               "; ".join(s.describe() for s in specs), spline.n_points if spline else None,
                               worst_d, worst_a))
    return tuple(out)


def _operations_of(recipe: _Recipe, library) -> list[Operation]:
    codes = {role: [library.code(spec, role) for spec in specs] for role, specs in recipe.roles.items()}
    base = Operation(library.name, recipe.construction, f"{recipe.construction}(...)",
                     kernel_tolerance=recipe.kernel_tolerance, reach=recipe.reach)
    try:
        calls = recipe.calls(library, codes)
        base.inputs = _input_records(recipe, library)
    except Exception as exc:  # noqa: BLE001 - a library failure is a result
        return [replace(base, error=_error_text(exc))]
    out = []
    for options, call in calls:
        try:
            shape, error = call.run(), None
        except Exception as exc:  # noqa: BLE001 - a library failure is a result
            shape, error = None, _error_text(exc)
        out.append(replace(base, call=call.text, options=options, shape=shape, error=error))
    return out


def operations(surface: Surface, *, libraries=("build123d", "cadquery"), n_points: int = DEFAULT_POINTS
               ) -> list[Operation]:
    """Every build123d / CadQuery call a CAD user would make for ``surface`` (unchecked).

    Parameters
    ----------
    surface : Surface
        A revolution (quadrics included), a sweep (translation, helical, general, path), a ruled
        surface or a bilinear patch; other surfaces have no such operation (an empty list).
    libraries : sequence of {"build123d", "cadquery"}
    n_points : int
        Points of the exact curve a spline input interpolates (curves neither library has exactly).

    Returns
    -------
    list of Operation
        In library order, then construction, then mode; ``error`` set where the library raised.

    Examples
    --------
    >>> import parasurf as ps
    >>> from parasurf.interop import operations
    >>> [(op.library, op.call) for op in operations(ps.Cylinder(1.0, 2.0))][0]
    ('build123d', 'Shell.revolve(Wire(Line((0, 1, 0), (2, 1, 0))), 360, Axis((0, 0, 0), (1, 0, 0)))')
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    unknown = [name for name in libraries if name not in LIBRARIES]
    if unknown:
        raise ValueError(f"libraries: expected names from {sorted(LIBRARIES)}, got {unknown}")
    out = []
    for name in libraries:
        library = LIBRARIES[name]()
        convert = functools.partial(curve_input, n_points=int(n_points), kinds=library.kinds)
        for recipe in _recipes(surface, convert):
            out.extend(_operations_of(recipe, library))
    return out


# ---------------------------------------------------------------------------
# checking them
# ---------------------------------------------------------------------------
def _surface_size(surface: Surface) -> float:
    (u0, u1), (v0, v1) = surface.domain
    return _size_of(surface.grid(np.linspace(u0, u1, 33), np.linspace(v0, v1, 33)))


def _failed(op: Operation, reason: str) -> Operation:
    return replace(op, checked=True, valid=False, passed=False, reasons=[reason])


def _volumes(op: Operation, report, volume_ref: float | None) -> tuple[float | None, float | None, list[str]]:
    """(accurate volume of the operation's solids, relative error, reasons) against the capped analytic solid."""
    shape = topods(op.shape)
    if not topo.count(shape, "solid"):
        return None, None, []
    volume = measure(shape).volume
    # volume is None only without solids, ruled out above
    if volume is None or volume_ref is None or not volume_ref > 0:
        return volume, None, []
    err = abs(volume - volume_ref) / volume_ref
    bound = report.bounds["volume_rel"]
    if err <= bound:
        return volume, err, []
    return volume, err, [f"volume: analytic {volume_ref:.12g}, operation {volume:.12g}: relative error {err:.3g} "
                         f"exceeds {bound:.3g}"]


def _check_one(surface: Surface, op: Operation, samples, size: float, volume_ref: float | None,
               timeout: float, tolerances: Tolerances) -> Operation:
    if op.error is not None:
        return _failed(op, f"the library raised: {op.error}")
    exact = op.inputs_exact and op.kernel_tolerance == 0.0
    tolerance = None if exact else tolerances.distance * size + op.budget() + op.kernel_tolerance
    try:
        report = cross_check(surface, topods(op.shape), samples=samples, tolerance=tolerance,
                             self_intersection_timeout=timeout, tolerances=tolerances)
    except (ValueError, KernelError) as exc:
        return _failed(op, f"the cross-check refused the shape: {_error_text(exc)}")
    volume, volume_error, more = _volumes(op, report, volume_ref)
    reasons = list(report.reasons) + more
    diagnose = _DIAGNOSES.get(op.construction)
    return replace(op, checked=True, tolerance=float(report.tolerance), exact=bool(report.exact),
                   max_distance=report.max_distance, max_normal_angle=report.max_normal_angle,
                   area_error=report.area_error, volume_analytic=volume_ref if volume is not None else None,
                   volume_brep=volume, volume_error=volume_error, valid=bool(report.valid),
                   passed=bool(report.passed and not more), bounds=dict(report.bounds), reasons=reasons,
                   frames=None if diagnose is None else diagnose(surface, op.shape), report=report)


def check_operations(surface: Surface, ops: list[Operation], samples=DEFAULT_SAMPLES, *,
                     self_intersection_timeout: float = 120.0,
                     tolerances: Tolerances = DEFAULT_TOLERANCES) -> list[Operation]:
    """Cross-check each operation's shape against ``surface``.

    Bounds: the cross-check's exact ones (``Tolerances.distance`` x size) when every input is
    exact and the kernel operation is exact (revolve, extrude, ruled loft: OpenCascade builds the
    revolved, extruded or ruled surface of the given edges). Otherwise the distance bound is that
    plus the operation's :meth:`Operation.budget` -- the measured deviation of the inputs from the
    exact curves; for a sweep the section's and the path's, and the path's tangent error times
    the section's reach from the path (the frame tilts with the tangent) -- plus the kernel's own
    approximation tolerance (:data:`PIPE_TOLERANCE` for sweeps); area, normal and curvature
    bounds then follow from that distance as the cross-check derives them for approximated
    builds. The volume of the operation's solid, measured accurately, is held to the
    cross-check's relative volume bound against :func:`.reference.reference_volume`.

    Parameters
    ----------
    surface : Surface
        The analytic surface the operations were made for.
    ops : list of Operation
        From :func:`operations`; not modified.
    samples : (int, int)
        The cross-check's sample grid.
    self_intersection_timeout : float
        Seconds allowed for each Boolean self-interference check.
    tolerances : Tolerances

    Returns
    -------
    list of Operation
        New records with the check's fields set; an operation whose library raised is
        ``passed=False`` with the library's words in ``reasons``.

    Examples
    --------
    >>> import parasurf as ps
    >>> from parasurf.interop import check_operations, operations
    >>> cone = ps.Cone(1.0, 2.0, 3.0)
    >>> [(op.passed, op.max_distance < 1e-12) for op in check_operations(cone, operations(cone), (9, 9))]
    [(True, True), (True, True)]
    """
    size = _surface_size(surface)
    volume_ref = reference_volume(surface)
    return [_check_one(surface, op, samples, size, volume_ref, self_intersection_timeout, tolerances)
            for op in ops]
