"""The ``parasurf flat`` command: flat patterns of the developable parts of part scripts.

    parasurf flat PART.py [PART.py ...] [-o out/] [--kfactor K] [--thickness T] [--material TEXT]
                  [--seam W] [--chord C] [--spline] [--strain-ok] [--json]

Every part whose surface is developable (K = 0, Eq. 6-48) is developed
(:func:`parasurf.analytic.develop.develop_faces`: one pattern per face between creases that are not
rulings) and written as ``NAME.dxf`` (verified on the re-read file) and ``NAME.svg``; ``flat.json``
holds each pattern's figures and proof. A part that is not developable is listed as skipped with
max |K| and where. The sheet thickness is ``--thickness``, else the part's own ``thickness``, else 0.

Exit status: 0 when at least one pattern was written and every developed pattern met its proof and
file check; 1 when one did not, or no part was developable; 2 for usage and user errors.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import enum
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..analytic import develop as flat
from ..errors import ParasurfError, UserError
from ..io import atomic
from ..part import Part, name_key
from .outdir import claimed

__all__ = ["FlatOptions", "FlatStatus", "PatternRecord", "FlatRecord", "flat_part", "run_flat", "add_parser",
           "command", "EXIT_OK", "EXIT_FAILED"]

EXIT_OK, EXIT_FAILED = 0, 1


@dataclass(frozen=True)
class FlatOptions:
    """What the command line asks of every part (None: the part's own value or the default)."""

    kfactor: float = flat.DEFAULT_KFACTOR
    thickness: float | None = None
    material: str = ""
    seam: float | None = None
    chord: float = flat.DEFAULT_FLAT_TOLERANCES.chord
    spline: bool = False
    strain_ok: bool = False
    unit: str = "mm"


class FlatStatus(str, enum.Enum):
    DEVELOPED = "developed"
    SKIPPED = "not developable"
    FAILED = "failed"


@dataclass(frozen=True)
class PatternRecord:
    """One written pattern: its files, figures and proof (JSON-ready through :func:`to_dict`)."""

    name: str
    dxf: str
    svg: str
    kind: str
    method: str
    area: float
    perimeter: float
    bbox: tuple[float, float, float, float]
    thickness: float
    kfactor: float
    offset: float
    seam: float | None
    transposed: bool
    overlaps: bool
    outline: dict[str, int]
    bend_lines: int
    pieces: tuple[flat.Piece, ...]
    proof: flat.FlatProof
    dxf_check: Any

    @property
    def problems(self) -> list[str]:
        """Why the pattern is not fit to cut (empty when it is)."""
        out = []
        if not self.proof.passed:
            out.append(f"{self.name}: the proof misses its bound {self.proof.bound:g}")
        if not self.dxf_check.passed:
            out.append(f"{self.name}: the DXF read back misses its area or perimeter bound")
        if self.overlaps:
            out.append(f"{self.name}: the pattern overlaps itself (cut it with more seams)")
        return out

    @property
    def passed(self) -> bool:
        return not self.problems


@dataclass(frozen=True)
class FlatRecord:
    """One part: what became of it, and its patterns."""

    name: str
    script: str
    status: FlatStatus
    reason: str
    developability: flat.Developability | None
    patterns: tuple[PatternRecord, ...] = ()


def _thickness(part: Part, options: FlatOptions) -> float:
    if options.thickness is not None:
        return options.thickness
    return float(part.thickness) if part.thickness is not None else 0.0


def _write_pattern(pattern: flat.FlatPattern, stem: str, outdir: Path, options: FlatOptions) -> PatternRecord:
    from ..io import dxf

    check = dxf.write_dxf(pattern, outdir / f"{stem}.dxf", name=stem, material=options.material,
                          unit=options.unit, chord=options.chord, spline=options.spline)
    dxf.write_svg(pattern, outdir / f"{stem}.svg", name=stem, material=options.material, unit=options.unit,
                  chord=options.chord)
    counts: dict[str, int] = {}
    for s in pattern.outline:
        counts[type(s).__name__] = counts.get(type(s).__name__, 0) + 1
    return PatternRecord(stem, f"{stem}.dxf", f"{stem}.svg", pattern.kind, pattern.method, pattern.area,
                         pattern.perimeter, pattern.bbox, pattern.thickness, pattern.kfactor, pattern.offset,
                         pattern.seam, pattern.transposed, pattern.overlaps, counts, len(pattern.rulings),
                         pattern.pieces, pattern.proof, check)


def flat_part(part: Part, script: str, outdir: Path, options: FlatOptions) -> FlatRecord:
    """Develop one part and write its patterns; never raises for the part's own problems."""
    scan = flat.developability(part.surface)
    if not scan.developable and not options.strain_ok:
        return FlatRecord(part.name, script, FlatStatus.SKIPPED, scan.reason, scan)
    try:
        patterns = flat.develop_faces(part.surface, kfactor=options.kfactor, thickness=_thickness(part, options),
                                      strain_ok=options.strain_ok, seam=options.seam)
        stems = [part.name] if len(patterns) == 1 else [f"{part.name}-{i + 1}" for i in range(len(patterns))]
        records = tuple(_write_pattern(p, stem, outdir, options) for p, stem in zip(patterns, stems))
    except (ValueError, ParasurfError) as exc:
        return FlatRecord(part.name, script, FlatStatus.FAILED, f"{type(exc).__name__}: {exc}", scan)
    problems = [text for r in records for text in r.problems]
    if problems:
        return FlatRecord(part.name, script, FlatStatus.FAILED, "; ".join(problems), scan, records)
    return FlatRecord(part.name, script, FlatStatus.DEVELOPED, "", scan, records)


def _prepare(outdir: Path) -> None:
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{outdir}: cannot create the output folder ({exc.strerror or exc})") from None
    if not outdir.is_dir():
        raise UserError(f"{outdir}: not a folder")


def run_flat(scripts: Any, outdir: Any, options: FlatOptions | None = None) -> dict[str, Any]:
    """Load every script (all before anything is written), develop and write; returns the report dict."""
    from . import pipeline

    options = FlatOptions() if options is None else options
    loaded = [(str(s), part) for s in scripts for part in pipeline.load_parts(s)]
    keys = [name_key(p.name) for _, p in loaded]
    twice = sorted({p.name for _, p in loaded if keys.count(name_key(p.name)) > 1})
    if twice:
        raise UserError(f"part name(s) used more than once (ignoring case): {', '.join(twice)}")
    outdir = Path(outdir)
    _prepare(outdir)
    with claimed(outdir):  # one writer per folder, as for build (app/outdir.py)
        records = [flat_part(part, script, outdir, options) for script, part in loaded]
        report = _report(records, options)
        atomic.write_bytes(outdir / "flat.json", to_json(report).encode("utf-8"))
    return report


def _report(records: list[FlatRecord], options: FlatOptions) -> dict[str, Any]:
    count = {s: sum(r.status is s for r in records) for s in FlatStatus}
    patterns = sum(len(r.patterns) for r in records)
    ok = count[FlatStatus.FAILED] == 0 and patterns > 0
    return {
        "command": "flat",
        "unit": options.unit,
        "options": dataclasses.asdict(options),
        "parts": [_clean(dataclasses.asdict(r)) for r in records],
        "summary": {"total": len(records), "developed": count[FlatStatus.DEVELOPED],
                    "skipped": count[FlatStatus.SKIPPED], "failed": count[FlatStatus.FAILED],
                    "patterns": patterns, "ok": ok},
    }


def _clean(value: Any) -> Any:
    """JSON-ready: enums by value, tuples as lists, non-finite floats as None."""
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def to_json(report: dict[str, Any]) -> str:
    return json.dumps(report, indent=2, allow_nan=False) + "\n"


# ---------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------
def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``flat`` sub-command to ``sub`` (an argparse sub-parsers object)."""
    f: argparse.ArgumentParser = sub.add_parser(
        "flat", help="flat patterns (DXF, SVG, flat.json) of the developable parts")
    f.add_argument("scripts", nargs="+", metavar="PART.py", help="part script(s)")
    f.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder (default: out)")
    f.add_argument("--kfactor", type=_fraction, default=flat.DEFAULT_KFACTOR, metavar="K",
                   help=f"neutral surface at K t from the inside (default {flat.DEFAULT_KFACTOR}: air bending "
                        "and rolling of mild steel)")
    f.add_argument("--thickness", type=_nonnegative, default=None, metavar="T",
                   help="sheet thickness in model units (default: the part's thickness, else 0)")
    f.add_argument("--material", default="", metavar="TEXT", help="material, written into the DXF")
    f.add_argument("--seam", type=float, default=None, metavar="W",
                   help="w of the ruling cut open on parts closed around (default: the start of the domain)")
    f.add_argument("--chord", type=_positive, default=flat.DEFAULT_FLAT_TOLERANCES.chord, metavar="C",
                   help=f"chord tolerance of curved edges (default {flat.DEFAULT_FLAT_TOLERANCES.chord})")
    f.add_argument("--spline", action="store_true", help="curved edges as SPLINE instead of LWPOLYLINE")
    f.add_argument("--strain-ok", action="store_true",
                   help="develop near-developable ruled surfaces too, with their strain reported")
    f.add_argument("--unit", choices=("mm", "inch", "m"), default="mm", help="unit of the model (DXF $INSUNITS)")
    f.add_argument("--json", action="store_true", help="print flat.json on stdout")
    return f


def _number(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def _fraction(text: str) -> float:
    x = _number(text)
    if not 0.0 <= x <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a K-factor in [0, 1], got {text!r}")
    return x


def _nonnegative(text: str) -> float:
    x = _number(text)
    if x < 0:
        raise argparse.ArgumentTypeError(f"expected a thickness >= 0, got {text!r}")
    return x


def _positive(text: str) -> float:
    x = _number(text)
    if not x > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return x


def _summary_lines(report: dict[str, Any]) -> list[str]:
    lines = []
    for p in report["parts"]:
        if not p["patterns"]:
            lines.append(f"{p['status']:>15}  {p['name']:<28} {p['reason']}")
        for r in p["patterns"]:
            pr = r["proof"]
            length = max([pr["perimeter_error"], pr["ruling_error"]] + [e["rel_error"] for e in pr["edges"]])
            lines.append(f"{p['status']:>15}  {r['name']:<28} {r['kind']:<20} area {r['area']:.6g} "
                         f"length error {length:.1e} area error {pr['area_error']:.1e}  -> {r['dxf']}")
    s = report["summary"]
    lines.append(f"{s['total']} part{'' if s['total'] == 1 else 's'}: {s['developed']} developed "
                 f"({s['patterns']} pattern{'' if s['patterns'] == 1 else 's'}), {s['skipped']} not developable, "
                 f"{s['failed']} failed")
    return lines


def command(args: argparse.Namespace) -> int:
    """Run ``parasurf flat`` from parsed arguments; returns the exit status (UserError propagates)."""
    options = FlatOptions(kfactor=args.kfactor, thickness=args.thickness, material=args.material, seam=args.seam,
                          chord=args.chord, spline=args.spline, strain_ok=args.strain_ok, unit=args.unit)
    outdir = Path(args.output)
    # part scripts may print: with --json, stdout must hold the report alone
    with contextlib.redirect_stdout(sys.stderr) if args.json else contextlib.nullcontext():
        report = run_flat([Path(s) for s in args.scripts], outdir, options)
    if args.json:
        sys.stdout.write(to_json(report))
    else:
        for line in _summary_lines(report):
            print(line)
        print(f"report: {outdir / 'flat.json'}")
    return EXIT_OK if report["summary"]["ok"] else EXIT_FAILED
