"""A lower layer never imports a higher one (DESIGN.md, docs/design.md principle 2)."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "lama"

#: Layer ranks, lowest first.  A module may import modules of its own rank or lower.
RANKS = {
    "errors": 0, "tolerances": 0, "units": 0,
    "geometry": 1,
    "spatial": 2,
    "constraints": 3,
    "grasp": 4,
    "paths": 5,
    "read": 6,
    "sim": 7,
    "llama": 8,
    "summary": 9, "cli": 9, "__init__": 9, "__main__": 9,
}


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_no_module_imports_a_higher_layer():
    bad = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC.parent).with_suffix("")
        module = ".".join(rel.parts)
        layer = _layer(module) if len(rel.parts) > 1 else "__init__"
        if layer not in RANKS:
            bad.append(f"{module}: layer {layer!r} has no rank in tests/test_layers.py")
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            for name in names:
                if not name.startswith("lama.") or name == "lama":
                    continue
                target = _layer(name)
                if target in RANKS and RANKS[target] > RANKS[layer]:
                    bad.append(f"{module} (rank {RANKS[layer]}) imports {name} (rank {RANKS[target]})")
    assert not bad, "\n".join(bad)
