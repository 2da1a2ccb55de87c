"""The house's rules, checked on the code: rooms that import downward only, no import cycles, a
small top level, docs whose references resolve, and no file that points outside the repository."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import rbt_arena
from rbt_arena.extras import MissingExtra
from tests.helpers import SOURCES, our_modules

ROOT = Path(__file__).resolve().parents[1]
if not SOURCES:
    pytest.skip("the repository's layout and import graph: no sources beside the tests (a wheel's run)",
                allow_module_level=True)
_spec = importlib.util.spec_from_file_location("import_graph", ROOT / "docs" / "import_graph.py")
assert _spec is not None and _spec.loader is not None
graph_tool = importlib.util.module_from_spec(_spec)
sys.modules["import_graph"] = graph_tool
_spec.loader.exec_module(graph_tool)

GRAPH = graph_tool.module_graph()


def test_no_module_takes_part_in_an_import_cycle():
    """Imports inside functions count: one that only dodges a cycle at import time is still a cycle."""
    assert graph_tool.cycles(GRAPH) == []


def test_every_module_is_in_a_room_and_imports_point_down():
    for module in GRAPH:
        graph_tool.room(module)  # raises for a module in no room
    assert graph_tool.upward(GRAPH) == []


def test_the_layer_check_sees_an_import_that_points_up():
    """The checker itself: a rules module that imported the exact engines would be refused."""
    bad = {**GRAPH, "rbt_arena.rules.game": GRAPH["rbt_arena.rules.game"] | {"rbt_arena.exact.evaluation"}}
    assert graph_tool.upward(bad) == [
        "rbt_arena.rules.game (rbt_arena.rules) imports rbt_arena.exact.evaluation (rbt_arena.exact)"]
    looped = {**GRAPH, "rbt_arena.rules.positions": GRAPH["rbt_arena.rules.positions"] | {"rbt_arena.rules.streams"},
              "rbt_arena.rules.streams": {"rbt_arena.rules.positions"}}
    assert any("rbt_arena.rules.streams" in c for c in graph_tool.cycles(looped))


def test_the_top_level_of_rbt_arena_is_small():
    top = [p.name for p in (ROOT / "rbt_arena").glob("*.py")]
    assert len(top) <= 10, top


def test_the_picture_in_docs_architecture_is_the_code_s():
    doc = (ROOT / "docs" / "architecture.md").read_text()
    start, end = doc.index(graph_tool.BEGIN) + len(graph_tool.BEGIN), doc.index(graph_tool.END)
    assert doc[start:end].strip() == graph_tool.mermaid(GRAPH), "run: python docs/import_graph.py --write"


def test_every_package_is_typed():
    for package in ("rbt_arena", "bots", "tournaments"):
        assert (ROOT / package / "py.typed").is_file()


# --- cross-references --------------------------------------------------------------------

ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc|obj):`~?([^`<]+?)`")
OURS = ("rbt_arena", "bots", "tournaments")


def _resolves(name: str, scopes: list[object]) -> bool:
    """Whether a dotted name is an importable module or an attribute of one (absolute names), or an
    attribute of one of ``scopes`` (names relative to the module or its classes)."""
    name = name.strip().removesuffix("()")
    parts = name.split(".")
    if parts[0] in OURS or parts[0] in ("numpy", "gymnasium", "pettingzoo"):
        for i in range(len(parts), 0, -1):
            try:
                obj: object = importlib.import_module(".".join(parts[:i]))
            except MissingExtra:  # a module about an extra that is not installed: it is there
                return True
            except ImportError:
                continue
            return _has(obj, parts[i:])
        return False
    return any(_has(scope, parts) for scope in scopes)


def _has(obj: object, path: list[str]) -> bool:
    for i, part in enumerate(path):
        fields = getattr(obj, "__dataclass_fields__", {})
        try:
            found = hasattr(obj, part)
        except MissingExtra:  # a package's submodule about an extra that is not installed
            return True
        if not found:
            return i == len(path) - 1 and (part in fields or part in getattr(obj, "__annotations__", {}))
        obj = getattr(obj, part)
    return True


def test_every_cross_reference_in_a_docstring_resolves():
    unresolved = []
    for module in our_modules():
        classes = [c for _, c in inspect.getmembers(module, inspect.isclass)]
        for node in ast.walk(ast.parse(inspect.getsource(module))):
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                doc = ast.get_docstring(node, clean=False)
            elif isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):  # attribute docstrings
                doc = node.value.value if isinstance(node.value.value, str) else None
            else:
                continue
            for target in ROLE.findall(doc or ""):
                if not _resolves(target, [module, *classes]):
                    unresolved.append(f"{module.__name__}: {target}")
    assert unresolved == []


def test_the_reference_checker_sees_a_name_that_does_not_exist():
    assert _resolves("rbt_arena.rules.game.State.move", [])
    assert _resolves("rbt_arena.rules.game.Game.placements", [])  # a dataclass field
    assert _resolves("rbt_arena.rules", [])  # a package is a module
    assert not _resolves("rbt_arena.rules.State", [])
    assert not _resolves("rbt_arena.belief.no_such_module", [])


def _tracked(*suffixes: str) -> list[Path]:
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / n for n in names if n.endswith(suffixes) and (ROOT / n).is_file()]


NAMED = re.compile(r"`((?:rbt_arena|bots|tournaments)(?:\.[A-Za-z_]\w*)+)(?:\([^`]*\))?`")
PATH = re.compile(r"(?<![\w/.-])((?:rbt_arena|bots|tournaments|docs|benchmarks|tests|examples|configs|models)"
                  r"/[\w/.-]*\w)")
NOT_MODULES = {"rbt_arena.bots"}  # the entry-point group of plugin bots


@pytest.mark.parametrize("doc", [p for p in _tracked(".md") if p.name != "CHANGELOG.md"],  # it names old paths
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_module_and_file_a_document_names_exists(doc):
    text = doc.read_text()
    missing = [name for name in NAMED.findall(text) if name not in NOT_MODULES and not _resolves(name, [])]
    missing += [path for path in PATH.findall(text) if "-v0" not in path and not _exists(path)]
    assert missing == []


def _exists(path: str) -> bool:
    """A file of the repository, or a shipped model as ``q=net:model=models/<file>`` names it
    (``rbt_arena.fully_observable.network.load``: ``rbt_arena/models/<file>``)."""
    return (ROOT / path).exists() or path.startswith("models/") and (ROOT / "rbt_arena" / path).exists()


def test_no_file_points_outside_the_repository():
    # The patterns in pieces, so that this file does not match them itself.
    spec = "SP" + "EC"
    outside = re.compile("|".join([r"\.\./" + "shared", "/" + "work/", r"\.\./" + "paper", rf"\b{spec}\b"]))
    found = [str(p.relative_to(ROOT)) for p in _tracked(".py", ".md", ".toml", ".yaml", ".txt", ".json", "run")
             if outside.search(p.read_text(errors="replace"))]
    assert found == []


SITE_PAGES_OF_ROOT_FILES: dict[str, str] = ast.literal_eval(
    re.search(r"^FROM_ROOT = (\{.*\})$", (ROOT / "docs" / "gen_pages.py").read_text(), re.M).group(1))  # type: ignore[union-attr]
"""The site's pages that docs/gen_pages.py makes from root files as the site builds (its FROM_ROOT)."""


def test_every_relative_link_in_the_docs_exists():
    for doc in _tracked(".md"):
        for target in re.findall(r"\]\(([^)#:]+)\)", doc.read_text()):
            if doc.parent == ROOT / "docs" and target in SITE_PAGES_OF_ROOT_FILES:
                target = f"../{SITE_PAGES_OF_ROOT_FILES[target]}"
            if doc.parent == ROOT / "docs" and target.startswith("api/"):
                continue  # the API reference: docs/gen_pages.py makes it as the site builds
            assert (doc.parent / target).exists(), f"{doc.name} links to a missing {target}"


# --- the process's memos -----------------------------------------------------------------

NOT_MEMOS = {
    "tournaments.running.runner._PARENT_ENDS": "the pipes to live workers: state, not a memo",
    "rbt_arena.memo._CLEARERS": "the registry of memos itself",
}


def test_every_module_level_container_that_grows_is_a_registered_memo():
    """A module-level dict or set that starts empty only grows: it must be made by rbt_arena.memo,
    so that memo.clear() forgets it."""
    found = []
    for module in our_modules():
        for node in ast.parse(inspect.getsource(module)).body:
            value = node.value if isinstance(node, (ast.Assign, ast.AnnAssign)) else None
            target = node.targets[0] if isinstance(node, ast.Assign) else getattr(node, "target", None)
            empty = (isinstance(value, ast.Dict) and not value.keys) or (
                isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id in ("dict", "set")
                and not value.args)
            if empty and isinstance(target, ast.Name) and f"{module.__name__}.{target.id}" not in NOT_MEMOS:
                found.append(f"{module.__name__}.{target.id}")
    assert found == []


def test_clearing_the_memos_forgets_everything_and_changes_no_result(tmp_path, monkeypatch):
    import bots
    from rbt_arena import memo
    from rbt_arena.exact.evaluation import evaluate
    from rbt_arena.fully_observable.qvalues import q_table
    from rbt_arena.policies import as_blind_policy
    from rbt_arena.rules.game import Game

    monkeypatch.setenv("RBT_CACHE_DIR", str(tmp_path))
    game = Game(window=(3, 3))

    def results() -> tuple:
        blind = as_blind_policy(bots.load("qmix:opponent_model=bot:minimax"))
        exact = evaluate(blind, bots.load("random"), game).expected_return
        played = [r.moves for r in bots.play_games(bots.load("optimal"), bots.load("minimax"), game, range(20))]
        return exact, played

    before = results()
    assert q_table.cache_info().currsize > 0
    memo.clear()
    assert q_table.cache_info().currsize == 0
    from bots.builtin import belief_bots, belief_options, optimal
    assert not belief_bots._DECISIONS and not optimal._SOLVERS and not belief_options._MODELS
    assert results() == before
    assert {"belief trackers", "optimal solvers", "worker bots", "opponent models"} <= set(memo.names())


def test_the_version_is_written_in_one_place():
    import importlib.metadata

    assert importlib.metadata.version("rbt-arena") == rbt_arena.__version__
    assert "version =" not in (ROOT / "pyproject.toml").read_text().split("[tool.setuptools.dynamic]")[0]
    out = subprocess.run([sys.executable, "-m", "tournaments.cli", "--version"], capture_output=True, text=True)
    assert out.stdout.strip() == f"rbt-arena {rbt_arena.__version__}"
