"""``python -m hil.config --write-doc FILE``: the command line of the configuration package."""

import sys
from pathlib import Path

from hil.config.docs import doc_with_reference


def main(argv: list[str]) -> int:
    """``python -m hil.config --write-doc FILE``: refresh the generated key reference."""
    if len(argv) != 2 or argv[0] != "--write-doc":
        print("usage: python -m hil.config --write-doc docs/configuration.md", file=sys.stderr)
        return 2
    path = Path(argv[1])
    try:
        path.write_text(doc_with_reference(path.read_text(encoding="utf-8")), encoding="utf-8")
    except OSError as exc:      # the doc to refresh must exist: its prose frames the reference
        print(f"python -m hil.config: {path}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return 0

