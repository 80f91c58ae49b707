"""The fleet report ``index.html``: one static, self-contained page (ROS-free).

Made from ``bags.parquet`` and ``windows.parquet`` alone, with inline CSS, inline SVG
charts and a few lines of inline JavaScript (sorting); no server, no external resource,
so it opens from a file share or a mail attachment. It shows

- a table of gearboxes (one row per ``hardware_id`` and gear set): bags, the level of the
  latest bag, the worst level over all bags and the check that gave it, colour-coded
  (OK green, WARN amber, STALE grey, ERROR red), sortable by any column (click a header;
  the order is kept in the address, ``index.html#sort=worst:desc``);
- per gearbox, the trend of the main indicators over time, one point per analysis window:
  the sideband rise over the healthy baseline [dB] (the largest member rise of the
  sideband check, coloured by the check's level, with its WARN and ERROR thresholds), the
  vibration RMS and the input speed [rpm]; at most :data:`MAX_POINTS` points per trend
  (the worst of each time bin beyond that);
- per gearbox, its bags with their worst levels and links to each bag's figures and report;
- the bags that could not be analysed, with their error.
"""

from __future__ import annotations

import html
import json
import math
from collections import defaultdict
from datetime import UTC, datetime
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from planetary_monitor.status import Level

__all__ = ['MAX_POINTS', 'write_report', 'render']

MAX_POINTS = 600
_COLOURS = {'OK': '#2e7d32', 'WARN': '#f9a825', 'STALE': '#757575', 'ERROR': '#c62828'}
_RANK = {lv.name: lv.severity_order for lv in Level}

_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0}
th,td{padding:.25em .6em;border:1px solid #ddd;text-align:left}
th[data-col]{cursor:pointer;background:#f3f3f3;user-select:none}
th[aria-sort=ascending]::after{content:' \\25B2'}th[aria-sort=descending]::after{content:' \\25BC'}
.lv{font-weight:600;color:#fff;border-radius:3px;padding:0 .4em}
.lv-OK{background:#2e7d32}.lv-WARN{background:#f9a825;color:#222}
.lv-STALE{background:#757575}.lv-ERROR{background:#c62828}
svg{background:#fafafa;border:1px solid #e0e0e0;margin:.2em 0}
svg text{font:11px sans-serif;fill:#444}.muted{color:#777}
"""

_JS = """
(function(){
  var table=document.getElementById('gearboxes');
  var body=table.tBodies[0];
  function key(td,kind){var v=td.getAttribute('data-sort');
    return kind==='text'?v:parseFloat(v);}
  function sortBy(col,dir){
    var th=table.querySelector('th[data-col="'+col+'"]');if(!th)return;
    var idx=Array.prototype.indexOf.call(th.parentNode.children,th);
    var kind=th.getAttribute('data-kind');var sign=dir==='asc'?1:-1;
    var rows=Array.prototype.slice.call(body.rows);
    rows.sort(function(a,b){var x=key(a.cells[idx],kind),y=key(b.cells[idx],kind);
      if(x<y)return -sign;if(x>y)return sign;
      return a.getAttribute('data-name')<b.getAttribute('data-name')?-1:1;});
    rows.forEach(function(r){body.appendChild(r);});
    table.querySelectorAll('th[data-col]').forEach(function(h){h.removeAttribute('aria-sort');});
    th.setAttribute('aria-sort',dir==='asc'?'ascending':'descending');
    table.setAttribute('data-sorted',col+':'+dir);
  }
  table.querySelectorAll('th[data-col]').forEach(function(th){
    th.addEventListener('click',function(){
      var col=th.getAttribute('data-col');
      var dir=th.getAttribute('aria-sort')==='descending'?'asc':'desc';
      sortBy(col,dir);history.replaceState(null,'','#sort='+col+':'+dir);});
  });
  var m=/sort=([a-z_]+):(asc|desc)/.exec(location.hash);
  if(m){sortBy(m[1],m[2]);}else{sortBy('worst','desc');}
})();
"""


def _e(text) -> str:
    return html.escape('' if text is None else str(text), quote=True)


def _badge(level: str | None) -> str:
    if not level:
        return '<span class="muted">none</span>'
    return f'<span class="lv lv-{_e(level)}">{_e(level)}</span>'


def _time(us: int | float | None) -> str:
    if us is None:
        return ''
    return datetime.fromtimestamp(us / 1e6, tz=UTC).strftime('%Y-%m-%d %H:%M:%S')


def _us(value) -> int | None:
    """A pyarrow timestamp scalar (as_py: datetime) or None -> microseconds since epoch."""
    if value is None:
        return None
    return int(round(value.timestamp() * 1e6))


def _max_rise(values) -> float | None:
    best = None
    for k, v in values or ():
        if k.endswith('_rise_db') and not k.endswith('_median_rise_db'):
            try:
                x = float(v)
            except ValueError:
                continue
            if math.isfinite(x) and (best is None or x > best):
                best = x
    return best


def _value(values, key: str) -> float | None:
    for k, v in values or ():
        if k == key:
            try:
                x = float(v)
            except ValueError:
                return None
            return x if math.isfinite(x) else None
    return None


def _load_trends(windows_path: Path) -> dict[tuple, list[dict]]:
    """Per (hardware_id, gearbox): one point per window (time, sideband rise, its level and
    thresholds, rms, speed), in time order."""
    schema = pq.read_schema(windows_path)
    columns = [
        c
        for c in (
            'hardware_id',
            'gearbox',
            'bag',
            'window_start',
            'speed_rpm',
            'check',
            'level',
            'values',
            'rms',
        )
        if c in schema.names
    ]
    table = pq.read_table(windows_path, columns=columns)
    if table.num_rows == 0:
        return {}
    table = table.filter(pc.is_in(table['check'], value_set=_pa_strings(['sideband fault'])))
    out: dict[tuple, list[dict]] = defaultdict(list)
    data = table.to_pylist()
    for row in data:
        out[(row['hardware_id'], row['gearbox'])].append(
            {
                'bag': row['bag'],
                't': _us(row['window_start']),
                'rise': _max_rise(row['values']),
                'level': row['level'],
                'warn': _value(row['values'], 'warn_db'),
                'error': _value(row['values'], 'error_db'),
                'rms': row.get('rms'),
                'speed': row['speed_rpm'],
            }
        )
    for points in out.values():
        points.sort(key=lambda p: p['t'])
    return out


def _pa_strings(values):
    return pa.array(values, type=pa.string())


def _thin(points: list[dict], key: str) -> list[dict]:
    """At most MAX_POINTS points with a value of ``key``: the largest of each time bin."""
    pts = [p for p in points if p.get(key) is not None]
    if len(pts) <= MAX_POINTS:
        return pts
    t0, t1 = pts[0]['t'], pts[-1]['t']
    width = (t1 - t0) / MAX_POINTS or 1
    bins: dict[int, dict] = {}
    for p in pts:
        b = min(int((p['t'] - t0) / width), MAX_POINTS - 1)
        if b not in bins or p[key] > bins[b][key]:
            bins[b] = p
    return [bins[b] for b in sorted(bins)]


def _chart(points: list[dict], key: str, title: str, unit: str, lines=()) -> str:
    """An inline SVG line chart of ``key`` over time, points coloured by level when
    ``key`` is the sideband rise; ``lines``: horizontal (value, label, colour) marks."""
    w, h, left, right, top, bottom = 640, 150, 56, 10, 18, 24
    pts = _thin(points, key)
    if not pts:
        return (
            f'<svg class="trend" data-indicator="{_e(key)}" data-points="0" width="{w}" '
            f'height="40"><text x="8" y="24">{_e(title)}: no values</text></svg>'
        )
    ts = [p['t'] for p in pts]
    ys = [p[key] for p in pts] + [v for v, _, _ in lines]
    t0, t1 = min(ts), max(ts)
    y0, y1 = min(ys), max(ys)
    if y1 - y0 < 1e-12:
        y0, y1 = y0 - 1.0, y1 + 1.0
    pad = 0.05 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad

    def sx(t):
        return left + (w - left - right) * ((t - t0) / (t1 - t0) if t1 > t0 else 0.5)

    def sy(v):
        return top + (h - top - bottom) * (1 - (v - y0) / (y1 - y0))

    parts = [
        f'<svg class="trend" data-indicator="{_e(key)}" data-points="{len(pts)}" '
        f'width="{w}" height="{h}" viewBox="0 0 {w} {h}" role="img" '
        f'aria-label="{_e(title)}">',
        f'<text x="{left}" y="12">{_e(title)} [{_e(unit)}]</text>',
        f'<line x1="{left}" y1="{h - bottom}" x2="{w - right}" y2="{h - bottom}" stroke="#999"/>',
        f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h - bottom}" stroke="#999"/>',
    ]
    for v in (y0 + pad, y1 - pad):
        parts.append(f'<text x="{left - 4}" y="{sy(v) + 4:.1f}" text-anchor="end">{v:.3g}</text>')
    parts.append(f'<text x="{left}" y="{h - 6}">{_e(_time(t0))}</text>')
    parts.append(f'<text x="{w - right}" y="{h - 6}" text-anchor="end">{_e(_time(t1))}</text>')
    for value, label, colour in lines:
        parts.append(
            f'<line x1="{left}" y1="{sy(value):.1f}" x2="{w - right}" y2="{sy(value):.1f}" '
            f'stroke="{colour}" stroke-dasharray="4 3"/>'
            f'<text x="{w - right - 2}" y="{sy(value) - 3:.1f}" text-anchor="end">'
            f'{_e(label)}</text>'
        )
    runs: list[list[dict]] = []  # one line per bag: no line across the time between bags
    for p in pts:
        if not runs or runs[-1][-1].get('bag') != p.get('bag'):
            runs.append([])
        runs[-1].append(p)
    for run in runs:
        path = ' '.join(f'{sx(p["t"]):.1f},{sy(p[key]):.1f}' for p in run)
        parts.append(f'<polyline fill="none" stroke="#1565c0" stroke-width="1" points="{path}"/>')
    if key == 'rise':
        for p in pts:
            parts.append(
                f'<circle cx="{sx(p["t"]):.1f}" cy="{sy(p[key]):.1f}" r="2.5" '
                f'fill="{_COLOURS.get(p["level"], "#000")}" data-level="{_e(p["level"])}"/>'
            )
    parts.append('</svg>')
    return ''.join(parts)


def _worst(levels) -> str | None:
    levels = [lv for lv in levels if lv]
    return max(levels, key=_RANK.__getitem__) if levels else None


def render(bags: list[dict], trends: dict[tuple, list[dict]], title: str) -> str:
    """The page for the bag rows (``bags.parquet`` as dicts) and the window trends.

    Parameters
    ----------
    bags : list of dict
        The rows of ``bags.parquet``.
    trends : dict of tuple to list of dict
        Per ``(hardware_id, gearbox)`` the trend points from ``windows.parquet`` (time,
        sideband rise, its level and thresholds, rms, speed), in time order.
    title : str
        The page title.

    Returns
    -------
    str
        A self-contained HTML page (inline SVG charts and script, no external resources).
    """
    groups: dict[tuple, list[dict]] = defaultdict(list)
    failed = []
    for b in bags:
        if b.get('error'):
            failed.append(b)
        else:
            groups[(b['hardware_id'], b['gearbox'])].append(b)
    check_names = [
        k
        for k in (bags[0].keys() if bags else ())
        if k
        not in {
            'bag',
            'label',
            'gearbox',
            'hardware_id',
            'start',
            'end',
            'windows',
            'worst_level',
            'decode_errors',
            'baseline',
            'figures',
            'elapsed_s',
            'warning',
            'error',
        }
    ]
    rows, sections = [], []
    for gi, (key, members) in enumerate(sorted(groups.items(), key=lambda kv: kv[0])):
        hardware_id, gearbox = key
        members.sort(key=lambda b: (b['start'] is None, _us(b['start']) or 0, b['bag']))
        latest = members[-1]
        worst = _worst(b['worst_level'] for b in members)
        worst_checks = sorted(
            {c for b in members for c in check_names if b.get(c) == worst and worst != 'OK'}
        )
        anchor = f'g{gi}'
        name = f'{hardware_id} · {gearbox}'
        rows.append(
            f'<tr data-name="{_e(name)}">'
            f'<td data-sort="{_e(name)}"><a href="#{anchor}">{_e(hardware_id)}</a></td>'
            f'<td data-sort="{_e(gearbox)}">{_e(gearbox)}</td>'
            f'<td data-sort="{len(members)}">{len(members)}</td>'
            f'<td data-sort="{_RANK.get(latest["worst_level"], -1)}" class="latest">'
            f'{_badge(latest["worst_level"])}</td>'
            f'<td data-sort="{_RANK.get(worst, -1)}" class="worst">{_badge(worst)}'
            f'{" " + _e(", ".join(worst_checks)) if worst_checks else ""}</td>'
            f'<td data-sort="{_us(latest["start"]) or 0}">{_e(_time(_us(latest["start"])))}</td>'
            '</tr>'
        )
        points = trends.get(key, [])
        warn = next((p['warn'] for p in points if p['warn'] is not None), None)
        error = next((p['error'] for p in points if p['error'] is not None), None)
        marks = []
        if warn is not None:
            marks.append((warn, f'WARN {warn:g} dB', _COLOURS['WARN']))
        if error is not None:
            marks.append((error, f'ERROR {error:g} dB', _COLOURS['ERROR']))
        bag_rows = []
        for b in members:
            links = ''
            if b.get('figures'):
                f = b['figures']
                links = ' '.join(
                    f'<a href="{_e(f)}/{n}">{label}</a>'
                    for n, label in (
                        ('report.md', 'report'),
                        ('levels.png', 'levels'),
                        ('spectrum.png', 'spectrum'),
                        ('diagnostics.csv', 'timeline'),
                    )
                )
            bag_rows.append(
                f'<tr><td>{_e(b["bag"])}</td><td>{_e(_time(_us(b["start"])))}</td>'
                f'<td>{b["windows"]}</td><td>{_badge(b["worst_level"])}</td>'
                f'<td class="links">{links}</td></tr>'
            )
        sections.append(
            f'<section class="gearbox" id="{anchor}" data-hardware-id="{_e(hardware_id)}" '
            f'data-gearbox="{_e(gearbox)}"><h2>{_e(hardware_id)} '
            f'<span class="muted">gear set {_e(gearbox)}</span> {_badge(worst)}</h2>'
            + _chart(points, 'rise', 'sideband rise over baseline', 'dB', marks)
            + _chart(points, 'rms', 'vibration RMS', 'sensor units')
            + _chart(points, 'speed', 'input speed', 'rpm')
            + '<table class="bags"><thead><tr><th>bag</th><th>start (UTC)</th>'
            '<th>windows</th><th>worst</th><th>figures</th></tr></thead><tbody>'
            + ''.join(bag_rows)
            + '</tbody></table></section>'
        )
    fail_html = ''
    if failed:
        fail_html = (
            '<h2>Bags not analysed</h2><table id="failed"><thead><tr><th>bag</th>'
            '<th>error</th></tr></thead><tbody>'
            + ''.join(f'<tr><td>{_e(b["bag"])}</td><td>{_e(b["error"])}</td></tr>' for b in failed)
            + '</tbody></table>'
        )
    n_bags = sum(len(m) for m in groups.values())
    summary = {
        'gearboxes': len(groups),
        'bags': n_bags,
        'failed': len(failed),
    }
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f'<title>{_e(title)}</title><style>{_CSS}</style></head><body>'
        f'<h1>{_e(title)}</h1>'
        f'<p id="summary" data-summary="{_e(json.dumps(summary))}">{len(groups)} gearboxes, '
        f'{n_bags} bags analysed, {len(failed)} failed.</p>'
        '<table id="gearboxes"><thead><tr>'
        '<th data-col="name" data-kind="text">gearbox (hardware_id)</th>'
        '<th data-col="gearset" data-kind="text">gear set</th>'
        '<th data-col="bags" data-kind="num">bags</th>'
        '<th data-col="latest" data-kind="num">latest</th>'
        '<th data-col="worst" data-kind="num">worst</th>'
        '<th data-col="time" data-kind="num">latest bag (UTC)</th>'
        '</tr></thead><tbody>'
        + ''.join(rows)
        + '</tbody></table>'
        + fail_html
        + ''.join(sections)
        + f'<script>{_JS}</script></body></html>\n'
    )


def write_report(out_dir: Path, bags_path: Path, windows_path: Path, path: Path) -> Path:
    """Render ``index.html`` from the fleet tables in ``out_dir``.

    Parameters
    ----------
    out_dir : Path
        The fleet output folder (its name titles the page).
    bags_path : Path
        ``bags.parquet``.
    windows_path : Path
        ``windows.parquet``.
    path : Path
        The page to write.

    Returns
    -------
    Path
        ``path``.
    """
    bags = pq.read_table(bags_path).to_pylist()
    trends = _load_trends(windows_path)
    path.write_text(render(bags, trends, f'Fleet report: {Path(out_dir).resolve().name}'))
    return path
