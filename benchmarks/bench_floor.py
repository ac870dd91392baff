"""parasurf against the OpenCascade floor: the irreducible kernel work of a part, done by raw OCP.

A *floor process* is a fresh Python process that does only what no tool can skip when it turns a
surface into checked STEP and STL: import OCP, make the B-rep, ``BRepCheck_Analyzer``, the Boolean
self-interference check (``BRepAlgoAPI_Check`` with the same two tests parasurf asks for), write
the STEP file and read it back, mesh (``BRepMesh_IncrementalMesh`` at parasurf's default
deflections: 1e-3 of the size, 0.2 rad) and write a binary STL. No cross-check against the
formula, no pictures, no report: those are what parasurf adds, and the ratio says what they cost.

- one part: ``parasurf build`` of a one-part script holding the Fig. 6-10 mug (a solid of
  revolution of the 25-pole cubic B-spline profile) against a floor process that builds the same
  solid by ``BRepPrimAPI_MakeRevol`` of the same B-spline edge. Target (issue 11): <= 2x the
  floor for the default ``build`` (the same files from the same formula, plus parasurf's check,
  pictures and report); ``build --operations`` also checks the build123d and CadQuery revolve
  operations of the part (both libraries imported, the part revolved twice more), reported beside
  it without a target.
- gallery: ``parasurf gallery`` (every core) against one floor process per part, each starting
  from the STEP file that gallery wrote (reading it stands in for the construction, which for a
  fitted part is more than raw OCP can do), summed and divided by the cores. Target <= 1.5x.
  The gallery's peak memory (largest resident set of the process and of any child) is reported
  against 600 MB.

Every figure is the wall time of a command run once, one after another in the same run; the load
average is in the notes. Tests never time anything.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PARASURF = Path(sys.executable).with_name("parasurf")
ONE_PART_TARGET = 2.0
GALLERY_TARGET = 1.5
MEMORY_TARGET_MB = 600.0

#: the floor process: argv = mode ("mug" or a STEP path), output folder; prints its own wall seconds
FLOOR = r'''
import sys, time
started = time.perf_counter()
from OCP.BRep import BRep_Builder
from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeSolid
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepLib import BRepLib
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
from OCP.Bnd import Bnd_Box
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt
from OCP.IFSelect import IFSelect_RetDone
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Reader, STEPControl_Writer
from OCP.StlAPI import StlAPI_Writer
from OCP.TColgp import TColgp_Array1OfPnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
from OCP.TopAbs import TopAbs_FACE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS_Shell

MUG = [(0.0, 0.684), (0.302, 0.684), (0.302, 0.684), (1.598, -0.288), (1.088, 0.405), (0.374, 0.773),
       (0.848, 0.993), (1.232, 1.446), (1.451, 1.875), (1.502, 2.631), (1.448, 3.308), (1.226, 4.076),
       (1.397, 4.449), (1.398, 4.592), (1.268, 4.572), (1.241, 4.485), (1.109, 4.170), (1.214, 3.669),
       (1.313, 2.889), (1.310, 2.280), (1.172, 1.575), (0.629, 1.119), (0.281, 0.882), (0.278, 0.891),
       (0.0, 0.897)]


def read(path):
    reader = STEPControl_Reader()
    assert reader.ReadFile(path) == IFSelect_RetDone, path
    reader.TransferRoots()
    return reader.OneShape()


def mug():
    poles = TColgp_Array1OfPnt(1, len(MUG))
    for i, (x, y) in enumerate(MUG):
        poles.SetValue(i + 1, gp_Pnt(x, y, 0.0))
    spans = len(MUG) - 3                       # open uniform, degree 3: knots 0 .. 22
    knots, mults = TColStd_Array1OfReal(1, spans + 1), TColStd_Array1OfInteger(1, spans + 1)
    for i in range(spans + 1):
        knots.SetValue(i + 1, float(i))
        mults.SetValue(i + 1, 4 if i in (0, spans) else 1)
    edge = BRepBuilderAPI_MakeEdge(Geom_BSplineCurve(poles, knots, mults, 3)).Edge()
    revolved = BRepPrimAPI_MakeRevol(edge, gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 1, 0))).Shape()
    builder, shell = BRep_Builder(), TopoDS_Shell()
    builder.MakeShell(shell)
    faces = TopExp_Explorer(revolved, TopAbs_FACE)
    while faces.More():
        builder.Add(shell, faces.Current())
        faces.Next()
    solid = BRepBuilderAPI_MakeSolid(shell).Solid()
    BRepLib.OrientClosedSolid_s(solid)
    return solid


mode, folder = sys.argv[1], sys.argv[2]
shape = mug() if mode == "mug" else read(mode)
assert BRepCheck_Analyzer(shape).IsValid()
BRepAlgoAPI_Check(shape, True, True).IsValid()
writer = STEPControl_Writer()
writer.Transfer(shape, STEPControl_AsIs)
assert writer.Write(folder + "/floor.step") == IFSelect_RetDone
again = read(folder + "/floor.step")
box = Bnd_Box()
BRepBndLib.Add_s(shape, box)
size = box.CornerMin().Distance(box.CornerMax())
BRepMesh_IncrementalMesh(shape, 1e-3 * size, False, 0.2, False)
stl = StlAPI_Writer()
stl.ASCIIMode = False
assert stl.Write(shape, folder + "/floor.stl")
print(time.perf_counter() - started)
'''

_MUG_PART = '''
"""The Fig. 6-10 mug alone (benchmarks/bench_floor.py)."""
import parasurf as ps
from parasurf.analytic.surfaces.mug import mug

PARTS = [ps.Part(name="mug", surface=mug(), solid=True)]
'''


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _cores() -> int:
    from parasurf.app import parallel

    return parallel.default_jobs()


def _floor(floor: Path, source: str, folder: Path) -> float:
    """Wall seconds of one floor process, measured from outside (interpreter start included)."""
    folder.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    done = subprocess.run([sys.executable, str(floor), source, str(folder)], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        raise RuntimeError(f"floor process on {source}: {done.stderr.strip()[-400:]}")
    return seconds


def _parasurf(args: list[str]) -> tuple[float, float]:
    """(wall seconds, peak resident MB of the process or any of its children) of one command."""
    code = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
            "r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True); "
            "s = time.perf_counter() - t; "
            "print(s, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, r.returncode); "
            "sys.stderr.write(r.stderr[-400:])")
    done = subprocess.run([sys.executable, "-c", code, str(PARASURF), *args, "--no-progress"],
                          capture_output=True, text=True)
    seconds, peak_kb, rc = done.stdout.split()
    if int(rc) not in (0, 1):    # 1: a part flagged by its check, which times the same
        raise RuntimeError(f"parasurf {' '.join(args)}: exit {rc}: {done.stderr.strip()}")
    return float(seconds), float(peak_kb) / 1024.0


def _one_part(folder: Path, floor: Path) -> list[dict]:
    script = folder / "mug_part.py"
    script.write_text(textwrap.dedent(_MUG_PART))
    load = _load()
    floor_s = min(_floor(floor, "mug", folder / f"floor{i}") for i in range(3))
    rows = [{"bench": "floor", "case": "one part: the mug, STEP + STL", "library": "raw OCP floor process",
             "seconds": floor_s, "note": "import OCP, revolve, BRepCheck, BOP check, STEP write + read, mesh, STL "
                                         "(best of 3)"}]
    for label, extra, target in (("parasurf build", [], True),
                                 ("parasurf build --operations (+ build123d/CadQuery revolves)", ["--operations"], False)):
        seconds = min(_parasurf(["build", str(script), "-o", str(folder / "build"), "--jobs", "1", *extra])[0]
                      for _ in range(2))
        ratio = seconds / floor_s
        row = {"bench": "floor", "case": "one part: the mug, STEP + STL", "library": label, "seconds": seconds,
               "ratio": ratio, "note": f"parasurf / floor (best of 2); load {load:.2f} -> {_load():.2f}"}
        if target:
            row.update(target=f"<= {ONE_PART_TARGET:g}x floor", status="PASS" if ratio <= ONE_PART_TARGET else "FAIL")
        rows.append(row)
    return rows


def _gallery(folder: Path, floor: Path, cores: int) -> list[dict]:
    out = folder / "gallery"
    load = _load()
    seconds, peak = _parasurf(["gallery", "-o", str(out)])
    steps = sorted(out.rglob("*.step"))
    if not steps:
        raise RuntimeError(f"the gallery wrote no STEP file under {out}")
    floors = [_floor(floor, str(step), folder / "floors" / step.stem) for step in steps]
    floor_wall = sum(floors) / cores
    ratio = seconds / floor_wall
    return [{"bench": "floor", "case": f"gallery: {len(steps)} STEP files", "library": "raw OCP floor processes",
             "seconds": floor_wall, "note": f"{len(steps)} processes, {sum(floors):.1f} s in all, divided by {cores} cores; "
                                            "each reads a gallery STEP file as its construction"},
            {"bench": "floor", "case": f"gallery: {len(steps)} STEP files", "library": f"parasurf gallery (--jobs {cores})",
             "seconds": seconds, "ratio": ratio, "target": f"<= {GALLERY_TARGET:g}x floor",
             "status": "PASS" if ratio <= GALLERY_TARGET else "FAIL",
             "note": f"parasurf / floor; load {load:.2f} -> {_load():.2f}"},
            {"bench": "floor", "case": "gallery: peak memory", "library": f"parasurf gallery (--jobs {cores})",
             "seconds": None, "ratio": peak / MEMORY_TARGET_MB, "target": f"<= {MEMORY_TARGET_MB:g} MB",
             "status": "PASS" if peak <= MEMORY_TARGET_MB else "FAIL",
             "note": f"{peak:.0f} MB: the largest resident set of the command or any child (ratio: / target)"}]


def run() -> list[dict]:
    rows: list[dict] = []
    cores = _cores()
    with tempfile.TemporaryDirectory(prefix="parasurf-bench-floor-") as tmp:
        folder = Path(tmp)
        floor = folder / "floor.py"
        floor.write_text(FLOOR)
        for case in (_one_part, lambda f, fl: _gallery(f, fl, cores)):
            rows.extend(case(folder, floor))
            print("  " + "; ".join(f"{r['library']} {r['seconds']:.2f} s" for r in rows if r.get("seconds")),
                  flush=True)
    return rows


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    from run import table  # noqa: E402 - the table of benchmarks/run.py

    print(table(run()))
