"""Imports run one way: the layers of the README's layout section, checked on the source.

Every ``import`` and ``from ... import`` in ``monorail_sim`` and ``controllers`` (also those
inside functions: a deferred import is an arrow all the same; not those under
``if TYPE_CHECKING:``, which never run) must point to a module of its
own layer or a lower one, and the module graph must have no circle. Controllers are found
at run time through their entry points (``monorail_sim.registry``): no module of the core
names one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Lowest first. A module belongs to the layer of the longest prefix that names it.
LAYERS = (
    ("base", ("monorail_sim", "monorail_sim.params_file", "monorail_sim.yaml_lines",
              "monorail_sim.result", "monorail_sim.progress", "monorail_sim.folder",
              "monorail_sim.engine", "monorail_sim.registry", "monorail_sim.vehicle.names",
              "monorail_sim.params")),
    ("parts", ("monorail_sim.vehicle", "monorail_sim.dampers", "monorail_sim.tires",
               "monorail_sim.track", "monorail_sim.wind", "monorail_sim.contact",
               "monorail_sim.drive", "monorail_sim.suspension", "monorail_sim.tireset",
               "monorail_sim.quarter_car.params", "monorail_sim.quarter_car.road",
               "monorail_sim.world")),
    ("control", ("monorail_sim.control",)),
    ("scenario", ("monorail_sim.scenario",)),
    ("metrics", ("monorail_sim.metrics",)),
    ("models", ("monorail_sim.model", "monorail_sim.full",
                "monorail_sim.reduced", "monorail_sim.quarter_car", "monorail_sim.export",
                "monorail_sim.modes", "monorail_sim.quasistatic", "monorail_sim.models")),
    ("controllers", ("controllers",)),
    ("results", ("monorail_sim.record", "monorail_sim.compare")),
    ("application", ("monorail_sim.run", "monorail_sim.sweep", "monorail_sim.maxspeed",
                     "monorail_sim.bench", "monorail_sim.report", "monorail_sim.study",
                     "monorail_sim.cli", "monorail_sim.__main__")),
)


def _modules() -> dict[str, Path]:
    out = {}
    for package in ("monorail_sim", "controllers"):
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _owner(name: str) -> str | None:
    """The module of ours that ``name`` (a module or a name in one) lives in."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _runtime_nodes(tree: ast.AST):
    """Every node but those under ``if TYPE_CHECKING:`` (type-only imports never run)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if (isinstance(child, ast.If) and isinstance(child.test, ast.Name)
                    and child.test.id == "TYPE_CHECKING"):
                stack.extend(child.orelse)
                continue
            stack.append(child)


def imports(module: str) -> set[str]:
    """The modules of ours that ``module`` imports."""
    path = MODULES[module]
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    out = set()
    for node in _runtime_nodes(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                       for a in node.names]
        else:
            continue
        out.update(o for o in map(_owner, targets) if o and o != module)
    return out


def layer(module: str) -> int:
    best = None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and (best is None or len(p) > best[1]):
                best = (i, len(p))
    if best is None:
        raise AssertionError(f"{module} is in no layer of tests/test_layers.py")
    return best[0]


GRAPH = {m: imports(m) for m in MODULES}


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_down(module):
    up = [f"{o} ({LAYERS[layer(o)][0]})" for o in sorted(GRAPH[module])
          if layer(o) > layer(module)]
    assert not up, f"{module} ({LAYERS[layer(module)][0]}) imports upward: {', '.join(up)}"


def test_no_circles():
    # Tarjan's strongly connected components
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert not circles, f"import circles: {circles}"


def test_the_core_names_no_controller():
    core = [m for m in MODULES if not m.startswith("controllers")]
    named = {m: sorted(o for o in GRAPH[m] if o.startswith("controllers")) for m in core}
    assert not {m: o for m, o in named.items() if o}


def test_a_planted_upward_import_is_found(tmp_path, monkeypatch):
    # the check itself: a parameter module importing the co-simulation is caught
    fake = tmp_path / "fake.py"
    fake.write_text("from monorail_sim.full.cosim import CoSimulation\n")
    monkeypatch.setitem(MODULES, "monorail_sim.vehicle.fake", fake)
    assert imports("monorail_sim.vehicle.fake") == {"monorail_sim.full.cosim"}
    assert layer("monorail_sim.full.cosim") > layer("monorail_sim.vehicle.fake")
