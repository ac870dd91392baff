"""Interoperation with the B-reps CAD users make: build123d and CadQuery operations, measures, CadQuery shapes.

* :func:`operations` / :func:`check_operations`: the library calls a CAD user would make for
  each of the chapter's constructions (revolve, sweep in every frame mode, ruled loft, extrude),
  cross-checked against the formula;
* :func:`frame_diagnosis`: where and why a kernel sweep's section frame leaves the analytic one;
* :func:`measure`: accurate area, volume and centroid of any shape, beside the kernel default;
* :func:`to_cadquery`: parasurf's own B-rep as a CadQuery Solid or Shell;
* :func:`foreign_shape`: a user's own B-rep (build123d, CadQuery, OCP, a STEP file by product)
  for ``cross_check(surface, shape=...)`` and ``parasurf check --against``.

This package talks to build123d, CadQuery and OCP by design.
"""
from .cadquery import to_cadquery
from .foreign import ForeignShape, foreign_shape
from .frames import FrameDiagnosis, frame_diagnosis
from .measure import Measures, measure
from .operations import InputRecord, Operation, check_operations, operations

__all__ = ["to_cadquery", "ForeignShape", "foreign_shape", "FrameDiagnosis", "frame_diagnosis", "Measures",
           "measure", "InputRecord", "Operation", "check_operations", "operations"]
