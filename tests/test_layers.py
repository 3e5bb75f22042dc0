"""One-way layers: each part of the package imports only parts of lower layers, so no two parts
import each other (the import graph is read from the source, not from what happens to be loaded)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "pvhdet"

# A part may import the parts of the layers before its own; parts of one layer are independent.
LAYERS = [
    {"errors", "atomic", "hardware", "records", "frame_ids", "stage_times", "conf", "resources"},  # conf and resources are files, not code
    {"geometry", "textfile"},
    {"data", "models", "metrics", "tracking"},
    {"simulator", "silhouettes"},
    {"viz"},  # figures of what the parts below make (the domain randomization gallery renders with the simulator)
    {"lit"},
    {"perf"},
    {"commands"},
    {"cli"},
    {"__main__"},
]
LAYER = {part: i for i, parts in enumerate(LAYERS) for part in parts}


def part_imports() -> dict[str, set[str]]:
    """{part: the other parts its modules import}, a part being a top-level module or package."""
    edges: dict[str, set[str]] = {}
    for path in PACKAGE.rglob("*.py"):
        part = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
        if part == "__init__":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module]
                if isinstance(node, ast.ImportFrom) and node.module
                else []
            )
            edges.setdefault(part, set()).update(n.split(".")[1] for n in names if n.startswith("pvhdet.") and n.split(".")[1] != part)
    return edges


def test_every_part_has_a_layer():
    assert set(part_imports()) <= set(LAYER), f"parts without a layer: {set(part_imports()) - set(LAYER)}"


def test_parts_import_only_lower_layers():
    upward = {(a, b) for a, targets in part_imports().items() for b in targets if LAYER[b] >= LAYER[a]}
    assert not upward, f"imports against the layers: {sorted(upward)}"


def test_every_package_states_its_purpose():
    for init in PACKAGE.rglob("__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and doc.strip(), f"{init.relative_to(PACKAGE.parent)} has no purpose docstring"
