"""The analytic layer is numpy only: importing it (or parasurf) loads no kernel and no scipy.

Each import runs in a fresh interpreter, so modules other tests loaded do not hide a leak.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

FORBIDDEN = ("OCP", "build123d", "cadquery", "scipy")

_PROBE = """
import json, sys
import {module}
print(json.dumps(sorted(m for m in sys.modules if m.startswith({forbidden!r}))))
"""


@pytest.mark.parametrize("module", ["parasurf.analytic", "parasurf"])
def test_import_loads_no_kernel_and_no_scipy(module):
    code = _PROBE.format(module=module, forbidden=FORBIDDEN)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    leaked = json.loads(out.stdout.strip().splitlines()[-1])
    assert leaked == [], f"import {module} loaded {leaked}"
