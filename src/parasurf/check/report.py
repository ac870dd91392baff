"""The cross-check's result: :class:`CheckReport`, and its JSON-safe form."""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

__all__ = ["CheckReport", "json_safe"]


@dataclass
class CheckReport:
    """What :func:`parasurf.check.cross_check` found.

    Attributes
    ----------
    samples : (int, int)
        Sample grid over the analytic domain.
    n_points : int
    size : float
        The part size, ``Surface.extent()`` (bounding-box diagonal of the analytic surface).
    tolerance : float
        The distance bound used (absolute, model units).
    exact : bool
        Whether the exact bounds applied.
    max_distance, rms_distance : float
        Sample-to-B-rep distances (absolute).
    max_normal_angle : float or None
        Radians, orientation-insensitive; None when no point had both normals.
    max_curvature_error : float or None
        Relative to the curvature scale (see :mod:`parasurf.check.normals`); None when not computed.
    area_analytic, area_brep : float
        The analytic area and the B-rep's, as ``measures["scope"]`` says (:mod:`parasurf.check.reference`):
        "solid", the solid's boundary area from its formulas (capped, swept or thickened) against all
        faces; "surface", the analytic surface against all faces; "carrying faces", the analytic
        surface against the faces that carry it (a shape given without saying how it was made).
    area_error : float or None
        |area_brep - area_analytic| / area_analytic.
    volume_analytic, volume_brep : float or None
        The solid's volume from its formulas (scope "solid"), else the enclosed volume of a closed
        surface; the B-rep solids'. None for open surfaces / shapes without a solid.
    volume_error : float or None
    valid : bool
        BRepCheck, self-interference, positive volume and finite box.
    passed : bool
        ``valid`` and every bound met.
    reasons : list of str
        One line per failed criterion.
    bounds : dict
        The bound of every criterion.
    counts : dict
        faces, carrying_faces, degenerate (skipped for normals/curvature), creases, edge_switched,
        fallback (per-point kernel projections), upper_bound (points left with an upper bound
        only), ocp_subsample, ocp_closer (subsample points where OCP found a nearer foot),
        feet_numpy, feet_kernel, feet_verified (feet evaluated by the face's numpy evaluator, by
        ``GeomLProp_SLProps``, and by both and compared: :mod:`parasurf.kernel.local`),
        faces_disagreed (faces whose spot check failed, evaluated wholly by the kernel).
    validity : dict
        brepcheck, self_intersection (True = interference found, None = not decided),
        statuses, timed_out, solid_volumes, bbox_finite, ocp_subsample_max_difference,
        feet_numpy_kernel_max_difference (largest numpy-to-kernel point difference over the verified
        feet, relative to the size).
    timings : dict
        Seconds: analytic, projection (bulk foot search), kernel_eval, fallback, measures,
        validity, total.
    kind : str
    notes : list of str
    us, vs : ndarray (n_u,), (n_v,)
        The sample parameters.
    distances : ndarray (n_u, n_v)
        Distance of every sample to the B-rep (for deviation maps).
    measures : dict
        What the area and volume were compared with (``scope``; ``analytic_method``, the formula:
        "pappus", "divergence", "steiner", "closed form" or "surface"; ``analytic_error``, its
        estimated relative error, which widens the bounds; ``analytic_parts``, its faces and their
        areas), how the B-rep's were obtained (``area_method``, ``volume_method``: "quadrature" /
        "gprop" / "gprop-spans") and GProp's quick volume beside the solids' (``volume_brep_gprop``).
    coverage : Coverage or None
        The share of the samples the checked faces carry within the distance bound, and its map
        over (u, v) (:class:`parasurf.check.coverage.Coverage`); None when not measured.
    """

    samples: tuple
    n_points: int
    size: float
    tolerance: float
    exact: bool
    max_distance: float
    rms_distance: float
    max_normal_angle: float | None
    max_curvature_error: float | None
    area_analytic: float | None
    area_brep: float | None
    area_error: float | None
    volume_analytic: float | None
    volume_brep: float | None
    volume_error: float | None
    valid: bool
    passed: bool
    reasons: list = field(default_factory=list)
    bounds: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    validity: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    kind: str = ""
    notes: list = field(default_factory=list)
    measures: dict = field(default_factory=dict)
    coverage: Any = field(default=None, repr=False)
    us: np.ndarray | None = field(default=None, repr=False)
    vs: np.ndarray | None = field(default=None, repr=False)
    distances: np.ndarray | None = field(default=None, repr=False)

    _PER_SAMPLE = ("us", "vs", "distances")

    def to_dict(self, per_sample: bool = False) -> dict:
        """A JSON-safe dict: plain Python numbers, NaN and inf as None, tuples as lists.

        The per-sample arrays (``us``, ``vs``, ``distances``, the coverage map) are left out unless
        ``per_sample``.
        """
        d = {k: v for k, v in asdict(self).items() if per_sample or k not in self._PER_SAMPLE}
        if not per_sample and d.get("coverage") is not None:
            del d["coverage"]["mask"]  # the coverage map is per sample too
        return json_safe(d)


@functools.singledispatch
def json_safe(x):
    """``x`` with numpy scalars and arrays as plain Python, non-finite floats as None, tuples as lists.

    Anything else is written as its ``str``.
    """
    return str(x)


@json_safe.register(dict)
def _(x: dict) -> dict:
    return {str(k): json_safe(v) for k, v in x.items()}


@json_safe.register(list)
@json_safe.register(tuple)
def _(x) -> list:
    return [json_safe(v) for v in x]


@json_safe.register(np.ndarray)
def _(x: np.ndarray):
    return json_safe(x.tolist())


@json_safe.register(bool)
@json_safe.register(np.bool_)
def _(x) -> bool:
    return bool(x)


@json_safe.register(int)
@json_safe.register(np.integer)
def _(x) -> int:
    return int(x)


@json_safe.register(float)
@json_safe.register(np.floating)
def _(x) -> float | None:
    v = float(x)
    return v if math.isfinite(v) else None


@json_safe.register(str)
@json_safe.register(type(None))
def _(x):
    return x
