"""The run report as one self-contained HTML page: ``report.html``.

The page shows the report of :mod:`parasurf.app.report_json` with three pictures per part
(shaded surface, deviation map over (u, v), Table 6-2 type map) embedded as data-URI PNGs, so it
needs no other file and no network, and it runs no script.
"""
from __future__ import annotations

import base64
import html
from pathlib import Path

from . import against, flat_stage
from .report_json import STATUS_ORDER, write_text

__all__ = ["render_html", "write_html"]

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
    """``x`` escaped for HTML text and attributes (None as empty)."""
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


def _heading(p: dict) -> list[str]:
    """The section's heading, its description line and, when there is one, the reason box."""
    status = p["status"]
    out = [f'<h2>{_e(p["name"])} <span class="badge {_e(status)}">{_e(status)}</span></h2>']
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
    return out


def _figures(p: dict, root: Path | None) -> list[str]:
    """The part's pictures, inlined, and what went wrong drawing them."""
    pics = []
    for kind in ("surface", "deviation", "types"):
        rel = (p.get("pictures") or {}).get(kind)
        uri = None if rel is None else _data_uri(Path(rel) if root is None else root / rel)
        if uri is not None:
            source = (p.get("picture_sources") or {}).get(kind)
            caption = _e(_CAPTIONS[kind]) + (f"<br><small>from {_e(source)}</small>" if source else "")
            pics.append(f'<figure><img alt="{_e(p["name"])} {kind}" width="320" height="240" src="{uri}">'
                        f'<figcaption>{caption}</figcaption></figure>')
    out = ['<div class="pics">' + "".join(pics) + "</div>"] if pics else []
    if p.get("picture_problems"):
        out.append('<p class="bad">' + _e("; ".join(p["picture_problems"])) + "</p>")
    return out


def _yes_no(value, yes: str, no: str) -> str:
    return {True: f'<span class="ok">{yes}</span>', False: f'<span class="bad">{no}</span>'}.get(value, "–")


def _measure_row(p: dict, what: str, unit: str) -> str:
    analytic, brep = p.get(f"{what}_analytic"), p.get(f"{what}_brep")
    return (f'{_num(analytic, "{:.8g}")} / {_num(brep, "{:.8g}")} '
            f'<small>(rel. {_rel_diff(analytic, brep)})</small>')


#: what the analytic area and volume are, by the check's scope (``record.measures["scope"]``)
_SCOPES = {"solid": "the solid's formulas ({}), against all faces and solids",
           "surface": "the analytic surface, against all faces",
           "carrying faces": "the analytic surface, against the faces carrying it"}


def _scope(p: dict) -> str:
    how = p.get("measures") or {}
    text = _SCOPES.get(how.get("scope") or "")     # no scope, no text
    return "–" if text is None else _e(text.format(how.get("analytic_method")))


def _check_rows(p: dict, unit: str) -> list[tuple[str, str]]:
    """(label, HTML) of the cross-check's figures."""
    exact = " (exact)" if p.get("exact") else " (approximated)" if p.get("exact") is False else ""
    bound = f' <small>(bound {p["distance_bound"]:.1e})</small>' if p.get("distance_bound") else ""
    return [
        ("B-rep", f'{_e(p.get("kind"))}{exact}'),
        ("cross-check samples", "×".join(str(n) for n in p["samples"]) if p.get("samples") else "–"),
        (f"max distance ({unit})", _num(p.get("max_distance"), "{:.3e}") + bound),
        (f"rms distance ({unit})", _num(p.get("rms_distance"), "{:.3e}")),
        (f"independent max distance ({unit})", _independent(p.get("independent"))),
        ("max normal angle (rad)", _num(p.get("max_normal_angle"), "{:.3e}")),
        ("max curvature error", _num(p.get("max_curvature_error"), "{:.3e}")),
        ("area and volume from", _scope(p)),
        (f"area analytic / B-rep ({unit}²)", _measure_row(p, "area", unit)),
        (f"volume analytic / B-rep ({unit}³)", _measure_row(p, "volume", unit)),
        ("valid B-rep", _yes_no(p.get("valid"), "yes", "no")),
        ("check", _yes_no(p.get("check_passed"), "passed", "failed")),
    ]


def _numbers(p: dict, unit: str) -> str:
    """The table of figures: the cross-check's, then files, timings, notes and remarks."""
    rows = _check_rows(p, unit)
    files = p.get("files") or {}
    if files:
        rows.append(("files", " ".join(f'<a href="{_e(v)}">{_e(Path(v).name)}</a>' for v in files.values())))
    timings = p.get("timings") or {}
    if timings:
        rows.append(("time (s)", ", ".join(f"{k} {v:.2f}" for k, v in timings.items())))
    if p.get("notes"):
        rows.append(("notes", _e("; ".join(p["notes"]))))
    if p.get("check_reasons") and p["status"] != "failed":
        rows.append(("check remarks", _e("; ".join(p["check_reasons"]))))
    return '<table class="numbers">' + "".join(f'<tr><th>{_e(k)}</th><td>{v}</td></tr>' for k, v in rows) + "</table>"


def _book_rows(b: dict, names) -> list[str]:
    mark = '<span class="ok">✓</span>' if b.get("agrees") else '<span class="bad">✗</span>'
    params = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, b.get("params") or []))
    verdict = "" if b.get("erratum") else '<br><small class="ok">text correct</small>'
    rows = [f'<tr><td class="label">{_e(b.get("label"))}<br><small>{_e(params)}</small>{verdict}</td>'
            f'<td class="num">{_column(b.get("book"), "{:g}")}</td>'
            f'<td class="num">{_column(b.get("expected"), "{:g}")}</td>'
            f'<td class="num">{_column(b.get("computed"), "{:.7g}")}</td>'
            f'<td class="num">{mark} {_num(b.get("error"), "{:.1e}")}</td></tr>']
    if b.get("erratum"):
        rows.append(f'<tr class="errrow"><td colspan="5"><span class="erratum"><b>erratum:</b> '
                    f'{_e(b["erratum"])}</span></td></tr>')
    return rows


def _book_table(p: dict) -> str:
    """The textbook's printed values beside the expected and the computed ones, errata below."""
    book = p.get("book") or []
    if not book:
        return '<p class="desc">The text prints no value for this part.</p>'
    names = p.get("param_names") or ["u", "v"]
    rows = [row for b in book for row in _book_rows(b, names)]
    return ("<table><tr><th>value</th><th>printed</th><th>expected</th><th>computed</th>"
            "<th>|computed − expected|</th></tr>" + "".join(rows) + "</table>")


def _part_html(p: dict, root: Path | None, unit: str) -> str:
    """One part's section: heading, pictures, the figures beside the textbook values."""
    out = [f'<section class="part" id="{_e(p["name"])}">', *_heading(p), *_figures(p, root)]
    out.append(f'<div class="cols"><div><h3>Cross-check</h3>{_numbers(p, unit)}</div>'
               f'<div class="scroll"><h3>Textbook values</h3>{_book_table(p)}</div></div>')
    out.extend(against.html_sections(p, root))  # coverage, measures, the libraries' operations
    out.extend(flat_stage.html_section(p, root))  # the flat pattern of a developable part
    out.append("</section>")
    return "\n".join(out)


def _cards(s: dict, unit: str) -> str:
    """The summary's cards: counts by status, worst deviation, slowest part, bytes, run time."""
    cards = [f'<div class="stat"><b>{s["total"]}</b><span>parts</span></div>']
    cards += [f'<div class="stat {k}"><b>{s[k]}</b><span>{k}</span></div>' for k in STATUS_ORDER]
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
    return "".join(cards)


def _index_row(p: dict) -> str:
    note = p.get("reason") or ""
    short = note if len(note) <= 90 else note[:88].rstrip() + "…"
    return (f'<tr><td class="nowrap"><a href="#{_e(p["name"])}">{_e(p["name"])}</a></td>'
            f'<td><span class="badge {_e(p["status"])}">{_e(p["status"])}</span></td>'
            f'<td class="nowrap">{_e(", ".join(p.get("equations") or []))}</td>'
            f'<td class="num">{_num(p.get("max_distance"), "{:.2e}")}</td>'
            f'<td class="num">{_num(p.get("volume_analytic"), "{:.7g}")}</td>'
            f'<td class="num">{_num(p.get("volume_brep"), "{:.7g}")}</td>'
            f'<td class="num">{_num((p.get("timings") or {}).get("total"), "{:.1f}")}</td>'
            f'<td class="note" title="{_e(note)}">{_e(short)}</td></tr>')


def _index(parts: list[dict], unit: str) -> str:
    """One row per part: status, equations, max distance, volumes, time, the reason in short."""
    return ('<div class="index"><table><tr><th>part</th><th>status</th><th>Eq.</th>'
            f'<th>max distance ({_e(unit)})</th><th>volume analytic</th><th>volume B-rep</th>'
            '<th>time (s)</th><th>note</th></tr>' + "".join(_index_row(p) for p in parts) + "</table></div>")


def render_html(report: dict, *, pictures_root=None) -> str:
    """The report as one self-contained HTML page (pictures inlined as data URIs)."""
    root = None if pictures_root is None else Path(pictures_root)
    s = report["summary"]
    unit = report.get("unit", "mm")
    title = {"gallery": "parasurf gallery"}.get(report.get("command") or "", "parasurf report")
    cards, index = _cards(s, unit), _index(report["parts"], unit)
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
<div class="cards">{cards}</div>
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
    write_text(path, render_html(report, pictures_root=pictures_root))
    return path
