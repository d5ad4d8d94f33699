"""What may import what (ARCHITECTURE.md): the library never imports derivations, nor verify but from the CLI,
and imports sympy, control and matplotlib only inside the functions that need them."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HEAVY = {"sympy", "control", "matplotlib", "casadi", "scipy"}


def _imports(path, top_level_only):
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    for node in nodes:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            yield ("." * node.level) + module


@pytest.mark.parametrize("path", sorted((REPO / "quadsym").glob("*.py")), ids=lambda p: p.name)
def test_library_does_not_import_upwards(path):
    forbidden = ["derivations", "quadsym.derivations", ".derivations"]
    if path.name != "cli.py":  # the CLI is the front end of verify too (`quadsym verify`)
        forbidden += ["verify", "quadsym.verify", ".verify"]
    for name in _imports(path, top_level_only=False):
        assert not name.startswith(tuple(forbidden)), f"{path.name} imports {name}"


@pytest.mark.parametrize("path", sorted((REPO / "quadsym").glob("*.py")), ids=lambda p: p.name)
def test_library_imports_heavy_modules_lazily(path):
    for name in _imports(path, top_level_only=True):
        assert name.split(".")[0] not in HEAVY, f"{path.name} imports {name} at module level"


@pytest.mark.parametrize("path", sorted((REPO / "derivations").glob("*.py")), ids=lambda p: p.name)
def test_derivations_do_not_import_verify(path):
    for name in _imports(path, top_level_only=False):
        assert "verify" not in name.split("."), f"{path.name} imports {name}"
