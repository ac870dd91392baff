"""glibc's malloc thresholds (parasurf/_malloc.py): set once, and they stop the refaulting they are for."""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(not (platform.system() == "Linux" and platform.libc_ver()[0] == "glibc"),
                                reason="glibc's mallopt only")

# Three 2 MB arrays made and dropped, four rounds: with glibc's start-up thresholds the first free
# raises the mmap threshold to 2 MB and the trim threshold to 4 MB, so the 6 MB freed at the top of
# the heap is trimmed back each round and faulted in again the next (about 1,000 pages of 4 KB a round,
# measured: 1429, 992, 992).
_ROUNDS = r"""
import json, resource, sys
import numpy as np
from parasurf import _blas
settled = None
if sys.argv[1] == "hot":
    with _blas.one_thread():        # the hot paths' entry settles the allocator
        pass
    from parasurf import _malloc
    settled = _malloc.settle()
faults = []
for _ in range(4):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    arrays = [np.ones(2 * 1024 * 1024 // 8) for _ in range(3)]
    del arrays
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
print(json.dumps({"settled": settled, "faults": faults}))
"""


def _rounds(mode: str, **env) -> dict:
    environ = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    environ.update(env)
    done = subprocess.run([sys.executable, "-c", _ROUNDS, mode], capture_output=True, text=True, env=environ,
                          timeout=120, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_settled_thresholds_keep_freed_arrays_for_reuse():
    settled = _rounds("hot")
    plain = _rounds("plain")
    assert settled["settled"] is True
    # reused memory faults (almost) no page in again
    assert max(settled["faults"][1:]) < 100
    assert min(plain["faults"][1:]) > 500        # glibc's own adaptation refaults ~4 MB a round: the test can fail


def test_the_users_choice_is_left_alone():
    assert _rounds("hot", PARASURF_MALLOC="system")["settled"] is False
    assert _rounds("hot", MALLOC_TRIM_THRESHOLD_="1000000")["settled"] is False
