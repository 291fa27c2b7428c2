"""``python -m hil.config --write-doc FILE``: the command line of the configuration package."""

import sys
from pathlib import Path

from hil.config.docs import _doc_with_reference


def main(argv: list[str]) -> int:
    """``python -m hil.config --write-doc FILE``: refresh the generated key reference."""
    if len(argv) != 2 or argv[0] != "--write-doc":
        print("usage: python -m hil.config --write-doc docs/configuration.md", file=sys.stderr)
        return 2
    path = Path(argv[1])
    path.write_text(_doc_with_reference(path.read_text(encoding="utf-8")), encoding="utf-8")
    return 0

