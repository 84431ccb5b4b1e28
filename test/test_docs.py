"""The documentation: a README a newcomer reads in minutes, results tables generated from
results/ (tools/docs_tables.py), the source documents cited by title (docs/references.md),
not by a path outside the repository."""
import subprocess
from pathlib import Path

from nodekit.testing import tool_module

ROOT = Path(__file__).resolve().parent.parent


def test_the_readme_is_short():
    assert len((ROOT / 'README.md').read_text().splitlines()) <= 250


def test_every_results_table_in_the_docs_is_what_results_holds():
    dt = tool_module('docs_tables')
    included = set()
    for doc in dt.documents():
        text = doc.read_text()
        assert dt.generated(text) == text, \
            f'{doc.relative_to(ROOT)}: a results table is stale (python tools/docs_tables.py)'
        included |= set(dt.sources(text))
    results = {str(p.relative_to(ROOT)) for p in (ROOT / 'results').glob('*.md')}
    assert results <= included, results - included


def test_a_stale_block_is_rewritten_from_its_source(tmp_path):
    dt = tool_module('docs_tables')
    (tmp_path / 'results').mkdir()
    (tmp_path / 'results' / 'x.md').write_text('| a |\n|---|\n| 2 |\n')
    doc = 'intro\n<!-- generated: results/x.md -->\n| a |\n|---|\n| 1 |\n<!-- end generated -->\n'
    new = dt.generated(doc, tmp_path)
    assert '| 2 |' in new and '| 1 |' not in new and new.startswith('intro\n')
    assert dt.generated(new, tmp_path) == new


def test_no_document_or_module_cites_the_seeds_by_a_path_outside_the_repository():
    tracked = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    for name in tracked:
        if name.endswith(('.md', '.py', '.yaml', '.toml')) and name != 'test/test_docs.py':
            text = (ROOT / name).read_text(errors='replace')
            assert 'shared/seeds' not in text and 'shared/notes' not in text, name
