"""The layers of robokin: which package may import which (docs/DEVELOPING.md).

Every module's imports are read from its syntax tree, imports inside
functions (lazy imports) included, without importing anything.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "robokin"
#: Packages robokin.kinematics must not import (they are built on top of it).
ABOVE_KINEMATICS = ("ik", "analysis", "calibration", "viewer", "parallel", "cli", "robot")
#: The bottom layer: data, descriptions and small helpers (they may import each other).
BASE = {
    "robokin.cachedirs",
    "robokin.catalog",
    "robokin.description",
    "robokin.dh",
    "robokin.errors",
    "robokin.extract",
    "robokin.jit",
    "robokin.kernel_arrays",
    "robokin.kernel_cache",
    "robokin.kernel_sources",
    "robokin.limits",
    "robokin.names",
    "robokin.notes",
    "robokin.outputs",
    "robokin.plotting",
    "robokin.registry",
    "robokin.robots_by_name",
    "robokin.sources",
    "robokin.spatial",
    "robokin.stops",
    "robokin.textfile",
}
#: The layers, lowest first (docs/DEVELOPING.md draws them). Above the bottom
#: layer a package imports only itself and packages of lower layers: two
#: packages on one layer (ik and parallel; calibration and analysis) are
#: siblings that never import each other.
LAYERS = (
    BASE,
    {"robokin.kinematics"},
    {"robokin.ik", "robokin.parallel"},
    {"robokin.calibration", "robokin.analysis"},
    {"robokin.viewer"},
    {"robokin.export"},
    {"robokin.robot"},
    {"robokin"},
    {"robokin.precompile"},
    {"robokin.cli"},
)
#: Known exceptions (module -> package it may import against the layers), each with its reason.
EXCEPTIONS = {
    # the IK section of ``robokin demo`` times robot.ik_batch / ik_all through the facade
    ("robokin.ik.demo", "robokin"): "the demo section loads robots through robokin.load",
}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def imports_of(path: Path, name: str, known: set[str]) -> set[str]:
    """robokin modules imported anywhere in ``path`` (``name`` is its module name)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                head = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*head, *([base] if base else [])])
            targets = [f"{base}.{alias.name}" for alias in node.names]
            targets = [t if t in known else base for t in targets]
        else:
            continue
        out.update(t for t in targets if t == "robokin" or t.startswith("robokin."))
    return {t for t in out if t in known} - {name}


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {name: imports_of(path, name, known) for name, path in mods.items()}


def package_of(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2])


def strongly_connected(g: dict[str, set[str]]) -> list[set[str]]:
    """Tarjan's components, iteratively (no recursion limit)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = 0
    for start in g:
        if start in index:
            continue
        work = [(start, iter(sorted(g[start])))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        top = stack.pop()
                        on_stack.discard(top)
                        component.add(top)
                        if top == node:
                            break
                    out.append(component)
            elif child not in index:
                index[child] = low[child] = counter
                counter += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(g[child]))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return out


@pytest.mark.slow
def test_kinematics_imports_no_layer_above_it():
    bad = sorted(
        f"{name} imports {target}"
        for name, targets in graph().items()
        if package_of(name) == "robokin.kinematics"
        for target in targets
        if package_of(target) in {f"robokin.{p}" for p in ABOVE_KINEMATICS}
    )
    assert not bad, "\n".join(bad)


@pytest.mark.slow
def test_no_import_cycle_spans_two_packages():
    g = graph()
    bad = []
    for component in strongly_connected(g):
        packages = {package_of(m) for m in component}
        if len(packages) > 1:
            bad.append(f"{sorted(packages)}: {', '.join(sorted(component))}")
    assert not bad, "\n".join(bad)


def test_the_checks_see_lazy_imports_and_cycles(tmp_path):
    """The graph reader finds a function-level import; the cycle finder finds a 3-cycle."""
    path = tmp_path / "mod.py"
    path.write_text("def f():\n    from robokin.ik import solve\n")
    assert imports_of(path, "robokin.kinematics.mod", set(modules())) == {"robokin.ik.solve"}
    components = strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}})
    assert {"a", "b", "c"} in components


def layer_of(package: str) -> int:
    found = [k for k, layer in enumerate(LAYERS) if package in layer]
    assert found, f"{package} is on no layer of tests/test_layers.py: add it to LAYERS"
    return found[0]


def layer_violations(g: dict[str, set[str]]) -> list[str]:
    """Imports of a package of a higher layer, or of a sibling above the bottom layer."""
    bad = []
    for name, targets in sorted(g.items()):
        own = package_of(name)
        here = layer_of(own)
        for target in sorted(targets):
            other = package_of(target)
            there = layer_of(other)
            if other == own or there < here or (here == there == 0):
                continue
            if (name, other) not in EXCEPTIONS:
                bad.append(f"{name} imports {target} (layer {there} from layer {here})")
    return bad


@pytest.mark.slow
def test_every_package_imports_only_lower_layers():
    bad = layer_violations(graph())
    assert not bad, "\n".join(bad)


def test_the_layer_check_sees_siblings_and_upward_imports():
    """analysis -> calibration (siblings) and kinematics -> ik (upward) are caught; down is not."""
    g = {
        "robokin.analysis.accuracy": {"robokin.calibration.model", "robokin.kinematics.tree"},
        "robokin.kinematics.tree": {"robokin.ik.solve", "robokin.spatial"},
        "robokin.spatial": {"robokin.errors"},
    }
    assert layer_violations(g) == [
        "robokin.analysis.accuracy imports robokin.calibration.model (layer 3 from layer 3)",
        "robokin.kinematics.tree imports robokin.ik.solve (layer 2 from layer 1)",
    ]
