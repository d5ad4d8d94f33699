"""The model (1)-(6): CasADi and SymPy agree, and the physics identities hold."""

import numpy as np
import pytest
import sympy as sp

from quadsym import model_functions
from quadsym.derivations import model as smodel
from quadsym.derivations import paper

S = smodel.symbols()
EXPR = smodel.model_expressions(S)
ETA = [S["phi"], S["theta"], S["psi"]]


def _random_args(rng):
    return {
        "eta": rng.uniform(-1.2, 1.2, 3),
        "w": rng.uniform(-3, 3, 3),
        "tau": rng.uniform(-0.1, 0.1, 3),
        "inertia": rng.uniform(1e-3, 5e-3, 3),
        "U": rng.uniform(-2, 2, 3),
        "mu": rng.uniform(0.5, 10),
        "m": rng.uniform(0.02, 2),
        "g": rng.uniform(9.7, 9.9),
    }


def _sympy_values(a):
    values = dict(zip(ETA, a["eta"]))
    values.update(zip(S["w"], a["w"]))
    values.update(zip(S["tau"], a["tau"]))
    values.update(zip(S["inertia"], a["inertia"]))
    values.update(zip(S["U"], a["U"]))
    values.update({S["mu"]: a["mu"], S["m"]: a["m"], S["g"]: a["g"]})
    return values


@pytest.mark.parametrize(
    "name",
    ["rotation", "euler_rates", "euler_rates_inverse", "rotational", "body_translational", "earth_translational", "force"],
)
def test_casadi_and_sympy_agree(name, rng):
    fn = getattr(model_functions(), name)
    expr = EXPR[name]
    for _ in range(25):
        a = _random_args(rng)
        args = [a[n] for n in fn.name_in()]
        got = np.array(fn(*args)).reshape(expr.shape, order="F")
        want = np.array(expr.evalf(subs=_sympy_values(a)), dtype=float)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13)


def test_rotation_is_special_orthogonal(rng):
    rot = EXPR["rotation"]
    assert sp.simplify(rot.T * rot - sp.eye(3)) == sp.zeros(3, 3)
    assert sp.simplify(rot.det() - 1) == 0
    fn = model_functions().rotation
    for _ in range(50):
        r = np.array(fn(rng.uniform(-np.pi, np.pi, 3)))
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-14)
        assert abs(np.linalg.det(r) - 1) < 1e-14


def test_rotation_is_yaw_pitch_roll_sequence():
    """(4) is Rx(phi) Ry(theta) Rz(psi), the 3-2-1 frame rotation built from elementary ones."""
    phi, theta, psi = ETA
    c, s = sp.cos, sp.sin
    rx = sp.Matrix([[1, 0, 0], [0, c(phi), s(phi)], [0, -s(phi), c(phi)]])
    ry = sp.Matrix([[c(theta), 0, -s(theta)], [0, 1, 0], [s(theta), 0, c(theta)]])
    rz = sp.Matrix([[c(psi), s(psi), 0], [-s(psi), c(psi), 0], [0, 0, 1]])
    assert sp.simplify(rx * ry * rz - EXPR["rotation"]) == sp.zeros(3, 3)


def test_force_is_eq6():
    """F = R^T [0 0 mu]^T equals (6) as printed."""
    phi, theta, psi = ETA
    c, s = sp.cos, sp.sin
    mu = S["mu"]
    printed = sp.Matrix(
        [
            mu * (s(phi) * s(psi) + c(phi) * s(theta) * c(psi)),
            mu * (-s(phi) * c(psi) + c(phi) * s(theta) * s(psi)),
            mu * c(phi) * c(theta),
        ]
    )
    assert sp.simplify(EXPR["force"] - printed) == sp.zeros(3, 1)


def test_euler_rates_satisfy_rotation_identity():
    """S(w) = -R_dot R^T: the body rates of (1) are those the rotation matrix implies."""
    result = smodel.body_rates_from_rotation()
    skew = result["skew"]
    assert sp.simplify(skew + skew.T) == sp.zeros(3, 3)
    assert result["difference"] == sp.zeros(3, 1)


def test_printed_euler_rates_fail_rotation_identity():
    result = smodel.body_rates_from_rotation(paper.euler_rate_matrix_printed)
    diff = result["difference"]
    assert diff[0] == 0 and diff[2] == 0
    t = sp.Symbol("t", real=True)
    phi, theta = (sp.Function(n, real=True)(t) for n in ("phi", "theta"))
    # the printed q is off by theta_dot (cos theta - cos phi)
    assert sp.simplify(diff[1] + theta.diff(t) * (sp.cos(theta) - sp.cos(phi))) == 0


def test_euler_rate_inverse():
    product = EXPR["euler_rates"] * EXPR["euler_rates_inverse"]
    assert sp.simplify(product - sp.eye(3)) == sp.zeros(3, 3)


def _time_derivative(expr, w_dot):
    """d/dt of an expression in (eta, w), with eta_dot = W^-1 w and the given w_dot."""
    eta_dot = EXPR["euler_rates_inverse"] * S["w"]
    total = sp.zeros(*expr.shape)
    for k in range(3):
        total += expr.diff(ETA[k]) * eta_dot[k] + expr.diff(S["w"][k]) * w_dot[k]
    return total


def _angular_momentum_rate(w_dot):
    h = EXPR["rotation"].T * sp.diag(*S["inertia"]) * S["w"]
    return sp.lambdify([ETA, list(S["w"]), list(S["inertia"])], _time_derivative(h, w_dot))


def test_angular_momentum_conserved(rng):
    """With tau = 0 the Earth-frame angular momentum R^T I w is constant (Euler's law)."""
    free = EXPR["rotational"].subs(dict(zip(S["tau"], [0, 0, 0])))
    rate = _angular_momentum_rate(free)
    for _ in range(50):
        inertia = rng.uniform(1e-3, 5e-3, 3)
        h_dot = np.array(rate(rng.uniform(-1.2, 1.2, 3), rng.uniform(-5, 5, 3), inertia), dtype=float)
        assert np.max(np.abs(h_dot)) < 1e-14


def test_printed_rotational_dynamics_break_angular_momentum(rng):
    printed = paper.rotational_dynamics_printed(S["w"], [0, 0, 0], S["inertia"])
    rate = _angular_momentum_rate(printed)
    worst = max(
        np.max(np.abs(np.array(rate(rng.uniform(-1, 1, 3), rng.uniform(-5, 5, 3), [2e-3, 3e-3, 5e-3]), dtype=float)))
        for _ in range(10)
    )
    assert worst > 1e-4


def _earth_acceleration_from_body(u_dot):
    """xi_ddot = d/dt (R^T U), with U_dot from a body-frame model."""
    velocity = EXPR["rotation"].T * S["U"]
    eta_dot = EXPR["euler_rates_inverse"] * S["w"]
    acc = sp.zeros(3, 1)
    for k in range(3):
        acc += velocity.diff(ETA[k]) * eta_dot[k] + velocity.diff(S["U"][k]) * u_dot[k]
    return acc


def test_body_and_earth_translational_dynamics_agree():
    """d/dt (R^T U) with U_dot of (3) equals (5), symbolically."""
    acc = _earth_acceleration_from_body(EXPR["body_translational"])
    assert sp.simplify(acc - EXPR["earth_translational"]) == sp.zeros(3, 1)


def test_printed_body_dynamics_disagree_with_earth_frame(rng):
    printed = paper.body_translational_dynamics_printed(EXPR["rotation"], S["mu"], S["m"], S["g"])
    diff = sp.lambdify(
        [ETA, list(S["w"]), list(S["U"]), S["mu"], S["m"], S["g"]],
        _earth_acceleration_from_body(printed) - EXPR["earth_translational"],
    )
    eta, u = rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)
    assert np.max(np.abs(np.array(diff(eta, [0.0, 0.0, 0.0], u, 4.0, 0.42, 9.81), dtype=float))) < 1e-12
    assert np.max(np.abs(np.array(diff(eta, [0.5, -0.3, 0.2], u, 4.0, 0.42, 9.81), dtype=float))) > 1e-2
