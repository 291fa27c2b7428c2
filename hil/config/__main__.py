"""``python -m hil.config --write-doc docs/configuration.md`` (:mod:`hil.config.cli`)."""

import sys

from hil.config.cli import main

sys.exit(main(sys.argv[1:]))
