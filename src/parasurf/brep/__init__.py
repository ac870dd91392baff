"""The B-rep layer: parasurf surfaces as OpenCascade shapes (build123d / OCP).

The constructions of parasurf (OCCT algorithms such as BRepPrimAPI_MakeRevol); every other
kernel call goes through :mod:`parasurf.kernel`. :func:`build` turns an analytic surface into
a :class:`BrepBuild` (the build123d Shape plus whether it is exact, the tolerance of any
approximation, what kind of construction it is, notes and whether the input self-intersects);
:func:`to_brep` returns just the Shape.
"""
from .build import BrepBuild, build, to_brep

__all__ = ["BrepBuild", "build", "to_brep"]
