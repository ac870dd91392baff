"""The fuzz suite's worker process: builds the inputs it is sent and runs the asked stages on them.

Run by tests/fuzz/test_fuzz.py as ``python _worker.py``: one JSON request per line on stdin
(``{"spec": ..., "stages": [...]}``), one JSON reply per line on the original stdout. Every
exception is caught and reported (type, message, the innermost parasurf frame); a crash or a
hang is seen by the parent as the process dying or not answering. OpenCascade's own messages
(written to file descriptor 1 from C++) and the inputs' warnings go to /dev/null.
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import traceback
import warnings
from pathlib import Path

import numpy as np


def _curve(ps, spec: dict):
    kind = spec["kind"]
    if kind == "line":
        return ps.Line(spec["p1"], spec["p2"])
    if kind == "polyline":
        return ps.Polyline(spec["points"], closed=spec["closed"])
    if kind == "ellipse":
        return ps.Ellipse(spec["a"], spec["b"], t_range=spec["t_range"], center=spec["center"])
    if kind == "bezier":
        return ps.BezierCurve(spec["points"])
    if kind == "bspline":
        return ps.BSplineCurve(spec["points"], degree=spec["degree"], knots=spec.get("knots"),
                               weights=spec.get("weights"))
    raise KeyError(kind)


def _general_transform(spec: dict):
    """A sweep transform written for one s: a turn about z, a scale and a shift, all growing with s."""
    angle, scale, shift, pole = spec["angle"], spec["scale"], spec["shift"], spec.get("pole")

    def transform(s):
        s = float(s)
        k = 1.0 + scale * s
        if pole is not None:
            k = 1.0 / (s - pole)   # a user's transform with a pole (ZeroDivisionError at s = pole)
        c, n = math.cos(angle * s), math.sin(angle * s)
        return [[k * c, k * n, 0, 0], [-k * n, k * c, 0, 0], [0, 0, k, 0],
                [shift[0] * s, shift[1] * s, shift[2] * s, 1]]
    return transform


def _surface(ps, spec: dict):
    kind = spec["kind"]
    if kind == "revolution":
        return ps.Revolution(_curve(ps, spec["profile"]), axis_point=spec["axis_point"],
                             axis_direction=spec["axis_direction"], angle=spec["angle"])
    if kind == "sweep_translation":
        return ps.Sweep.translation(_curve(ps, spec["profile"]), spec["vector"])
    if kind == "sweep_helical":
        return ps.Sweep.helical(_curve(ps, spec["profile"]), spec["axis_point"], spec["axis_direction"],
                                spec["pitch"], spec["turns"])
    if kind == "sweep_general":
        return ps.Sweep(_curve(ps, spec["profile"]), _general_transform(spec), s_range=spec["s_range"])
    if kind == "ruled":
        return ps.Ruled(_curve(ps, spec["c0"]), _curve(ps, spec["c1"]))
    if kind == "bilinear":
        return ps.Bilinear(*spec["corners"])
    if kind == "bezier_surface":
        return ps.BezierSurface(spec["net"])
    if kind == "bspline_surface":
        return ps.BSplineSurface(spec["net"], degree_u=spec["degree_u"], degree_v=spec["degree_v"],
                                 weights=spec.get("weights"))
    if kind == "sphere":
        return ps.Sphere(spec["r"], center=spec["center"])
    if kind == "torus":
        return ps.Torus(spec["h"], spec["k"], spec["a"], spec["b"])
    raise KeyError(kind)


def _is_surface(spec: dict) -> bool:
    return spec["kind"] not in ("line", "polyline", "ellipse", "bezier", "bspline")


def _evaluate(obj, surface: bool) -> None:
    if surface:
        (u0, u1), (v0, v1) = obj.domain
        us, vs = np.linspace(u0, u1, 5), np.linspace(v0, v1, 5)
        obj.grid(us, vs)
        obj.grid_derivatives(us, vs)
    else:
        lo, hi = obj.domain
        obj.evaluate(np.linspace(lo, hi, 7))


def _export(ps, obj, folder: str) -> None:
    target = Path(folder) / "fuzz.step"
    ps.export_step([("fuzz", ps.to_brep(obj))], target)
    left = sorted(p.name for p in Path(folder).iterdir() if p.name != "fuzz.step")
    if left:
        raise AssertionError(f"export_step left {left} beside the file")
    target.unlink(missing_ok=True)


def _run(ps, spec: dict, stages: list[str], folder: str) -> str:
    """Run the stages in order; the last one reached."""
    obj = (_surface if _is_surface(spec) else _curve)(ps, spec)
    done = "construct"
    for stage in stages:
        done = stage
        if stage == "evaluate":
            _evaluate(obj, _is_surface(spec))
        elif stage == "to_brep":
            ps.to_brep(obj)
        elif stage == "cross_check":
            ps.cross_check(obj, samples=(spec.get("samples", 12),) * 2)
        elif stage == "export_step":
            _export(ps, obj, folder)
    return done


def _where(exc: BaseException) -> str:
    """``file:line`` of the innermost frame inside parasurf (else the innermost frame)."""
    frames = traceback.extract_tb(exc.__traceback__)
    inside = [f for f in frames if f"{os.sep}parasurf{os.sep}" in f.filename]
    f = (inside or frames or [None])[-1]
    if f is None:
        return "?"
    name = f.filename.split(f"{os.sep}src{os.sep}")[-1]
    return f"{name}:{f.lineno} in {f.name}"


def _answer(ps, request: dict, folder: str) -> dict:
    stage = "construct"
    try:
        stage = _run(ps, request["spec"], request["stages"], folder)
        return {"outcome": "ok"}
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - every exception is reported, the parent judges
        allowed = isinstance(exc, ValueError | ps.ParasurfError) and bool(str(exc).strip())
        return {"outcome": "raised", "allowed": allowed, "type": f"{type(exc).__module__}.{type(exc).__qualname__}",
                "message": " ".join(str(exc).split())[:300], "where": _where(exc), "stage": stage}


def main() -> None:
    replies = os.fdopen(os.dup(1), "w", encoding="utf-8")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    warnings.simplefilter("ignore")
    import parasurf as ps
    import parasurf.check  # noqa: F401 - the kernel side imported before the first input's time limit runs
    import parasurf.io.export  # noqa: F401

    replies.write(json.dumps({"ready": True}) + "\n")
    replies.flush()
    with tempfile.TemporaryDirectory(prefix="parasurf-fuzz-") as folder:
        for line in sys.stdin:
            reply = _answer(ps, json.loads(line), folder)
            replies.write(json.dumps(reply) + "\n")
            replies.flush()


if __name__ == "__main__":
    main()
