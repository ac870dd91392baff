"""Checks the installed environment: one OCP distribution, and build123d and CadQuery both import.

build123d 0.12 asks for ``cadquery-ocp-novtk`` and CadQuery 2.8 for ``cadquery-ocp``; both write the
same ``OCP`` files, so having both installed means one silently overwrote the other. ``make install``
installs from requirements.lock with --no-deps to keep just ``cadquery-ocp``; this script proves it.
"""
from __future__ import annotations

import sys
from importlib import metadata

OCP_DISTRIBUTIONS = ("cadquery-ocp", "cadquery-ocp-novtk")


def main() -> int:
    installed = []
    for name in OCP_DISTRIBUTIONS:
        try:
            installed.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            pass
    if len(installed) != 1:
        print(f"check_env: expected exactly one OCP distribution, found {installed or 'none'}", file=sys.stderr)
        return 1
    import build123d  # noqa: F401  - both libraries must load on the one OCP
    import cadquery  # noqa: F401
    import OCP

    print(f"check_env: {installed[0]}; OCP {getattr(OCP, '__version__', '?')}; build123d "
          f"{metadata.version('build123d')}; cadquery {metadata.version('cadquery')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
