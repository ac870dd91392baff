"""Accurate area, volume and centroid of a B-rep: one integrator for the check, the STEP export and the report.

OCCT's own integration (``BRepGProp``) takes each face as one smooth patch and misses by 1e-8 ..
4e-4 on B-spline revolutions and NURBS faces even at Eps 1e-12. So every face is measured by the
best rule it admits (:func:`face_area`): a curved face that is its whole UV rectangle by composite
Gauss-Legendre on its own kernel geometry (knot-aligned, refined to 1e-14,
:func:`parasurf.kernel.evaluate.face_integrals`); a plane by GProp (exact there: its boundary
integrals are of lines and arcs); any other face by GProp over small pieces (cut at every knot and
into pieces of equal area, :func:`_spanwise`), good to about 1e-12, and checked against GProp's
undivided figures (a division that lost a face gives way to them, labelled "gprop-whole"). Volumes
by the divergence theorem over the same faces (:func:`solid_volume`). Every figure carries an
error estimate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
from OCP.BRepGProp import BRepGProp
from OCP.GeomAbs import GeomAbs_Shape
from OCP.GProp import GProp_GProps
from OCP.ShapeUpgrade import ShapeUpgrade_ShapeDivideArea, ShapeUpgrade_ShapeDivideContinuity
from OCP.TopAbs import TopAbs_REVERSED
from OCP.TopoDS import TopoDS_Shape

from ..errors import KernelError
from . import convert, evaluate, memo, topo

__all__ = ["Props", "props", "solid_props", "FaceArea", "face_area", "SolidVolume", "solid_volume",
           "volume_gk", "PROPS_EPS", "AREA_PIECES", "PLANE_EPS", "QUADRATURE_CONVERGED",
           "VOLUME_SANITY", "DIVISION_AGREEMENT", "UNDIVIDED_ERROR", "SANITY_EPS"]

#: relative accuracy asked of OCCT's integration of volume and area, per face; the
#: fixed-order default is off by 4e-4 on a rational B-spline sphere.
PROPS_EPS = 1e-9

#: faces are cut into pieces of 1/AREA_PIECES of the total area for the integrals
AREA_PIECES = 64

#: GProp accuracy asked on planar faces (exact enough: their boundary integrals are of lines and arcs)
PLANE_EPS = 1e-12

#: the face quadrature stops when doubling its panels changes the integral by less than this (relative)
QUADRATURE_CONVERGED = 1e-14

#: a divergence-theorem volume further than this (relative) from GProp's is not trusted (a face
#: orientation the sum got wrong); GProp's figure is then taken
VOLUME_SANITY = 1e-3

#: the pieces' area and volume must be GProp's undivided figures to this (relative), their centroid
#: to this times the bounding-box diagonal: the undivided figures miss by 4e-5 at most, a face
#: lost or emptied by the division by far more. Otherwise the undivided figures are taken.
DIVISION_AGREEMENT = 1e-3

#: relative error estimate of GProp's undivided figures where they replace a division that failed
#: the agreement check (the worst undivided miss measured at ``PROPS_EPS`` is 4e-5)
UNDIVIDED_ERROR = 1e-4

#: GProp accuracy of the undivided figures the quadrature's volume and centroid are checked
#: against (to ``VOLUME_SANITY`` / ``DIVISION_AGREEMENT``): 12 times faster than ``PROPS_EPS`` on a
#: degree-9 B-spline hull, and its miss there (2e-11 in volume, 1e-8 of the size in centroid) far
#: inside the check's 1e-3
SANITY_EPS = 1e-6

#: accuracy asked of ``VolumePropertiesGK``, the quick whole-solid volume of validity checks
GK_EPS = 1e-10


@dataclass(frozen=True)
class Props:
    """Volume, area and centroid of a shape, in model units (mm, mm^2, mm^3).

    ``volume`` is None for a shape without solids; ``centroid`` is then the area centroid.
    ``area_error`` and ``volume_error`` estimate the absolute error of the figures (the stopping
    bounds of the rules used, see :func:`face_area` and :func:`solid_volume`). ``centroid_method``
    says how the centroid was obtained: "gprop-spans" (GProp over the divided shape) or
    "gprop-whole" (the division failed its agreement check, ``DIVISION_AGREEMENT``: GProp on the
    undivided shape).
    """

    volume: float | None
    area: float
    centroid: tuple[float, float, float]
    area_error: float = 0.0
    volume_error: float | None = None
    centroid_method: str = "gprop-spans"


@dataclass(frozen=True)
class FaceArea:
    """The area of one face.

    Attributes
    ----------
    area : float
        The accurate figure.
    method : str
        "quadrature" (Gauss-Legendre on the face geometry), "gprop" (a plane), "gprop-spans"
        (GProp over small pieces) or "gprop-whole" (GProp on the whole face: its division failed
        the agreement check, see ``DIVISION_AGREEMENT``).
    error : float
        Estimated absolute error of ``area``.
    """

    area: float
    method: str
    error: float


@dataclass(frozen=True)
class SolidVolume:
    """The volume of one solid: figure, method ("quadrature", "gprop-spans" or "gprop-whole", see
    :class:`FaceArea`) and error estimate."""

    volume: float
    method: str
    error: float


def _unshared(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A deep copy of ``shape`` in which every face has a surface (and its edges pcurves) of its own.

    Builders leave several faces on one surface: the four quarter faces of a ruled circle
    (Eq. 6-43) all sit on the one ring-shaped B-spline, each trimmed to its quarter. The
    dividers of ShapeUpgrade re-base face after face on its own segment of the surface, and
    the pcurve records of the shared edges, keyed by surface and location, go with the first
    face: the others keep an edge without a curve on their new surface (BRepCheck:
    NoCurveOnSurface), for which GProp gives 0 alone and the first face's figures in the whole
    (the closed ruled cylinder came out centred on one quarter), and ShapeDivideArea drops them.
    """
    try:
        return BRepBuilderAPI_Copy(shape, True, False).Shape()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepBuilderAPI_Copy", str(exc)) from None


def _spans(shape: TopoDS_Shape) -> TopoDS_Shape:
    """A copy of ``shape`` divided at every knot of its surfaces (and of the curves they sweep).

    OCCT's integrators take each face as one smooth patch: across the 23 spans of the
    B-spline profile of a revolved bottle they are off by 2.5e-5 (adaptive Gauss) or 9e-8
    (Gauss-Kronrod, which reports 2.6e-6). Cut at the knots (C3 criterion, which every
    knot of a cubic breaks) each face is one polynomial or analytic patch. The input is
    not touched; the division works on an :func:`_unshared` copy.
    """
    try:
        div = ShapeUpgrade_ShapeDivideContinuity(_unshared(shape))
        div.SetSurfaceCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.SetBoundaryCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.SetPCurveCriterion(GeomAbs_Shape.GeomAbs_C3)
        div.Perform()
        out = div.Result()
    except KernelError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise KernelError("ShapeUpgrade_ShapeDivideContinuity", str(exc)) from None
    return shape if out.IsNull() else out


def _pieces(shape: TopoDS_Shape, max_area: float) -> TopoDS_Shape:
    """A copy of ``shape`` with every face cut into pieces of at most ``max_area``.

    ``shape`` is :func:`_spans`' result, whose faces have surfaces of their own already; it is
    not copied again (a copy of that result made ShapeDivideArea return a negative area for
    the trimmed lateral face of a mitred build123d cylinder).
    """
    try:
        div = ShapeUpgrade_ShapeDivideArea(shape)
        div.MaxArea = max_area
        div.Perform()
        out = div.Result()
    except Exception as exc:  # noqa: BLE001
        raise KernelError("ShapeUpgrade_ShapeDivideArea", str(exc)) from None
    return shape if out.IsNull() else out


@dataclass(frozen=True)
class _Spanwise:
    """GProp over small pieces: the figures, and how much they moved from the knot-cut ones.

    ``divided`` is False when the divided shape failed :func:`_agrees` and GProp's undivided
    figures were taken instead (the changes are then ``UNDIVIDED_ERROR`` of the figures).
    """

    area: float
    area_change: float
    volume: float | None
    volume_change: float | None
    centroid: tuple[float, float, float]
    divided: bool = True

    @property
    def method(self) -> str:
        """Label: "gprop-spans" (GProp over the pieces) or "gprop-whole" (undivided: the division failed)."""
        return "gprop-spans" if self.divided else "gprop-whole"


@dataclass(frozen=True)
class _Figures:
    """GProp's figures of one shape: area, volume (None without solids) and centroid ``(3,)``
    (of the volume with solids, else of the area)."""

    area: float
    volume: float | None
    centroid: np.ndarray


def _gprop(shape, volume: bool, eps: float = PROPS_EPS) -> GProp_GProps:
    g = GProp_GProps()
    if volume:
        BRepGProp.VolumeProperties_s(shape, g, eps)
    else:
        BRepGProp.SurfaceProperties_s(shape, g, eps)
    return g


def _figures(shape, with_volume: bool) -> _Figures:
    surface = _gprop(shape, volume=False)
    measure = _gprop(shape, volume=True) if with_volume else surface
    centre = measure.CentreOfMass()
    return _Figures(float(surface.Mass()), float(measure.Mass()) if with_volume else None,
                    np.array([centre.X(), centre.Y(), centre.Z()]))


def _agrees(divided: _Figures, whole: _Figures, size: float) -> bool:
    """The divided shape's figures are the undivided ones to ``DIVISION_AGREEMENT``.

    Area and volume relative to the undivided figure, the centroid relative to ``size`` (the
    bounding-box diagonal). A face lost, emptied or moved by the division changes them by far
    more than GProp's undivided figures miss (4e-5 at most).
    """
    bound = DIVISION_AGREEMENT
    if not abs(divided.area - whole.area) <= bound * whole.area:
        return False
    if whole.volume is not None and not (divided.volume is not None
                                         and abs(divided.volume - whole.volume) <= bound * abs(whole.volume)):
        return False
    return bool(np.linalg.norm(divided.centroid - whole.centroid) <= bound * size)


def _point(centre: np.ndarray) -> tuple[float, float, float]:
    return float(centre[0]), float(centre[1]), float(centre[2])


def _undivided(whole: _Figures) -> _Spanwise:
    volume_change = None if whole.volume is None else UNDIVIDED_ERROR * abs(whole.volume)
    return _Spanwise(whole.area, UNDIVIDED_ERROR * whole.area, whole.volume, volume_change,
                     _point(whole.centroid), divided=False)


def _spanwise(shape: TopoDS_Shape) -> _Spanwise:
    """Area, volume (None without solids) and centroid by OCCT's adaptive Gauss over small pieces.

    On whole faces the integration misses its target (Eps 1e-9): areas by 4e-5 on a
    translational sweep of a cubic spline, 3e-5 on a bilinear patch, 2e-7 on a rational
    B-spline sphere; the volume of a bottle revolved from a 23-span B-spline profile by
    2.5e-5 (Gauss-Kronrod: 9e-8, and its centroid goes wrong on some split spheres).
    Cut at the knots (:func:`_spans`) and into ``AREA_PIECES`` pieces of equal area, the
    same integration agrees with the closed forms to 1e-12 on those surfaces and with the
    analytic layer's Pappus volume of the bottle to 3e-10. The change from the knot-cut
    figures to the piece-wise ones is kept as an (over-)estimate of the remaining error.
    Both divided shapes are checked against the undivided figures (:func:`_agrees`); when
    either fails, the undivided figures are returned (``divided`` False, "gprop-whole").
    """
    with_volume = topo.count(shape, "solid") > 0
    try:
        whole = _figures(shape, with_volume)
        if not whole.area > 0:
            raise KernelError("BRepGProp.SurfaceProperties", f"area {whole.area} of a shape with faces")
        size = topo.bbox_diagonal(shape, optimal=False)
        spans = _spans(shape)
        rough = _figures(spans, with_volume)
        if not _agrees(rough, whole, size):
            return _undivided(whole)
        fine = _figures(_pieces(spans, rough.area / AREA_PIECES), with_volume)
    except KernelError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise KernelError("BRepGProp properties", str(exc)) from None
    if not _agrees(fine, whole, size):
        return _undivided(whole)
    volume_change = None if fine.volume is None or rough.volume is None else abs(fine.volume - rough.volume)
    return _Spanwise(fine.area, abs(fine.area - rough.area), fine.volume, volume_change, _point(fine.centroid))


def _plain_area(face, eps: float) -> float:
    return memo.remembered("plain_area", face, lambda: _gprop_area(face, eps), key=eps, oriented=False)


def _gprop_area(face, eps: float) -> float:
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, g, eps)
    return float(g.Mass())


def _quadrature(face: evaluate.FaceGeom):
    """(area, flux about 0, vector) by quadrature when the face is its whole UV rectangle, else None."""
    if face.evaluate is None or face.kind == "plane" or not evaluate.is_untrimmed(face):
        return None
    try:
        return evaluate.face_integrals(face, converged=QUADRATURE_CONVERGED)
    except RuntimeError:  # the node caps were reached: the pieces rule takes the face
        return None


def face_area(face: evaluate.FaceGeom) -> FaceArea:
    """The area of one face (``evaluate.face_geometry``), by the best rule it admits (see the module).

    GProp's plain figure of a curved face is not computed: it would be a second integration
    (1 s on a large B-spline) of a figure only good to 1e-8 .. 1e-5; the figure build123d and
    CadQuery give is in :func:`parasurf.interop.measure.measure` (``default_area``).
    """
    if face.kind == "plane":
        plain = _plain_area(face.face, PLANE_EPS)
        return FaceArea(plain, "gprop", PLANE_EPS * plain)
    integrals = _quadrature(face)
    if integrals is not None:
        return FaceArea(integrals[0], "quadrature", QUADRATURE_CONVERGED * integrals[0])
    pieces = _spanwise(face.face)
    return FaceArea(pieces.area, pieces.method, pieces.area_change)


def _face_geometries(shape, known) -> list:
    """(face, FaceGeom) of every face of ``shape``, reusing the FaceGeom of ``known`` (its cached integrals)."""
    out = []
    for face in topo.faces(shape):
        same = next((g for g in known if g.face.IsSame(face)), None)
        out.append((face, same if same is not None else evaluate.face_geometry(face)))
    return out


def _flux_term(face, geometry: evaluate.FaceGeom, centre: np.ndarray) -> tuple[float, float] | None:
    """(∬ (S - c) . N dA over the face, outward, and its error estimate), or None without a rule.

    Planar faces exactly as (O - c) . N_plane times their area (S - c is constant along N on a
    plane); untrimmed curved faces by quadrature. The outward normal is S_U x S_V on FORWARD
    faces and its opposite on REVERSED ones.
    """
    sign = -1.0 if face.Orientation() == TopAbs_REVERSED else 1.0
    if geometry.kind == "plane":
        u, v = np.array([geometry.bounds[0]]), np.array([geometry.bounds[2]])
        point, d_u, d_v = geometry.derivatives(u, v, 1)
        term = sign * float((point[0] - centre) @ np.cross(d_u[0], d_v[0])) * _plain_area(geometry.face, PLANE_EPS)
        return term, PLANE_EPS * abs(term)
    integrals = _quadrature(geometry)
    if integrals is None:
        return None
    reach = float(np.max(np.linalg.norm(geometry.box - centre, axis=-1)))   # |S - c| <= reach on the face
    return sign * (integrals[1] - centre @ integrals[2]), QUADRATURE_CONVERGED * reach * integrals[0]


def solid_volume(solid, known=(), reference: float | None = None) -> SolidVolume:
    """Volume of one solid by the divergence theorem over its faces, V = 1/3 sum ∬ (S - c) . N dA.

    Parameters
    ----------
    solid : TopoDS_Solid
    known : sequence of FaceGeom
        Faces already read (their quadratures are cached).
    reference : float, optional
        An independent volume (GProp's) the sum must agree with to ``VOLUME_SANITY``; the
        piece-wise GProp volume when not given.

    Returns
    -------
    SolidVolume
        "quadrature" when every face has a rule (:func:`_flux_term`) and the sum agrees with the
        reference, else "gprop-spans" (:func:`_spanwise`).
    """
    faces = _face_geometries(solid, known)
    boxes = np.array([geometry.box for _, geometry in faces])
    centre = 0.5 * (boxes[:, 0].min(axis=0) + boxes[:, 1].max(axis=0))
    total = error = 0.0
    for face, geometry in faces:
        term = _flux_term(face, geometry, centre)
        if term is None:
            return _spanwise_volume(solid)
        total += term[0]
        error += term[1]
    volume = total / 3.0
    if reference is None:
        reference = _spanwise_volume(solid).volume
    if not abs(volume - reference) <= VOLUME_SANITY * abs(reference):
        return _spanwise_volume(solid)
    return SolidVolume(volume, "quadrature", error / 3.0)


def _spanwise_volume(solid) -> SolidVolume:
    """:func:`_spanwise` of one solid: its volume and the volume's change, never None on a solid."""
    pieces = _spanwise(solid)
    if pieces.volume is None or pieces.volume_change is None:
        raise KernelError("BRepGProp.VolumeProperties", "no volume for a solid")
    return SolidVolume(pieces.volume, pieces.method, pieces.volume_change)


def volume_gk(solid, eps: float = GK_EPS) -> float:
    """``BRepGProp.VolumePropertiesGK`` of one solid: quick, good to about 1e-8 (validity checks)."""
    g = GProp_GProps()
    BRepGProp.VolumePropertiesGK_s(topo.to_topods(solid), g, eps)
    return float(g.Mass())


def props(shape: TopoDS_Shape) -> Props:
    """Volume, area and centroid of ``shape``, each face and solid by its best rule (see the module).

    The area is the sum of :func:`face_area` over the faces, the volume the sum of
    :func:`solid_volume` over the solids (checked against the piece-wise GProp volume), the
    centroid the piece-wise GProp one (:func:`_spanwise`; GProp's undivided one, labelled
    "gprop-whole", when the division fails its check). Computed once per shape inside a
    :func:`parasurf.kernel.memo.shared` block.
    """
    shape = topo.to_topods(shape)
    return memo.remembered("props", shape, lambda: _props(shape))


def _plane_moments(face, geometry: evaluate.FaceGeom, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(∬ (S - o) dA, ∬ (S - o)² ⊙ n dA) of a planar face, n its parametric unit normal.

    GProp's centroid g and inertia matrix (about g: I_xx = ∬ (y² + z²) dA, ...) of a plane are
    exact to ``PLANE_EPS`` (boundary integrals of its edges), and ∬ (x - g_x)² dA =
    (I_yy + I_zz - I_xx) / 2.
    """
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, g, PLANE_EPS)
    area, c = float(g.Mass()), g.CentreOfMass()
    centre = np.array([c.X(), c.Y(), c.Z()])
    m = g.MatrixOfInertia()
    inertia = np.array([[m.Value(i, j) for j in (1, 2, 3)] for i in (1, 2, 3)])
    square = 0.5 * (np.trace(inertia) - 2.0 * np.diag(inertia))          # ∬ (x_i - g_i)² dA
    u, v = np.array([geometry.bounds[0]]), np.array([geometry.bounds[2]])
    _, d_u, d_v = geometry.derivatives(u, v, 1)
    n = np.cross(d_u[0], d_v[0])
    n = n / np.linalg.norm(n)
    shift = centre - o
    return area * shift, (square + area * shift ** 2) * n


def _quadrature_props(shape, faces, geometries, areas, solids) -> Props | None:
    """Area, volume and centroid all by quadrature (curved faces) and exact plane integrals, or None.

    Taken when every face has one of those rules and the shape is its solids' faces (or has
    none): the centroid is o + ½ Σ ∬ (S - o)² ⊙ n dA / V for solids (divergence theorem), o +
    Σ ∬ (S - o) dA / A for shells. GProp's undivided figures (good to 4e-5) must agree to
    ``VOLUME_SANITY`` (volume) and ``DIVISION_AGREEMENT`` (centroid, of the diagonal), else
    None and the pieces rule is taken.
    """
    if any(a.method not in ("quadrature", "gprop") for a in areas):
        return None
    if solids and sum(topo.count(solid, "face") for solid in solids) != len(faces):
        return None
    # the sanity reference: GProp's undivided volume (or area) and its centroid, nothing else
    whole = _gprop(shape, volume=bool(solids), eps=SANITY_EPS)
    whole_centroid = convert.xyz(whole.CentreOfMass())
    boxes = np.array([geometry.box for geometry in geometries])
    o = 0.5 * (boxes[:, 0].min(axis=0) + boxes[:, 1].max(axis=0))
    first, square = np.zeros(3), np.zeros(3)
    for face, geometry in zip(faces, geometries):
        if geometry.kind == "plane":
            f, q = _plane_moments(face, geometry, o)
        else:
            f, q = evaluate.face_moments(geometry, QUADRATURE_CONVERGED).about(o)
        sign = -1.0 if face.Orientation() == TopAbs_REVERSED else 1.0
        first, square = first + f, square + sign * q
    area = float(sum(a.area for a in areas))
    area_error = float(sum(a.error for a in areas))
    size = float(np.linalg.norm(boxes[:, 1].max(axis=0) - boxes[:, 0].min(axis=0)))
    if not solids:
        centroid = o + first / area
        if not np.linalg.norm(centroid - whole_centroid) <= DIVISION_AGREEMENT * size:
            return None
        return Props(None, area, _point(centroid), area_error, centroid_method="quadrature")
    volumes = [solid_volume(solid, geometries, _solid_reference(solid, float(whole.Mass()), len(solids)))
               for solid in solids]
    if any(v.method != "quadrature" for v in volumes):
        return None
    volume = float(sum(v.volume for v in volumes))
    if volume == 0.0:    # no centroid (an empty or inside-out solid is refused by the callers)
        return None
    centroid = o + 0.5 * square / volume
    if not np.linalg.norm(centroid - whole_centroid) <= DIVISION_AGREEMENT * size:
        return None
    return Props(volume, area, _point(centroid), area_error, float(sum(v.error for v in volumes)), "quadrature")


def _solid_reference(solid, whole_volume: float, n_solids: int) -> float:
    """GProp's undivided volume of ``solid`` (the shape's own, ``whole_volume``, when it is the only solid)."""
    if n_solids == 1:
        return whole_volume
    return float(_gprop(solid, volume=True, eps=SANITY_EPS).Mass())


def _props(shape: TopoDS_Shape) -> Props:
    faces = topo.faces(shape)
    geometries = [evaluate.face_geometry(face) for face in faces]
    areas = [face_area(geometry) for geometry in geometries]
    solids = topo.solids(shape)
    quick = _quadrature_props(shape, faces, geometries, areas, solids)
    if quick is not None:
        return quick
    with_pieces = _spanwise(shape)
    area = float(sum(a.area for a in areas))
    area_error = float(sum(a.error for a in areas))
    if not solids:
        return Props(None, area, with_pieces.centroid, area_error, centroid_method=with_pieces.method)
    reference = with_pieces.volume if len(solids) == 1 else None
    volumes = [solid_volume(solid, geometries, reference) for solid in solids]
    return Props(float(sum(v.volume for v in volumes)), area, with_pieces.centroid, area_error,
                 float(sum(v.error for v in volumes)), with_pieces.method)


def solid_props(shape: TopoDS_Shape, whole: Props | None = None) -> list[Props]:
    """:func:`props` of every solid of ``shape``, in exploration order; ``whole`` (the
    shape's own properties) is reused when the shape is one solid and nothing else."""
    solids = topo.solids(shape)
    if whole is not None and len(solids) == 1 and topo.count(solids[0], "face") == topo.count(shape, "face"):
        return [whole]
    return [props(s) for s in solids]
