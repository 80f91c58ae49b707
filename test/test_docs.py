"""The documentation has no dangling references (issue 9).

Every relative link and image of the README and docs/ points at a file of the repository (and,
with ``#anchor``, at a heading of it), every repository file or module a page cites in code
spans exists, no page or source cites a path outside the repository, every model-notes item
cited anywhere is one that docs/model.md lists, every page of docs/ is reachable from the
README, every subcommand has its section in docs/cli.md, and the README stays a front door.
"""

from __future__ import annotations

import ast
import re
import subprocess
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / 'planetary_monitor'

LINK = re.compile(r'!?\[(?P<text>[^\]]*)\]\((?P<target>[^)\s]+)(?:\s+"[^"]*")?\)')
CODE_SPAN = re.compile(r'(?<!`)`([^`\n]+)`(?!`)')
FENCE = re.compile(r'^(```|~~~).*?^\1', re.S | re.M)
HEADING = re.compile(r'^(#{1,6})\s+(.*?)\s*#*\s*$', re.M)
OUTSIDE = re.compile(r'(?<![\w.])(\.\./shared\b|/work/\w+)')
MODEL_NOTES_ITEM = re.compile(r'model-notes items? (\d+)(?:[–-](\d+))?')


@cache
def tracked_files() -> tuple[str, ...]:
    """The repository's files as git lists them (falls back to a walk outside a checkout)."""
    try:
        out = subprocess.run(
            ['git', 'ls-files', '--cached', '--others', '--exclude-standard'],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        files = [f for f in out.splitlines() if (REPO / f).exists()]
    except (OSError, subprocess.CalledProcessError):  # pragma: no cover - not a checkout
        files = [
            str(p.relative_to(REPO))
            for p in REPO.rglob('*')
            if p.is_file() and '.venv' not in p.parts and '.git' not in p.parts
        ]
    return tuple(sorted(files))


def doc_pages() -> list[Path]:
    pages = [REPO / 'README.md', *sorted((REPO / 'docs').glob('*.md'))]
    pages += [REPO / f for f in tracked_files() if f.endswith('README.md') and '/' in f]
    return pages


def _prose(text: str) -> str:
    """Markdown without its fenced code blocks (commands there are examples, not citations)."""
    return FENCE.sub('', text)


def slug(heading: str) -> str:
    """The anchor GitHub gives a heading: the rendered text, lower case, punctuation except
    '-' and '_' dropped, spaces to '-'."""
    text = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', heading)  # links: their text
    text = text.replace('`', '').replace('*', '')
    text = re.sub(r'<[^>]+>', '', text).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


@cache
def anchors(page: Path) -> frozenset[str]:
    seen: dict[str, int] = {}
    out = set()
    for _, title in HEADING.findall(_prose(page.read_text(encoding='utf-8'))):
        s = slug(title)
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f'{s}-{n}')
    return frozenset(out)


def _inside_repo(path: Path) -> bool:
    try:
        path.resolve().relative_to(REPO)
    except ValueError:
        return False
    return True


def _links(page: Path):
    for m in LINK.finditer(_prose(page.read_text(encoding='utf-8'))):
        target = m.group('target')
        if re.match(r'^[a-z][a-z0-9+.-]*:', target):  # http:, https:, mailto:
            continue
        yield target


def _link_problems(page: Path) -> list[str]:
    problems = []
    rel = page.relative_to(REPO)
    for target in _links(page):
        path_part, _, anchor = target.partition('#')
        dest = (page.parent / path_part) if path_part else page
        if not _inside_repo(dest):
            problems.append(f'{rel}: {target}: outside the repository')
        elif not dest.exists():
            problems.append(f'{rel}: {target}: no such file')
        elif anchor and dest.suffix == '.md' and anchor not in anchors(dest):
            problems.append(f'{rel}: {target}: no heading #{anchor} in {dest.relative_to(REPO)}')
    return problems


def _top_level_names() -> set[str]:
    return {f.split('/', 1)[0] for f in tracked_files() if '/' in f}


def _subpackages() -> set[str]:
    return {p.name for p in PACKAGE.iterdir() if (p / '__init__.py').exists()}


def _cited_path_problems(page: Path) -> list[str]:
    """Code spans that name a repository path (``planetary_monitor/...``, ``test/...``,
    ``config/...``, or a sub-package path like ``nodes/params.py``) must exist; a glob must
    match something. Spans with placeholders (``<...>``, ``…``) or spaces are not paths."""
    problems = []
    rel = page.relative_to(REPO)
    tops = _top_level_names() | {'.ci'}
    subs = _subpackages()
    files = tracked_files()
    for span in CODE_SPAN.findall(_prose(page.read_text(encoding='utf-8'))):
        span = span.strip()
        if (
            '/' not in span
            or ' ' in span
            or any(c in span for c in '<>…$=:{}()')
            or span.startswith(('/', 'http'))
        ):
            continue
        first = span.split('/', 1)[0]
        if first in tops:
            rooted = span
        elif first in subs and span.endswith(('.py', '/')):  # not a topic (gearbox/vibration)
            rooted = f'planetary_monitor/{span}'
        else:
            continue
        rooted = rooted.rstrip('/')
        if '*' in rooted:
            pattern = re.compile(
                '^' + re.escape(rooted).replace(r'\*\*', '.*').replace(r'\*', '[^/]*') + '$'
            )
            if not any(pattern.match(f) for f in files):
                problems.append(f'{rel}: `{span}`: matches no file')
        elif not (REPO / rooted).exists():
            problems.append(f'{rel}: `{span}`: no such file or folder')
    return problems


@cache
def _module_names(path: Path) -> frozenset[str]:
    tree = ast.parse(path.read_text(encoding='utf-8'))
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(t.id for t in targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.ImportFrom | ast.Import):
            names.update((a.asname or a.name).split('.')[0] for a in node.names)
    return frozenset(names)


def _cited_module_problems(page: Path) -> list[str]:
    """``planetary_monitor.a.b.Name`` in a code span: the module ``a.b`` defines ``Name``.

    A dotted name whose first part is no module of the package (``planetary_monitor.version``,
    a bag's metadata key) is not a citation."""
    problems = []
    rel = page.relative_to(REPO)
    for span in CODE_SPAN.findall(_prose(page.read_text(encoding='utf-8'))):
        for dotted in re.findall(r'\bplanetary_monitor(?:\.\w+)+', span):
            parts = dotted.split('.')
            path, i = PACKAGE, 1
            while i < len(parts) and (
                (path / parts[i]).is_dir() or (path / f'{parts[i]}.py').is_file()
            ):
                path = path / parts[i] if (path / parts[i]).is_dir() else path / f'{parts[i]}.py'
                i += 1
            if i == len(parts) or i == 1:  # all modules; or no module at all (a key name)
                continue
            module = path / '__init__.py' if path.is_dir() else path
            if not module.is_file() or parts[i] not in _module_names(module):
                problems.append(f'{rel}: `{dotted}`: {parts[i]!r} not found')
    return problems


@pytest.mark.parametrize('page', doc_pages(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_exists(page):
    assert _link_problems(page) == []


@pytest.mark.parametrize('page', doc_pages(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_cited_repository_file_exists(page):
    assert _cited_path_problems(page) + _cited_module_problems(page) == []


def test_the_link_checks_can_fail(tmp_path, monkeypatch):
    """The checks above find a dangling link, a missing anchor, a path outside the
    repository, a cited file that does not exist and a module name that is not there."""
    monkeypatch.setattr(__import__(__name__), 'REPO', tmp_path)
    monkeypatch.setattr(__import__(__name__), 'PACKAGE', tmp_path / 'planetary_monitor')
    (tmp_path / 'planetary_monitor' / 'io').mkdir(parents=True)
    (tmp_path / 'planetary_monitor' / '__init__.py').write_text('')
    (tmp_path / 'planetary_monitor' / 'io' / '__init__.py').write_text('')
    (tmp_path / 'planetary_monitor' / 'io' / 'bag_io.py').write_text('def open_bag(): ...\n')
    (tmp_path / 'docs').mkdir()
    (tmp_path / 'docs' / 'b.md').write_text('# Only heading\n')
    page = tmp_path / 'docs' / 'a.md'
    page.write_text(
        '# A\n[ok](b.md) [ok](b.md#only-heading) [gone](c.md) [anchor](b.md#nope)\n'
        '[out](../../elsewhere.md) `planetary_monitor/io/bag_io.py` `io/missing.py`\n'
        '`planetary_monitor.io.bag_io.open_bag` `planetary_monitor.io.bag_io.close_bag`\n'
    )
    tracked_files.cache_clear()
    try:
        links = _link_problems(page)
        cited = _cited_path_problems(page) + _cited_module_problems(page)
    finally:
        tracked_files.cache_clear()
    assert [p.split(': ')[1] for p in links] == ['c.md', 'b.md#nope', '../../elsewhere.md']
    assert len(cited) == 2 and 'io/missing.py' in cited[0] and 'close_bag' in cited[1]


def test_slugs_follow_github():
    assert slug("The paper's errata (model-notes items)") == 'the-papers-errata-model-notes-items'
    assert (
        slug('A parallel-shaft stage (`kind: parallel`)') == 'a-parallel-shaft-stage-kind-parallel'
    )
    assert slug('Model analyses: `simulate`, `sweep`') == 'model-analyses-simulate-sweep'


def _source_files() -> list[str]:
    keep = ('.py', '.md', '.yaml', '.yml', '.xml', '.cfg', '.toml', '.txt', '.ini')
    return [
        f
        for f in tracked_files()
        if (f.endswith(keep) or f.startswith(('scripts/', '.ci/')))
        and not f.startswith('bags/')
        and f != 'test/test_docs.py'
    ]


def test_nothing_cites_a_path_outside_the_repository():
    """The repository stands alone: no page, source or config cites ../shared or /work/."""
    hits = []
    for f in _source_files():
        for n, line in enumerate((REPO / f).read_text(encoding='utf-8').splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f'{f}:{n}: {line.strip()[:100]}')
    assert hits == []


def test_cited_docs_exist():
    """Every ``docs/<page>`` that code, configs or pages cite exists (the code once cited a
    ``docs/model-notes`` that never did)."""
    cited = re.compile(r'(?<![\w/.])docs/([\w./-]*[\w])')
    missing = []
    for f in _source_files():
        for n, line in enumerate((REPO / f).read_text(encoding='utf-8').splitlines(), 1):
            for target in cited.findall(line):
                base = (REPO / f).parent if f.startswith('docs/') and '/' not in target else REPO
                if not (REPO / 'docs' / target).exists() and not (base / target).exists():
                    missing.append(f'{f}:{n}: docs/{target}')
    assert missing == []


def _errata_items() -> set[int]:
    text = (REPO / 'docs' / 'model.md').read_text(encoding='utf-8')
    section = text.split("## The paper's errata (model-notes items)", 1)
    assert len(section) == 2, "docs/model.md lost its section of the paper's errata"
    body = section[1].split('\n## ', 1)[0]
    return {int(n) for n in re.findall(r'^(\d+)\. ', body, re.M)}


def test_every_cited_model_notes_item_is_listed():
    items = _errata_items()
    assert items == set(range(1, max(items) + 1))
    unknown = []
    for f in _source_files():
        text = (REPO / f).read_text(encoding='utf-8')
        for m in MODEL_NOTES_ITEM.finditer(text):
            lo = int(m.group(1))
            hi = int(m.group(2) or lo)
            unknown += [f'{f}: model-notes item {n}' for n in range(lo, hi + 1) if n not in items]
    assert unknown == []


def test_every_docs_page_is_reachable_from_the_readme():
    seen, todo = set(), [REPO / 'README.md']
    while todo:
        page = todo.pop()
        if page in seen or not page.exists():
            continue
        seen.add(page)
        for target in _links(page):
            dest = (page.parent / target.partition('#')[0]).resolve()
            if dest.suffix == '.md':
                todo.append(dest)
    unreachable = [
        str(p.relative_to(REPO)) for p in sorted((REPO / 'docs').glob('*.md')) if p not in seen
    ]
    assert unreachable == []


def test_every_subcommand_has_its_section_in_cli_md():
    from planetary_monitor.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == 'command')
    names = list(sub.choices)
    assert 'kinematics' in names and 'analyze-bag' in names
    text = (REPO / 'docs' / 'cli.md').read_text(encoding='utf-8')
    headings = [title for _, title in HEADING.findall(_prose(text))]
    missing = [n for n in names if not any(f'`{n}' in h or f' {n}`' in h for h in headings)]
    assert missing == [], 'docs/cli.md has no section for these subcommands'


def test_the_readme_is_a_front_door():
    text = (REPO / 'README.md').read_text(encoding='utf-8')
    lines = text.splitlines()
    assert len(lines) <= 200, f'README.md has {len(lines)} lines (hard limit 200)'
    assert './scripts/demo' in text and './scripts/test' in text
    assert re.search(r'!\[[^\]]*\]\(docs/readme/[^)]+\.png\)', text), 'the picture'
    for page in ('docs/cli.md', 'docs/gearsets.md', 'docs/architecture.md'):
        assert f']({page})' in text
