"""The exact backstepping tracker (7)-(20): error dynamics, inverse kinematics, f_z handling."""

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from quadsym import backstepping_function, model_functions, preset, tracker_parameters
from quadsym.derivations import backstepping as sb
from quadsym.derivations import paper
from quadsym.design.gains import integral_gain, sliding_gain


def test_error_dynamics_derived():
    """(5) + (7) + (9) + (11) give m r_dot = -K_r r - K_i rho - F~_d."""
    d = sb.error_dynamics()
    assert (d["m_r_dot"] - d["closed_form"]).applyfunc(sp.simplify) == sp.zeros(3, 1)


def test_printed_error_dynamics_sign():
    d = sb.error_dynamics()
    s = d["symbols"]
    printed = paper.error_dynamics_printed(d["r"], d["rho"], d["force_error"], s["m"], s["kr"], s["ki"])
    diff = (s["m"] * printed - d["m_r_dot"]).applyfunc(sp.simplify)
    assert diff == 2 * d["force_error"]  # the printed (12) is wrong exactly by the sign of F~_d


def test_sliding_polynomial_is_designed_second_order():
    """(14) with the gains (15) is the standard s^2 + 2 zeta wn s + wn^2."""
    m, wn, zeta, s = sp.symbols("m omega_n zeta s", positive=True)
    poly = sb.sliding_polynomial(m, sliding_gain(m, wn, zeta), integral_gain(m, wn), s)
    assert sp.expand(poly.as_expr() - (s**2 + 2 * zeta * wn * s + wn**2)) == 0


def _call(fn, **kwargs):
    return {k: np.array(v, dtype=float).ravel() for k, v in fn(**kwargs).items()}


def _random_inputs(rng, params, fz_low=0.3):
    while True:
        args = dict(
            xi=rng.uniform(-2, 2, 3), xi_dot=rng.uniform(-1, 1, 3), xi_d=rng.uniform(-2, 2, 3),
            xi_dot_d=rng.uniform(-1, 1, 3), xi_ddot_d=rng.uniform(-3, 3, 3), rho=rng.uniform(-1, 1, 3),
            psi_d=rng.uniform(-np.pi, np.pi), **params,
        )
        out = _call(backstepping_function(), **args)
        if out["F_d"][2] > fz_low * params["m"] * params["g"]:
            return args, out


def test_inverse_kinematics_reproduce_desired_force(rng):
    """R(eta_d)^T [0, 0, mu_d] = F_d (6)/(16) wherever f_z,d >= f_z,min."""
    params = tracker_parameters(preset("ardrone2"))
    force = model_functions().force
    for _ in range(200):
        args, out = _random_inputs(rng, params)
        eta_d = [out["phi_d"][0], out["theta_d"][0], args["psi_d"]]
        realised = np.array(force(eta_d, out["mu_d"][0])).ravel()
        np.testing.assert_allclose(realised, out["F_d"], rtol=1e-12, atol=1e-12)
        assert out["fz_limited"][0] == 0


def test_vertical_acceleration_is_body_z_of_model(rng):
    """(20) equals the body-frame z acceleration of (3) when F = F_d, at rest (w = 0, U = 0)."""
    params = tracker_parameters(preset("ardrone2"))
    body = model_functions().body_translational
    for _ in range(50):
        args, out = _random_inputs(rng, params)
        eta_d = [out["phi_d"][0], out["theta_d"][0], args["psi_d"]]
        u_dot = np.array(body(eta_d, [0, 0, 0], [0, 0, 0], out["mu_d"][0], params["m"], params["g"])).ravel()
        assert out["w_d_dot"][0] == pytest.approx(u_dot[2], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("fz_over_mg", [0.1, 0.05, 0.0, -1e-12, -1.0, -1e6])
def test_small_or_negative_fz_is_defined(rng, fz_over_mg):
    """Below the floor: finite, tilt < pi/2, flag set, horizontal force kept, f_z raised to the floor."""
    params = tracker_parameters(preset("ardrone2"))
    mg = params["m"] * params["g"]
    fn = backstepping_function()
    force = model_functions().force
    for _ in range(20):
        # choose the acceleration feed-forward so that F_d has the wanted f_z (all else zero)
        args = dict(xi=np.zeros(3), xi_dot=np.zeros(3), xi_d=np.zeros(3), xi_dot_d=np.zeros(3),
                    rho=np.zeros(3), psi_d=rng.uniform(-np.pi, np.pi), **params)
        horizontal = rng.uniform(-2, 2, 2)
        args["xi_ddot_d"] = np.array([*horizontal, fz_over_mg * params["g"] - params["g"]])
        out = _call(fn, **args)
        assert all(np.isfinite(v).all() for v in out.values())
        assert abs(out["phi_d"][0]) < np.pi / 2 and abs(out["theta_d"][0]) < np.pi / 2
        assert out["mu_d"][0] > 0
        floor = params["fz_min"]
        expected_flag = 1.0 if out["F_d"][2] < floor else 0.0
        assert out["fz_limited"][0] == expected_flag
        realised = np.array(force([out["phi_d"][0], out["theta_d"][0], args["psi_d"]], out["mu_d"][0])).ravel()
        np.testing.assert_allclose(realised[:2], out["F_d"][:2], rtol=1e-12, atol=1e-12)
        assert realised[2] == pytest.approx(max(out["F_d"][2], floor), rel=1e-12)
        if fz_over_mg <= 0:
            assert expected_flag == 1.0


def test_exact_law_gives_designed_error_dynamics():
    """Point mass (5) driven by F = F_d: e(t) follows the linear error system of the design.

    The reference is the matrix exponential of the companion form of
    (s + lam)(s^2 + 2 zeta wn s + wn^2), built from the design alone.
    """
    design = preset("ardrone2")
    params = tracker_parameters(design)
    fn = backstepping_function()
    m, g = params["m"], params["g"]
    omega = 0.5  # desired circle, rad/s

    def desired(t):
        return (np.array([np.cos(omega * t), np.sin(omega * t), 0.75]),
                np.array([-omega * np.sin(omega * t), omega * np.cos(omega * t), 0.0]),
                np.array([-omega**2 * np.cos(omega * t), -omega**2 * np.sin(omega * t), 0.0]))

    def rhs(t, y):
        xi, xi_dot, rho = y[0:3], y[3:6], y[6:9]
        xd, vd, ad = desired(t)
        out = fn(xi=xi, xi_dot=xi_dot, xi_d=xd, xi_dot_d=vd, xi_ddot_d=ad, rho=rho, psi_d=0.3, **params)
        acc = np.array(out["F_d"]).ravel() / m - np.array([0, 0, g])  # (5) with F = F_d
        return np.concatenate([xi_dot, acc, np.array(out["rho_dot"]).ravel()])

    y0 = np.concatenate([[0.6, -0.4, 0.2], [0.1, 0.3, -0.2], np.zeros(3)])
    t_end = 6.0
    sol = solve_ivp(rhs, (0, t_end), y0, rtol=1e-11, atol=1e-12)
    xd, vd, _ = desired(t_end)
    e_end = xd - sol.y[0:3, -1]
    xd0, vd0, _ = desired(0.0)
    for k, axis in enumerate("xyz"):
        ax = getattr(design, axis)
        lam, wn, zeta = ax.lam, ax.natural_frequency, ax.damping_ratio
        # state (rho, r, e): rho' = r, m r' = -K_r r - K_i rho, e' = r - lam e
        kr, ki = 2 * m * zeta * wn, m * wn**2
        a = np.array([[0, 1, 0], [-ki / m, -kr / m, 0], [0, 1, -lam]])
        e0 = xd0[k] - y0[k]
        r0 = (vd0[k] - y0[3 + k]) + lam * e0
        want = (expm(a * t_end) @ np.array([0.0, r0, e0]))[2]
        assert e_end[k] == pytest.approx(want, abs=1e-8)


def test_simplified_kinematics_equal_eqs_18_and_20(rng):
    """The generated law computes cos(theta_d) and cos(phi_d) cos(theta_d) algebraically; (18), (20) as written agree."""
    params = tracker_parameters(preset("crazyflie"))
    for _ in range(100):
        args, out = _random_inputs(rng, params)
        f = out["F_d"]
        psi = args["psi_d"]
        theta = np.arctan2(f[0] * np.cos(psi) + f[1] * np.sin(psi), f[2])  # (17)
        phi = np.arctan2(np.cos(theta) * (f[0] * np.sin(psi) - f[1] * np.cos(psi)), f[2])  # (18)
        mu = f[2] / (np.cos(phi) * np.cos(theta))  # (19)
        w_d_dot = mu / params["m"] - params["g"] * np.cos(phi) * np.cos(theta)  # (20)
        np.testing.assert_allclose([out["theta_d"][0], out["phi_d"][0], out["mu_d"][0], out["w_d_dot"][0]],
                                   [theta, phi, mu, w_d_dot], rtol=1e-12, atol=1e-12)
