"""The project keeps the shape docs/architecture.md promises: no function over 60 lines,
no class with more than 15 attributes (records aside: they declare data), no module over
600 lines, and no import cycle (function-level imports included). The loop's modules and
the sweep package are checked one by one, every package of the project as a whole, with
each exception named below with its reason. Read from the source with :mod:`ast`."""
import ast
from pathlib import Path

import pytest

HIL = Path(__file__).resolve().parents[1] / "hil"

#: The loop and its sources, the faults, the runner and the CLI's run.
MODULES = ["bench.py", "faults.py", "runner.py", "cli.py", "world.py", "boards.py",
           *(f"loop/{p.name}" for p in sorted((HIL / "loop").glob("*.py"))),
           *(f"sensors/{p.name}" for p in sorted((HIL / "sensors").glob("*.py"))),
           *(f"pilot/{p.name}" for p in sorted((HIL / "pilot").glob("*.py")))]
#: Modules of the loop's package that other work owns (docs/architecture.md: the recorder).
NOT_HERE = {"loop/recorder.py", "loop/rows.py", "loop/wire.py"}
#: The sweep package: held to the same limits.
SWEEP = [f"sweep/{p.name}" for p in sorted((HIL / "sweep").glob("*.py"))]
OURS = [m for m in MODULES if m not in NOT_HERE] + SWEEP


def tree(rel: str) -> ast.Module:
    return ast.parse((HIL / rel).read_text(), rel)


def module_name(path: Path) -> str:
    parts = path.relative_to(HIL.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def runtime_imports(module: ast.Module):
    """Names imported anywhere in ``module`` but under ``if TYPE_CHECKING:``."""
    skip = set()
    for node in ast.walk(module):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            skip.update(id(n) for n in ast.walk(node))
    for node in ast.walk(module):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield from (f"{node.module}.{a.name}" for a in node.names)
            yield node.module


def import_graph() -> dict[str, set[str]]:
    paths = {module_name(p): p for p in HIL.rglob("*.py")}
    return {name: {n for n in runtime_imports(ast.parse(p.read_text())) if n in paths and n != name}
            for name, p in paths.items()}


def cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle_and_only_cycles():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]


def test_no_import_cycle_goes_through_the_loop_s_modules():
    ours = {module_name(HIL / m) for m in OURS} | {"hil.compose"}
    assert [c for c in cycles(import_graph()) if c & ours] == []


@pytest.mark.parametrize("rel", OURS)
def test_no_module_over_600_lines(rel):
    assert len((HIL / rel).read_text().splitlines()) <= 600


@pytest.mark.parametrize("rel", OURS)
def test_no_function_over_60_lines(rel):
    long = [(f.name, f.end_lineno - f.lineno + 1) for f in ast.walk(tree(rel))
            if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)) and f.end_lineno - f.lineno + 1 > 60]
    assert long == []


def attributes(cls: ast.ClassDef) -> set[str]:
    """``self.x = ...`` anywhere in the class's methods, and its class-level names."""
    names = {t.id for n in cls.body if isinstance(n, (ast.Assign, ast.AnnAssign))
             for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
    for node in ast.walk(cls):
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, (ast.AnnAssign, ast.AugAssign)) else []
        for t in targets:
            for e in (t.elts if isinstance(t, ast.Tuple) else [t]):
                if isinstance(e, ast.Attribute) and getattr(e.value, "id", None) == "self":
                    names.add(e.attr)
    return names


def test_attributes_counts_self_and_class_level_names():
    cls = ast.parse("class A:\n    k = 1\n    def f(self):\n        self.a, self.b = 1, 2\n"
                    "        self.c: int = 3\n        self.a += 1\n").body[0]
    assert attributes(cls) == {"k", "a", "b", "c"}


#: Classes above the limit, and why.
EXEMPT = {
    # A frozen parameter record, one field per [gps] key the receiver model takes
    # (tests/test_compose.py checks each): split, it would be two records that every
    # caller builds together.
    "GpsConfig": "a flat parameter record",
}


@pytest.mark.parametrize("rel", OURS)
def test_no_class_with_more_than_15_attributes(rel):
    big = [(c.name, len(attributes(c))) for c in ast.walk(tree(rel))
           if isinstance(c, ast.ClassDef) and len(attributes(c)) > 15 and c.name not in EXEMPT]
    assert big == []


# -- the whole project ----------------------------------------------------------------
#: Every package of the project, held to the same limits but for the places below.
PROJECT = HIL.parent
PACKAGES = ("hil", "nmea", "firmware_model")
#: Functions over 60 lines, and why they are better whole.
LONG_FUNCTIONS = {
    ("hil/dynamics/eom.py", "derivative_tuple"):
        "eqs. 3.1-3.19 in the thesis's order, read side by side with its twin in kernel.c, "
        "which tests/dynamics hold to it bit for bit",
    ("firmware_model/listing.py", "parseGPS"):
        "the listing's parseGPS statement by statement (docs/fidelity.md: same names, same order)",
}
#: Modules over 600 lines, and why.
LONG_MODULES = {
    "firmware_model/listing.py": "the listing's firmware mirrored in one file, in the listing's order",
}
#: Classes with more than 15 attributes that are not records, and why.
BIG_CLASSES = {
    ("firmware_model/listing.py", "Firmware"): "the listing's globals, one attribute each, by their listing names",
}


def project_files() -> list[str]:
    return sorted(str(p.relative_to(PROJECT)) for pkg in PACKAGES for p in (PROJECT / pkg).rglob("*.py"))


def is_record(cls: ast.ClassDef) -> bool:
    """A dataclass, NamedTuple or msgspec Struct: it declares data (one field per key,
    column or value), which the attribute count does not measure."""
    names = {ast.unparse(d).split("(")[0] for d in cls.decorator_list} | {ast.unparse(b) for b in cls.bases}
    return bool(names & {"dataclass", "dataclasses.dataclass", "NamedTuple", "typing.NamedTuple", "msgspec.Struct"})


def test_is_record_tells_records_from_classes():
    src = ("@dataclass(frozen=True)\nclass A:\n    x: int\nclass B(NamedTuple):\n    x: int\n"
           "class C(msgspec.Struct):\n    x: int\nclass D:\n    x = 1\n")
    assert [is_record(c) for c in ast.parse(src).body] == [True, True, True, False]


def test_no_import_cycle_anywhere_in_the_project():
    assert cycles(import_graph()) == []


@pytest.mark.parametrize("rel", project_files())
def test_the_project_keeps_the_size_limits(rel):
    text = (PROJECT / rel).read_text()
    module = ast.parse(text, rel)
    long = [f.name for f in ast.walk(module) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
            and f.end_lineno - f.lineno + 1 > 60 and (rel, f.name) not in LONG_FUNCTIONS]
    big = [c.name for c in ast.walk(module) if isinstance(c, ast.ClassDef) and len(attributes(c)) > 15
           and not is_record(c) and (rel, c.name) not in BIG_CLASSES]
    too_long = len(text.splitlines()) > 600 and rel not in LONG_MODULES
    assert (long, big, too_long) == ([], [], False)
