"""The report's modules, the telemetry command and the model board keep issue 25's
shape: no function over 60 lines, no class with more than 15 attributes, no module over
600 lines, no import cycle (function-level imports included) through any of them.
Read from the source with :mod:`ast`, by the helpers of tests/test_layout.py (tests/ is
on sys.path through tests/conftest.py); the limits are the issue's."""
import ast

import pytest
from test_layout import HIL, attributes, cycles, import_graph, module_name, tree

MODULES = ["report/html.py", "report/compare.py", "report/plots.py", "telemetry_cli.py", "model/board.py"]


@pytest.mark.parametrize("rel", MODULES)
def test_no_module_over_600_lines(rel):
    assert len((HIL / rel).read_text().splitlines()) <= 600


@pytest.mark.parametrize("rel", MODULES)
def test_no_function_over_60_lines(rel):
    long = [(f.name, f.end_lineno - f.lineno + 1) for f in ast.walk(tree(rel))
            if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)) and f.end_lineno - f.lineno + 1 > 60]
    assert long == []


@pytest.mark.parametrize("rel", MODULES)
def test_no_class_with_more_than_15_attributes(rel):
    big = [(c.name, len(attributes(c))) for c in ast.walk(tree(rel))
           if isinstance(c, ast.ClassDef) and len(attributes(c)) > 15]
    assert big == []


def test_no_import_cycle_goes_through_these_modules():
    ours = {module_name(HIL / m) for m in MODULES}
    assert [c for c in cycles(import_graph()) if c & ours] == []
