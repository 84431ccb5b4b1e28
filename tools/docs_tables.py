#!/usr/bin/env python3
"""The docs' results tables, generated from ``results/``: every block

    <!-- generated: results/<name>.md -->
    ...
    <!-- end generated -->

in README.md, docs/*.md and <robot>/README.md holds that file's text, as the experiment
wrote it (its title line and tables, the date and machine beside them).

    python tools/docs_tables.py            # rewrite the blocks from results/
    python tools/docs_tables.py --check    # exit 1 naming each block that differs
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r'(<!-- generated: (?P<src>\S+) -->\n)(?P<body>.*?)(<!-- end generated -->)',
                   re.S)


def documents(root: Path = ROOT) -> list[Path]:
    return [root / 'README.md', *sorted((root / 'docs').glob('*.md')),
            *sorted(root.glob('*_robot/README.md'))]


def generated(text: str, root: Path = ROOT) -> str:
    """``text`` with every generated block holding its source file's text."""
    def fill(m: re.Match) -> str:
        src = root / m['src']
        if not src.is_file():
            raise SystemExit(f'a generated block names {m["src"]}, which does not exist')
        return f'{m[1]}\n{src.read_text().strip()}\n\n{m[4]}'
    return BLOCK.sub(fill, text)


def sources(text: str) -> list[str]:
    return [m['src'] for m in BLOCK.finditer(text)]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--check', action='store_true', help='change nothing; exit 1 if stale')
    args = ap.parse_args(argv)
    stale = []
    for doc in documents():
        text = doc.read_text()
        new = generated(text)
        if new != text:
            stale.append(doc.relative_to(ROOT))
            if not args.check:
                doc.write_text(new)
    if args.check and stale:
        print('stale generated tables (python tools/docs_tables.py): '
              + ', '.join(map(str, stale)))
        return 1
    for doc in stale:
        print(f'wrote {doc}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
