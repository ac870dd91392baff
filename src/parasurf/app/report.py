"""The run report: ``report.json`` (machine-readable) and ``report.html`` (one self-contained page).

The JSON holds, per part, the equations it implements, the textbook's printed values
beside the expected and the computed ones (with the errata), the cross-check numbers,
the status and the exported files (paths relative to the report); and a summary. The
HTML shows the same with three pictures per part (shaded surface, deviation map over
(u, v), Table 6-2 type map) embedded as data-URI PNGs, so the page needs no other file
and no network.
"""
from __future__ import annotations

import base64
import contextlib
import datetime as _dt
import html
import json
import os
import platform
from pathlib import Path

from ..io import atomic as _atomic

__all__ = ["SCHEMA_VERSION", "PART_FIELDS", "build_report", "write_json", "write_html", "render_html"]

SCHEMA_VERSION = 1

#: fields every entry of ``report["parts"]`` carries
PART_FIELDS = (
    "name", "script", "description", "equations", "surface", "param_names", "domain", "status", "reason",
    "problems", "flag", "unexpected_pass", "book", "kind", "exact", "tolerance", "notes", "samples",
    "max_distance", "rms_distance", "max_normal_angle", "max_curvature_error", "area_analytic", "area_brep",
    "volume_analytic", "volume_brep", "size", "distance_bound", "independent", "valid", "passed", "check_reasons", "surface_types", "unit",
    "step_unit", "files", "exports", "step", "pictures", "timings",
)

_STATUS_ORDER = ("passed", "flagged", "failed")


def _rel(path, root: Path | None) -> str | None:
    if path is None:
        return None
    if root is None:
        return str(path)
    return Path(os.path.relpath(Path(path).resolve(), root.resolve())).as_posix()


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for mod, attr in (("parasurf", "__version__"), ("numpy", "__version__"), ("build123d", "__version__"),
                      ("OCP", "__version__")):
        with contextlib.suppress(Exception):
            m = __import__(mod)
            out[mod] = str(getattr(m, attr))
    return out


def build_report(records, *, outdir=None, started: float | None = None, command: str = "build",
                 scripts=(), formats=(), unit: str = "mm") -> dict:
    """Assemble the report from ``process_part`` records.

    Parameters
    ----------
    records : list of dict
        What :func:`parasurf.pipeline.process_part` returned, one per part.
    outdir : path, optional
        The report's folder; file paths are made relative to it.
    started : float, optional
        ``time.time()`` at the start of the run.

    Returns
    -------
    dict
        ``{"schema": 1, "command", "generated", "unit", "formats", "scripts", "parts": [...],
        "summary": {...}}``. The summary has ``total``, ``passed``, ``flagged``, ``failed``,
        ``unexpected_passes``, ``ok`` (no failure), ``worst_deviation`` {name, max_distance,
        relative}, ``slowest`` {name, seconds}, ``output_bytes`` (exported files and pictures),
        ``elapsed`` (seconds) and ``versions``.
    """
    root = None if outdir is None else Path(outdir)
    parts = []
    out_bytes = 0
    for rec in records:
        p = {k: rec.get(k) for k in PART_FIELDS}
        p["files"] = {k: _rel(v, root) for k, v in (rec.get("files") or {}).items()}
        p["step"] = p["files"].get("step")
        p["pictures"] = {k: _rel(v, root) for k, v in (rec.get("pictures") or {}).items()}
        p["script"] = None if rec.get("script") is None else str(rec["script"])
        if rec.get("picture_problems"):
            p["picture_problems"] = list(rec["picture_problems"])
        if rec.get("picture_sources"):
            p["picture_sources"] = dict(rec["picture_sources"])
        for path in list((rec.get("files") or {}).values()) + list((rec.get("pictures") or {}).values()):
            with contextlib.suppress(OSError):
                out_bytes += Path(path).stat().st_size
        parts.append(p)

    counts = {s: sum(p["status"] == s for p in parts) for s in _STATUS_ORDER}
    measured = [p for p in parts if p["max_distance"] is not None]
    worst = max(measured, key=lambda p: p["max_distance"], default=None)
    timed = [p for p in parts if (p.get("timings") or {}).get("total") is not None]
    slowest = max(timed, key=lambda p: p["timings"]["total"], default=None)
    now = _dt.datetime.now(_dt.timezone.utc)
    summary = {
        "total": len(parts),
        **counts,
        "unexpected_passes": sum(bool(p["unexpected_pass"]) for p in parts),
        "ok": counts["failed"] == 0,
        "worst_deviation": None if worst is None else {
            "name": worst["name"], "max_distance": worst["max_distance"],
            "relative": (worst["max_distance"] / worst["size"]) if worst.get("size") else None,
        },
        "slowest": None if slowest is None else {"name": slowest["name"],
                                                 "seconds": slowest["timings"]["total"]},
        "output_bytes": out_bytes,
        "elapsed": None if started is None else max(now.timestamp() - started, 0.0),
        "versions": _versions(),
    }
    return {
        "schema": SCHEMA_VERSION,
        "command": command,
        "generated": now.isoformat(timespec="seconds"),
        "unit": "mm",
        "step_unit": unit,
        "formats": list(formats),
        "scripts": [str(s) for s in scripts],
        "parts": parts,
        "summary": summary,
    }




def _atomic_write_text(path: Path, text: str) -> None:
    _atomic.write_bytes(Path(path), text.encode("utf-8"))


def to_json(report: dict) -> str:
    """The report as JSON text (strict: no NaN or infinity)."""
    return json.dumps(report, indent=1, allow_nan=False, sort_keys=False) + "\n"


def write_json(report: dict, path) -> Path:
    """Write ``report`` to ``path`` as JSON, whole or not at all."""
    path = Path(path)
    _atomic_write_text(path, to_json(report))
    return path


# ---------------------------------------------------------------------------
# HTML
# ---------------------------------------------------------------------------
_CSS = """
:root { --ink:#1d2630; --muted:#5b6773; --line:#dde3e8; --card:#ffffff; --bg:#f3f5f7;
        --pass:#2b8a3e; --flag:#c77700; --fail:#c92a2a; }
* { box-sizing: border-box; }
body { margin:0; font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;
       color:var(--ink); background:var(--bg); }
header { background:#1d2630; color:#fff; padding:20px 32px 18px; }
header h1 { margin:0 0 4px; font-size:22px; font-weight:600; }
header p { margin:0; color:#b8c2cc; font-size:13px; }
main { max-width:1120px; margin:0 auto; padding:20px 24px 48px; }
.cards { display:flex; flex-wrap:wrap; gap:12px; margin:0 0 20px; }
.stat { background:var(--card); border:1px solid var(--line); border-radius:8px; padding:8px 14px; min-width:96px; }
.stat b { display:block; font-size:22px; font-weight:600; }
.stat span { color:var(--muted); font-size:12px; }
.stat.passed b { color:var(--pass); } .stat.flagged b { color:var(--flag); } .stat.failed b { color:var(--fail); }
table { border-collapse:collapse; width:100%; }
th, td { text-align:left; padding:4px 8px; border-bottom:1px solid var(--line); vertical-align:top; }
th { font-weight:600; color:var(--muted); font-size:12px; }
td.num { font-variant-numeric:tabular-nums; white-space:nowrap; }
.index { background:var(--card); border:1px solid var(--line); border-radius:8px; padding:8px 12px; margin-bottom:24px; overflow-x:auto; }
.index a { color:var(--ink); font-weight:600; text-decoration:none; }
.part { background:var(--card); border:1px solid var(--line); border-radius:8px; padding:16px 20px; margin:0 0 20px; }
.part h2 { margin:0; font-size:18px; display:flex; align-items:center; gap:10px; }
.part .desc { color:var(--muted); margin:4px 0 10px; }
.badge { display:inline-block; border-radius:10px; padding:1px 9px; font-size:12px; font-weight:600; color:#fff; }
.badge.passed { background:var(--pass); } .badge.flagged { background:var(--flag); } .badge.failed { background:var(--fail); }
.reason { border-left:4px solid var(--flag); background:#fff8eb; padding:6px 10px; margin:8px 0 12px; }
.reason.failed { border-color:var(--fail); background:#fff0f0; }
.pics { display:flex; flex-wrap:wrap; gap:12px; margin:8px 0 12px; }
figure { margin:0; width:326px; border:1px solid var(--line); border-radius:6px; background:#fff; padding:2px; }
figure img { display:block; width:320px; height:240px; }
figcaption { color:var(--muted); font-size:12px; padding:2px 6px 4px; }
.cols { display:grid; grid-template-columns: minmax(400px, 5fr) 6fr; gap:24px; }
.cols > div { min-width:0; }
td.label, td.nowrap { white-space:nowrap; }
td.note { color:var(--muted); font-size:12px; min-width:160px; }
tr.errrow td { border-top:none; padding-top:0; font-size:13px; }
tr:has(+ tr.errrow) td { border-bottom:none; }
table.numbers th { white-space:nowrap; }
@media (max-width: 1000px) { .cols { grid-template-columns: 1fr; } }
.scroll { overflow-x:auto; }
h3 { font-size:13px; margin:8px 0 4px; color:var(--muted); text-transform:uppercase; letter-spacing:.04em; }
.erratum { color:var(--fail); }
.ok { color:var(--pass); } .bad { color:var(--fail); }
code { font-size:12px; }
footer { color:var(--muted); font-size:12px; margin-top:24px; }
.legend { color:var(--muted); font-size:13px; margin:-6px 0 16px; }
"""


def _e(x) -> str:
    return html.escape("" if x is None else str(x), quote=True)


def _num(x, fmt="{:.4g}") -> str:
    return "–" if x is None else fmt.format(x)


def _point(p) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in p) + ")" if p else "–"


def _independent(ind) -> str:
    if not ind or ind.get("max_distance") is None:
        return "–"
    grid = "×".join(str(n) for n in ind["grid"])
    return f'{ind["max_distance"]:.3e} <small>({grid} grid, {_e(ind["method"])})</small>'


def _column(p, fmt) -> str:
    """Coordinates one above the other: narrow enough for a table column."""
    return "<br>".join(_e(fmt.format(x)) for x in p) if p else "–"


def _rel_diff(a, b) -> str:
    if a is None or b is None:
        return "–"
    scale = max(abs(a), abs(b))
    return "0" if scale == 0 else f"{abs(a - b) / scale:.1e}"


def _data_uri(path: Path) -> str | None:
    try:
        data = path.read_bytes()
    except OSError:
        return None
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


_CAPTIONS = {
    "surface": "shaded analytic surface",
    "deviation": "distance of the analytic samples to the B-rep over the parameter domain",
    "types": "Table 6-2 class (sign of K and H) over the parameter domain",
}


def _part_html(p: dict, root: Path | None, unit: str) -> str:
    status = p["status"]
    out = [f'<section class="part" id="{_e(p["name"])}">',
           f'<h2>{_e(p["name"])} <span class="badge {_e(status)}">{_e(status)}</span></h2>']
    eq = ", ".join(f"Eq. {e}" for e in p.get("equations") or [])
    out.append(f'<p class="desc">{_e(p.get("description"))}'
               f'{" — " + _e(eq) if eq else ""}'
               f'{" — <code>" + _e(p.get("surface")) + "</code>" if p.get("surface") else ""}</p>')
    if p.get("reason"):
        cls = "reason failed" if status == "failed" else "reason"
        extra = ""
        if status == "flagged" and p.get("problems"):
            extra = "<br><small>observed: " + _e("; ".join(p["problems"])) + "</small>"
        out.append(f'<div class="{cls}"><b>{"why it failed" if status == "failed" else "flag"}:</b> '
                   f'{_e(p["reason"])}{extra}</div>')
    pics = []
    for kind in ("surface", "deviation", "types"):
        rel = (p.get("pictures") or {}).get(kind)
        uri = None
        if rel is not None:
            path = Path(rel) if root is None else root / rel
            uri = _data_uri(path)
        if uri is not None:
            source = (p.get("picture_sources") or {}).get(kind)
            caption = _e(_CAPTIONS[kind]) + (f"<br><small>from {_e(source)}</small>" if source else "")
            pics.append(f'<figure><img alt="{_e(p["name"])} {kind}" width="320" height="240" src="{uri}">'
                        f'<figcaption>{caption}</figcaption></figure>')
    if pics:
        out.append('<div class="pics">' + "".join(pics) + "</div>")
    if p.get("picture_problems"):
        out.append('<p class="bad">' + _e("; ".join(p["picture_problems"])) + "</p>")

    rows = [
        ("B-rep", f'{_e(p.get("kind"))}{" (exact)" if p.get("exact") else " (approximated)" if p.get("exact") is False else ""}'),
        ("cross-check samples", "×".join(str(n) for n in p["samples"]) if p.get("samples") else "–"),
        (f"max distance ({unit})", _num(p.get("max_distance"), "{:.3e}")
         + (f' <small>(bound {p["distance_bound"]:.1e})</small>' if p.get("distance_bound") else "")),
        (f"rms distance ({unit})", _num(p.get("rms_distance"), "{:.3e}")),
        (f"independent max distance ({unit})", _independent(p.get("independent"))),
        ("max normal angle (rad)", _num(p.get("max_normal_angle"), "{:.3e}")),
        ("max curvature error", _num(p.get("max_curvature_error"), "{:.3e}")),
        (f"area analytic / B-rep ({unit}²)", f'{_num(p.get("area_analytic"), "{:.8g}")} / '
                                             f'{_num(p.get("area_brep"), "{:.8g}")} '
                                             f'<small>(rel. {_rel_diff(p.get("area_analytic"), p.get("area_brep"))})</small>'),
        (f"volume analytic / B-rep ({unit}³)", f'{_num(p.get("volume_analytic"), "{:.8g}")} / '
                                               f'{_num(p.get("volume_brep"), "{:.8g}")} '
                                               f'<small>(rel. {_rel_diff(p.get("volume_analytic"), p.get("volume_brep"))})</small>'),
        ("valid B-rep", {True: '<span class="ok">yes</span>', False: '<span class="bad">no</span>'}.get(p.get("valid"), "–")),
        ("check", {True: '<span class="ok">passed</span>', False: '<span class="bad">failed</span>'}.get(p.get("passed"), "–")),
    ]
    files = p.get("files") or {}
    if files:
        rows.append(("files", " ".join(f'<a href="{_e(v)}">{_e(Path(v).name)}</a>' for v in files.values())))
    t = p.get("timings") or {}
    if t:
        rows.append(("time (s)", ", ".join(f"{k} {v:.2f}" for k, v in t.items())))
    if p.get("notes"):
        rows.append(("notes", _e("; ".join(p["notes"]))))
    if p.get("check_reasons") and status != "failed":
        rows.append(("check remarks", _e("; ".join(p["check_reasons"]))))
    numbers = '<table class="numbers">' + "".join(f'<tr><th>{_e(k)}</th><td>{v}</td></tr>' for k, v in rows) + "</table>"

    book = p.get("book") or []
    if book:
        names = p.get("param_names") or ["u", "v"]
        brows = []
        for b in book:
            err = b.get("error")
            mark = '<span class="ok">✓</span>' if b.get("agrees") else '<span class="bad">✗</span>'
            params = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, b.get("params") or []))
            verdict = "" if b.get("erratum") else '<br><small class="ok">text correct</small>'
            brows.append(f'<tr><td class="label">{_e(b.get("label"))}<br><small>{_e(params)}</small>{verdict}</td>'
                         f'<td class="num">{_column(b.get("book"), "{:g}")}</td>'
                         f'<td class="num">{_column(b.get("expected"), "{:g}")}</td>'
                         f'<td class="num">{_column(b.get("computed"), "{:.7g}")}</td>'
                         f'<td class="num">{mark} {_num(err, "{:.1e}")}</td></tr>')
            if b.get("erratum"):
                brows.append(f'<tr class="errrow"><td colspan="5"><span class="erratum"><b>erratum:</b> '
                             f'{_e(b["erratum"])}</span></td></tr>')
        booktable = ("<table><tr><th>value</th><th>printed</th><th>expected</th><th>computed</th>"
                     "<th>|computed − expected|</th></tr>" + "".join(brows) + "</table>")
    else:
        booktable = '<p class="desc">The text prints no value for this part.</p>'
    out.append(f'<div class="cols"><div><h3>Cross-check</h3>{numbers}</div>'
               f'<div class="scroll"><h3>Textbook values</h3>{booktable}</div></div>')
    out.append("</section>")
    return "\n".join(out)


def render_html(report: dict, *, pictures_root=None) -> str:
    """The report as one self-contained HTML page (pictures inlined as data URIs)."""
    root = None if pictures_root is None else Path(pictures_root)
    s = report["summary"]
    unit = report.get("unit", "mm")
    title = {"gallery": "parasurf gallery"}.get(report.get("command"), "parasurf report")
    cards = [f'<div class="stat {k}"><b>{s[k]}</b><span>{k}</span></div>' for k in _STATUS_ORDER]
    cards.insert(0, f'<div class="stat"><b>{s["total"]}</b><span>parts</span></div>')
    if s.get("worst_deviation"):
        w = s["worst_deviation"]
        cards.append(f'<div class="stat"><b>{w["max_distance"]:.1e}</b><span>worst deviation ({_e(unit)}), '
                     f'{_e(w["name"])}</span></div>')
    if s.get("slowest"):
        cards.append(f'<div class="stat"><b>{s["slowest"]["seconds"]:.1f} s</b><span>slowest, '
                     f'{_e(s["slowest"]["name"])}</span></div>')
    cards.append(f'<div class="stat"><b>{s["output_bytes"] / 1e6:.2f} MB</b><span>files written</span></div>')
    if s.get("elapsed") is not None:
        cards.append(f'<div class="stat"><b>{s["elapsed"]:.0f} s</b><span>run time</span></div>')

    index_rows = []
    for p in report["parts"]:
        va, vb = p.get("volume_analytic"), p.get("volume_brep")
        note = p.get("reason") or ""
        short = note if len(note) <= 90 else note[:88].rstrip() + "…"
        index_rows.append(
            f'<tr><td class="nowrap"><a href="#{_e(p["name"])}">{_e(p["name"])}</a></td>'
            f'<td><span class="badge {_e(p["status"])}">{_e(p["status"])}</span></td>'
            f'<td class="nowrap">{_e(", ".join(p.get("equations") or []))}</td>'
            f'<td class="num">{_num(p.get("max_distance"), "{:.2e}")}</td>'
            f'<td class="num">{_num(va, "{:.7g}")}</td><td class="num">{_num(vb, "{:.7g}")}</td>'
            f'<td class="num">{_num((p.get("timings") or {}).get("total"), "{:.1f}")}</td>'
            f'<td class="note" title="{_e(note)}">{_e(short)}</td></tr>')
    index = ('<div class="index"><table><tr><th>part</th><th>status</th><th>Eq.</th>'
             f'<th>max distance ({_e(unit)})</th><th>volume analytic</th><th>volume B-rep</th>'
             '<th>time (s)</th><th>note</th></tr>' + "".join(index_rows) + "</table></div>")
    versions = ", ".join(f"{k} {v}" for k, v in (s.get("versions") or {}).items())
    body = "\n".join(_part_html(p, root, unit) for p in report["parts"])
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{_e(title)}</title>
<style>{_CSS}</style></head>
<body>
<header><h1>{_e(title)}</h1>
<p>Rogers &amp; Adams surfaces: analytic samples, OpenCascade B-rep, cross-check, STEP for CAM.
Generated {_e(report.get("generated"))}; lengths in {_e(unit)}{"" if report.get("step_unit", unit) == unit else ", STEP files in " + _e(report.get("step_unit"))}.</p></header>
<main>
<div class="cards">{"".join(cards)}</div>
<p class="legend"><span class="badge passed">passed</span> the B-rep matches the analytic surface within the
cross-check's bounds (distance, normals, curvature, area, volume, validity) and the printed values check out;
<span class="badge flagged">flagged</span> the part is known not to pass, for the reason it states;
<span class="badge failed">failed</span> something did not hold (the reason is given; no file is written for it).
Machine-readable: <a href="report.json">report.json</a>.</p>
{index}
{body}
<footer>{_e(versions)}</footer>
</main></body></html>
"""


def write_html(report: dict, path, *, pictures_root=None) -> Path:
    """Write the self-contained HTML page, whole or not at all."""
    path = Path(path)
    _atomic_write_text(path, render_html(report, pictures_root=pictures_root))
    return path
