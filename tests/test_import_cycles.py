"""No import cycles between the modules of the apcs packages: every ``import`` and
``from ... import`` of an apcs module (at the top or inside a function: a deferred import still
ties the two modules together) is an edge, and the graph has no cycle. Parsed with :mod:`ast`,
nothing is imported."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / 'src'


def module_name(path: Path) -> str:
    package_root = path.relative_to(SRC).parts[1:]      # src/<pkg>/<pkg>/... -> <pkg>/...
    parts = list(package_root)
    parts[-1] = parts[-1][:-3]
    if parts[-1] == '__init__':
        parts.pop()
    return '.'.join(parts)


def modules() -> dict[str, Path]:
    found = {}
    for path in SRC.glob('*/*/**/*.py'):
        if path.parts[len(SRC.parts)] == path.parts[len(SRC.parts) + 1]:
            found[module_name(path)] = path
    return found


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    package = name if path.name == '__init__.py' else name.rpartition('.')[0]
    edges = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        targets = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                anchor = package.split('.')
                anchor = anchor[:len(anchor) - node.level + 1]
                base = '.'.join([*anchor, base] if base else anchor)
            targets = [base] + [f'{base}.{alias.name}' for alias in node.names]
        for target in targets:
            while target and target not in known:
                target = target.rpartition('.')[0]
            if target and target != name and not name.startswith(target + '.'):
                edges.add(target)
    return edges


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        stack.pop()
        state[node] = 2
        return None
    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def test_the_finder_sees_a_cycle_through_a_deferred_import():
    assert find_cycle({'a': {'b'}, 'b': {'a'}}) == ['a', 'b', 'a']
    assert find_cycle({'a': {'b'}, 'b': set()}) is None


def test_the_apcs_modules_import_each_other_without_cycles():
    found = modules()
    assert 'apcs_common.lockstep' in found and 'apcs_dynamics.ros.node' in found
    graph = {name: imports_of(name, path, set(found)) for name, path in found.items()}
    assert 'apcs_dynamics.plant' in graph['apcs_dynamics.core']
    assert find_cycle(graph) is None, ' -> '.join(find_cycle(graph))
