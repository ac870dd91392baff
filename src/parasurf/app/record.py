"""What the pipeline records of one part: :class:`PartRecord`, and the one rule that gives its :class:`Status`.

A record holds what each stage found (book values, the build, the cross-check, the independent
projection, the exports, the pictures); ``status``, ``reason``, ``unexpected_pass`` and
``passed`` are not stored but decided from those fields by :func:`decide`, so they can never
disagree. ``to_dict()`` is the part's entry of ``report.json``.
"""
from __future__ import annotations

import enum
from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["Status", "Decision", "decide", "BookRow", "IndependentSummary", "PartRecord", "PART_FIELDS"]

#: fields every entry of ``report["parts"]`` carries, in this order
PART_FIELDS = (
    "name", "script", "description", "equations", "surface", "param_names", "domain", "status", "reason",
    "problems", "flag", "unexpected_pass", "book", "kind", "exact", "tolerance", "notes", "samples",
    "max_distance", "rms_distance", "max_normal_angle", "max_curvature_error", "area_analytic", "area_brep",
    "volume_analytic", "volume_brep", "size", "distance_bound", "independent", "valid", "passed", "check_passed",
    "check_reasons", "surface_types", "unit", "step_unit", "files", "exports", "step", "pictures", "timings",
    "measures", "coverage", "covered", "covered_max_distance", "coverage_map", "against", "operations",
    "frame_diagnosis", "interop_problems", "flat",
)


class Status(str, enum.Enum):
    """How a part came out (a ``str``, so it compares with and serialises as its value).

    passed
        Every check held: the cross-check, the printed values, the independent projection, the export.
    flagged
        Something did not hold, and the part says it is expected not to (``Part.flag``).
    failed
        Something did not hold, unexpectedly: a check failed or a stage raised.
    """

    PASSED = "passed"
    FLAGGED = "flagged"
    FAILED = "failed"


@dataclass(frozen=True)
class Decision:
    """A part's status, the reason shown for it, and whether a flagged part passed all the same."""

    status: Status
    reason: str
    unexpected_pass: bool


def decide(problems: list[str], flag: str | None) -> Decision:
    """The status of a part with these ``problems`` (what did not hold) and ``flag`` (why it is expected to fail).

    No problem: passed (a flagged part then passes unexpectedly, which the reason says). Problems on
    a flagged part: flagged, with the flag as reason (failing is what it should do). Otherwise
    failed, with every problem as reason.
    """
    if not problems:
        reason = "" if flag is None else f"flagged ({flag}) but passed"
        return Decision(Status.PASSED, reason, flag is not None)
    if flag is not None:
        return Decision(Status.FLAGGED, flag, False)
    return Decision(Status.FAILED, "; ".join(problems), False)


@dataclass(frozen=True)
class BookRow:
    """A value the text prints, beside the expected and the computed one.

    ``error`` is the largest |computed - expected| over the coordinates, ``tolerance`` the
    precision the expected value is matched to, ``agrees`` whether it is (None and False when the
    shapes differ).
    """

    label: str
    params: list
    book: list
    expected: list
    computed: list
    erratum: str
    error: float | None
    tolerance: float | None
    agrees: bool

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class IndependentSummary:
    """The independent projection (OpenCascade alone, a grid of its own): its worst distance and where."""

    grid: list
    method: str
    max_distance: float | None
    at: list | None
    unmeasured: int

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class PartRecord:
    """Everything the pipeline found about one part (see :data:`PART_FIELDS` for its JSON form).

    Lengths are in ``unit`` (the model's millimetres); ``step_unit`` is the STEP file's unit.
    ``area_analytic`` and ``volume_analytic`` are the solid's, from its formulas, when the B-rep is a
    solid (capped, swept or thickened; ``measures["scope"]`` is then "solid" and
    ``measures["analytic_method"]`` says which formula), else the analytic surface's. ``timings``
    holds the seconds of every stage: book, build, check (and its own stages as ``check_<stage>``),
    independent, ``export_<format>`` and export (all formats), pictures, surface_types, total.
    ``check_passed`` is the cross-check's own verdict; ``passed`` is the part's (``status`` is
    passed), which also weighs the book values, the independent projection and the export. Paths
    are absolute; the report makes them relative to itself. ``coverage`` .. ``interop_problems``
    are :mod:`parasurf.app.against`'s: the share of samples the B-rep carries (and its (u, v) map
    where the B-rep is the user's or not all are carried), the user's B-rep (``against``), the
    library operations and their frame diagnosis, and what could not be compared; ``measures``
    also gets the B-rep's accurate figures beside the kernel default there.
    """

    name: str
    script: str | None
    description: str
    equations: list
    surface: str
    param_names: list
    domain: list
    flag: str | None
    step_unit: str
    unit: str = "mm"
    problems: list = field(default_factory=list)
    book: list = field(default_factory=list)
    kind: str | None = None
    exact: bool | None = None
    tolerance: float | None = None
    notes: list = field(default_factory=list)
    samples: list | None = None
    max_distance: float | None = None
    rms_distance: float | None = None
    max_normal_angle: float | None = None
    max_curvature_error: float | None = None
    area_analytic: float | None = None
    area_brep: float | None = None
    volume_analytic: float | None = None
    volume_brep: float | None = None
    size: float | None = None
    distance_bound: float | None = None
    independent: IndependentSummary | None = None
    valid: bool | None = None
    check_passed: bool | None = None
    check_reasons: list = field(default_factory=list)
    surface_types: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)
    exports: dict = field(default_factory=dict)
    pictures: dict = field(default_factory=dict)
    picture_sources: dict = field(default_factory=dict)
    picture_problems: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    measures: dict = field(default_factory=dict)
    coverage: float | None = None
    covered: int | None = None
    covered_max_distance: float | None = None
    coverage_map: list | None = None
    against: Any = None
    operations: list | None = None
    frame_diagnosis: list | None = None
    interop_problems: list = field(default_factory=list)
    flat: Any = None   # app/flat_stage.FlatSummary of a developable part (None: not developable, or not run)

    @property
    def decision(self) -> Decision:
        """:func:`decide` on this record's problems and flag."""
        return decide(self.problems, self.flag)

    @property
    def status(self) -> Status:
        return self.decision.status

    @property
    def reason(self) -> str:
        return self.decision.reason

    @property
    def unexpected_pass(self) -> bool:
        return self.decision.unexpected_pass

    @property
    def passed(self) -> bool:
        """The part passed: the same as ``status is Status.PASSED``."""
        return self.status is Status.PASSED

    @property
    def step(self) -> str | None:
        """The STEP file written, if any."""
        return self.files.get("step")

    def to_dict(self) -> dict:
        """The JSON-ready record: every key of :data:`PART_FIELDS`, then the picture details."""
        out = {key: getattr(self, key) for key in PART_FIELDS + ("picture_sources", "picture_problems")}
        out["status"] = self.status.value
        out["book"] = [row.to_dict() for row in self.book]
        out["independent"] = None if self.independent is None else self.independent.to_dict()
        out["against"] = None if self.against is None else self.against.to_dict()
        out["flat"] = None if self.flat is None else self.flat.to_dict()
        out["problems"], out["notes"] = list(self.problems), list(self.notes)
        out["files"], out["exports"], out["pictures"] = dict(self.files), dict(self.exports), dict(self.pictures)
        return out
