"""Is the B-rep valid: ``BRepCheck_Analyzer``, Boolean self-interference, a finite box, solids of positive volume.

The self-interference check (``BRepAlgoAPI_Check`` with small-edge and self-interference tests)
runs in a forked child with a time limit (``self_intersection_timeout``, default 120 s) so that it
can be stopped; a timeout makes the shape not valid with the reason stated, never hidden
(:func:`parasurf.kernel.validity.self_intersection`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..kernel import props, topo
from ..kernel import validity as kernel_validity

__all__ = ["SELF_INTERSECTION_TIMEOUT", "Validity", "validity"]

#: default time limit of the Boolean self-interference check (seconds)
SELF_INTERSECTION_TIMEOUT = 120.0


@dataclass(frozen=True)
class Validity:
    """What the validity checks found.

    Attributes
    ----------
    brepcheck : bool
        ``BRepCheck_Analyzer`` accepts the shape.
    boolean : SelfIntersection
        The Boolean self-interference check.
    bbox_finite : bool
    solids : list of TopoDS_Solid
    solid_volumes : list of float
        ``VolumePropertiesGK`` of each solid (a quick figure: positive or not).
    reasons : list of str
        One line per failed check.
    known_self_intersecting : bool
        The build said its input self-intersects; the shape is then not valid whatever the
        Boolean check finds.
    """

    brepcheck: bool
    boolean: kernel_validity.SelfIntersection
    bbox_finite: bool
    solids: list = field(default_factory=list)
    solid_volumes: list = field(default_factory=list)
    reasons: list = field(default_factory=list)
    known_self_intersecting: bool = False

    @property
    def valid(self) -> bool:
        """Every check passed."""
        return not self.reasons

    @property
    def self_intersecting(self) -> bool | None:
        """True when interference was found or the build says so, None when undecided."""
        if self.known_self_intersecting:
            return True
        return None if self.boolean.ok is None else not self.boolean.ok

    def to_dict(self) -> dict:
        """The report's ``validity`` entries."""
        return {"brepcheck": self.brepcheck, "self_intersection_mode": self.boolean.mode,
                "statuses": list(self.boolean.statuses), "timed_out": self.boolean.timed_out,
                "self_intersection": self.self_intersecting, "bbox_finite": self.bbox_finite,
                "solid_volumes": list(self.solid_volumes)}


def _boolean_reason(boolean: kernel_validity.SelfIntersection, timeout: float) -> str | None:
    if boolean.timed_out:
        return (f"self-intersection check (BRepAlgoAPI_Check) timed out after {timeout:g} s: "
                "validity not established")
    if boolean.ok is None:
        return f"self-intersection check (BRepAlgoAPI_Check) failed: {boolean.error}"
    if not boolean.ok:
        return ("BRepAlgoAPI_Check: " + (", ".join(boolean.statuses) or "not valid")
                + " (self-intersecting or invalid for Boolean operations)")
    return None


def validity(shape, timeout: float, known_self_intersecting: bool = False,
             pending: kernel_validity.PendingCheck | None = None) -> Validity:
    """Run every validity check on ``shape``; ``timeout`` limits the self-interference check (s).

    ``known_self_intersecting`` (the build's ``self_intersecting``) makes the shape not valid
    even where the Boolean check does not find the interference (or cannot decide in time).
    ``pending``: the Boolean check already started for ``shape``
    (:func:`parasurf.kernel.validity.start_self_intersection`), collected here.
    """
    brepcheck = kernel_validity.analyzer_valid(shape)
    boolean = (kernel_validity.self_intersection(shape, timeout) if pending is None
               else pending.result(timeout))
    finite = kernel_validity.bbox_finite(shape)
    solids = topo.solids(shape)
    volumes = [props.volume_gk(solid) for solid in solids]
    reasons = [] if brepcheck else ["BRepCheck_Analyzer: the shape is not valid"]
    reasons += [r for r in (_boolean_reason(boolean, timeout),) if r is not None]
    if known_self_intersecting and boolean.ok is not False:
        reasons.append("the build reports that the input self-intersects (BrepBuild.self_intersecting)")
    if not finite:
        reasons.append("bounding box is void or not finite")
    if any(not v > 0 for v in volumes):
        reasons.append(f"a solid has a non-positive volume ({min(volumes):.6g})")
    return Validity(brepcheck, boolean, finite, solids, volumes, reasons, known_self_intersecting)
