"""parasurf's own B-rep as a CadQuery shape, beside build123d's :func:`parasurf.brep.build.to_brep`.

The shape is the very ``TopoDS_Shape`` :func:`parasurf.brep.build.build` makes (exact where the
kernel can be, verified where fitted), wrapped by ``cadquery.Shape.cast``: a ``cadquery.Solid``
where the geometry closes, else a ``cadquery.Shell`` (a single face is sewn into a one-face shell),
so it goes straight into a ``Workplane`` (``Workplane().add(shape)``) for unions, fillets and
CadQuery's exporters. The other way needs nothing: ``cross_check(surface, shape=cq_shape.wrapped)``.
"""
from __future__ import annotations

from OCP.BRep import BRep_Builder
from OCP.TopoDS import TopoDS_Shell

from ..brep.build import build
from ..kernel import topo

__all__ = ["to_cadquery"]


def _shell(faces: list) -> TopoDS_Shell:
    shell = TopoDS_Shell()
    builder = BRep_Builder()
    builder.MakeShell(shell)
    for face in faces:
        builder.Add(shell, face)
    return shell


def to_cadquery(surface, **build_options):
    """The B-rep of ``surface`` as a CadQuery ``Solid`` (when it closes) or ``Shell``.

    Parameters
    ----------
    surface : parasurf Surface
    **build_options
        ``solid=``, ``thickness=``, ``tolerance=`` of :func:`parasurf.brep.build.build`.

    Returns
    -------
    cadquery.Solid or cadquery.Shell
        A shape holding several solids comes back as a ``cadquery.Compound``.

    Examples
    --------
    >>> import parasurf as ps
    >>> from parasurf.interop import to_cadquery
    >>> type(to_cadquery(ps.Sphere(1.0))).__name__
    'Solid'
    """
    import cadquery  # here, not at import: a build that never asks for CadQuery shapes skips its 0.9 s

    shape = build(surface, **build_options).topods
    solids = topo.solids(shape)
    if len(solids) == 1:
        return cadquery.Shape.cast(solids[0])
    if solids:
        return cadquery.Shape.cast(shape)
    shells = topo.entities(shape, "shell")
    if len(shells) == 1:
        return cadquery.Shape.cast(shells[0])
    return cadquery.Shape.cast(_shell(topo.faces(shape)))
