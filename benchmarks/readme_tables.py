"""Put the tables the benchmarks printed into the README, so that no figure there is typed.

The README marks each generated table with a pair of comments::

    <!-- table:recognition-test -->
    ... (replaced) ...
    <!-- /table:recognition-test -->

and ``python benchmarks/readme_tables.py README.md recognition-test=/tmp/test.md ...`` replaces
what lies between each named pair by the file's text (written by a benchmark's ``--markdown``
option). A name without its pair in the README, or a pair without a file, is an error: nothing
is written then.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path


def replace_tables(text: str, tables: dict[str, str]) -> str:
    """``text`` with the block of each ``name`` in ``tables`` replaced by its content."""
    for name, content in tables.items():
        pattern = re.compile(
            rf"(<!-- table:{re.escape(name)} -->\n).*?(<!-- /table:{re.escape(name)} -->)", re.S
        )
        if not pattern.search(text):
            raise SystemExit(f"no block '<!-- table:{name} -->' ... in the README")
        block = content.rstrip("\n") + "\n"
        text = pattern.sub(lambda m, block=block: m.group(1) + block + m.group(2), text)
    return text


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("readme", help="the README to update")
    parser.add_argument("tables", nargs="+", help="NAME=FILE pairs")
    args = parser.parse_args(argv)
    tables = {}
    for pair in args.tables:
        name, sep, file = pair.partition("=")
        if not sep:
            raise SystemExit(f"'{pair}' is not NAME=FILE")
        tables[name] = Path(file).read_text(encoding="utf-8")
    readme = Path(args.readme)
    readme.write_text(replace_tables(readme.read_text(encoding="utf-8"), tables), "utf-8")
    print(f"updated {len(tables)} table(s) in {readme}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
