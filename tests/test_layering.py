"""What may import what (ARCHITECTURE.md): rooms in the order of the flow, no upward import, no cycle,
heavy modules imported lazily, and ARCHITECTURE.md's tree equal to the files git tracks."""

import ast
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HEAVY = {"sympy", "control", "matplotlib", "casadi", "scipy", "pyulog", "pandas", "pyarrow", "dask", "distributed",
         "rotorpy", "tqdm", "rich"}

#: The rooms of quadsym in the order of the flow: a room may import the rooms of a lower rank only
#: (and itself). Rooms of one rank are peers and do not import each other. Rooms listed here that
#: have no folder yet are where the open issues' work lands.
RANK = {
    "common": 0,
    "design": 1,
    "laws": 2,
    "sim": 3,
    "linear": 4,
    "export": 4,
    "missions": 5,
    "controller": 5,
    "outputs": 6,
    "identify": 6,
    "experiments": 7,
    "campaign": 7,
    "verify": 8,
    "tune": 9,
    "integrations": 9,
    "report": 9,
    "cli": 10,
}
#: derivations (SymPy) sit beside the laws: they may import common, design and laws, and only verify
#: imports them.
DERIVATIONS_MAY_IMPORT = {"common", "design", "laws", "derivations"}
DERIVATIONS_IMPORTED_BY = {"verify", "derivations"}


def _module_name(path):
    rel = path.relative_to(REPO).with_suffix("")
    parts = list(rel.parts)
    if parts[0] in ("verify", "derivations"):
        parts = ["quadsym"] + parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _library_files():
    files = sorted((REPO / "quadsym").rglob("*.py"))
    files += sorted((REPO / "verify").glob("*.py")) + sorted((REPO / "derivations").glob("*.py"))
    return files


MODULES = {_module_name(p): p for p in _library_files()}


def _imports(path, top_level_only=False):
    """Absolute names of the modules ``path`` imports (relative imports resolved)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    for node in nodes:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")
                parent = parent[:len(parent) - (node.level - 1)]
                base = ".".join(parent + ([base] if base else []))
            for alias in node.names:
                full = f"{base}.{alias.name}"
                yield full if full in MODULES else base


def _room(module):
    parts = module.split(".")
    if parts[0] != "quadsym":
        return None
    if len(parts) == 1:
        return "facade"
    return parts[1] if parts[1] in RANK or parts[1] == "derivations" else "facade-module"


ROOM_FILES = [p for p in _library_files() if p.relative_to(REPO).parts[0] != "quadsym" or len(p.relative_to(REPO).parts) > 2]


@pytest.mark.parametrize("path", ROOM_FILES, ids=lambda p: str(p.relative_to(REPO)))
def test_no_upward_import(path):
    here = _room(_module_name(path))
    for name in _imports(path):
        there = _room(name)
        if there is None:
            continue
        assert there not in ("facade", "facade-module"), (
            f"{path.relative_to(REPO)} imports {name}: a room imports rooms, never the quadsym facade")
        if there == "derivations":
            assert here in DERIVATIONS_IMPORTED_BY, f"{path.relative_to(REPO)} imports {name}"
            continue
        if here == "derivations":
            assert there in DERIVATIONS_MAY_IMPORT, f"{path.relative_to(REPO)} imports {name}"
            continue
        assert there == here or RANK[there] < RANK[here], (
            f"{path.relative_to(REPO)} ({here}, rank {RANK[here]}) imports {name} ({there}, rank {RANK[there]})")


def _cycles(graph):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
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
                cycles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def test_no_import_cycle():
    graph = {m: {n for n in _imports(p) if n in MODULES and n != m} for m, p in MODULES.items()}
    assert not _cycles(graph), f"import cycles: {_cycles(graph)}"


def test_cycle_check_is_live():
    """The check above finds a cycle through three modules, and none in a chain."""
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


@pytest.mark.parametrize("path", sorted((REPO / "quadsym").rglob("*.py")), ids=lambda p: str(p.relative_to(REPO)))
def test_library_imports_heavy_modules_lazily(path):
    for name in _imports(path, top_level_only=True):
        assert name.split(".")[0] not in HEAVY, f"{path.relative_to(REPO)} imports {name} at module level"


@pytest.mark.parametrize("room", sorted(p.parent.name for p in (REPO / "quadsym").glob("*/__init__.py")))
def test_each_room_is_ranked_and_says_what_it_holds(room):
    assert room in RANK, f"quadsym/{room}/ is not a room of ARCHITECTURE.md (add it to RANK and the document)"
    doc = ast.get_docstring(ast.parse((REPO / "quadsym" / room / "__init__.py").read_text()))
    assert doc, f"quadsym/{room}/__init__.py has no docstring"
    assert "import" in doc, f"quadsym/{room}/__init__.py does not say what the room may import"


def test_architecture_tree_is_git_ls_files():
    text = (REPO / "ARCHITECTURE.md").read_text()
    block = text.split("## The tree", 1)[1].split("```", 2)[1]
    listed = set()
    stack = []
    for line in block.splitlines():
        entry = line.split("#", 1)[0].rstrip()
        if not entry.strip():
            continue
        depth = (len(entry) - len(entry.lstrip())) // 2
        name = entry.strip()
        stack = stack[:depth] + [name.rstrip("/")]
        if not name.endswith("/"):
            listed.add("/".join(stack))
    tracked = subprocess.run(["git", "ls-files", "quadsym"], cwd=REPO, capture_output=True, text=True, check=True)
    files = {line for line in tracked.stdout.splitlines() if line}
    if not files:
        pytest.skip("not a git checkout")
    assert listed == files, f"missing from ARCHITECTURE.md: {sorted(files - listed)}; " \
                            f"not tracked: {sorted(listed - files)}"


@pytest.mark.parametrize("path", sorted((REPO / "derivations").glob("*.py")), ids=lambda p: p.name)
def test_derivations_do_not_import_verify(path):
    for name in _imports(path):
        assert "verify" not in name.split("."), f"{path.name} imports {name}"
