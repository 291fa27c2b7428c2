"""hil knows the board only as bytes: no module of hil imports the board package, and
the one that loads it for ``board.link = "memory"`` does so by name (docs/architecture.md,
"Links")."""
from __future__ import annotations

import ast
from pathlib import Path

HIL = Path(__file__).resolve().parents[2] / "hil"
SEAM = HIL / "link" / "inprocess.py"


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_no_hil_module_imports_the_board_package():
    offenders = [str(p.relative_to(HIL)) for p in sorted(HIL.rglob("*.py"))
                 if any(n == "firmware_model" or n.startswith("firmware_model.") for n in _imports(p))]
    assert offenders == []



def test_the_seam_loads_the_board_package_by_name():
    from hil.link import inprocess
    assert inprocess.BOARD_PACKAGE == "firmware_model" and "importlib" in _imports(SEAM)
