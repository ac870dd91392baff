"""Suite-wide markers: what `make test-fast` leaves out.

The gallery (every example through the kernel), the arris reader and the headless browser are the
slow, whole-product tests; they carry the ``slow`` marker (and their own: ``gallery``, ``arris``,
``browser``) so that ``pytest -m "not slow"`` is the fast loop. Marking here, by module, keeps one
rule instead of a decorator on every test.

Tests marked ``heavy`` (arris reading the fitted parts' many-thousand-pole files in full, minutes
each) are skipped unless ``--heavy`` is given: ``make test-heavy`` runs them.
"""
from __future__ import annotations

import pytest

#: test module -> markers every test in it carries
_MODULE_MARKERS = {
    "test_gallery.py": ("slow", "gallery"),
    "test_export_arris.py": ("slow", "arris"),
}


def pytest_addoption(parser):
    parser.addoption("--heavy", action="store_true",
                     help="also run the tests marked heavy (minutes each; make test-heavy)")


def pytest_collection_modifyitems(config, items):
    skip_heavy = pytest.mark.skip(reason="heavy: run with --heavy (make test-heavy)")
    for item in items:
        if "heavy" in item.keywords and not config.getoption("--heavy"):
            item.add_marker(skip_heavy)
        for name in _MODULE_MARKERS.get(item.path.name, ()):
            item.add_marker(getattr(pytest.mark, name))
        if "browser" in item.name or "chromium" in item.name:
            item.add_marker(pytest.mark.browser)
            item.add_marker(pytest.mark.slow)
