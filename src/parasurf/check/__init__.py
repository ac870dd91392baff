"""Cross-check an analytic surface against its OpenCascade B-rep.

``cross_check(surface, shape)`` samples the analytic surface on a staggered grid (:mod:`.sample`),
takes its bounds from :class:`~parasurf.tolerances.Tolerances` (:mod:`.bounds`) and measures
against the B-rep: the distance from every sample to the nearest face, at foot points the kernel
evaluated (:mod:`.project`); normal angle and curvature error there (:mod:`.normals`); validity,
with the Boolean self-interference check in a child process under a time limit (:mod:`.validity`);
area and volume by the one accurate integrator :mod:`parasurf.kernel.props` against the solid's
formulas or the surface's (:mod:`.reference`, :mod:`.measures`). ``passed`` needs a valid B-rep
and every bound met, each failure a line in ``reasons`` (:mod:`.verdict`).

Each stage is a function over the dataclasses the one before returned; :func:`cross_check` only
assembles them into a :class:`CheckReport`. No module here imports OCP: :mod:`parasurf.kernel` does.
"""
from __future__ import annotations

import contextlib
import time

import numpy as np

from .._blas import pinned
from ..analytic import _validate
from ..analytic.base import Surface
from ..kernel import distance as kernel_distance
from ..kernel import topo
from ..kernel import validity as kernel_validity
from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from . import coverage, measures, project
from .bounds import Bounds, bounds
from .normals import NormalComparison, compare
from .project import MAX_FALLBACK, OCP_SUBSAMPLE, Feet
from .reference import Made, Reference, reference
from .report import CheckReport, json_safe
from .sample import Samples, limit_normals, offset, sample, sample_params, samples_arg
from .subject import subject
from .validity import SELF_INTERSECTION_TIMEOUT, Validity, validity
from .verdict import Verdict, check_notes, verdict

__all__ = ["CheckReport", "Made", "cross_check", "independent_distances", "OCP_SUBSAMPLE", "MAX_FALLBACK",
           "SELF_INTERSECTION_TIMEOUT"]

# Kept importable under their former private names (tests and benchmarks/bench_check.py use them).
_json_safe = json_safe
_sample_params = sample_params


class _Stopwatch:
    """Seconds per stage, summed under the stage's name (insertion order kept)."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self.start = time.perf_counter()

    @contextlib.contextmanager
    def __call__(self, name: str):
        begin = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - begin

    def done(self) -> dict[str, float]:
        return {**self.seconds, "total": time.perf_counter() - self.start}


def _sheet_notes(tau: float) -> list[str]:
    if not tau:
        return []
    return [f"samples on the offset sheet Q + tau n, tau = {tau:g} (a wall on both sides: the surface itself "
            "lies inside it)"]


def _made(shape, solid, thickness, side) -> Made | None:
    """What the B-rep was made as; None when a shape is given and the caller says nothing of it."""
    if shape is not None and solid is None and thickness is None:
        return None
    if not (solid is None or solid is True or solid is False or (isinstance(solid, str) and solid == "auto")):
        raise ValueError(f"solid: expected None, 'auto', True or False, got {solid!r}")
    if thickness is not None:
        thickness = _validate.scalar("thickness", thickness)
    if not isinstance(side, str):
        raise ValueError(f"side: expected 'outside', 'inside' or 'both', got {side!r}")
    return Made("auto" if solid is None else solid, thickness, side)


def _arguments(surface, samples, tolerance, timeout, tolerances) -> tuple[tuple[int, int], float | None, float]:
    """The validated (grid, tolerance, timeout); ValueError naming the argument otherwise."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    grid = samples_arg(samples)
    if tolerance is not None:
        tolerance = _validate.scalar("tolerance", tolerance, positive=True)
    timeout = _validate.scalar("self_intersection_timeout", timeout, positive=True)
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances: expected a parasurf Tolerances, got {type(tolerances).__name__}")
    return grid, tolerance, timeout


def _report(samples: Samples, limits: Bounds, feet: Feet, normals: NormalComparison, ref: Reference,
            areas: measures.Areas, volumes: measures.Volumes, valid: Validity, outcome: Verdict, kind: str,
            notes: list, timings: dict) -> CheckReport:
    """The :class:`CheckReport` of the stages' results."""
    d = feet.distance
    counts = {"faces": len(feet.faces), "carrying_faces": len(areas.carrying), "measured_faces": len(areas.measured),
              "degenerate": normals.degenerate, "creases": normals.creases, "edge_switched": normals.edge_switched,
              "fallback": feet.fallback, "upper_bound": feet.upper_bound, "ocp_subsample": feet.subsample,
              "ocp_closer": feet.closer, "feet_numpy": feet.local.numpy, "feet_kernel": feet.local.kernel,
              "feet_verified": feet.local.verified, "faces_disagreed": len(feet.local.disagreed)}
    how = {"scope": ref.scope.value, "analytic_method": ref.method, "analytic_error": ref.error,
           "analytic_parts": [list(p) for p in ref.parts], "area_method": areas.methods,
           "volume_method": volumes.methods, "volume_brep_gprop": volumes.gprop}
    return CheckReport(
        samples=samples.shape, n_points=d.size, size=samples.size, tolerance=float(limits.distance),
        exact=limits.exact, max_distance=float(np.max(d)), rms_distance=float(np.sqrt(np.mean(d ** 2))),
        max_normal_angle=normals.max_angle, max_curvature_error=normals.max_curvature,
        area_analytic=areas.analytic, area_brep=areas.brep, area_error=areas.error,
        volume_analytic=volumes.analytic, volume_brep=volumes.brep, volume_error=volumes.error,
        valid=valid.valid, passed=outcome.passed, reasons=outcome.reasons, bounds=limits.to_dict(), counts=counts,
        validity={**valid.to_dict(), "ocp_subsample_max_difference": feet.subsample_difference,
                  "feet_numpy_kernel_max_difference": feet.local.max_difference},
        timings=timings, kind=kind, notes=notes, measures=how,
        us=samples.us, vs=samples.vs, distances=d.reshape(samples.shape).copy())


@pinned
def cross_check(surface: Surface, shape=None, samples=(64, 64), tolerance=None, *, solid=None,
                thickness: float | None = None, side: str = "outside", faces=None, min_coverage=None,
                self_intersection_timeout: float = SELF_INTERSECTION_TIMEOUT,
                tolerances: Tolerances = DEFAULT_TOLERANCES) -> CheckReport:
    """Cross-check ``surface`` against its B-rep (see the package docstring for every criterion).

    Parameters
    ----------
    surface : Surface
        The analytic (reference) surface.
    shape : BrepBuild, build123d Shape, CadQuery Shape or Workplane, TopoDS_Shape or STEP file path, optional
        The B-rep; built with ``parasurf.brep.build(surface)`` when None. A BrepBuild supplies
        ``exact``, its recorded ``tolerance`` and ``face_param`` (projection seeds); a bare
        shape is held to the exact bounds unless ``tolerance`` is given.
    samples : (int, int)
        Grid over the analytic domain, boundaries included; n_u * n_v points.
    tolerance : float, optional
        Absolute distance bound; replaces the default and marks the check as approximated.
    solid : {None, "auto", True, False}
        How the B-rep was made (as ``brep.build(solid=...)``, ``Part.solid``). Said (or
        ``thickness`` given, or ``shape`` None and so built here with these arguments): a B-rep
        with solids is held to the solid's formulas (:func:`parasurf.analytic.solids.solid_measures`:
        capped, swept or thickened), all its faces and solids measured; one without to the
        surface's area over all its faces. None with a shape given: the surface's area against
        the faces that carry it (a shape may hold faces that are not the surface's).
    thickness : float, optional
        The thickness the B-rep was made with (``brep.build(thickness=...)``).
    side : {"outside", "inside", "both"}
        Which side of the normal the thickness is on.
    faces : sequence of int or callable, optional
        The faces to check (:func:`parasurf.check.coverage.select_faces`): indices in the shape's
        exploration order, or a predicate on build123d Faces; default every face. Each sample is
        matched to its nearest checked face.
    min_coverage : float, optional
        The share of the samples the faces must carry within the distance bound, in (0, 1]
        (``report.coverage``); below 1 (an edited part) the deviation is judged on the covered
        samples (:mod:`parasurf.check.coverage`), and ``max_distance`` and ``rms_distance`` are
        theirs (``coverage.farthest`` is over every sample). Default: all of them, the plain
        verdict (or what a :class:`parasurf.interop.foreign.ForeignShape` asks).
    self_intersection_timeout : float
        Seconds allowed for the Boolean self-interference check.
    tolerances : Tolerances
        Every bound of the check (:mod:`parasurf.check.bounds`).

    Returns
    -------
    CheckReport

    Examples
    --------
    >>> import parasurf as ps
    >>> report = cross_check(ps.Sphere(2.0), samples=(8, 8))
    >>> report.passed, report.max_distance <= 1e-9 * report.size
    (True, True)
    """
    clock = _Stopwatch()
    grid, tolerance, timeout = _arguments(surface, samples, tolerance, self_intersection_timeout, tolerances)
    made = _made(shape, solid, thickness, side)
    target = subject(surface, shape, made)
    # the Boolean self-interference check (seconds on a fitted wall) runs in a child from here on
    with contextlib.closing(kernel_validity.start_self_intersection(target.shape)) as pending:
        return _checked(surface, target, made, grid, tolerance, timeout, faces, min_coverage, pending, clock,
                        tolerances)


def _checked(surface, target, made, grid, tolerance, timeout, faces, min_coverage, pending, clock,
             tolerances) -> CheckReport:
    """:func:`cross_check` once the subject is known and its Boolean check started (``pending``)."""
    min_coverage = coverage.min_coverage_arg(target.min_coverage if min_coverage is None else min_coverage)
    with clock("analytic"):
        analytic = sample(surface, grid, tolerances)
        tau = 0.0 if made is None else made.sheet()
        if tau:   # a wall on both sides: the surface lies inside it, its faces are the offset sheets
            analytic = offset(analytic, surface, tau)
    limits = bounds(tolerances, analytic.size, target.exact, target.recorded_tolerance, tolerance)
    with clock("projection"):
        checked = coverage.select_faces(project.read_faces(target.shape), faces)
        seeds = None if checked.restricted else target.face_param
        feet = project.bulk(analytic, checked.faces, seeds, limits.distance)
    with clock("kernel_eval"):
        project.evaluate_feet(feet, analytic)
    with clock("fallback"):
        project.reproject(feet, analytic, tolerances)
        project.measure_failing(feet, analytic, target.shape, limits.distance, tolerances)
        project.subsample(feet, analytic, tolerances)
        # a shape the caller brings may have trimmed faces (an edited part), a selection leaves faces out
        trimmed = coverage.trim(feet, analytic, checked) if target.foreign or checked.restricted else 0
        cover = coverage.coverage(analytic, feet, limits.distance, min_coverage, checked, trimmed)
        normals = compare(analytic, feet, limits, cover.mask if cover.judged else None)
    with clock("measures"):
        ref = reference(surface, made, bool(topo.solids(target.shape)))
        areas = measures.areas(ref, analytic, feet)
    with clock("validity"):
        valid = validity(target.shape, timeout, target.self_intersecting, pending)
    with clock("measures"):
        volumes = measures.volumes(ref, valid, feet)
    outcome = verdict(surface, analytic, feet, limits, normals, areas, volumes, valid, ref, cover)
    report = _report(analytic, limits, feet, normals, ref, areas, volumes, valid, outcome, target.kind,
                     target.notes + _sheet_notes(tau) + ref.notes + check_notes(feet) + coverage.notes(cover, checked),
                     clock.done())
    report.coverage = cover
    # max_distance and rms_distance are None exactly when no sample is covered
    if cover.judged and cover.covered and cover.max_distance is not None and cover.rms_distance is not None:
        # an edited part: its deviation is that of the samples it still carries (coverage.farthest: all)
        report.max_distance, report.rms_distance = cover.max_distance, cover.rms_distance
    return report


@pinned
def independent_distances(surface: Surface, shape, grid=(16, 16), offset: float = 0.0):
    """Distances of the analytic points on a uniform ``grid`` to the shape's faces, by OpenCascade alone.

    A second opinion beside :func:`cross_check`: no seeds, no numpy evaluation of the B-rep,
    the kernel's distance to the faces as ``BRepExtrema_DistShapeShape`` measures it, with each
    face's and edge's search set up once (:func:`parasurf.kernel.distance.face_distances`), on a
    grid of its own. Against a solid a point inside is at distance 0, so the distance is taken
    to the faces.

    Parameters
    ----------
    surface : Surface
    shape : build123d Shape, TopoDS_Shape or BrepBuild
    grid : (int, int)
    offset : float
        Measure the points of the offset sheet Q + offset n instead (``Made.sheet()``: a wall on
        both sides of the surface).

    Returns
    -------
    us : (n,) ndarray, vs : (m,) ndarray, distances : (n, m) ndarray (NaN where the query failed)
    """
    grid = samples_arg(tuple(grid))
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, grid[0]), np.linspace(v0, v1, grid[1])
    points = surface.grid(us, vs).reshape(-1, 3)
    if offset:
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        points = points + float(offset) * limit_normals(surface, uu.ravel(), vv.ravel())
    return us, vs, kernel_distance.face_distances(shape, points).reshape(grid)
