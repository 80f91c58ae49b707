"""The fleet report in a real browser: headless Chromium renders index.html (JS run) and
the test reads the resulting DOM; plus the page's self-containment and its grouping."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from datetime import UTC, datetime
from html.parser import HTMLParser

import pyarrow.parquet as pq
import pytest

from fleet.fleet_archive import ARCHIVE, HARDWARE_ID
from planetary_monitor.fleet.html_report import render

CHROMIUM_FLAGS = (
    '--headless',
    '--no-sandbox',
    '--disable-gpu',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
)


def _chromium() -> str:
    exe = shutil.which('chromium') or shutil.which('chromium-browser')
    if exe is None:
        if os.environ.get('CI'):
            pytest.fail('chromium is missing: .ci/run installs it (apt-get install chromium)')
        pytest.skip('chromium not installed (apt-get install chromium; CI installs it)')
    return exe


def _dump_dom(url: str, tmp_path) -> str:
    """The DOM after the page's scripts ran (``--dump-dom``)."""
    proc = subprocess.run(
        [
            _chromium(),
            *CHROMIUM_FLAGS,
            f'--user-data-dir={tmp_path / "chromium-profile"}',
            '--virtual-time-budget=5000',
            '--dump-dom',
            url,
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


class _Page(HTMLParser):
    """Just enough of the DOM: gearbox table rows (cells' text), sections, SVGs, links."""

    def __init__(self):
        super().__init__()
        self.stack: list[tuple[str, dict]] = []
        self.table_attrs: dict = {}
        self.rows: list[list[str]] = []
        self.sections: list[dict] = []
        self.svgs: list[dict] = []
        self.circles: list[str] = []
        self.links: list[str] = []
        self.classes: list[str] = []
        self.external: list[str] = []
        self._in_gearboxes = False
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == 'table' and a.get('id') == 'gearboxes':
            self._in_gearboxes = True
            self.table_attrs = a
        if self._in_gearboxes and tag == 'tr' and 'data-name' in a:
            self.rows.append([])
        if self._in_gearboxes and tag == 'td':
            self._cell = []
        if tag == 'section':
            self.sections.append(a)
        if tag == 'svg':
            self.svgs.append(a)
        if tag == 'circle':
            self.circles.append(a.get('data-level'))
        if tag == 'a' and 'href' in a:
            self.links.append(a['href'])
        if tag in ('script', 'link', 'img', 'iframe') and (a.get('src') or a.get('href')):
            self.external.append(a.get('src') or a.get('href'))
        if 'class' in a:
            self.classes.extend(a['class'].split())

    def handle_endtag(self, tag):
        if tag == 'table':
            self._in_gearboxes = False
        if tag == 'td' and self._cell is not None and self.rows:
            self.rows[-1].append(' '.join(''.join(self._cell).split()))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    return page


def test_report_renders_in_chromium(fleet_run, tmp_path):
    out, _, doc = fleet_run
    index = out / 'index.html'
    assert index.is_file()
    dom = _dump_dom(index.as_uri(), tmp_path)
    page = _parse(dom)
    # the page's script ran: it sorted the table by the default column and said so
    assert page.table_attrs.get('data-sorted') == 'worst:desc'
    # one gearbox (the archive's hardware_id and gear set): latest = day 3 (sun fault)
    assert len(page.rows) == 1
    name, gearset, bags, latest, worst, when = page.rows[0]
    assert (name, gearset, bags) == (HARDWARE_ID, 'dong2021', str(len(ARCHIVE)))
    assert latest == 'ERROR' and worst.startswith('ERROR') and 'sideband fault' in worst
    assert when.startswith('2025-03-03')
    assert {'lv-ERROR', 'lv-OK'} <= set(page.classes)
    # the trends: one chart per main indicator, a point per window of the three bags
    windows = sum(
        r['windows'] for r in pq.read_table(out / 'bags.parquet').to_pylist() if r['error'] is None
    )
    charts = {s['data-indicator']: int(s['data-points']) for s in page.svgs}
    assert set(charts) == {'rise', 'rms', 'speed'}
    assert charts['rms'] == charts['speed'] == windows
    assert 0 < charts['rise'] <= windows  # windows still learning the baseline have none
    assert 'ERROR' in page.circles and 'OK' in page.circles
    # links to every bag's figures, which exist
    figure_links = [h for h in page.links if h.endswith('.png')]
    assert len(figure_links) == 2 * len(ARCHIVE)
    for href in figure_links:
        assert (out / href).is_file(), href
    # the bags that failed are listed with their error
    assert 'truncated' in dom and 'speed_only' in dom
    # self-contained: no external resource at all
    assert page.external == []
    assert not re.search(r'(src|href)="(https?:)?//', dom)


def _row(bag, hw, gearbox, day, worst, **checks):
    start = datetime(2025, 3, day, tzinfo=UTC)
    base = {
        'bag': bag,
        'label': bag,
        'gearbox': gearbox,
        'hardware_id': hw,
        'start': start,
        'end': start,
        'windows': 5,
        'worst_level': worst,
        'decode_errors': 0,
        'baseline': 'learned',
        'figures': f'bags/{bag}',
        'elapsed_s': 1.0,
        'error': None,
        'sideband fault': checks.get('sideband', 'OK'),
        'data quality': checks.get('quality', 'OK'),
    }
    return base


def test_sorting_in_chromium_follows_the_address(tmp_path):
    """Two rigs and a third gearbox: rows sort by the column named in #sort=..."""
    bags = [
        _row('a1', 'rig1', 'dong2021', 1, 'OK'),
        _row('a2', 'rig1', 'dong2021', 5, 'WARN', quality='WARN'),
        _row('b1', 'rig2', 'dong2021', 2, 'ERROR', sideband='ERROR'),
        _row('b2', 'rig2', 'dong2021', 3, 'OK'),
        _row('c1', 'test_stand', 'spectraquest_gfd', 4, 'STALE'),
    ]
    page = tmp_path / 'index.html'
    page.write_text(render(bags, {}, 'Fleet report: plant'))
    default = _parse(_dump_dom(page.as_uri(), tmp_path))
    # worst level, descending: ERROR (rig2) > STALE (test_stand) > WARN (rig1)
    assert [r[0] for r in default.rows] == ['rig2', 'test_stand', 'rig1']
    assert [r[3] for r in default.rows] == ['OK', 'STALE', 'WARN']  # latest bag's level
    by_name = _parse(_dump_dom(page.as_uri() + '#sort=name:asc', tmp_path))
    assert by_name.table_attrs['data-sorted'] == 'name:asc'
    assert [r[0] for r in by_name.rows] == ['rig1', 'rig2', 'test_stand']
    by_time = _parse(_dump_dom(page.as_uri() + '#sort=time:desc', tmp_path))
    assert [r[0] for r in by_time.rows] == ['rig1', 'test_stand', 'rig2']
    assert [s['data-hardware-id'] for s in by_time.sections] == ['rig1', 'rig2', 'test_stand']
