"""The PID derived from the backstepping law by SymPy equals the closed forms of quadsym.design.gains."""

import pytest
import sympy as sp

from quadsym.design import gains as closed
from quadsym import integrator_initial_condition
from quadsym.derivations import pid as spid

AXES = "xyz"


def test_small_angle_inverse_kinematics_are_eqs_21_to_24():
    """The series expansion of (16) gives (21) and its solution (22)-(24), as printed."""
    ik = spid.small_angle_inverse_kinematics()
    k = ik["symbols"]
    c, s = sp.cos(k["psi"]), sp.sin(k["psi"])
    mu, phi, theta = k["mu"], k["phi"], k["theta"]
    eq21 = sp.Matrix([mu * (phi * s + theta * c), mu * (-phi * c + theta * s), mu])
    assert sp.simplify(ik["linearised"] - eq21) == sp.zeros(3, 1)
    assert sp.simplify(ik["theta"] - (k["fx"] * c + k["fy"] * s) / k["fz"]) == 0
    assert sp.simplify(ik["phi"] - (k["fx"] * s - k["fy"] * c) / k["fz"]) == 0
    assert ik["mu"] == k["fz"]


@pytest.mark.parametrize("axis", AXES)
def test_derived_gains_equal_closed_form(axis):
    d = spid.derive_pid()
    s = d["symbols"]
    j = AXES.index(axis)
    m, g, lam, kr, ki = s["m"], s["g"], s["lam"][j], s["kr"][j], s["ki"][j]
    got = d["axes"][axis]
    assert sp.simplify(got["P"] - closed.proportional_gain(m, g, kr, ki, lam)) == 0
    assert sp.simplify(got["I"] - closed.integral_pid_gain(m, g, ki, lam)) == 0
    assert sp.simplify(got["D"] - closed.derivative_gain(m, g, kr, lam)) == 0
    assert sp.simplify(got["feedforward"] - 1 / g) == 0
    # and in the designer's terms, through (15): P = (wn^2 + 2 zeta wn lam)/g, ...
    wn, zeta = sp.symbols("omega_n zeta", positive=True)
    design = {kr: closed.sliding_gain(m, wn, zeta), ki: closed.integral_gain(m, wn)}
    assert sp.simplify(got["P"].subs(design) - (wn**2 + 2 * zeta * wn * lam) / g) == 0
    assert sp.simplify(got["I"].subs(design) - wn**2 * lam / g) == 0
    assert sp.simplify(got["D"].subs(design) - (lam + 2 * zeta * wn) / g) == 0


@pytest.mark.parametrize("axis", AXES)
def test_dropped_constant_vanishes_only_for_integrator_start(axis):
    """The term (29)-(30) drop is zero iff sigma(0) = -e(0)/lam, the start quadsym.laws.pid uses."""
    d = spid.derive_pid()
    s = d["symbols"]
    j = AXES.index(axis)
    constant = d["axes"][axis]["constant"]
    assert constant != 0
    (start,) = sp.solve(constant, s["sigma0"][j])
    assert sp.simplify(start + s["e0"][j] / s["lam"][j]) == 0
    assert integrator_initial_condition([0.3, -0.2, 0.1], [0.5, 0.4, 2.0]) == pytest.approx(
        [float(start.subs({s["e0"][j]: e, s["lam"][j]: l})) for e, l in [(0.3, 0.5), (-0.2, 0.4), (0.1, 2.0)]]
    )


def test_yaw_coefficients():
    """With psi_d != 0 the error enters rotated by the yaw alone (22)-(23)."""
    d = spid.derive_pid()
    s = d["symbols"]
    m, g, psi = s["m"], s["g"], s["psi"]
    p = [closed.proportional_gain(m, g, s["kr"][j], s["ki"][j], s["lam"][j]) for j in range(2)]
    ex, ey = s["e"][0], s["e"][1]
    assert sp.simplify(d["yaw"]["theta"][ex] - p[0] * sp.cos(psi)) == 0
    assert sp.simplify(d["yaw"]["theta"][ey] - p[1] * sp.sin(psi)) == 0
    assert sp.simplify(d["yaw"]["phi"][ex] - p[0] * sp.sin(psi)) == 0
    assert sp.simplify(d["yaw"]["phi"][ey] + p[1] * sp.cos(psi)) == 0


def test_fz_term_is_zero_only_at_hover_force():
    """theta_d with the true f_z,d differs from (26) unless f_z,d = m g (z error and z feed-forward zero)."""
    d = spid.derive_pid()
    s = d["symbols"]
    z_quiet = {s["e"][2]: 0, s["e_dot"][2]: 0, s["sigma"][2]: 0, s["e0"][2]: 0, s["sigma0"][2]: 0, s["acc_d"][2]: 0}
    assert sp.simplify(d["fz_term"].subs(z_quiet)) == 0
    assert sp.simplify(d["fz_term"]) != 0


@pytest.mark.parametrize("axis", AXES)
def test_outer_loop_polynomial_factors_as_designed(axis):
    """s^3 + gD s^2 + gP s + gI, derived from the linearised model, is (s + lam)(s^2 + 2 zeta wn s + wn^2)."""
    result = spid.outer_loop_polynomial()
    poly = result["polynomials"][axis]
    sym = result["symbols"]
    j = AXES.index(axis)
    g = sym["g"]
    s = poly.gens[0]
    P, I, D = sym["P"][j], sym["I"][j], sym["D"][j]
    assert sp.expand(poly.as_expr() - (s**3 + g * D * s**2 + g * P * s + g * I)) == 0
    m, wn, zeta, lam = sp.symbols("m omega_n zeta lambda", positive=True)
    kr, ki = closed.sliding_gain(m, wn, zeta), closed.integral_gain(m, wn)
    gains = {
        P: closed.proportional_gain(m, g, kr, ki, lam),
        I: closed.integral_pid_gain(m, g, ki, lam),
        D: closed.derivative_gain(m, g, kr, lam),
    }
    designed = poly.as_expr().subs(gains)
    assert sp.expand(designed - (s + lam) * (s**2 + 2 * zeta * wn * s + wn**2)) == 0
    assert sp.factor(designed, s).has(s + lam)
