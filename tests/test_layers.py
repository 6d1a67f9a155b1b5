"""The dependency direction of docs/architecture.md, checked on the source text.

Every module's imports are read with `ast` (nothing is imported, so a lazy import inside a
function counts as much as one at the top) and each one's layer is compared with what the
importing layer may use: the language at the bottom; the backends and the runtime side by
side on it, neither importing the other; the 2D plant on the runtime; the terminal on top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

LAYERS = {
    "seqplan": "seqplan",
    "runtime": "seqplan.runtime",
    "backends": "seqplan.backends",
    "plant2d": "seqplan.plant2d",
    "tui": "seqplan.tui",
    "smv_templates": "seqplan.smv_templates",
}
"""Folder → the import name it is installed as (pyproject.toml's package-dir)."""

MAY_IMPORT = {
    "seqplan": {"seqplan"},
    "seqplan.smv_templates": {"seqplan", "seqplan.smv_templates"},
    "seqplan.backends": {"seqplan", "seqplan.backends", "seqplan.smv_templates"},
    "seqplan.runtime": {"seqplan", "seqplan.runtime"},
    "seqplan.plant2d": {"seqplan", "seqplan.runtime", "seqplan.plant2d"},
    "seqplan.tui": set(LAYERS.values()),
}
"""Per layer, the layers its modules may import."""

ALSO_MAY_IMPORT = {"seqplan/__main__.py": frozenset({"seqplan.tui"})}
"""`python -m seqplan` hands over to the command line, and does nothing else."""


def layer_of(name: str) -> str | None:
    """The layer a module name belongs to; None for modules outside seqplan."""
    if name != "seqplan" and not name.startswith("seqplan."):
        return None
    return max(
        (layer for layer in LAYERS.values() if name == layer or name.startswith(layer + ".")),
        key=len,
    )


def imported_names(source: str) -> set[str]:
    """Every module name the source imports. `from seqplan import runtime` imports the
    subpackage, so each imported name also counts as `module.name`."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found


def wrong_imports(source: str, layer: str, also: frozenset[str] = frozenset()) -> list[str]:
    """The imports of a module of `layer` that reach a layer it may not use (`also`: layers
    this one module may use besides)."""
    allowed = MAY_IMPORT[layer] | also
    return sorted(
        name
        for name in imported_names(source)
        if (target := layer_of(name)) is not None and target not in allowed
    )


def modules() -> list[tuple[str, str]]:
    """(path from the repository root, layer) of every module; only the modules directly in
    seqplan/ are the language."""
    found = []
    for folder, layer in LAYERS.items():
        where = ROOT / folder
        files = where.glob("*.py") if folder == "seqplan" else where.rglob("*.py")
        found += [(path.relative_to(ROOT).as_posix(), layer) for path in sorted(files)]
    return found


def test_no_layer_imports_one_above_it() -> None:
    found = modules()
    for layer in LAYERS.values():
        assert any(of == layer for _, of in found), f"no modules found for {layer}"
    wrong = [
        f"{path} ({layer}) imports {name}"
        for path, layer in found
        for name in wrong_imports(
            (ROOT / path).read_text(), layer, ALSO_MAY_IMPORT.get(path, frozenset())
        )
    ]
    assert wrong == []


@pytest.mark.parametrize(
    ("layer", "source", "wrong"),
    [
        ("seqplan.runtime", "from seqplan.backends.sat import SatPlanner", "seqplan.backends.sat"),
        ("seqplan.backends", "import seqplan.runtime.tick", "seqplan.runtime.tick"),
        ("seqplan", "from seqplan import tui", "seqplan.tui"),
        ("seqplan", "from seqplan.tui.cli import main", "seqplan.tui.cli"),
        ("seqplan", "def later() -> None:\n    import seqplan.plant2d\n", "seqplan.plant2d"),
        ("seqplan.runtime", "from seqplan.smv_templates import x", "seqplan.smv_templates"),
        ("seqplan.plant2d", "from seqplan.backends import guards", "seqplan.backends"),
        ("seqplan.plant2d", "from seqplan.runtime.tick import tick", None),
        ("seqplan.backends", "from seqplan.model import Model\nimport pysat", None),
        ("seqplan.tui", "import seqplan.backends.sat, seqplan.runtime, seqplan.plant2d", None),
    ],
)
def test_the_check_tells_wrong_imports_from_right_ones(
    layer: str, source: str, wrong: str | None
) -> None:
    found = wrong_imports(source, layer)
    if wrong is None:
        assert found == []
    else:
        assert wrong in found
