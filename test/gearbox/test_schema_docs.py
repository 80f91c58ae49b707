"""The generated schema tables of docs/gearsets.md (moved from the README, issue 9)."""

from __future__ import annotations

import pytest

from planetary_monitor.gearbox import schema_docs
from planetary_monitor.gearbox.gearset import KIND_SCHEMAS, schema_markdown


def _block(text: str, kind: str) -> str:
    begin, end = schema_docs.markers(kind)
    assert begin in text and end in text, f'docs/gearsets.md has no table for kind {kind!r}'
    return text.split(begin, 1)[1].split(end, 1)[0].strip()


@pytest.mark.parametrize('kind', list(KIND_SCHEMAS))
def test_docs_schema_table_is_current(repo_root, kind):
    text = (repo_root / 'docs' / 'gearsets.md').read_text()
    assert _block(text, kind) == schema_markdown(KIND_SCHEMAS[kind]), (
        'docs/gearsets.md is stale: run python -m planetary_monitor.gearbox.schema_docs'
    )


def test_the_planetary_table_lists_the_keys_users_look_for(repo_root):
    table = _block((repo_root / 'docs' / 'gearsets.md').read_text(), 'planetary')
    for key in ('geometry.sun_teeth', 'meshes.sun_planet.backlash_m', 'faults[i].severity'):
        assert f'| `{key}` |' in table


def test_the_generator_writes_what_the_check_expects(repo_root):
    text = (repo_root / 'docs' / 'gearsets.md').read_text()
    assert schema_docs.DOCS_PATH == repo_root / 'docs' / 'gearsets.md'
    assert schema_docs.update_docs(text) == text
    stale = text.replace('| `planets.count` | int |', '| `planets.count` | float |')
    assert stale != text
    assert schema_docs.update_docs(stale) == text


def test_the_generator_rejects_a_file_without_markers():
    with pytest.raises(ValueError, match="kind 'planetary'"):
        schema_docs.update_docs('# no tables here\n')


def test_main_check_reports_a_stale_file(tmp_path, monkeypatch, capsys):
    doc = tmp_path / 'gearsets.md'
    doc.write_text(''.join('{}\nold\n{}\n'.format(*schema_docs.markers(k)) for k in KIND_SCHEMAS))
    monkeypatch.setattr(schema_docs, 'DOCS_PATH', doc)
    assert schema_docs.main(['--check']) == 1
    assert 'out of date' in capsys.readouterr().err
    assert schema_docs.main([]) == 0
    assert schema_markdown() in doc.read_text() and 'old' not in doc.read_text()
    assert schema_docs.main(['--check']) == 0
