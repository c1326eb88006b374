"""The package's layout: imports run one way, down the layers of the README's package map, and no module
imports itself back through others (no import cycles).

The layer order is written once, in the README's "For developers" section (the block after ``<!-- layers -->``);
:func:`readme_layers` reads it. Every import counts, at module level and inside functions alike (a lazy import is still a dependency);
only imports under ``if TYPE_CHECKING:`` are left out, since they never run. ``from P import name`` depends
on the module ``P.name`` when there is one, otherwise on ``P`` itself.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "ffsr_pin"
README = ROOT / "README.md"
LAYERS_MARKER = "<!-- layers -->"


def module_names(root: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package at ``root``."""
    names = {}
    for file in root.rglob("*.py"):
        parts = list(file.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(parts)] = file
    return names


def _runtime_imports(tree: ast.AST):
    """Import nodes of ``tree``, skipping the bodies of ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports."""
    modules = module_names(root)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, file in modules.items():
        is_package = file.name == "__init__.py"
        for node in _runtime_imports(ast.parse(file.read_text(), str(file))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                base = node.module or ""
                if node.level:
                    anchor = name.split(".") if is_package else name.split(".")[:-1]
                    anchor = anchor[: len(anchor) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [
                    f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def readme_layers(readme: Path = README) -> list[list[str]]:
    """The layers of the README's map, top first: one row of package names each (the fenced block that follows
    ``<!-- layers -->``). ``__init__`` names the package's own ``__init__``."""
    lines = readme.read_text(encoding="utf-8").splitlines()
    start = lines.index(LAYERS_MARKER) + 1
    while not lines[start].startswith("```"):
        start += 1
    rows = []
    for line in lines[start + 1 :]:
        if line.startswith("```"):
            return rows
        rows.append(line.split())
    raise AssertionError(f"{readme}: the layers block after {LAYERS_MARKER} is not closed")


def package_of(module: str) -> str:
    """The top-level package or module of a dotted name (``ffsr_pin.model.robot`` -> ``model``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def upward_imports(graph: dict[str, set[str]], layers: list[list[str]]) -> list[str]:
    """Imports of a package on the same layer or on a layer above its own, as "module -> module" lines."""
    row = {name: i for i, names in enumerate(layers) for name in names}
    found = []
    for module in sorted(graph):
        for target in sorted(graph[module]):
            a, b = package_of(module), package_of(target)
            if a != b and row[b] <= row[a]:
                found.append(f"{module} -> {target} ({a} is on layer {row[a]}, {b} on layer {row[b]})")
    return found


def test_every_package_is_on_exactly_one_layer_of_the_readme():
    layers = readme_layers()
    named = [name for names in layers for name in names]
    assert len(named) == len(set(named)), f"named twice in the README's layers: {named}"
    packages = {package_of(m) for m in module_names(PACKAGE)}
    assert set(named) == packages, (
        f"missing from the README's layers: {sorted(packages - set(named))}; "
        f"not in the package: {sorted(set(named) - packages)}"
    )


def test_imports_run_down_the_layers():
    """Function-level (lazy) imports included; only ``if TYPE_CHECKING:`` imports are left out."""
    found = upward_imports(import_graph(PACKAGE), readme_layers())
    assert not found, "imports up or across a layer:\n" + "\n".join(found)


def test_an_upward_import_is_found_also_in_a_function(tmp_path):
    """The check itself: a lazy import of a higher layer, or of a sibling on the same layer, is reported."""
    package = tmp_path / "pkg"
    for sub in ("top", "left", "right", "low"):
        (package / sub).mkdir(parents=True)
        (package / sub / "__init__.py").write_text("")
    (package / "__init__.py").write_text("")
    (package / "top" / "a.py").write_text("from pkg.low import x\n")
    (package / "left" / "b.py").write_text("def f():\n    from pkg.top import a\n")
    (package / "right" / "c.py").write_text("from pkg.left import b\n")
    (package / "low" / "x.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.top import a\n"
    )
    readme = tmp_path / "README.md"
    readme.write_text(f"# map\n\n{LAYERS_MARKER}\n\n```text\ntop\nleft right\nlow __init__\n```\n")
    layers = readme_layers(readme)
    assert layers == [["top"], ["left", "right"], ["low", "__init__"]]
    found = upward_imports(import_graph(package), layers)
    assert [line.split(" (")[0] for line in found] == ["pkg.left.b -> pkg.top.a", "pkg.right.c -> pkg.left.b"]


def test_the_package_has_no_import_cycle():
    found = cycles(import_graph(PACKAGE))
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_a_cycle_is_found_also_through_a_function_level_import(tmp_path):
    """The check itself: a lazy import that closes a circle is a cycle; one under TYPE_CHECKING is not."""
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text("from pkg.sub.b import B\n")
    (package / "a.py").write_text("from pkg.sub import b\n")
    (package / "sub" / "b.py").write_text("B = 1\n\ndef f():\n    from pkg import a\n")
    (package / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import a\n")
    (package / "d.py").write_text("from . import c\n")
    graph = import_graph(package)
    assert cycles(graph) == [["pkg.a", "pkg.sub.b"]]
    assert graph["pkg.c"] == set() and graph["pkg.d"] == {"pkg.c"}


def test_at_most_twelve_modules_sit_at_the_top_of_the_package():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= 12, top


MAX_MODULE_LINES = 500
"""One concept per module: a module longer than this is split (the project's rule; the engine's integrator grew to
519 lines once and was split)."""


def test_no_module_is_longer_than_the_rule():
    long = {
        str(file.relative_to(ROOT)): lines
        for file in sorted(PACKAGE.rglob("*.py"))
        if (lines := len(file.read_text().splitlines())) > MAX_MODULE_LINES
    }
    assert long == {}
