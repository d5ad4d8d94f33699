"""Notebooks are stored without outputs, reimplement nothing, render equations from the derivations, and run top to bottom."""

import ast
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))

#: The notebooks of issue 6.1; more may be added.
EXPECTED = (
    "00_model_and_frames.ipynb",
    "01_pid_from_backstepping.ipynb",
    "02_gains_poles_steps.ipynb",
    "03_verification.ipynb",
    "04_export_and_sil.ipynb",
    "05_paper_experiments.ipynb",
)

#: Notebooks whose equations are the derivation's: they must render them from quadsym.derivations.
DERIVATION_NOTEBOOKS = ("00_model_and_frames.ipynb", "01_pid_from_backstepping.ipynb")

#: Longest a notebook may take under the test (s): the whole suite must stay well under 15 min on 2 cores.
RUN_TIMEOUT = 300

#: An IPython line or cell magic, or a shell escape (not a continuation line such as ``% (a, b)``).
MAGIC = re.compile(r"^\s*(%{1,2}[A-Za-z]|![A-Za-z./])")


def _code_cells(path):
    return [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


def _python(source):
    """A cell's source without IPython magics and shell escapes, parsed."""
    lines = ["" if MAGIC.match(line) else line for line in source.splitlines()]
    return ast.parse("\n".join(lines))


def test_there_are_notebooks():
    assert NOTEBOOKS
    missing = [name for name in EXPECTED if not (NOTEBOOK_DIR / name).exists()]
    assert not missing, f"missing notebooks: {missing}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3", f"{path.name}: kernel must be python3"
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, f"{path.name}: clear outputs before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_reimplements_nothing(path):
    """No function or class is defined in a notebook: they call the library (plotting and glue only)."""
    for cell in _code_cells(path):
        for node in ast.walk(_python(cell.source)):
            assert not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)), (
                f"{path.name}: a code cell defines a {type(node).__name__} (line {node.lineno}): "
                "put the logic in the library and call it")
        assert not re.search(r"^\s*(def|class)\s", cell.source, re.MULTILINE), f"{path.name}: `def`/`class` in a cell"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_equations_are_rendered_not_typed(path):
    """Every rendered formula is SymPy's LaTeX of a computed expression; markdown holds no display maths."""
    for cell in _code_cells(path):
        for node in ast.walk(_python(cell.source)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "Math":
                assert "latex(" in ast.unparse(node), (
                    f"{path.name}: Math(...) without sp.latex(...) of a computed expression: {ast.unparse(node)[:120]}")
    for cell in nbformat.read(path, as_version=4).cells:
        if cell.cell_type == "markdown":
            assert "$$" not in cell.source and "\\begin{" not in cell.source, (
                f"{path.name}: display maths typed in markdown; render it from quadsym.derivations instead")


@pytest.mark.parametrize("name", DERIVATION_NOTEBOOKS)
def test_derivation_notebooks_use_the_derivations(name):
    """00 and 01 take their equations from quadsym.derivations and render them with Math."""
    sources = "\n".join(c.source for c in _code_cells(NOTEBOOK_DIR / name))
    imported = [node for c in _code_cells(NOTEBOOK_DIR / name) for node in ast.walk(_python(c.source))
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("quadsym.derivations")]
    assert imported, f"{name}: does not import quadsym.derivations"
    assert "Math(" in sources and "sp.latex(" in sources, f"{name}: renders no equation"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_runs_top_to_bottom(path, tmp_path):
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=RUN_TIMEOUT, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    assert not list(tmp_path.iterdir()), f"{path.name}: wrote files into its working directory (use a tempdir)"


def test_make_notebooks_command_writes_executed_html(tmp_path, clean_env):
    """`make notebooks` runs `jupyter nbconvert --to html --execute`: the same on one notebook gives a page with
    its outputs (the stored notebook has none)."""
    import re
    import subprocess
    import sys
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    makefile = (repo / "Makefile").read_text()
    assert re.search(r"^notebooks:", makefile, flags=re.M) and "nbconvert --to html --execute" in makefile
    jupyter = Path(sys.executable).parent / "jupyter"
    done = subprocess.run([str(jupyter), "nbconvert", "--to", "html", "--execute", "--output-dir", str(tmp_path),
                           str(repo / "notebooks" / "00_model_and_frames.ipynb")], capture_output=True, text=True,
                          env=clean_env, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    html = (tmp_path / "00_model_and_frames.html").read_text()
    assert "data:image/png;base64" in html and "jp-OutputArea" in html
