"""The import graph of RBT Arena, read from the code: modules, the rooms they live in, and the
picture in docs/architecture.md.

    python docs/import_graph.py            # print the rooms' graph as a Mermaid block
    python docs/import_graph.py --write    # put it into docs/architecture.md

Every ``import`` counts, those inside functions too. ``tests/test_architecture.py`` checks with it
that no module takes part in an import cycle and that every import points down the layers below.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rbt_arena", "bots", "tournaments")

# The rooms from the bottom up: a module may import from its own room and from rooms lower in its
# package's list; a package may import from the packages before it.
LAYERS: dict[str, list[tuple[str, ...]]] = {
    "rbt_arena": [
        ("rbt_arena.errors", "rbt_arena.memo", "rbt_arena.models"),
        ("rbt_arena.extras",),
        ("rbt_arena.jit", "rbt_arena.cache"),
        ("rbt_arena.rules",),
        ("rbt_arena.policies",),
        ("rbt_arena.fully_observable", "rbt_arena.envs"),
        ("rbt_arena.belief", "rbt_arena.equilibrium"),
        ("rbt_arena.exact",),
        ("rbt_arena.integrations",),
        ("rbt_arena",),
    ],
    "bots": [
        ("bots.isolation.faults",),
        ("bots.base",),
        ("bots.loading",),
        ("bots.builtin", "bots.adapters", "bots.isolation.isolated"),
        ("bots.play",),
        ("bots.table_seats",),
        ("bots.drawn_seats",),
        ("bots.batch",),
        ("bots.single",),
        ("bots.vector",),
        ("bots.vector_sb3",),
        ("bots",),
        ("bots.isolation.host",),
    ],
    "tournaments": [
        ("tournaments.statistics",),
        ("tournaments.storage",),
        ("tournaments.running",),
        ("tournaments.reports",),
        ("tournaments.studies",),
        ("tournaments.server",),
        ("tournaments.config",),
        ("tournaments.tournament",),
        ("tournaments.cli", "tournaments"),
    ],
}


def modules() -> dict[str, Path]:
    """Every module of the three packages (a package's ``__init__`` under the package's name)."""
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


def imports(path: Path, known: Iterable[str]) -> set[str]:
    """The project's modules that the module at ``path`` imports (anywhere in it)."""
    known = set(known)
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{alias.name}" for alias in node.names]
            names = [n if n in known else node.module for n in names]
        else:
            continue
        out |= {n for n in names if n.split(".")[0] in PACKAGES and n in known}
    return out


def module_graph() -> dict[str, set[str]]:
    """Module -> the project's modules it imports."""
    found = modules()
    return {name: imports(path, found) - {name} for name, path in found.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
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
                out.append(sorted(component))

    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def room(module: str) -> str:
    """The room (layer entry) a module belongs to: the longest entry of LAYERS that prefixes it."""
    best = ""
    for layers in LAYERS.values():
        for entry in (e for layer in layers for e in layer):
            if (module == entry or module.startswith(entry + ".")) and len(entry) > len(best):
                best = entry
    if not best:
        raise ValueError(f"module {module} is in no room of docs/import_graph.py's LAYERS")
    return best


def rank(entry: str) -> tuple[int, int]:
    """(package, layer) of a room: imports may only go to a rank at or below their own."""
    for p, layers in enumerate(LAYERS.values()):
        for r, layer in enumerate(layers):
            if entry in layer:
                return p, r
    raise ValueError(entry)


def upward(graph: dict[str, set[str]]) -> list[str]:
    """Every import that points up the layers (or sideways into a room of the same layer)."""
    bad = []
    for a, deps in sorted(graph.items()):
        for b in sorted(deps):
            ra, rb = room(a), room(b)
            if ra != rb and rank(rb) >= rank(ra):
                bad.append(f"{a} ({ra}) imports {b} ({rb})")
    return bad


def room_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """Room -> rooms it imports from, transitively reduced (an arrow that a path of others also
    gives is left out, so the picture shows the layers)."""
    edges: dict[str, set[str]] = {room(m): set() for m in graph}
    for a, deps in graph.items():
        edges[room(a)] |= {room(b) for b in deps if room(b) != room(a)}

    def reach(start: str, skip: tuple[str, str]) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            v = todo.pop()
            for w in edges[v]:
                if (v, w) != skip and w not in seen:
                    seen.add(w)
                    todo.append(w)
        return seen

    return {a: {b for b in deps if b not in reach(a, (a, b))} for a, deps in edges.items()}


def mermaid(graph: dict[str, set[str]]) -> str:
    """The rooms' graph as a Mermaid flowchart, one subgraph per package, arrows pointing down."""
    reduced = room_graph(graph)
    node = {r: re.sub(r"\W", "_", r) for r in reduced}
    lines = ["```mermaid", "flowchart TB"]
    for package, layers in LAYERS.items():
        lines.append(f"  subgraph {package}_pkg[{package}]")
        for layer in reversed(layers):
            for entry in layer:
                if entry in reduced:
                    count = sum(1 for m in graph if room(m) == entry)
                    label = f"{package}/__init__.py" if entry == package else entry.removeprefix(package + ".")
                    lines.append(f"    {node[entry]}[\"{label}\"]" if count == 1 else
                                 f"    {node[entry]}[\"{label}/ ({count} modules)\"]")
        lines.append("  end")
    for a in sorted(reduced):
        for b in sorted(reduced[a]):
            lines.append(f"  {node[a]} --> {node[b]}")
    lines.append("```")
    return "\n".join(lines)


BEGIN, END = "<!-- import graph: begin (docs/import_graph.py --write) -->", "<!-- import graph: end -->"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="replace the picture in docs/architecture.md")
    args = parser.parse_args()
    picture = mermaid(module_graph())
    if not args.write:
        print(picture)
        return
    doc = ROOT / "docs" / "architecture.md"
    text = doc.read_text()
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    doc.write_text(text[:start] + "\n" + picture + "\n" + text[end:])
    print(f"wrote the import graph into {doc}")


if __name__ == "__main__":
    main()
