"""Small PNG pictures for the report: shaded surface, deviation map, Table 6-2 type map.

Every picture is 320 x 240 pixels, drawn straight from arrays: the maps are the sample arrays
coloured through a lookup table and scaled to pixels, the 3-D view is the sampled surface
splatted into a depth buffer (all in numpy), and Pillow, which is already there for the PNG
encoder, draws the few words and the PNG. matplotlib took 175 ms a picture and 0.4 s to import
in each process; these take a few milliseconds. The functions return PNG bytes; the report
embeds them as data URIs so the page needs no other file. Nothing here is global, so pictures
can be drawn from worker processes or threads side by side.
"""
from __future__ import annotations

import functools
import io
import math
import textwrap

import numpy as np

__all__ = ["TYPE_COLOURS", "TYPE_NAMES", "WIDTH", "HEIGHT", "render_surface", "render_deviation",
           "render_types", "render_classes", "render_message", "png_size", "viridis"]

#: Table 6-2 classes in legend order and the colour each one is drawn in.
TYPE_NAMES = ("elliptic", "hyperbolic", "parabolic", "planar")
TYPE_COLOURS = ("#d1495b", "#2e86ab", "#edae49", "#9aa5b1")

#: picture size in pixels: keeps the page light.
WIDTH, HEIGHT = 320, 240

#: matplotlib's viridis at 17 evenly spaced points (read from matplotlib 3.11), interpolated linearly
_VIRIDIS = ("440154 48186a 472d7b 424086 3b528b 33638d 2c728e 26828e 21918c 1fa088 28ae80 3fbc73 5ec962 "
            "84d44b addc30 d8e219 fde725").split()
#: the 3-D view: elevation and azimuth of the eye (degrees), as matplotlib's view_init(24, -58)
_ELEVATION, _AZIMUTH = 24.0, -58.0
_INK, _MUTED, _WARN, _BAD = (34, 34, 34), (110, 110, 110), (201, 42, 42), (122, 42, 42)
#: the most points the 3-D view refines its grid to (about three per pixel of the canvas)
_DENSE = 240_000
#: the deviation map's and type map's plot rectangle (left, top, right, bottom) in pixels
_PLOT = (46, 38, 236, 200)


def _rgb(hex_colour: str) -> tuple[int, int, int]:
    h = hex_colour.lstrip("#")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


def viridis(t: np.ndarray) -> np.ndarray:
    """RGB uint8 (..., 3) of values ``t`` in [0, 1] (clipped; NaN as 0) on the viridis scale."""
    anchors = np.array([_rgb(h) for h in _VIRIDIS], float)
    x = np.clip(np.nan_to_num(np.asarray(t, float), nan=0.0), 0.0, 1.0) * (len(anchors) - 1)
    i = np.minimum(x.astype(int), len(anchors) - 2)
    f = (x - i)[..., None]
    return np.round(anchors[i] * (1.0 - f) + anchors[i + 1] * f).astype(np.uint8)


@functools.lru_cache(maxsize=8)
def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _canvas():
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (WIDTH, HEIGHT), (255, 255, 255))
    return image, ImageDraw.Draw(image)


def _png(image) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="PNG", compress_level=6)
    return buf.getvalue()


def _text(draw, xy, text: str, size: int = 10, fill=_INK, anchor: str = "la") -> None:
    draw.text(xy, text, fill=fill, font=_font(size), anchor=anchor)


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) in pixels read from a PNG's IHDR chunk."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("data: expected PNG bytes (bad signature)")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


# ---------------------------------------------------------------------------
# the shaded 3-D view
# ---------------------------------------------------------------------------
def _shade(normals: np.ndarray, rgb, light=(-0.45, -0.55, 0.70)) -> np.ndarray:
    """Per-vertex RGB in [0, 1] from a two-sided Lambert model with a little ambient light.

    ``normals`` (..., 3), possibly NaN at degenerate points (poles), which get the ambient
    colour. Two-sided because open surfaces are seen from both sides. Component arithmetic:
    no BLAS call.
    """
    light = np.asarray(light, float) / math.sqrt(sum(c * c for c in light))
    dot = normals[..., 0] * light[0] + normals[..., 1] * light[1] + normals[..., 2] * light[2]
    lam = np.abs(np.nan_to_num(dot, nan=0.0))
    intensity = 0.35 + 0.65 * lam
    return np.clip(np.asarray(rgb, float) * intensity[..., None] + 0.08 * lam[..., None] ** 8, 0.0, 1.0)


def _view() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Screen right, screen up and towards-the-eye unit vectors of the view."""
    e, a = math.radians(_ELEVATION), math.radians(_AZIMUTH)
    eye = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    right = np.array([-math.sin(a), math.cos(a), 0.0])
    return right, np.cross(eye, right), eye


def _refined(grid: np.ndarray, factor: int, axis: int) -> np.ndarray:
    """Linear refinement of ``grid`` (n, m, c) by ``factor`` along ``axis`` (0 or 1)."""
    if factor == 1:
        return grid
    n = grid.shape[axis]
    s = np.linspace(0.0, n - 1.0, (n - 1) * factor + 1)
    i = np.minimum(s.astype(int), n - 2)
    w = (s - i).reshape((-1, 1, 1) if axis == 0 else (1, -1, 1))
    out = np.take(grid, i, axis=axis)     # in place: two arrays of the refined size, not five
    out *= 1.0 - w
    far = np.take(grid, i + 1, axis=axis)
    far *= w
    out += far
    return out


def _dense(grid: np.ndarray, fu: int, fv: int) -> np.ndarray:
    """Bilinear refinement of an (n, m, c) grid by ``fu`` along the first direction, ``fv`` the
    second (one direction, then the other)."""
    return _refined(_refined(grid, fu, 0), fv, 1)


def _project(points: np.ndarray, top: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel x, pixel y and depth (towards the eye) of points (..., 3), one scale on every axis,
    the view fitted into the canvas below ``top`` pixels."""
    right, up, eye = _view()
    x = points[..., 0] * right[0] + points[..., 1] * right[1] + points[..., 2] * right[2]
    y = points[..., 0] * up[0] + points[..., 1] * up[1] + points[..., 2] * up[2]
    z = points[..., 0] * eye[0] + points[..., 1] * eye[1] + points[..., 2] * eye[2]
    finite = np.isfinite(x) & np.isfinite(y)
    if not np.any(finite):
        raise ValueError("points: no finite point to draw")
    x0, x1 = float(np.min(x[finite])), float(np.max(x[finite]))
    y0, y1 = float(np.min(y[finite])), float(np.max(y[finite]))
    span = max(x1 - x0, y1 - y0, 1e-300)
    scale = 0.9 * min(WIDTH, HEIGHT - top) / span
    px = WIDTH / 2 + (x - 0.5 * (x0 + x1)) * scale
    py = top + (HEIGHT - top) / 2 - (y - 0.5 * (y0 + y1)) * scale
    return px, py, z


def _splat(px, py, depth, colours) -> np.ndarray:
    """(HEIGHT, WIDTH, 3) uint8 of points splatted 2 x 2 pixels each, the nearest to the eye in
    front (a depth buffer: the largest depth per pixel by ``np.maximum.at``). The four offsets
    go one after the other over the same points (no copy of the points per offset), the later
    one drawn over the earlier where two are equally near."""
    keep = np.isfinite(px) & np.isfinite(py) & np.isfinite(depth)
    ix, iy = np.floor(px[keep]).astype(np.int64), np.floor(py[keep]).astype(np.int64)
    d = depth[keep]
    rgb = np.round(colours[keep] * 255).astype(np.uint8)
    offsets = []
    nearest = np.full(HEIGHT * WIDTH, -np.inf)
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        x, y = ix + dx, iy + dy
        inside = np.nonzero((x >= 0) & (x < WIDTH) & (y >= 0) & (y < HEIGHT))[0]
        pixel = y[inside] * WIDTH + x[inside]
        np.maximum.at(nearest, pixel, d[inside])
        offsets.append((inside, pixel))
    image = np.full((HEIGHT * WIDTH, 3), 255, dtype=np.uint8)
    for inside, pixel in offsets:
        front = d[inside] >= nearest[pixel]
        image[pixel[front]] = rgb[inside[front]]
    return image.reshape(HEIGHT, WIDTH, 3)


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
        A 320 x 240 PNG: the grid refined bilinearly until neighbours are 1.5 pixels apart,
        seen from elevation 24 deg, azimuth -58 deg with one scale on every axis.
    """
    from PIL import Image

    pts = np.asarray(points, float)
    if pts.ndim != 3 or pts.shape[-1] != 3 or min(pts.shape[:2]) < 2:
        raise ValueError(f"points: expected an (n, m, 3) grid with n, m >= 2, got shape {pts.shape}")
    nrm = np.asarray(normals, float)
    if nrm.shape != pts.shape:
        raise ValueError(f"normals: expected shape {pts.shape} like points, got {nrm.shape}")
    top = 16 if title else 0
    px, py, _ = _project(pts, top)
    # refine each direction until neighbours are at most 1.5 pixels apart (the 2 x 2 splats then
    # leave no hole), at most 16-fold
    factors = []
    for axis in (0, 1):
        step = np.hypot(np.diff(px, axis=axis), np.diff(py, axis=axis))
        largest = float(np.max(step[np.isfinite(step)], initial=0.0))
        factors.append(int(min(16, max(1, math.ceil(largest / 1.5)))))
    # at most _DENSE points: the view is 320 x 240 pixels, more only costs time
    n, m = pts.shape[:2]
    while ((n - 1) * factors[0] + 1) * ((m - 1) * factors[1] + 1) > _DENSE and max(factors) > 1:
        k = 0 if factors[0] >= factors[1] else 1
        factors[k] -= 1
    dense = _dense(np.concatenate([pts, _shade(nrm, rgb)], axis=-1), *factors)
    px, py, depth = _project(dense[..., :3], top)
    image = Image.fromarray(_splat(px.ravel(), py.ravel(), depth.ravel(), dense[..., 3:].reshape(-1, 3)))
    if title:
        from PIL import ImageDraw

        _text(ImageDraw.Draw(image), (WIDTH / 2, 2), title, 10, anchor="ma")
    return _png(image)


# ---------------------------------------------------------------------------
# maps over the (u, v) domain
# ---------------------------------------------------------------------------
def _cells(centres: np.ndarray, pixels: int) -> np.ndarray:
    """For each of ``pixels`` evenly spaced positions across the sample centres' span (outer half
    cells included), the index of the nearest centre (pcolormesh's "nearest" shading)."""
    c = np.asarray(centres, float)
    if c.size == 1:
        return np.zeros(pixels, dtype=int)
    edges = np.concatenate([[c[0] - 0.5 * (c[1] - c[0])], 0.5 * (c[1:] + c[:-1]), [c[-1] + 0.5 * (c[-1] - c[-2])]])
    at = edges[0] + (np.arange(pixels) + 0.5) * (edges[-1] - edges[0]) / pixels
    return np.clip(np.searchsorted(edges, at, side="right") - 1, 0, c.size - 1)


def _map(draw, image, colours: np.ndarray, us, vs, names) -> None:
    """The (n, m, 3) uint8 ``colours`` of the samples on the plot rectangle, u across and v up, with
    the axes' names and end values."""
    left, top, right, bottom = _PLOT
    iu, iv = _cells(us, right - left), _cells(vs, bottom - top)[::-1]
    image.paste(_from_array(colours[iu[None, :], iv[:, None]]), (left, top))
    draw.rectangle((left - 1, top - 1, right, bottom), outline=_MUTED)
    _text(draw, ((left + right) / 2, bottom + 14), names[0], 10, anchor="ma")
    _text(draw, (left, bottom + 3), f"{us[0]:.3g}", 8, _MUTED)
    _text(draw, (right, bottom + 3), f"{us[-1]:.3g}", 8, _MUTED, anchor="ra")
    _text(draw, (left - 4, bottom), f"{vs[0]:.3g}", 8, _MUTED, anchor="rd")
    _text(draw, (left - 4, top), f"{vs[-1]:.3g}", 8, _MUTED, anchor="ra")
    _text(draw, (8, (top + bottom) / 2), names[1], 10, anchor="lm")


def _from_array(pixels: np.ndarray):
    from PIL import Image

    return Image.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8))


def _log_ticks(floor: float, top: float) -> list[float]:
    """Decades within [floor, top], at most six of them (every other one when there are more)."""
    lo, hi = math.ceil(math.log10(floor) - 1e-9), math.floor(math.log10(top) + 1e-9)
    decades = list(range(lo, hi + 1))
    while len(decades) > 6:
        decades = decades[::2]
    return [10.0 ** k for k in decades]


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
        Distance of Q(us[i], vs[j]) to the B-rep, in model units; NaN where not measured (grey).
    param_names : (str, str)
        Axis labels, the text's names for the parameters.
    bound : float, optional
        The cross-check's distance bound: named in the title, and drawn as a red line on the
        colour bar when it falls within the scale.
    unit : str
        Length unit for the colour-bar label.
    """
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
    span = math.log10(top * 1.0001) - math.log10(floor)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (np.log10(np.clip(d, floor, None)) - math.log10(floor)) / span
    colours = viridis(t)
    colours[~np.isfinite(d)] = (200, 200, 200)
    image, draw = _canvas()
    _map(draw, image, colours, us, vs, param_names)
    # the colour bar: floor at the bottom, the largest distance at the top
    left, top_px, bottom = 250, _PLOT[1], _PLOT[3]
    rows = np.linspace(1.0, 0.0, bottom - top_px)
    image.paste(_from_array(np.repeat(viridis(rows)[:, None, :], 10, axis=1)), (left, top_px))
    draw.rectangle((left - 1, top_px - 1, left + 10, bottom), outline=_MUTED)

    def height(value: float) -> float:
        return bottom - (math.log10(value) - math.log10(floor)) / span * (bottom - top_px)
    for tick in _log_ticks(floor, top):
        y = height(tick)
        draw.line((left + 10, y, left + 13, y), fill=_MUTED)
        _text(draw, (left + 15, y), f"{tick:.0e}".replace("e-0", "e-").replace("e+0", "e"), 8, _MUTED, anchor="lm")
    if bound and floor <= bound <= top:
        y = height(bound)
        draw.line((left - 3, y, left + 12, y), fill=(209, 73, 91), width=2)
    _text(draw, (left + 5, bottom + 14), f"({unit})", 8, _MUTED, anchor="ma")
    over = bound is not None and bound > 0 and worst > bound
    title = f"deviation, max {worst:.2e} {unit}"
    if bound:
        title += f"\n(bound {bound:.1e}{', over it' if over else ''})"
    draw.multiline_text((WIDTH / 2, 3), title, fill=_WARN if over else _INK, font=_font(10), anchor="ma",
                        align="center", spacing=1)
    return _png(image)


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
    us = np.asarray(us, float)
    vs = np.asarray(vs, float)
    t = np.asarray(types)
    if t.shape != (us.size, vs.size):
        raise ValueError(f"types: expected shape (len(us), len(vs)) = ({us.size}, {vs.size}), got {t.shape}")
    codes = np.full(t.shape, len(TYPE_NAMES), dtype=int)
    for k, name in enumerate(TYPE_NAMES):
        codes[t == name] = k
    # the four classes always in the legend, "undefined" (white) only where there is some
    labels = list(TYPE_NAMES) + (["undefined"] if np.any(codes == len(TYPE_NAMES)) else [])
    return render_classes(us, vs, codes, list(TYPE_COLOURS) + ["#ffffff"], labels, "Table 6-2 surface type",
                          param_names=param_names)


def render_classes(us: np.ndarray, vs: np.ndarray, codes: np.ndarray, colours: list[str], labels: list[str],
                   title: str, *, param_names=("u", "v")) -> bytes:
    """A map of classes over the (u, v) domain: ``codes`` (n, m) ints index ``colours`` (hex), the
    legend names the first ``len(labels)`` of them."""
    palette = np.array([_rgb(c) for c in colours], dtype=np.uint8)
    image, draw = _canvas()
    _map(draw, image, palette[np.asarray(codes, int)], np.asarray(us, float), np.asarray(vs, float), param_names)
    _text(draw, (WIDTH / 2, 4), title, 10, anchor="ma")
    for k, name in enumerate(labels):
        y = 80 + 18 * k
        draw.rectangle((244, y, 253, y + 9), fill=tuple(int(c) for c in palette[k]), outline=(85, 85, 85))
        _text(draw, (258, y + 5), name, 9, anchor="lm")
    return _png(image)


def render_message(text: str) -> bytes:
    """A placeholder picture carrying a short message (why a picture could not be drawn)."""
    image, draw = _canvas()
    lines = [line for part in str(text).splitlines() for line in (textwrap.wrap(part, 46) or [""])][:12]
    draw.multiline_text((WIDTH / 2, HEIGHT / 2), "\n".join(lines), fill=_BAD, font=_font(10), anchor="mm",
                        align="center")
    return _png(image)
