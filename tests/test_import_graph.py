"""The package's import graph: no circles, and no module imports one of a higher layer.

Every module under drumlmp/ is parsed with ast (nothing is imported); every ``import`` and
``from ... import`` counts, also those inside functions, which is where a circle hides, and
those under ``if TYPE_CHECKING:``: they never run, but a type-only import is a dependence all
the same (the module's meaning refers to the other one), so it too must point downward.
``from drumlmp.x import y`` is an edge to ``drumlmp.x.y`` when that is a module, else to
``drumlmp.x``.

Layers, lowest first: a module may import its own layer and the ones below. The analysis is
a branch of its own: it may import only the base modules, drumlmp.rundir and itself.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

pytestmark = pytest.mark.unit

PACKAGE = Path(__file__).resolve().parents[1] / "drumlmp"

LAYERS: list[tuple[str, ...]] = [
    # base: no drumlmp imports but each other
    ("drumlmp", "drumlmp.errors", "drumlmp.jsonfiles", "drumlmp.plugin_path",
     "drumlmp.lammps_env", "drumlmp.lammps_log", "drumlmp.data", "drumlmp.benchstats"),
    ("drumlmp.rundir", "drumlmp.arguments"),
    # the scene's rules use physics's stability bound and step counts, so it sits below the
    # scene; it reads a scene through its own protocol (physics.SceneLike)
    ("drumlmp.physics",),
    ("drumlmp.scene", "drumlmp.presets"),
    ("drumlmp.packing", "drumlmp.plugin", "drumlmp.accuracy", "drumlmp.deck",
     "drumlmp.deck_rules", "drumlmp.warmstart"),
    ("drumlmp.render",),
    ("drumlmp.runner", "drumlmp.equilibration", "drumlmp.resume", "drumlmp.engines",
     "drumlmp.engines.liggghts"),
    ("drumlmp.campaign",),
    ("drumlmp.slurm",),
    ("drumlmp.campaign_cli", "drumlmp.estimate", "drumlmp.demo"),
    ("drumlmp.cli",),
]
ANALYSIS = "drumlmp.analysis"
ANALYSIS_MAY_IMPORT = {"drumlmp", "drumlmp.errors", "drumlmp.jsonfiles", "drumlmp.rundir"}
LAYER_OF_ANALYSIS = 1  # what may import it: the layers above rundir


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def all_modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_only(node: ast.AST) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports_of(name: str, path: Path, modules: set[str], *, type_only: bool = True
               ) -> set[str]:
    """The drumlmp modules that ``name`` (at ``path``) imports, anywhere in its body; with
    ``type_only`` False, without the imports under ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    is_package = path.name == "__init__.py"
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if not type_only and isinstance(node, ast.If) and _type_checking_only(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            for alias in node.names:
                found.add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".") if is_package else name.split(".")[:-1]
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.add(sub if sub in modules else target)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return {m for m in found if m in modules and m != name}


def import_graph(*, type_only: bool = True) -> dict[str, set[str]]:
    """Module -> the modules it imports (type-only imports included unless ``type_only`` is
    False)."""
    modules = all_modules()
    names = set(modules)
    return {name: imports_of(name, path, names, type_only=type_only)
            for name, path in modules.items()}


def layer_of(module: str) -> int | None:
    if module == ANALYSIS or module.startswith(ANALYSIS + "."):
        return LAYER_OF_ANALYSIS
    for i, layer in enumerate(LAYERS):
        if module in layer:
            return i
    return None


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def strongconnect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strongconnect(w)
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
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return out


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    bad = []
    for module, targets in sorted(graph.items()):
        mine = layer_of(module)
        in_analysis = mine == LAYER_OF_ANALYSIS and module.startswith(ANALYSIS)
        for target in sorted(targets):
            if in_analysis:
                if not (target in ANALYSIS_MAY_IMPORT or target == ANALYSIS
                        or target.startswith(ANALYSIS + ".")):
                    bad.append(f"{module} -> {target} (the analysis imports only "
                               f"{', '.join(sorted(ANALYSIS_MAY_IMPORT))})")
            elif mine is not None and (theirs := layer_of(target)) is not None and theirs > mine:
                bad.append(f"{module} (layer {mine}) -> {target} (layer {theirs})")
    return bad


def test_every_module_has_a_layer():
    missing = [m for m in import_graph() if layer_of(m) is None]
    assert not missing, f"add these modules to LAYERS in {__file__}: {missing}"


def test_no_circles():
    found = cycles(import_graph())
    assert not found, f"import circles: {found}"


def test_no_upward_imports():
    bad = upward_imports(import_graph())
    assert not bad, "imports from a lower layer to a higher one:\n" + "\n".join(bad)


def test_the_walker_sees_imports_inside_functions_and_type_only_ones(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import b\n"
                    "def f():\n    from a import x\n    import c.d\n")
    assert imports_of("m", path, {"a", "a.x", "b", "c.d"}) == {"a.x", "b", "c.d"}
    assert imports_of("m", path, {"a", "a.x", "b", "c.d"}, type_only=False) == {"a.x", "c.d"}


@pytest.mark.parametrize("guard", ["from typing import TYPE_CHECKING\nif TYPE_CHECKING:",
                                   "import typing\nif typing.TYPE_CHECKING:"])
def test_an_upward_type_only_import_is_refused(tmp_path, guard):
    """physics as it was (Scene imported for its annotations only) fails the layer check."""
    path = tmp_path / "physics.py"
    path.write_text(f"{guard}\n    from drumlmp.scene import Scene\n\n"
                    "def steps(scene: Scene) -> int:\n    return 0\n")
    modules = set(all_modules())
    graph = {"drumlmp.physics": imports_of("drumlmp.physics", path, modules)}
    assert upward_imports(graph) == ["drumlmp.physics (layer 2) -> drumlmp.scene (layer 3)"]
    runtime = {"drumlmp.physics": imports_of("drumlmp.physics", path, modules, type_only=False)}
    assert upward_imports(runtime) == []  # what the test saw before type-only imports counted


def test_the_package_has_no_type_only_import_that_points_upward():
    everything, runtime = import_graph(), import_graph(type_only=False)
    type_only = {m: everything[m] - runtime[m] for m in everything}
    assert not upward_imports(type_only) and not cycles(everything)


if __name__ == "__main__":  # counts for the record: python tests/test_import_graph.py
    g = import_graph()
    runtime = import_graph(type_only=False)
    found = cycles(g)
    bad = upward_imports(g)
    print(f"modules {len(g)}, edges {sum(map(len, g.values()))} (of which type-only "
          f"{sum(len(g[m] - runtime[m]) for m in g)}), circles (strongly connected components) "
          f"{len(found)}, upward imports {len(bad)} (type-only imports included)")
    for c in found:
        print("circle:", " ".join(c))
    for b in bad:
        print("upward:", b)
