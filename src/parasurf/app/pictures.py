"""Small PNG pictures for the report: shaded surface, deviation map, Table 6-2 type map.

Every picture is drawn with matplotlib's object API on its own ``Figure`` and an
Agg canvas, never through ``pyplot``: pyplot keeps a global figure registry,
which is neither thread-safe nor cheap, and the report must be renderable from
worker processes or threads side by side. The functions return PNG bytes; the
report embeds them as data URIs so the page needs no other file.
"""
from __future__ import annotations

import io

import numpy as np

__all__ = ["TYPE_COLOURS", "TYPE_NAMES", "render_surface", "render_deviation", "render_types",
           "render_message", "png_size"]

#: Table 6-2 classes in legend order and the colour each one is drawn in.
TYPE_NAMES = ("elliptic", "hyperbolic", "parabolic", "planar")
TYPE_COLOURS = ("#d1495b", "#2e86ab", "#edae49", "#9aa5b1")

#: picture size in inches at ``_DPI``: 320 x 240 pixels keeps the page light.
_SIZE = (3.2, 2.4)
_DPI = 100


def _figure(size=_SIZE):
    # Imported here so that importing parasurf (and the CLI's --help) stays fast.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=_DPI)
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    return buf.getvalue()


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) in pixels read from a PNG's IHDR chunk."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("data: expected PNG bytes (bad signature)")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _shade(normals: np.ndarray, rgb, light=(-0.45, -0.55, 0.70)) -> np.ndarray:
    """Per-vertex RGBA from a two-sided Lambert model with a little ambient light.

    ``normals`` (n, m, 3), possibly NaN at degenerate points (poles), which get the
    ambient colour. Two-sided because open surfaces are seen from both sides.
    """
    light = np.asarray(light, float)
    light = light / np.linalg.norm(light)
    lam = np.abs(np.nan_to_num(normals @ light, nan=0.0))
    intensity = 0.35 + 0.65 * lam
    out = np.empty(normals.shape[:-1] + (4,))
    out[..., :3] = np.clip(np.asarray(rgb, float) * intensity[..., None] + 0.08 * lam[..., None] ** 8, 0, 1)
    out[..., 3] = 1.0
    return out


def render_surface(points: np.ndarray, normals: np.ndarray, rgb=(0.62, 0.66, 0.72), *,
                   title: str = "") -> bytes:
    """A shaded 3-D view of a sampled surface.

    Parameters
    ----------
    points : (n, m, 3) array
        Surface points on a tensor grid of the (u, v) domain.
    normals : (n, m, 3) array
        Unit normals there (NaN allowed where the surface is degenerate).
    rgb : three floats in [0, 1]
        Base colour (the part's colour).
    title : str
        Optional caption drawn above the view.

    Returns
    -------
    bytes
        A 320 x 240 PNG.
    """
    pts = np.asarray(points, float)
    if pts.ndim != 3 or pts.shape[-1] != 3 or min(pts.shape[:2]) < 2:
        raise ValueError(f"points: expected an (n, m, 3) grid with n, m >= 2, got shape {pts.shape}")
    nrm = np.asarray(normals, float)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals: expected shape {pts.shape} like points, got {nrm.shape}")
    colours = _shade(nrm, rgb)
    # plot_surface colours quad (i, j) with facecolors[i, j]; average its four corners.
    quad = 0.25 * (colours[:-1, :-1] + colours[1:, :-1] + colours[:-1, 1:] + colours[1:, 1:])
    fig = _figure()
    ax = fig.add_axes((0.0, 0.0, 1.0, 0.92 if title else 1.0), projection="3d")
    ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], facecolors=quad, shade=False,
                    rstride=1, cstride=1, linewidth=0, antialiased=False)
    lo, hi = pts.reshape(-1, 3).min(axis=0), pts.reshape(-1, 3).max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) or 1.0
    # Equal scale on the three axes, so a sphere looks like one.
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=1.25)
    ax.view_init(elev=24, azim=-58)
    ax.set_axis_off()
    if title:
        fig.suptitle(title, fontsize=8, y=0.98)
    return _png(fig)


def render_deviation(us: np.ndarray, vs: np.ndarray, distances: np.ndarray, *,
                     param_names=("u", "v"), bound: float | None = None, unit: str = "mm") -> bytes:
    """The analytic-to-B-rep distance over the (u, v) domain, log colour scale.

    Parameters
    ----------
    us : (n,) array
        u parameters of the samples (increasing).
    vs : (m,) array
        v parameters of the samples (increasing).
    distances : (n, m) array
        Distance of Q(us[i], vs[j]) to the B-rep, in model units; NaN where not measured.
    param_names : (str, str)
        Axis labels, the text's names for the parameters.
    bound : float, optional
        The cross-check's distance bound: named in the title, and drawn as a line on the
        colour bar when it falls within the scale.
    unit : str
        Length unit for the colour-bar label.
    """
    from matplotlib.colors import LogNorm

    us = np.asarray(us, float)
    vs = np.asarray(vs, float)
    d = np.asarray(distances, float)
    if us.ndim != 1 or vs.ndim != 1 or d.shape != (us.size, vs.size):
        raise ValueError(f"distances: expected shape (len(us), len(vs)) = ({us.size}, {vs.size}), got {d.shape}")
    finite = d[np.isfinite(d)]
    # A log scale shows exact constructions (1e-15) and approximations (1e-6) alike; the
    # scale spans six decades below the largest distance, exact zeros drawn at the floor.
    worst = float(finite.max()) if finite.size else float("nan")
    top = max(worst if finite.size else 0.0, 1e-15)
    floor = max(top * 1e-6, 1e-16)
    shown = np.clip(d, floor, None)
    fig = _figure()
    ax = fig.add_axes((0.15, 0.17, 0.60, 0.70))
    cax = fig.add_axes((0.78, 0.17, 0.04, 0.70))
    mesh = ax.pcolormesh(us, vs, shown.T, shading="nearest", cmap="viridis",
                         norm=LogNorm(vmin=floor, vmax=top * 1.0001))
    cb = fig.colorbar(mesh, cax=cax)
    cb.ax.tick_params(labelsize=6)
    cb.set_label(f"distance ({unit})", fontsize=7)
    if bound and floor <= bound <= top:
        cb.ax.axhline(bound, color="#d1495b", linewidth=1.5)
    ax.set_xlabel(param_names[0], fontsize=8)
    ax.set_ylabel(param_names[1], fontsize=8)
    ax.tick_params(labelsize=6)
    title = f"deviation, max {worst:.2e} {unit}"
    if bound:
        title += f"\n(bound {bound:.1e}{', over it' if worst > bound else ''})"
    ax.set_title(title, fontsize=8, color="#c92a2a" if bound and worst > bound else "black")
    return _png(fig)


def render_types(us: np.ndarray, vs: np.ndarray, types: np.ndarray, *, param_names=("u", "v")) -> bytes:
    """Table 6-2 surface types over the (u, v) domain, four colours with a legend.

    Parameters
    ----------
    us : (n,) array
        u parameters of the sample centres.
    vs : (m,) array
        v parameters of the sample centres.
    types : (n, m) array of str
        Entries of :data:`TYPE_NAMES` (anything else is drawn white, labelled "undefined").
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    us = np.asarray(us, float)
    vs = np.asarray(vs, float)
    t = np.asarray(types)
    if t.shape != (us.size, vs.size):
        raise ValueError(f"types: expected shape (len(us), len(vs)) = ({us.size}, {vs.size}), got {t.shape}")
    codes = np.full(t.shape, len(TYPE_NAMES), dtype=float)
    for k, name in enumerate(TYPE_NAMES):
        codes[t == name] = k
    cmap = ListedColormap(list(TYPE_COLOURS) + ["#ffffff"])
    fig = _figure()
    ax = fig.add_axes((0.15, 0.17, 0.50, 0.70))
    ax.pcolormesh(us, vs, codes.T, shading="nearest", cmap=cmap, vmin=-0.5, vmax=len(TYPE_NAMES) + 0.5)
    ax.set_xlabel(param_names[0], fontsize=8)
    ax.set_ylabel(param_names[1], fontsize=8)
    ax.tick_params(labelsize=6)
    ax.set_title("Table 6-2 surface type", fontsize=8)
    present = [k for k in range(len(TYPE_NAMES) + 1) if np.any(codes == k)]
    handles = [Patch(facecolor=(TYPE_COLOURS[k] if k < len(TYPE_NAMES) else "#ffffff"), edgecolor="#555555",
                     label=(TYPE_NAMES[k] if k < len(TYPE_NAMES) else "undefined")) for k in range(len(TYPE_NAMES))]
    if len(TYPE_NAMES) in present:
        handles.append(Patch(facecolor="#ffffff", edgecolor="#555555", label="undefined"))
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.67, 0.52), fontsize=7, frameon=False)
    return _png(fig)


def render_message(text: str) -> bytes:
    """A placeholder picture carrying a short message (why a picture could not be drawn)."""
    fig = _figure()
    fig.text(0.5, 0.5, text, ha="center", va="center", fontsize=8, wrap=True, color="#7a2a2a")
    return _png(fig)
