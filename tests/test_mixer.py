"""The rotor mixer (39)-(45): exact inverse, linear mixer to first order, hover speed, units."""

import math
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from quadsym.laws import mixer as mixers
from quadsym.laws import rotors
from quadsym import preset, preset_names
from quadsym.laws.backend import casadi_ops, sympy_ops
from quadsym.derivations import mixer as smix

#: Plain floating-point ops, enough for rotor_wrench, linear_mixer and hover_rotor_speed.
NUMERIC = SimpleNamespace(name="numpy", sqrt=math.sqrt, column=lambda items: np.array([float(v) for v in items]))

#: Rotor layout of the "+" frame (quadsym.laws.rotors' docstring), z up: positions / l and
#: spin direction seen from above (+1 counter-clockwise, -1 clockwise).
POSITIONS = [(1, 0, 0), (0, -1, 0), (-1, 0, 0), (0, 1, 0)]
SPIN = [-1, +1, -1, +1]


def _physical_allocation(l, t, d):
    """[mu, tau] per unit Omega_i^2 from r x f and the rotors' reaction torques (Newton's third law)."""
    columns = []
    for (x, y, z), spin in zip(POSITIONS, SPIN):
        force = sp.Matrix([0, 0, t])
        torque = sp.Matrix([l * x, l * y, l * z]).cross(force)
        # the air's drag torque on a rotor opposes its spin; the motor balances it and
        # the frame feels the opposite: -spin * d about z
        torque += sp.Matrix([0, 0, -spin * d])
        columns.append(sp.Matrix([t, *torque]))
    return sp.Matrix.hstack(*columns)


def _wrench(omega, v):
    mu, tau = rotors.rotor_wrench(NUMERIC, omega, v.arm_length, v.thrust_factor, v.drag_factor)
    return np.array([mu, *tau])


def test_allocation_matrix_is_rigid_body_physics():
    """The Jacobian of (39)-(40) w.r.t. Omega_i^2 equals the sum of r_i x f_i and the rotors' reactions."""
    s = smix.mixer_symbols()
    derived = smix.allocation_matrix()
    assert sp.simplify(derived - _physical_allocation(s["l"], s["t"], s["d"])) == sp.zeros(4, 4)
    assert sp.simplify(derived.det()) != 0


def test_exact_mixer_reproduces_thrust_and_torques(rng):
    """rotor_wrench(sqrt(exact_mixer(mu, tau))) = (mu, tau) in CasADi, where all squares are positive."""
    ops = casadi_ops()
    mu, l, t, d = (ca.SX.sym(n) for n in ("mu", "l", "t", "d"))
    tau = ca.SX.sym("tau", 3)
    squares = mixers.exact_mixer(ops, mu, tau, l, t, d)
    got_mu, got_tau = rotors.rotor_wrench(ops, ca.sqrt(squares), l, t, d)
    f = ca.Function("round_trip", [mu, tau, l, t, d], [ca.vertcat(got_mu, got_tau), squares])

    checked = 0
    for name in preset_names():
        v = preset(name).vehicle
        n = 400
        thrust = v.mass * v.gravity * rng.uniform(0.3, 2.0, n)
        sign = rng.choice([-1.0, 1.0], (3, n))
        size = rng.uniform(0.05, 1.5, (3, n))  # bounded away from 0: relative error is meaningful
        torques = sign * size * np.array([[v.arm_length], [v.arm_length], [v.drag_factor / v.thrust_factor]]) * thrust / 4
        wrench, sq = f.map(n)(thrust, torques, v.arm_length, v.thrust_factor, v.drag_factor)
        wrench, sq = np.array(wrench), np.array(sq)
        demand = np.vstack([thrust, torques])
        ok = np.all(sq > 0, axis=0)
        assert 50 < ok.sum() < n  # some demands are unreachable (negative squares), most are not
        relative = np.abs(wrench[:, ok] - demand[:, ok]) / np.abs(demand[:, ok])
        assert relative.max() < 1e-12
        checked += ok.sum()
    assert checked > 100


def test_exact_mixer_is_the_derived_inverse():
    """SymPy: A^-1 [mu, tau] by LU solve equals exact_mixer, and A exact_mixer(mu, tau) = (mu, tau)."""
    check = smix.exact_mixer_check()
    assert check["difference"] == sp.zeros(4, 1)
    s = check["symbols"]
    forward = _physical_allocation(s["l"], s["t"], s["d"]) * check["mixer"]
    assert sp.simplify(forward - sp.Matrix([s["mu"], *s["tau"]])) == sp.zeros(4, 1)


def test_linear_mixer_first_order(rng):
    """linear_mixer gives (m g + 8 t Oh dnet, 4 l t Oh dphi, 4 l t Oh dtheta, 8 d Oh dpsi) + O(eps^2)."""
    for name in preset_names():
        v = preset(name).vehicle
        oh = rotors.hover_rotor_speed(NUMERIC, v.mass, v.gravity, v.thrust_factor)
        l, t, d = v.arm_length, v.thrust_factor, v.drag_factor
        direction = rng.uniform(-1, 1, 4) * 0.05 * oh
        gains = np.array([8 * t * oh, 4 * l * t * oh, 4 * l * t * oh, 8 * d * oh])
        np.testing.assert_allclose(mixers.torque_gains(l, t, d, oh), gains[1:], rtol=1e-14)

        def residual(eps):
            inc = eps * direction
            got = _wrench(mixers.linear_mixer(NUMERIC, oh, *inc), v)
            expected = np.array([v.mass * v.gravity, 0, 0, 0]) + gains * inc
            return np.abs(got - expected)

        r1, r2 = residual(1.0), residual(0.5)
        assert np.all(r1 > 0)
        ratio = r1 / r2
        assert np.all((3.5 < ratio) & (ratio < 4.5)), ratio  # a wrong gain would leave O(eps): ratio 2


def test_torque_gains_match_linearised_wrench():
    """SymPy: the Jacobian of the wrench at hover through linear_mixer is diag(8 t Oh, torque_gains)."""
    lin = smix.linearised_wrench()
    s = lin["symbols"]
    oh = s["omega_h"]
    gains = mixers.torque_gains(s["l"], s["t"], s["d"], oh)
    assert sp.simplify(lin["jacobian"] - sp.diag(8 * s["t"] * oh, *gains)) == sp.zeros(4, 4)
    assert sp.simplify(lin["hover"] - sp.Matrix([4 * s["t"] * oh**2, 0, 0, 0])) == sp.zeros(4, 1)


def test_printed_mixer_gives_wrong_roll_sign():
    """(43) as printed makes a positive roll command give a negative roll torque; the correction fixes it."""
    s = smix.mixer_symbols()
    l, t, oh = s["l"], s["t"], s["omega_h"]
    assert sp.simplify(smix.printed_mixer_torque() + 4 * l * t * oh) == 0
    assert sp.simplify(smix.corrected_mixer_torque() - 4 * l * t * oh) == 0
    # numerically, through the wrench: tau_phi = l t (Omega_4^2 - Omega_2^2), and a positive
    # roll (right-hand about +x, z up) needs tau_phi > 0, i.e. rotor 4 (+y) faster than rotor 2
    v = preset("ardrone2").vehicle
    oh_num = v.hover_rotor_speed
    d_phi = 0.01 * oh_num
    printed = _wrench(smix.linear_mixer_printed(NUMERIC, oh_num, 0.0, d_phi, 0.0, 0.0), v)
    corrected = _wrench(mixers.linear_mixer(NUMERIC, oh_num, 0.0, d_phi, 0.0, 0.0), v)
    assert printed[1] < 0 < corrected[1]
    assert printed[1] == pytest.approx(-corrected[1], rel=1e-12)
    # pitch and yaw columns are the same in both
    for k in (2, 3):
        inc = [0.0, 0.0, 0.0, 0.0]
        inc[k] = d_phi
        np.testing.assert_allclose(_wrench(smix.linear_mixer_printed(NUMERIC, oh_num, *inc), v),
                                   _wrench(mixers.linear_mixer(NUMERIC, oh_num, *inc), v), rtol=1e-14)


@pytest.mark.parametrize("name", preset_names())
def test_hover_speed_carries_the_weight(name):
    """(44): four rotors at Omega_h give exactly m g; hover_rotor_speed agrees with the Vehicle's."""
    v = preset(name).vehicle
    oh = rotors.hover_rotor_speed(NUMERIC, v.mass, v.gravity, v.thrust_factor)
    assert oh == pytest.approx(v.hover_rotor_speed, rel=1e-15)
    assert 4 * v.thrust_factor * oh**2 == pytest.approx(v.mass * v.gravity, rel=1e-14)
    wrench = _wrench([oh] * 4, v)
    np.testing.assert_allclose(wrench, [v.mass * v.gravity, 0, 0, 0], rtol=1e-14, atol=1e-18)
    # the printed (44) is Omega_h^2, not Omega_h: for these vehicles it is off by orders of magnitude
    printed = v.mass * v.gravity / (4 * v.thrust_factor)
    assert printed == pytest.approx(oh**2, rel=1e-14)
    assert abs(printed - oh) > 100 * oh


def test_hover_rotor_speed_symbolic():
    m, g, t = sp.symbols("m g t", positive=True)
    oh = rotors.hover_rotor_speed(sympy_ops(), m, g, t)
    assert sp.simplify(4 * t * oh**2 - m * g) == 0
    assert oh.is_positive


def test_printed_hover_speed_has_wrong_units():
    """(44) as printed, m g/(4 t) with t in N s^2, has dimension 1/time^2; the square root has 1/time."""
    from sympy.physics import units as u
    from sympy.physics.units.systems.si import SI, dimsys_SI

    dims = smix.hover_speed_units()
    assert dimsys_SI.equivalent_dims(dims["printed"], u.time**-2)
    assert not dimsys_SI.equivalent_dims(dims["printed"], 1 / u.time)
    assert dimsys_SI.equivalent_dims(dims["corrected"], 1 / u.time)
    # a rotor speed in rad/s has dimension 1/time (the radian is dimensionless)
    rate = dimsys_SI.get_dimensional_dependencies(SI.get_dimensional_expr(u.radian / u.second))
    assert rate == dimsys_SI.get_dimensional_dependencies(dims["corrected"])
    # in SI units: 1 kg times 1 m/s^2 over 4 N s^2 is 1/4 per second squared
    assert sp.simplify(u.convert_to(dims["printed_expr"], u.second) - 1 / (4 * u.second**2)) == 0
    assert sp.simplify(u.convert_to(dims["corrected_expr"], u.second) - 1 / (2 * u.second)) == 0


def test_net_speed_increment_gives_vertical_acceleration(rng):
    """(45): at hover, dO_net = m wd/(8 t Oh) alone gives (mu - m g)/m = wd + O(eps^2)."""
    for name in preset_names():
        v = preset(name).vehicle
        oh = v.hover_rotor_speed
        w_dot = rng.uniform(0.5, 3.0) * rng.choice([-1, 1])  # m/s^2

        def residual(eps):
            d_net = rotors.net_speed_increment(v.mass, v.thrust_factor, oh, eps * w_dot)
            wrench = _wrench(mixers.linear_mixer(NUMERIC, oh, d_net, 0.0, 0.0, 0.0), v)
            np.testing.assert_allclose(wrench[1:], 0, atol=1e-15)
            return abs((wrench[0] - v.mass * v.gravity) / v.mass - eps * w_dot)

        r1, r2 = residual(1.0), residual(0.5)
        assert 3.5 < r1 / r2 < 4.5
        assert r1 < 0.1 * abs(w_dot)
