"""STEP for CAM, STL and glTF for viewing: atomic, validated writers.

Every writer here follows the same sequence, so that a file at the target path is
always whole and checked, and a failure leaves nothing behind:

1. Validate the input before anything is written: null shapes, shapes without faces,
   solids of zero (or negative) volume and non-finite geometry (a NaN or infinity in a
   vertex, a pole, weight or knot, a placement or the bounding box) are a ``ValueError``
   naming the item.
2. Produce the file content into a temporary file in the target's folder, flushed and
   ``fsync``-ed. STEP text is rendered in memory first and scanned for ``NAN``/``INF``
   tokens before it touches the disk.
3. Re-read the temporary file and check it (STEP: names, colours, validation
   properties, and per solid volume, area and centroid after re-import; STL/glTF:
   triangle count and the mesh's bounding box). A failure raises
   :class:`parasurf.errors.CheckFailed`. OCCT 7.9.3 does not read back every STEP
   rendering of every shape as written, so :func:`export_step` tries a few (closed
   faces split or not, pcurves or not) and keeps the first that verifies. Surfaces of
   revolution of an ellipse, parabola or hyperbola are written in their exact rational
   B-spline form (deviation measured, recorded in ``StepReport.notes``), which readers
   outside OpenCascade accept where they refuse the revolved conic (arris 0.9.1 does).
4. ``os.replace`` it onto the target and ``fsync`` the folder. On any failure the
   temporary file is removed and an existing target is left as it was.

Units. parasurf's model unit is the millimetre: shape coordinates are millimetres.
``unit`` is the STEP file's length unit; the geometry is scaled into it by OCCT and
the file declares it, so the file re-read in millimetres has the original size.
glTF files are written in metres with +Y up, as the glTF specification requires.

Volumes, areas and centroids (reported, written as STEP validation properties, and
compared after re-import) are integrated over the faces' knot spans cut into small
pieces: OCCT's whole-face integration is off by up to 4e-5 on spline faces.

Colours are sRGB triples in [0, 1] (what a colour picker shows); STEP files hold them
as given, glTF converts them to its linear base colour.

The format logic lives in :mod:`.step` (STEP) and :mod:`.mesh` (STL, glTF), the input
checks in :mod:`.items`, the OpenCascade calls in :mod:`parasurf.kernel`.
"""
from __future__ import annotations

from . import items as item_checks
from . import mesh, step
from .atomic import UMASK as _UMASK  # noqa: F401  # the umask the finished files follow (tests)
from .folder import ensure_folder
from .items import DEFAULT_COLOR, ZERO_VOLUME  # noqa: F401
from .mesh import MeshReport, read_glb, read_stl_binary  # noqa: F401
from .step import (  # noqa: F401
    COLOR_TOLERANCE,
    EXACT_CONVERSION,
    SCHEMAS,
    UNITS,
    Expected,
    FormulaCheck,
    Reimport,
    SolidProps,
    StepItem,
    StepReport,
)

__all__ = ["export_step", "export_stl", "export_gltf", "StepReport", "StepItem", "SolidProps",
           "Reimport", "Expected", "FormulaCheck", "MeshReport", "UNITS", "SCHEMAS", "DEFAULT_COLOR"]


def export_step(items, path, unit: str = "mm", schema: str = "AP214", *, names=None, colors=None,
                verify: bool = True, tolerance: float = 1e-6, split_closed: bool = True,
                pcurves: bool | None = None, expected=None) -> StepReport:
    """Write shapes to a STEP file for CAM, atomically, and check the file by re-reading it.

    Each item becomes one STEP product with its name, its colour, and geometric
    validation properties (volume, surface area, centroid) that a receiving system can
    check its import against.

    Parameters
    ----------
    items : Shape, or list of entries
        A build123d Shape (or ``TopoDS_Shape``, or a parasurf ``BrepBuild``), or a list
        whose entries are each one of: a shape; ``(name, shape)``; ``(name, shape, rgb)``;
        ``(part, shape)`` with ``part`` a :class:`parasurf.part.Part` (its ``name`` and
        ``color`` are used). A shape may be a solid, a compound of solids, a shell or a
        face; coordinates are millimetres. Default name: the build123d ``label``, else
        ``"item<k>"``; default colour :data:`DEFAULT_COLOR`.
    path : str or os.PathLike
        Target file. Its folder is created when missing and its parent exists (else
        ``ValueError`` naming the path); it must be writable.
    unit : {"mm", "inch", "m"}
        The file's length unit; the geometry is scaled into it.
    schema : {"AP214", "AP242"}
        AP214 (automotive_design) or AP242 (managed model based 3D engineering).
    names : sequence of str, optional
        One printable ASCII name per item, overriding the entries' names.
    colors : sequence of (3,) sRGB in [0, 1], optional
        One colour per item, overriding the entries' colours.
    verify : bool
        Re-read the temporary file and compare (default); False only writes atomically.
    tolerance : float
        Relative tolerance of the re-import check: volumes and areas relative to their
        value, centroids relative to the item's bounding-box diagonal.
    split_closed : bool
        Split faces that are closed in a periodic direction (a full sphere's single face)
        in two (ShapeUpgrade_ShapeDivideClosed) where that verifies, else write them as they
        are (default); False never splits. OCCT writes such a face with a VERTEX_LOOP bound
        that STEP readers outside OpenCascade may refuse (arris 0.9.1 does). Geometry,
        volume and area are unchanged, which the re-import check confirms.
    pcurves : bool, optional
        Write each edge's parametric curves on its faces (PCURVE) or not; None (default)
        tries with, then without. OCCT 7.9.3 reads neither choice back correctly for every
        shape: with pcurves, the split sphere of ``parasurf.brep`` (a left-handed spherical
        surface on a reversed face) comes back with twice its volume; without them, the
        brep paraboloid of Eq. 6-5 comes back with its centroid 1.7 % off.
    expected : sequence of Expected or None, optional
        One entry per item: the volume and area the item's formulas give
        (``parasurf.analytic.solids.solid_measures``) and their relative tolerance. The file's
        figures must then also agree with them (to that tolerance plus ``tolerance``); the report's
        ``StepItem.formula`` records file and in-memory shape against them. The one integrator
        (:mod:`parasurf.kernel.props`) measures file and shape alike.

    A surface of revolution of an ellipse, parabola or hyperbola is written as its exact
    rational B-spline form (``parasurf.kernel.prepare.exact_nurbs_conics``: distance to the original surface
    measured, at most ``EXACT_CONVERSION`` times the item's size, 1e-15 mm measured), with a
    note; the properties written and checked stay those of the shape as given.

    When ``verify`` is on, the ways of writing allowed by ``split_closed`` and ``pcurves``
    are tried in the order (split, pcurves), (split, no pcurves), (unsplit, pcurves),
    (unsplit, no pcurves); the first file that verifies is kept, and the report records
    how it was written and why the others were rejected.

    Returns
    -------
    StepReport

    Raises
    ------
    ValueError
        Bad arguments, or an item that is null, has no faces, has a solid of zero or
        negative volume, or holds non-finite geometry — before anything is written.
    parasurf.errors.CheckFailed
        The written file does not read back as written (no file is left).
    parasurf.errors.KernelError
        OpenCascade failed to translate or write.
    OSError
        The folder cannot be written (nothing is left behind).
    """
    options = step.StepOptions.of(unit, schema, verify=verify, tolerance=tolerance, split_closed=split_closed,
                                  pcurves=pcurves, expected=expected)
    target = item_checks.target(path)
    entries = item_checks.normalise(items, names, colors)
    options.expected_for(len(entries))
    checked = [item_checks.checked(f"items[{i}]", entry) for i, entry in enumerate(entries)]
    return step.write(checked, target, options)   # creates the folder once the items are accepted


def export_stl(shape, path, tolerance: float | None = None, angular_tolerance: float = 0.2) -> MeshReport:
    """Write a binary STL for viewing, atomically, and check it by re-reading.

    Parameters
    ----------
    shape : Shape or list of entries
        A build123d Shape / ``TopoDS_Shape`` / parasurf ``BrepBuild`` (solid, compound,
        shell or face, mm), or a list of entries as for :func:`export_step` (all go into
        the one mesh; STL holds no names or colours). Nothing is modified: copies are meshed.
    path : str or os.PathLike
        Target file; its folder is created when missing and its parent exists.
    tolerance : float, optional
        Linear deflection in mm (largest chord distance); default 1e-3 times the
        largest item's bounding-box diagonal.
    angular_tolerance : float
        Angular deflection in radians, in (0, pi).

    Returns
    -------
    MeshReport

    Raises
    ------
    ValueError
        Bad arguments or a shape refused as by :func:`export_step`.
    parasurf.errors.CheckFailed
        The file read back has no triangles, non-finite vertices, a triangle count other
        than the mesh's, or vertices outside the shape's box by more than the deflection.
    """
    target = item_checks.target(path)
    where = "shape" if item_checks.is_shape(shape) else "shape[{}]"
    entries = item_checks.normalise(shape)
    checked = [item_checks.checked(where.format(i), entry) for i, entry in enumerate(entries)]
    ensure_folder(target)   # after the items' checks: a refused item leaves no new folder behind
    lin, ang = mesh.deflections(tolerance, angular_tolerance, max(it.size for it in checked))
    return mesh.write_stl(checked, target, lin, ang)


def export_gltf(shape_or_items, path, tolerance: float | None = None, angular_tolerance: float = 0.2, *,
                names=None, colors=None) -> MeshReport:
    """Write a binary glTF (.glb) for viewing, atomically, and check it by re-reading.

    One node per item, named, with the item's colour as its material. The file is in
    metres with +Y up (glTF convention): model (x, y, z) mm -> (x, z, -y) / 1000.

    Parameters
    ----------
    shape_or_items : Shape or list of entries
        As ``items`` of :func:`export_step`.
    path : str or os.PathLike
        Target file; binary glTF only (a ``.gltf`` path, which would need a separate
        ``.bin``, is refused). Its folder is created when missing and its parent exists.
    tolerance : float, optional
        Linear deflection in mm; default 1e-3 times the largest item's bounding-box diagonal.
    angular_tolerance : float
        Angular deflection in radians, in (0, pi).
    names, colors : optional
        As for :func:`export_step`.

    Returns
    -------
    MeshReport
        ``mesh_bbox`` is in metres, +Y up.
    """
    target = item_checks.target(path)
    if target.suffix.lower() == ".gltf":
        raise ValueError(f"path: expected a binary glTF (.glb) path, got {str(target)!r}")
    entries = item_checks.normalise(shape_or_items, names, colors)
    checked = [item_checks.checked(f"items[{i}]", entry) for i, entry in enumerate(entries)]
    ensure_folder(target)
    lin, ang = mesh.deflections(tolerance, angular_tolerance, max(it.size for it in checked))
    return mesh.write_gltf(checked, target, lin, ang)
