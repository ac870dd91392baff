"""A non-editable install works: the wheel carries the examples, the version is the metadata's.

The wheel is built from this tree and installed into a temporary folder that comes first on
``PYTHONPATH``, so the checks run against the wheel's copy, not the editable source.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel_site(tmp_path_factory):
    root = tmp_path_factory.mktemp("wheel")
    dist, site, tree = root / "dist", root / "site", root / "tree"
    # built from a copy without build/ and egg-info: setuptools would reuse a stale build/lib
    shutil.copytree(REPO, tree, ignore=shutil.ignore_patterns(".venv", "build", "dist", "out", ".git", "*.egg-info",
                                                               "__pycache__", ".pytest_cache", ".hypothesis"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["wheel", "--no-deps", "-w", str(dist), str(tree)],
                   check=True, capture_output=True, timeout=600)
    wheel = next(dist.glob("parasurf-*.whl"))
    subprocess.run(pip + ["install", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, capture_output=True, timeout=600)
    return site


def _run(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(site))
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.slow
def test_wheel_ships_the_examples_and_the_gallery_finds_them(wheel_site, tmp_path):
    probe = ("import json, parasurf; from parasurf.app import cli; p = cli.default_examples(); "
             "print(json.dumps({'file': parasurf.__file__, 'examples': str(p), "
             "'scripts': [s.name for s in cli.example_scripts(p)]}))")
    res = _run(wheel_site, "-c", probe, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    found = json.loads(res.stdout)
    assert Path(found["file"]).is_relative_to(wheel_site)
    assert Path(found["examples"]).is_relative_to(wheel_site)
    expected = sorted(p.name for p in (REPO / "examples").glob("*.py") if not p.name.startswith("_"))
    assert found["scripts"] == expected
    # one bundled example through the CLI of the installed copy, by its installed path
    script = Path(found["examples"]) / "fig6_01_cylinder.py"
    res = _run(wheel_site, "-m", "parasurf.app.cli", "check", str(script), "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["parts"][0]["passed"] is True


def test_every_package_is_in_the_wheel_list():
    with open(REPO / "pyproject.toml", "rb") as fh:
        listed = set(tomllib.load(fh)["tool"]["setuptools"]["packages"])
    src = REPO / "src"
    found = {".".join(init.parent.relative_to(src).parts) for init in src.rglob("__init__.py")}
    assert found | {"parasurf.examples"} == listed


def test_version_is_written_once():
    import parasurf

    with open(REPO / "pyproject.toml", "rb") as fh:
        declared = tomllib.load(fh)["project"]["version"]
    assert parasurf.__version__ == declared
    text = "\n".join(p.read_text() for p in (REPO / "src" / "parasurf").rglob("*.py"))
    assert f'"{declared}"' not in text


def test_one_ocp_distribution_and_both_cad_libraries_import():
    res = subprocess.run([sys.executable, str(REPO / "tools" / "check_env.py")], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert "cadquery-ocp 7.9.3" in res.stdout
