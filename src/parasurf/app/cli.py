"""The ``parasurf`` command line: a thin layer over :mod:`parasurf.app.pipeline`.

    parasurf build PART.py [-o out/] [--format step,stl,gltf] [--unit mm|inch|m] [--json]
    parasurf check PART.py [--against FILE.step ...] [--min-coverage F] [--json]
    parasurf gallery [-o out] [--examples DIR] [--json]

each with ``--jobs N`` (worker processes, default one per core) or ``--scheduler ADDRESS`` (a Dask
cluster), and ``--operations/--no-operations`` (the build123d and CadQuery operations beside
parasurf's build; on for gallery, off for build and check).

Exit status: 0 when every part passed or was flagged with its expected reason, 1 when a
check failed, 2 for a usage or user error (bad option, missing file, a script that raises,
an unwritable output folder), reported in one line without a traceback. ``--json``
prints the report on stdout; the progress bar goes to stderr.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from ..errors import UserError
from . import against
from .outdir import EXIT_TERMINATED, Terminated, terminate_as_interrupt

__all__ = ["main", "default_examples"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit status 2, never a usage dump."""

    def error(self, message):
        raise _UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def default_examples() -> Path:
    """The bundled examples: the package ``parasurf.examples`` (the repository's ``examples/``).

    pyproject.toml maps that package onto ``examples/``, so an editable install finds the
    repository folder and a wheel carries its own copy; ``--examples DIR`` overrides both.
    """
    import importlib.util

    spec = importlib.util.find_spec("parasurf.examples")
    if spec is None or not spec.submodule_search_locations:
        return Path(__file__).resolve().parent / "examples"  # names a missing folder in the error
    return Path(list(spec.submodule_search_locations)[0]).resolve()


def _formats(text: str) -> tuple[str, ...]:
    from .pipeline import FORMATS

    items = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in items if f not in FORMATS]
    if bad or not items:
        raise argparse.ArgumentTypeError(
            f"expected a comma-separated list of {', '.join(FORMATS)}, got {text!r}")
    return tuple(items)


def _parser() -> _Parser:
    from .pipeline import UNITS

    p = _Parser(prog="parasurf", description="Build, cross-check and export the surfaces of part scripts.",
                epilog="exit status: 0 all parts passed or flagged as expected, 1 a check failed, "
                       "2 usage or user error")
    sub = p.add_subparsers(dest="command", metavar="{build,check,gallery,flat}", parser_class=_Parser)

    def common(sp):
        sp.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
        sp.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: only when stderr is a terminal)")
        sp.add_argument("--samples", type=_samples, default=None, metavar="N[xM]",
                        help="cap on the cross-check grid (the part's own grid where smaller)")
        sp.add_argument("--jobs", type=_jobs, default=None, metavar="N",
                        help="worker processes (default: one per core; 1 runs the parts in this process)")
        sp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the parts on the Dask cluster of this scheduler (tcp://host:8786); "
                             "needs parasurf[cluster]")
        against.add_operations_argument(sp)

    b = sub.add_parser("build", help="build, check and export the parts of part scripts")
    b.add_argument("scripts", nargs="+", metavar="PART.py", help="part script(s)")
    b.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder (default: out)")
    b.add_argument("--format", dest="formats", type=_formats, default=("step", "stl"),
                   metavar="step,stl,gltf", help="export formats (default: step,stl)")
    b.add_argument("--unit", choices=UNITS, default="mm",
                   help="length unit of the STEP file; the model is in mm (default: mm)")
    b.add_argument("--no-pictures", dest="pictures", action="store_false", help="skip the report pictures")
    common(b)

    c = sub.add_parser("check", help="build and cross-check only; nothing is written")
    c.add_argument("scripts", nargs="+", metavar="PART.py", help="part script(s)")
    against.add_arguments(c)
    common(c)

    g = sub.add_parser("gallery", help="build, check and export every bundled example")
    g.add_argument("-o", "--output", default="out", metavar="DIR", help="output folder (default: out)")
    g.add_argument("--examples", type=Path, default=None, metavar="DIR",
                   help=f"folder of part scripts (default: {default_examples()})")
    g.add_argument("--format", dest="formats", type=_formats, default=("step", "stl"),
                   metavar="step,stl,gltf", help="export formats (default: step,stl)")
    g.add_argument("--unit", choices=UNITS, default="mm",
                   help="length unit of the STEP files; the models are in mm (default: mm)")
    g.add_argument("--no-pictures", dest="pictures", action="store_false", help="skip the report pictures")
    common(g)

    from .flat import add_parser as flat_parser

    flat_parser(sub)   # parasurf flat: flat patterns of the developable parts (app/flat.py)
    return p


def _jobs(text: str) -> int:
    try:
        jobs = int(text)
    except ValueError:
        jobs = 0
    if jobs < 1:
        raise argparse.ArgumentTypeError(f"expected a positive number of worker processes, got {text!r}")
    return jobs


def _samples(text: str) -> tuple[int, int]:
    try:
        parts = [int(x) for x in text.lower().split("x")]
    except ValueError:
        parts = []
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2 or min(parts) < 2:
        raise argparse.ArgumentTypeError(f"expected N or NxM with N, M >= 2, got {text!r}")
    return parts[0], parts[1]


@contextlib.contextmanager
def _stdout_to_stderr():
    """Send everything written to stdout (Python prints of part scripts, and OpenCascade's
    own messages, which go to file descriptor 1 from C++) to stderr, so that ``--json``
    leaves stdout holding the report alone."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no real stdout (embedded use): Python-level redirection only
        saved = None
    try:
        if saved is not None:
            os.dup2(2, 1)
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stderr.flush()
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)


def example_scripts(folder: Path) -> list[Path]:
    """The part scripts of an examples folder: ``*.py`` not starting with ``_``, sorted."""
    if not folder.is_dir():
        raise UserError(f"{folder}: no examples folder there (give one with --examples DIR)")
    scripts = sorted(p for p in folder.glob("*.py") if not p.name.startswith("_"))
    if not scripts:
        raise UserError(f"{folder}: no part scripts (*.py) in the examples folder")
    return scripts


def _summary_lines(report: dict) -> list[str]:
    unit = report.get("unit", "mm")
    lines = []
    for p in report["parts"]:
        d = p.get("max_distance")
        dist = f"{d:.2e} {unit}" if d is not None else "–"
        tail = f"  {p['reason']}" if p.get("reason") else ""
        where = f"  -> {p['step']}" if p.get("step") else ""
        lines.append(f"{p['status']:>8}  {p['name']:<28} max distance {dist:<14}{where}{tail}")
    s = report["summary"]
    lines.append(f"{s['total']} part{'' if s['total'] == 1 else 's'}: "
                 f"{s['passed']} passed, {s['flagged']} flagged, {s['failed']} failed"
                 + (f", {s['unexpected_passes']} flagged but passed" if s["unexpected_passes"] else ""))
    return lines


@terminate_as_interrupt  # SIGTERM cleans up as Ctrl-C does (temporary files, the folder's lock)
def main(argv=None) -> int:
    """Run the command line; returns the exit status (the console script exits with it)."""
    from . import parallel
    from .pipeline import run

    parser = _parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise _UsageError("parasurf: expected a command: build, check or gallery (see parasurf --help)")
        if args.command == "flat":
            from .flat import command as flat_command

            return flat_command(args)
        if args.command == "gallery":
            folder = args.examples if args.examples is not None else default_examples()
            scripts = example_scripts(folder)
        else:
            scripts = [Path(s) for s in args.scripts]
        outdir = None if args.command == "check" else Path(args.output)
        with _stdout_to_stderr() if args.json else contextlib.nullcontext():
            report = run(scripts, outdir,
                         formats=getattr(args, "formats", ()) if outdir is not None else (),
                         unit=getattr(args, "unit", "mm"), progress=args.progress,
                         pictures=getattr(args, "pictures", True), samples=args.samples,
                         command=args.command, jobs=args.jobs or parallel.default_jobs(),
                         scheduler=args.scheduler, against=getattr(args, "against", ()),
                         min_coverage=getattr(args, "min_coverage", None),
                         operations=against.operations_wanted(args.command, args.operations))
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_USAGE
    except UserError as exc:
        print(f"parasurf: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except Terminated:
        print("parasurf: terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("parasurf: interrupted", file=sys.stderr)
        return 130

    if args.json:
        from . import report_json

        sys.stdout.write(report_json.to_json(report))
    else:
        for line in _summary_lines(report):
            print(line)
        if outdir is not None:
            print(f"report: {outdir / 'report.html'}")
    return EXIT_OK if report["summary"]["ok"] else EXIT_FAILED


def entry() -> None:
    """The console script: :func:`main`, then the process ends without the interpreter's teardown.

    Finalizing the interpreter after a build takes 0.4 s (OCP's thousands of classes; the workers
    skip it too, :func:`parasurf.app.parallel._worker_main`). By then every file is written,
    fsynced and renamed and the folder's lock is released; the ``atexit`` handlers and logging's
    shutdown still run and the standard streams are flushed, so only the freeing of memory the
    operating system takes back anyway is skipped.
    """
    try:
        code = main()
    except SystemExit as exc:   # argparse: --help, --version, a usage error
        code = exc.code
    if code is None:
        code = 0
    elif not isinstance(code, int):   # SystemExit("message"): said on stderr, status 1, as Python does
        print(code, file=sys.stderr)
        code = 1
    import atexit
    import logging

    atexit._run_exitfuncs()
    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):   # a closed pipe (parasurf ... | head) has nothing to take
            stream.flush()
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    entry()
