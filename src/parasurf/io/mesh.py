"""STL and glTF for viewing: the format logic of ``export_stl`` and ``export_gltf``.

Checked items (:mod:`.items`) are meshed (:mod:`parasurf.kernel.mesh`), written into a
temporary file, read back by the independent readers here (:func:`read_stl_binary`,
:func:`read_glb`) and checked: triangle count, finite vertices, vertices inside the shape's
box up to the deflection. This module imports no OCP.
"""
from __future__ import annotations

import json
import math
import struct
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..analytic import _validate as validate
from ..errors import CheckFailed
from ..kernel import exchange, topo
from ..kernel import mesh as kernel_mesh
from . import atomic
from .items import Item, union_box

__all__ = ["MeshReport", "read_stl_binary", "read_glb", "deflections", "write_stl", "write_gltf"]


@dataclass(frozen=True)
class MeshReport:
    """What ``export_stl`` / ``export_gltf`` wrote.

    Attributes
    ----------
    path, format : str
        File written and "stl" or "glb".
    bytes, triangles : int
        File size and triangle count read back from the file.
    deflection, angular_deflection : float
        Linear (mm) and angular (rad) meshing deflection.
    shape_bbox : ((3,), (3,))
        Exact bounding box of the shape(s), mm, model axes.
    mesh_bbox : ((3,), (3,))
        Bounding box of the vertices read back, in the file's own axes and unit
        (STL: mm, model axes; glTF: metres, +Y up).
    names : tuple of str
        Item names (glTF nodes); empty for STL.
    """

    path: str
    format: str
    bytes: int
    triangles: int
    deflection: float
    angular_deflection: float
    shape_bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    mesh_bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    names: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        return json.loads(json.dumps(asdict(self)))


def deflections(tolerance, angular_tolerance, size: float) -> tuple[float, float]:
    """Linear (mm; default 1e-3 of ``size``) and angular (rad, in (0, pi)) meshing deflections."""
    lin = 1e-3 * size if tolerance is None else validate.scalar("tolerance", tolerance, positive=True)
    ang = validate.scalar("angular_tolerance", angular_tolerance, positive=True)
    if not ang < math.pi:
        raise ValueError(f"angular_tolerance: expected a number in (0, pi), got {ang}")
    return lin, ang


def _box_tuple(box: np.ndarray):
    return tuple(tuple(float(x) for x in row) for row in box)


def _within(points: np.ndarray, box: np.ndarray, margin: float) -> float:
    """Largest distance by which ``points (n, 3)`` stick out of ``box (2, 3)`` (0 when inside)."""
    below = np.max(box[0] - points, initial=0.0)
    above = np.max(points - box[1], initial=0.0)
    return float(max(below, above)) - margin


def _mesh_checks(fmt: str, pts: np.ndarray, normals: np.ndarray | None, n: int, expected: int,
                 box: np.ndarray, margin: float) -> np.ndarray:
    """CheckFailed unless the file's n triangles are the mesh's, finite and inside ``box`` (2, 3)
    up to ``margin``; the box (2, 3) of the vertices read back."""
    if n == 0:
        raise CheckFailed(f"{fmt}: the file holds no triangles")
    if n != expected:
        raise CheckFailed(f"{fmt}: the file holds {n} triangles, the mesh has {expected}")
    if not np.all(np.isfinite(pts)) or (normals is not None and not np.all(np.isfinite(normals))):
        raise CheckFailed(f"{fmt}: the file holds non-finite vertex or normal values")
    # float32 storage rounds each coordinate by up to 2^-24 of its magnitude
    slack = margin + 2.0 ** -23 * float(np.max(np.abs(box)))
    out = _within(pts, box, slack)
    if out > 0:
        raise CheckFailed(f"{fmt}: vertices lie {out + slack:.6g} outside the shape's bounding box "
                          f"(allowed {slack:.6g})")
    return np.array([pts.min(axis=0), pts.max(axis=0)])


# --------------------------------------------------------------------------- STL

_STL_DTYPE = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def read_stl_binary(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``(n, 3, 3)`` and normals ``(n, 3)`` of a binary STL, float64; ValueError if malformed."""
    if len(data) < 84:
        raise ValueError(f"STL: expected at least 84 bytes, got {len(data)}")
    (n,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * n:
        raise ValueError(f"STL: header says {n} triangles ({84 + 50 * n} bytes), file has {len(data)} bytes")
    rec = np.frombuffer(data, dtype=_STL_DTYPE, count=n, offset=84)
    return rec["v"].astype(np.float64), rec["normal"].astype(np.float64)


def write_stl(items: list[Item], target: Path, lin: float, ang: float) -> MeshReport:
    """One binary STL of all items' meshes, written atomically and checked by re-reading it."""
    box = union_box(items)
    meshed = topo.compound([kernel_mesh.meshed_copy(it.shape, lin, ang) for it in items])
    expected = kernel_mesh.triangle_count(meshed)

    def check(tmp: str):
        data = Path(tmp).read_bytes()
        try:
            tri, normals = read_stl_binary(data)
        except ValueError as exc:
            raise CheckFailed(str(exc)) from None
        return _mesh_checks("STL", tri.reshape(-1, 3), normals, len(tri), expected, box, lin), len(tri)

    mesh_box, n = atomic.atomic_write(target, lambda tmp: kernel_mesh.write_stl(meshed, tmp), check)
    return MeshReport(str(target), "stl", target.stat().st_size, n, lin, ang, _box_tuple(box),
                      _box_tuple(mesh_box))


# --------------------------------------------------------------------------- glTF

# glTF: (x, y, z) mm, +Z up  ->  (x, z, -y) m, +Y up
_ZUP_TO_GLTF = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]) * 1e-3


def _gltf_box(box: np.ndarray) -> np.ndarray:
    corners = np.array(np.meshgrid(*box.T, indexing="ij")).reshape(3, -1).T  # (8, 3)
    mapped = corners @ _ZUP_TO_GLTF
    return np.array([mapped.min(axis=0), mapped.max(axis=0)])


def _node_matrix(node: dict) -> np.ndarray:
    """4x4 column-vector matrix of a glTF node (``matrix`` or T * R * S)."""
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    t = np.array(node.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    s = np.array(node.get("scale", [1, 1, 1]), dtype=np.float64)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * s
    m[:3, 3] = t
    return m


_GL_TYPES = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_GL_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def _glb_chunks(data: bytes) -> tuple[dict, bytes]:
    """The JSON document and the binary chunk of a glb container."""
    if len(data) < 20:
        raise ValueError(f"glb: expected at least 20 bytes, got {len(data)}")
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise ValueError(f"glb: bad header (magic {magic!r}, version {version}, length {length} of {len(data)})")
    chunks: dict[bytes, bytes] = {}
    off = 12
    while off + 8 <= len(data):
        clen, ctype = struct.unpack_from("<I4s", data, off)
        chunks.setdefault(ctype, data[off + 8: off + 8 + clen])
        off += 8 + clen
    if b"JSON" not in chunks:
        raise ValueError("glb: no JSON chunk")
    return json.loads(chunks[b"JSON"]), chunks.get(b"BIN\x00", b"")


def _accessor(doc: dict, binary: bytes, k: int) -> np.ndarray:
    """The values (count, width) of accessor ``k``, float64."""
    acc = doc["accessors"][k]
    view = doc["bufferViews"][acc["bufferView"]]
    dt = np.dtype(_GL_TYPES[acc["componentType"]])
    width = _GL_WIDTH[acc["type"]]
    stride = view.get("byteStride", dt.itemsize * width)
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    count = acc["count"]
    if start + stride * (count - 1) + dt.itemsize * width > len(binary):
        raise ValueError(f"glb: accessor {k} runs past the binary chunk")
    raw = np.frombuffer(binary, dtype=np.uint8, count=stride * (count - 1) + dt.itemsize * width, offset=start)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(count, dt.itemsize * width), strides=(stride, 1))
    return np.ascontiguousarray(rows).view(dt).reshape(count, width).astype(np.float64)


@dataclass
class _Scene:
    """What the walk over a glTF scene collects."""

    positions: list
    triangles: int
    names: list


def _visit(doc: dict, binary: bytes, k: int, parent: np.ndarray, found: _Scene) -> None:
    """Collect node ``k`` and its children: world-space positions, triangles, names."""
    node = doc["nodes"][k]
    m = parent @ _node_matrix(node)
    if "name" in node:
        found.names.append(node["name"])
    for prim in (doc["meshes"][node["mesh"]]["primitives"] if "mesh" in node else []):
        if prim.get("mode", 4) != 4:
            raise ValueError(f"glb: primitive mode {prim.get('mode')} (only triangles expected)")
        p = _accessor(doc, binary, prim["attributes"]["POSITION"])
        found.positions.append(p @ m[:3, :3].T + m[:3, 3])
        found.triangles += (_accessor(doc, binary, prim["indices"]).shape[0] if "indices" in prim
                            else p.shape[0]) // 3
    for c in node.get("children", []):
        _visit(doc, binary, c, m, found)


def read_glb(data: bytes) -> dict[str, Any]:
    """Parse a binary glTF 2.0: world-space positions ``(n, 3)`` (metres, +Y up), triangle
    count, node names. ValueError when the container or its accessors are malformed."""
    doc, binary = _glb_chunks(data)
    found = _Scene([], 0, [])
    scene = doc.get("scenes", [{}])[doc.get("scene", 0)]
    for k in scene.get("nodes", []):
        _visit(doc, binary, k, np.eye(4), found)
    pts = np.concatenate(found.positions) if found.positions else np.zeros((0, 3))
    return {"positions": pts, "triangles": found.triangles, "names": found.names}


def write_gltf(items: list[Item], target: Path, lin: float, ang: float) -> MeshReport:
    """One binary glTF of the items (a named, coloured node each), written atomically and checked."""
    box = union_box(items)
    entries = [exchange.DocEntry(it.name, it.color, kernel_mesh.meshed_copy(it.shape, lin, ang), it.props)
               for it in items]
    expected = sum(kernel_mesh.triangle_count(e.shape) for e in entries)
    gbox = _gltf_box(box)

    def check(tmp: str):
        try:
            got = read_glb(Path(tmp).read_bytes())
        except (ValueError, KeyError, IndexError, TypeError) as exc:
            raise CheckFailed(f"glTF: the file does not parse ({exc})") from None
        mesh_box = _mesh_checks("glTF", got["positions"], None, got["triangles"], expected, gbox, lin * 1e-3)
        missing = [it.name for it in items if it.name not in got["names"]]
        if missing:
            raise CheckFailed(f"glTF: no node named {missing}")
        return mesh_box, got["triangles"]

    mesh_box, n = atomic.atomic_write(target, lambda tmp: kernel_mesh.write_glb(entries, tmp), check)
    return MeshReport(str(target), "glb", target.stat().st_size, n, lin, ang, _box_tuple(box),
                      _box_tuple(mesh_box), tuple(it.name for it in items))
