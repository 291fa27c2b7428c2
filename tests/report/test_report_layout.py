"""The report's modules, the telemetry command and the model board keep issue 25's
shape: no function over 60 lines, no class with more than 15 attributes, no module over
600 lines, no import cycle (function-level imports included) through any of them.
Read from the source with :mod:`ast`, by the helpers of tests/test_layout.py (tests/ is
on sys.path through tests/conftest.py); the limits are the issue's."""
import ast

import pytest
from test_layout import HIL, attributes, cycles, import_graph, module_name

MODULES = ["report/html.py", "report/compare.py", "report/plots.py", "telemetry_cli.py", "model/board.py"]


def over_the_limits(source: str) -> list[str]:
    """What in a module's source exceeds issue 25's size limits, one text each."""
    out = []
    n_lines = len(source.splitlines())
    if n_lines > 600:
        out.append(f"module: {n_lines} lines")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno >= 60:
            out.append(f"function {node.name}: {node.end_lineno - node.lineno + 1} lines")
        elif isinstance(node, ast.ClassDef) and len(attributes(node)) > 15:
            out.append(f"class {node.name}: {len(attributes(node))} attributes")
    return out


def test_the_checker_sees_each_limit_passed_and_not_one_reached():
    def source(fn_lines, n_attrs, pad_lines):
        return ("def f():\n" + "    x = 1\n" * (fn_lines - 1) + "class C:\n"
                + "".join(f"    a{i} = {i}\n" for i in range(n_attrs)) + "#\n" * pad_lines)
    at_limits = source(60, 15, 600 - 60 - 16)
    assert len(at_limits.splitlines()) == 600 and over_the_limits(at_limits) == []
    assert over_the_limits(source(61, 16, 600 - 61 - 17 + 1)) == [
        "module: 601 lines", "function f: 61 lines", "class C: 16 attributes"]


@pytest.mark.parametrize("rel", MODULES)
def test_within_the_size_limits(rel):
    assert over_the_limits((HIL / rel).read_text()) == []


def test_no_import_cycle_goes_through_these_modules():
    ours = {module_name(HIL / m) for m in MODULES}
    assert [c for c in cycles(import_graph()) if c & ours] == []
