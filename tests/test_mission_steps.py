"""simulate() reads as the mission's steps: set-up, FSM tick, setpoints, compiled chunk, logging, result."""

import ast
from pathlib import Path

MISSION = Path(__file__).resolve().parents[1] / "quadsym" / "missions" / "mission.py"
STEPS = ("_set_up", "_next_stretch", "_belief", "_fsm_tick", "_setpoints", "_start_integrator", "fly", "append",
         "result")


def _function(name):
    tree = ast.parse(MISSION.read_text())
    return next(node for node in tree.body if isinstance(node, ast.FunctionDef) and node.name == name)


def _simulate():
    return _function("simulate")


def test_simulate_calls_each_named_step():
    """simulate() and its stretch function call the steps by name."""
    calls = [node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id
             for name in ("simulate", "_next_stretch") for node in ast.walk(_function(name))
             if isinstance(node, ast.Call) and isinstance(node.func, (ast.Attribute, ast.Name))]
    for step in STEPS:
        assert step in calls, f"simulate() does not call {step}"


def test_simulate_body_is_short():
    """The body (without its docstring) fits on a screen: the work is in the named steps."""
    node = _simulate()
    body = node.body[1:] if isinstance(node.body[0], ast.Expr) else node.body
    lines = body[-1].end_lineno - body[0].lineno + 1
    assert lines <= 30, f"simulate() body is {lines} lines"
    names = {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    assert len(names) <= 14, f"simulate() keeps {len(names)} locals: {sorted(names)}"  # it kept 18 before the split
