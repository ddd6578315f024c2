"""A lower layer never imports a higher one, and no package's imports form a cycle
(DESIGN.md; docs/design.md principle 2, whose list of layers this test reads).

The layers are the groups of principle 2, lowest first: ``a`` → ``b``, ``c`` →
... ; the names in one group share a rank.  A module of ``lama`` is in the
layer of its first name under ``lama`` (``lama.paths.segment`` in ``paths``,
``lama.units`` in ``units``); ``lama/__init__.py`` and ``lama/__main__.py``
stand with the top group.

Imports are read from the source (``ast``), each where it is written:

- *module level*: what runs when the module is imported (including imports
  inside a module-level ``if``/``try``, excluding ``if TYPE_CHECKING:``);
- *deferred*: inside a function or class body's function, or under
  ``TYPE_CHECKING`` -- they run late, or never, so they do not deadlock an
  import, but a cycle they close is still two modules that need each other.

Layers: every import counts, deferred ones too.  Cycles: the module-level
imports of all of ``lama`` form none (so none inside a package);
deferred imports may close a cycle only where :data:`DEFERRED_CYCLES` lists it,
and every listed cycle must still exist (pay the debt, delete the entry).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "lama"
DESIGN = ROOT / "docs" / "design.md"

#: Cycles closed by deferred imports, each as its sorted modules: a debt, with
#: its owner.  The physics backend's controller and holds name the backend's
#: option types under TYPE_CHECKING (lama.sim, being split; reported to it).
DEFERRED_CYCLES: set[tuple[str, ...]] = {
    ("lama.sim.physics.backend", "lama.sim.physics.controller", "lama.sim.physics.holds"),
}


def layer_ranks(text: str) -> dict[str, int]:
    """The ranks principle 2 of docs/design.md gives: ``{layer: rank}``."""
    m = re.search(r"^2\. \*\*Layers import downward only\.\*\*(.*?)\.\s", text, re.S | re.M)
    assert m, "docs/design.md has no principle 2 '**Layers import downward only.**' listing the layers"
    groups = [re.findall(r"`([a-z_]+)`", g) for g in m.group(1).split("→")]
    assert len(groups) > 1 and all(groups), f"expected layers a → b, c → ... in principle 2, found {m.group(1)!r}"
    ranks = {name: rank for rank, group in enumerate(groups) for name in group}
    top = len(groups) - 1
    ranks.update({"__init__": top, "__main__": top})
    return ranks


RANKS = layer_ranks(DESIGN.read_text())


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports(path: Path) -> list[tuple[str, bool]]:
    """(imported ``lama`` module, whether at module level) for every import in
    ``path``; ``from lama.x import y`` names ``lama.x.y`` when that is a module."""
    out: list[tuple[str, bool]] = []

    def names(node) -> list[str]:
        if isinstance(node, ast.Import):
            return [a.name for a in node.names]
        if node.level or not node.module:
            return []
        subs = [f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in MODULES]
        return subs if len(subs) == len(node.names) else subs + [node.module]

    def visit(nodes, top: bool) -> None:
        for node in nodes:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                out.extend((n, top) for n in names(node) if n == "lama" or n.startswith("lama."))
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                visit(ast.iter_child_nodes(node), False)
            elif isinstance(node, ast.If) and _is_type_checking(node.test):
                visit(node.body, False)
                visit(node.orelse, top)
            else:
                visit(ast.iter_child_nodes(node), top)

    visit(ast.parse(path.read_text()).body, True)
    return out


def _graph(module_level_only: bool) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for module, path in MODULES.items():
        for name, top in imports(path):
            if name in MODULES and name != module and (top or not module_level_only):
                graph[module].add(name)
    return graph


def cycles(graph: dict[str, set[str]]) -> set[tuple[str, ...]]:
    """The strongly connected components of more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: set[tuple[str, ...]] = set()

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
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
                found.add(tuple(sorted(comp)))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return found


def test_the_design_page_lists_every_layer_in_the_order_the_code_has():
    assert list(RANKS)[:4] == ["errors", "tolerances", "units", "geometry"]
    missing = sorted({_layer(m) for m in MODULES} - set(RANKS))
    assert not missing, f"layers with no place in docs/design.md principle 2: {', '.join(missing)}"
    listed = sorted(set(RANKS) - {_layer(m) for m in MODULES} - {"__init__", "__main__"})
    assert not listed, f"docs/design.md principle 2 lists layers lama does not have: {', '.join(listed)}"


def test_no_module_imports_a_higher_layer():
    bad = []
    for module, path in sorted(MODULES.items()):
        layer = _layer(module)
        for name, top in imports(path):
            target = _layer(name)
            if name != "lama" and target in RANKS and RANKS[target] > RANKS[layer]:
                where = "" if top else " (deferred)"
                bad.append(f"{module} ({layer}, rank {RANKS[layer]}) imports {name} ({target}, rank {RANKS[target]}){where}")
    assert not bad, "\n".join(bad)


def test_module_level_imports_form_no_cycle():
    found = cycles(_graph(module_level_only=True))
    assert not found, "import cycles at module level:\n" + "\n".join(" <-> ".join(c) for c in sorted(found))


def test_deferred_imports_close_only_the_listed_cycles():
    found = cycles(_graph(module_level_only=False))
    new = found - DEFERRED_CYCLES
    assert not new, "import cycles (counting imports in functions and under TYPE_CHECKING):\n" + "\n".join(
        " <-> ".join(c) for c in sorted(new))
    paid = DEFERRED_CYCLES - found
    assert not paid, "no longer cycles; delete them from DEFERRED_CYCLES:\n" + "\n".join(" <-> ".join(c) for c in sorted(paid))


def test_the_checks_see_a_cycle_and_a_deferred_one(tmp_path):
    """The parser and the search on a made-up package: a -> b at module level, b -> a
    inside a function and c -> a under TYPE_CHECKING."""
    pkg = tmp_path / "lama" / "demo"
    pkg.mkdir(parents=True)
    (pkg / "a.py").write_text("from lama.demo.b import f\n")
    (pkg / "b.py").write_text("def f():\n    from lama.demo import a\n")
    (pkg / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import lama.demo.a\nelse:\n    import lama.units\n")
    assert imports(pkg / "a.py") == [("lama.demo.b", True)]
    assert imports(pkg / "b.py") == [("lama.demo", False)]
    assert imports(pkg / "c.py") == [("lama.demo.a", False), ("lama.units", True)]
    graph = {"lama.demo.a": {"lama.demo.b"}, "lama.demo.b": {"lama.demo.a"}, "lama.demo.c": {"lama.demo.a"}}
    assert cycles(graph) == {("lama.demo.a", "lama.demo.b")}
    assert cycles({"x": {"y"}, "y": {"z"}, "z": set()}) == set()


def test_the_layer_list_is_read_from_principle_two():
    text = "1. **Pure.** x\n2. **Layers import downward only.** `errors`, `units` →\n   `geometry` → `cli`. The rest.\n"
    assert layer_ranks(text) == {"errors": 0, "units": 0, "geometry": 1, "cli": 2, "__init__": 2, "__main__": 2}
