"""The bulk foot points over several faces (check/project.py ``bulk``) against every face tried.

``bulk`` projects each sample onto its likeliest face first and onto another face only when
that face's box and search grid come near enough; the nearest foot must be the one found by
projecting every sample onto every face.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import parasurf as ps
from parasurf.brep import build
from parasurf.check import project as check_project
from parasurf.check.sample import sample
from parasurf.kernel import project as kernel_project
from parasurf.kernel import topo
from parasurf.tolerances import DEFAULT_TOLERANCES

SECTIONS = [(60.0, 30.0, 0.0), (45.0, 35.0, 50.0), (40.0, 40.0, 100.0)]


def _every_face(points: np.ndarray, faces: list, size: float) -> tuple[np.ndarray, np.ndarray]:
    """(distance, face) of the nearest foot over every face, every point tried on each."""
    d = np.stack([kernel_project.project(f, points, None, size)[2] for f in faces])
    return d.min(axis=0), d.argmin(axis=0)


def _counting(monkeypatch) -> list:
    calls: list = []
    real = kernel_project.project

    def counted(fg, P, *args, **kwargs):
        calls.append(P.shape[0])
        return real(fg, P, *args, **kwargs)
    monkeypatch.setattr(kernel_project, "project", counted)
    return calls


@pytest.mark.parametrize("ruled", [True, False])
def test_bulk_finds_the_nearest_face_of_a_loft_on_and_off_the_surface(ruled, monkeypatch):
    loft = ps.Loft([ps.Ellipse(a, b, center=(0.0, 0.0, z)) for a, b, z in SECTIONS], ruled=ruled)
    b = build(loft, solid=True)
    faces = check_project.read_faces(topo.to_topods(b))
    assert len(faces) > 3
    samples = sample(loft, (48, 40), DEFAULT_TOLERANCES)
    # off the surface too: each sample moved along a random direction by up to 5 % of the size
    rng = np.random.default_rng(7)
    step = rng.normal(size=samples.points.shape)
    step *= (0.05 * samples.size * rng.uniform(0, 1, (len(step), 1))) / np.linalg.norm(step, axis=1, keepdims=True)
    for points in (samples.points, samples.points + step):
        moved = type(samples)(**{**samples.__dict__, "points": points})
        calls = _counting(monkeypatch)
        feet = check_project.bulk(moved, faces, b.face_param, 1e-9 * samples.size)
        monkeypatch.undo()
        want, _ = _every_face(points, faces, samples.size)
        assert np.max(np.abs(feet.distance - want)) <= 1e-12 * samples.size
        assert sum(calls) < 0.5 * len(faces) * len(points)      # far fewer than every face for every point


def test_grid_lower_bound_is_below_the_true_distance():
    # a bicubic patch and points all around it: the bound never exceeds the distance
    net = np.array([[[10.0 * i, 10.0 * j, 3.0 * math.sin(i + 0.7 * j)] for j in range(5)] for i in range(6)])
    surface = ps.BSplineSurface(net)
    b = build(surface)
    face = check_project.read_faces(topo.to_topods(b))[0]
    rng = np.random.default_rng(3)
    points = rng.uniform([-20, -20, -20], [70, 60, 20], (4000, 3))
    u, v, d, clipped, converged = kernel_project.project(face, points, None, 60.0)
    low = kernel_project.grid_lower_bound(face, points)
    assert np.all(converged | clipped)
    assert np.all(low <= d + 1e-12) and np.any(low > 0)
