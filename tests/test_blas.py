"""parasurf._blas: BLAS runs on one thread inside parasurf's calls and the caller's count comes back.

No timing here (benchmarks/bench_blas.py measures default against pinned); these tests read the
thread counts that threadpoolctl reports from inside and after the calls.
"""
import numpy as np
import pytest
import threadpoolctl

import parasurf as ps
from parasurf import _blas


def _counts() -> list[int]:
    return [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]


@pytest.fixture
def two_threads():
    if not _blas.blas_libraries():
        pytest.skip("no BLAS library that threadpoolctl can drive")
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        if max(_counts()) < 2:
            pytest.skip("the BLAS library runs single-threaded here")
        yield


def test_one_thread_inside_and_the_callers_count_after(two_threads):
    before = _counts()
    with _blas.one_thread():
        assert set(_counts()) == {1}
        with _blas.one_thread():             # nested: still one, and the inner exit restores nothing
            assert set(_counts()) == {1}
        assert set(_counts()) == {1}
    assert _counts() == before


def test_restored_when_the_call_raises(two_threads):
    before = _counts()

    @_blas.pinned
    def fails():
        assert set(_counts()) == {1}
        raise RuntimeError("inside")
    with pytest.raises(RuntimeError, match="inside"):
        fails()
    assert _counts() == before


def test_surface_calls_run_on_one_thread(two_threads, monkeypatch):
    surface = ps.BSplineSurface(np.random.default_rng(0).normal(size=(6, 7, 3)), degree_u=3, degree_v=3)
    seen = []
    grid = type(surface)._grid

    def recording(self, us, vs):
        seen.append(_counts())
        return grid(self, us, vs)
    monkeypatch.setattr(type(surface), "_grid", recording)
    before = _counts()
    surface.grid(np.linspace(0, 1, 30), np.linspace(0, 1, 40))
    assert seen and set(seen[0]) == {1} and _counts() == before
