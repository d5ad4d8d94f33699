"""ERRATA.md is generated from derivations/errata.py, and every test it cites exists."""

import ast

import pytest

from quadsym.derivations.errata import ERRATA, render_markdown


def test_errata_file_is_current(repo):
    assert (repo / "ERRATA.md").read_text() == render_markdown(), "run: python -m quadsym.derivations.errata"


def _test_names(path):
    tree = ast.parse(path.read_text())
    return {node.name for node in ast.walk(tree) if isinstance(node, ast.FunctionDef)}


@pytest.mark.parametrize("item", ERRATA, ids=[e.equations for e in ERRATA])
def test_cited_tests_exist(repo, item):
    assert item.tests
    for node in item.tests:
        file, name = node.split("::")
        assert name in _test_names(repo / file), node


def test_required_equations_recorded():
    """The issue names (1), (12), (29)-(30) at least."""
    text = " ".join(e.equations for e in ERRATA)
    for eq in ("(1)", "(12)", "(29)", "(30)"):
        assert eq in text
