"""Tests of parasurf.kernel.local: numpy point, normal and curvature at the feet, confirmed by the kernel.

The reference is the kernel's own ``GeomLProp_SLProps`` (``parasurf.kernel.distance.local_props``)
at the same parameters; the sphere's pole and K, H of a sphere and a torus are also checked
against their closed forms (K = 1/r^2, |H| = 1/r; the torus as in tests/analytic/test_differential.py).
"""
import math

import numpy as np
import pytest
from build123d import Axis, Solid

import parasurf as ps
from parasurf.brep import build
from parasurf.check import cross_check
from parasurf.kernel import distance as kernel_distance
from parasurf.kernel import evaluate, local, topo


def _faces():
    shapes = [Solid.make_sphere(2), Solid.make_cylinder(1, 3), Solid.make_cone(2, 1, 3), Solid.make_torus(3, 1)]
    shapes += [s.rotate(Axis((1, -2, 0.5), (0.3, 0.8, 0.5)), 37.0).translate((4, -3, 7)) for s in shapes]
    net = np.stack(np.meshgrid(np.arange(4.0), np.arange(5.0), indexing="ij"), -1)
    net = np.concatenate([net, np.sin(net[..., :1]) * np.cos(net[..., 1:])], -1)
    weights = 1 + 0.3 * np.sin(np.arange(20.0)).reshape(4, 5)
    faces = [f for s in shapes for f in topo.faces(s.wrapped)]
    faces += topo.faces(build(ps.BSplineSurface(net, degree_u=2, degree_v=3, weights=weights)).topods)
    faces += topo.faces(build(ps.Paraboloid(0.5, 2.0)).topods)
    return [evaluate.face_geometry(f) for f in faces]


def _params(fg, n, rng):
    umin, umax, vmin, vmax = fg.bounds
    return rng.uniform(umin, umax, n), rng.uniform(vmin, vmax, n)


def test_numpy_figures_are_the_kernels():
    rng = np.random.default_rng(5)
    for fg in _faces():
        u, v = _params(fg, 200, rng)
        size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        check = local.LocalCheck()
        mine = local.local_props(fg, u, v, rng.uniform(size=200), size, check, 0)
        kernel = kernel_distance.local_props(fg.surface, u, v)
        assert check.disagreed == [] and check.numpy + check.kernel == 200, fg.kind
        assert local.SPREAD <= check.verified <= local.SPREAD + local.FARTHEST, fg.kind
        assert np.max(np.linalg.norm(mine.points - kernel.points, axis=-1)) <= 1e-12 * size, fg.kind
        defined = ~np.isnan(kernel.normals[:, 0])
        assert np.array_equal(defined, ~np.isnan(mine.normals[:, 0])), fg.kind
        assert np.max(np.linalg.norm(mine.normals[defined] - kernel.normals[defined], axis=-1)) <= 1e-12, fg.kind
        scale = max(1.0 / size, float(np.nanmax(np.abs(kernel.mean))), math.sqrt(float(np.nanmax(np.abs(kernel.gaussian)))))
        assert np.nanmax(np.abs(mine.gaussian - kernel.gaussian)) <= 1e-10 * scale ** 2, fg.kind
        assert np.nanmax(np.abs(mine.mean - kernel.mean)) <= 1e-10 * scale, fg.kind


def test_closed_forms_and_the_pole():
    sphere = evaluate.face_geometry(topo.faces(Solid.make_sphere(2).wrapped)[0])
    v = np.array([-math.pi / 2, -0.3, 0.4, math.pi / 2])     # the two poles and two parallels
    u = np.array([0.7, 1.0, 2.0, 5.0])
    check = local.LocalCheck()
    got = local.local_props(sphere, u, v, np.zeros(4), 4.0, check, 0)
    kernel = kernel_distance.local_props(sphere.surface, u[[0, 3]], v[[0, 3]])
    for mine, theirs in zip((got.points, got.normals, got.gaussian, got.mean),
                            (kernel.points, kernel.normals, kernel.gaussian, kernel.mean)):
        np.testing.assert_array_equal(mine[[0, 3]], theirs)   # the poles are the kernel's, whatever it says
    assert check.kernel == 2 and check.numpy == 2
    assert got.gaussian[1:3] == pytest.approx([0.25, 0.25], abs=1e-15)
    assert np.abs(got.mean[1:3]) == pytest.approx([0.5, 0.5], abs=1e-15)
    torus = evaluate.face_geometry(topo.faces(Solid.make_torus(3, 1).wrapped)[0])
    t = np.linspace(0.1, 6.0, 50)
    got = local.local_props(torus, np.full(50, 0.4), t, np.zeros(50), 8.0, local.LocalCheck(), 0)
    # OCC's torus: rho = 3 + cos V about the axis, so K = cos V / (1 * (3 + cos V))
    assert got.gaussian == pytest.approx(np.cos(t) / (3 + np.cos(t)), abs=1e-14)


def test_a_wrong_evaluator_hands_the_face_to_the_kernel(monkeypatch):
    fg = evaluate.face_geometry(topo.faces(Solid.make_sphere(2).wrapped)[0])
    right = fg.evaluate

    def shifted(U, V, nder=2):       # 1e-9 of the size off: beyond rounding, well inside any bound
        out = right(U, V, nder)
        return [out[0] + 4e-9] + out[1:]
    monkeypatch.setattr(fg, "evaluate", shifted)
    u, v = _params(fg, 100, np.random.default_rng(3))
    check = local.LocalCheck()
    got = local.local_props(fg, u, v, np.zeros(100), 4.0, check, 7)
    kernel = kernel_distance.local_props(fg.surface, u, v)
    assert check.disagreed == [7] and check.kernel == 100 and check.numpy == 0
    assert np.array_equal(got.points, kernel.points)
    assert check.max_difference == pytest.approx(math.sqrt(3) * 4e-9 / 4.0, rel=1e-6)


def test_the_farthest_feet_carry_the_kernels_figures():
    fg = evaluate.face_geometry(topo.faces(Solid.make_torus(3, 1).wrapped)[0])
    u, v = _params(fg, 500, np.random.default_rng(4))
    far = np.zeros(500)
    worst = np.array([17, 230, 499])
    far[worst] = [3.0, 2.0, 1.0]
    chosen = local._chosen(500, far)
    assert set(worst) <= set(chosen.tolist()) and chosen.size <= local.SPREAD + local.FARTHEST


def test_cross_check_counts_how_the_feet_were_evaluated():
    report = cross_check(ps.Sphere(2.0), samples=(40, 30))
    counts = report.counts
    assert report.passed
    assert counts["feet_numpy"] + counts["feet_kernel"] == 1200
    assert counts["feet_kernel"] == 2 * 30          # the rows of samples at the two poles
    assert counts["feet_verified"] > 0 and counts["faces_disagreed"] == 0
    assert report.validity["feet_numpy_kernel_max_difference"] <= 1e-14


def _mug_face():
    from parasurf.analytic.surfaces.mug import mug
    surface = mug()
    made = build(surface)
    faces = [evaluate.face_geometry(f) for f in topo.faces(made.topods)]
    return surface, made, next(f for f in faces if f.kind == "revolution")


@pytest.mark.parametrize("seeded", [True, False])
def test_the_projections_derivatives_are_the_feets(seeded):
    # the projection hands over the derivatives of its last Newton step, carried to the foot:
    # they must be the face's own at the returned parameters (evaluated afresh here)
    from parasurf.kernel import project
    rng = np.random.default_rng(8)
    for fg in [f for f in _faces() if f.foot is None] + [_mug_face()[2]]:
        u, v = _params(fg, 300, rng)
        size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        points = fg.derivatives(u, v, 0)[0]
        seeds = (u, v) if seeded else None
        U, V, dist, _, converged, jet, has = project.project(fg, points, seeds, size, jet=True)
        assert converged.all(), fg.kind
        if seeded:     # the exact parameters: every foot's last step is of rounding size
            assert has.all() and dist.max() <= 1e-12 * size, fg.kind
        assert has.sum() >= 0.5 * has.size, fg.kind
        fresh = fg.derivatives(U[has], V[has], 2)
        for k, (mine, theirs) in enumerate(zip(jet[:, has], fresh)):
            scale = max(1.0, float(np.abs(theirs).max()))
            assert np.abs(mine - theirs).max() <= (1e-13 if k < 3 else 1e-10) * scale, (fg.kind, k)


def test_cross_check_figures_do_not_depend_on_reusing_the_projections_derivatives(monkeypatch):
    from parasurf.kernel import project
    surface, made, _ = _mug_face()
    reused = cross_check(surface, made, samples=(60, 50))
    monkeypatch.setattr(project, "JET_STEP", -1.0)       # no foot keeps its step's derivatives
    fresh = cross_check(surface, made, samples=(60, 50))
    monkeypatch.setattr(project, "JET_STEP", 1e-12)
    monkeypatch.setattr(project, "JET_MAX_POINTS", 100)  # too many points to keep them
    many = cross_check(surface, made, samples=(60, 50))
    assert many.max_distance == fresh.max_distance and many.counts == fresh.counts
    assert reused.passed and fresh.passed
    for name in ("max_distance", "max_normal_angle", "max_curvature_error"):
        a, b = getattr(reused, name), getattr(fresh, name)
        assert abs(a - b) <= 1e-12 * max(abs(b), 1e-300) + 1e-15 * reused.size, name
    assert reused.counts == fresh.counts and reused.counts["feet_numpy"] + reused.counts["feet_kernel"] == 3000


def test_the_carried_derivatives_are_first_order_in_the_step():
    # _keep_jet carries [S, S_u, S_v] over a step to first order: over a step h the error is
    # O(h^2) (not O(h), as the uncarried values would be); second derivatives are kept as they are
    from parasurf.kernel import project
    fg = _mug_face()[2]
    u, v = _params(fg, 50, np.random.default_rng(2))
    derivs = fg.derivatives(u, v, 2)
    for h in (1e-3, 1e-4):
        du, dv = np.full(50, h), np.full(50, -0.5 * h)
        kept, has = np.empty((6, 50, 3)), np.zeros(50, dtype=bool)
        project._keep_jet(kept, has, np.arange(50), derivs, du, dv, np.ones(50, dtype=bool))
        fresh = fg.derivatives(u + du, v + dv, 2)
        assert has.all()
        for k in range(3):
            scale = float(np.abs(fresh[k]).max())
            error = float(np.abs(kept[k] - fresh[k]).max()) / scale
            stale = float(np.abs(derivs[k] - fresh[k]).max()) / scale
            assert error <= 1e3 * h * h and stale >= 10 * error, (k, h, error, stale)
        for k in range(3, 6):
            assert np.array_equal(kept[k], derivs[k])
        # some feet only (gathered), the others left alone
        some = np.arange(50) % 3 == 0
        part, has = np.full((6, 50, 3), np.nan), np.zeros(50, dtype=bool)
        project._keep_jet(part, has, np.arange(50), derivs, du, dv, some)
        assert np.array_equal(has, some) and np.isnan(part[:, ~some]).all()
        assert np.array_equal(part[:, some], kept[:, some])


@pytest.mark.parametrize("transposed", [False, True])
def test_seeds_on_a_tensor_grid_are_evaluated_as_a_grid_with_the_same_feet(transposed, monkeypatch):
    # seeds forming a grid (U major, or V major as a build whose U is the samples' v gives) take
    # the first Newton step from the tensor-product evaluation: the feet are the pointwise ones
    from parasurf.kernel import project
    faces = [f for f in _faces() if f.kind == "bspline"] + [_mug_face()[2]]
    for fg in faces:
        umin, umax, vmin, vmax = fg.bounds
        us, vs = np.linspace(umin, umax, 23), np.linspace(vmin, vmax, 17)
        UU, VV = np.meshgrid(us, vs, indexing="xy" if transposed else "ij")
        U0, V0 = UU.ravel(), VV.ravel()
        size = float(np.linalg.norm(fg.box[1] - fg.box[0]))
        # points off the face along its normal (10^-3 of the size): Newton has work to do
        S, Su, Sv = fg.derivatives(U0, V0, 1)
        n = np.cross(Su, Sv)
        n /= np.linalg.norm(n, axis=-1, keepdims=True) + 1e-300
        points = S + 1e-3 * size * np.nan_to_num(n)
        assert project._tensor_grid(U0, V0) is not None
        grid = project.project(fg, points, (U0 + 1e-4, V0 - 1e-4), size, jet=True)
        assert project._tensor_grid(U0 + 1e-4, V0 - 1e-4)[2] == transposed
        monkeypatch.setattr(project, "_tensor_grid", lambda U, V: None)
        pointwise = project.project(fg, points, (U0 + 1e-4, V0 - 1e-4), size, jet=True)
        monkeypatch.undo()
        for a, b in zip(grid[:5], pointwise[:5]):
            assert np.allclose(a, b, rtol=0, atol=1e-12 * max(1.0, size)), fg.kind
        assert np.array_equal(grid[6], pointwise[6])
        assert np.allclose(grid[5][:, grid[6]], pointwise[5][:, grid[6]], rtol=0, atol=1e-12 * max(1.0, size))
