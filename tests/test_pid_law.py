"""The PID tracker as a CasADi Function: it is the backstepping law it came from."""

import numpy as np
import pytest

from quadsym import backstepping_function, integrator_initial_condition, model_functions, pid_function, preset
from quadsym import tracker_parameters
from quadsym.derivations import paper


def _np(v):
    return np.array(v, dtype=float).ravel()


def _scenario(rng):
    return dict(
        xi=rng.uniform(-2, 2, 3), xi_dot=rng.uniform(-1, 1, 3), xi_d=rng.uniform(-2, 2, 3),
        xi_dot_d=rng.uniform(-1, 1, 3), xi_ddot_d=rng.uniform(-2, 2, 3),
    )


def _backstepping_small_angle(state, rho, psi, bs):
    """The backstepping force (11) through the small-angle kinematics with f_z,d = m g (26)-(28)."""
    out = backstepping_function()(rho=rho, psi_d=psi, **state, **bs)
    f = _np(out["F_d"])
    mg = bs["m"] * bs["g"]
    return np.array([(f[0] * np.sin(psi) - f[1] * np.cos(psi)) / mg, (f[0] * np.cos(psi) + f[1] * np.sin(psi)) / mg, f[2]])


@pytest.mark.parametrize("name", ["ardrone2", "crazyflie"])
def test_pid_equals_small_angle_backstepping_with_integrator_start(rng, name):
    """With sigma(0) = -e(0)/lam the PID's (phi_d, theta_d, mu_d) equal the backstepping law's, always."""
    design = preset(name)
    bs, pid = tracker_parameters(design, "backstepping"), tracker_parameters(design, "pid")
    lam = np.array(bs["lam"])
    for _ in range(100):
        e0 = rng.uniform(-1, 1, 3)
        sigma0 = np.array(integrator_initial_condition(e0, lam))
        state = _scenario(rng)
        e = state["xi_d"] - state["xi"]
        sigma = sigma0 + rng.uniform(-2, 2, 3)  # whatever the integrator has accumulated since
        rho = e - e0 + lam * (sigma - sigma0)  # int_0^t r dt for the same history
        psi = rng.uniform(-np.pi, np.pi)
        out = pid_function("pid")(sigma=sigma, psi=psi, **state, **pid)
        got = np.array([float(out["phi_d"]), float(out["theta_d"]), float(out["mu_d"])])
        np.testing.assert_allclose(got, _backstepping_small_angle(state, rho, psi, bs), rtol=1e-12, atol=1e-12)


def test_pid_with_zero_integrator_start_is_offset(rng):
    """Starting the integrator at 0 offsets theta_d by K_i e_x(0)/(m g) for ever (psi = 0)."""
    design = preset("ardrone2")
    bs, pid = tracker_parameters(design, "backstepping"), tracker_parameters(design, "pid")
    lam = np.array(bs["lam"])
    e0 = np.array([0.5, -0.3, 0.2])
    state = _scenario(rng)
    e = state["xi_d"] - state["xi"]
    sigma = rng.uniform(-1, 1, 3)  # accumulated from sigma(0) = 0
    rho = e - e0 + lam * sigma
    out = pid_function("pid")(sigma=sigma, psi=0.0, **state, **pid)
    offset = float(out["theta_d"]) - _backstepping_small_angle(state, rho, 0.0, bs)[1]
    assert offset == pytest.approx(bs["ki"][0] * e0[0] / (bs["m"] * bs["g"]), rel=1e-12)


def test_pid_matches_exact_backstepping_to_second_order(rng):
    """Near hover the PID differs from the exact law (17)-(19) by O(eps^2): halving eps quarters it."""
    design = preset("ardrone2")
    bs, pid = tracker_parameters(design, "backstepping"), tracker_parameters(design, "pid")
    lam = np.array(bs["lam"])
    direction = _scenario(rng)
    differences = []
    for eps in (1e-2, 5e-3, 2.5e-3):
        state = {k: eps * v for k, v in direction.items()}
        e = state["xi_d"] - state["xi"]
        sigma = np.array(integrator_initial_condition(e, lam))  # rho = 0 at this instant
        exact = backstepping_function()(rho=np.zeros(3), psi_d=0.2, **state, **bs)
        approx = pid_function("pid")(sigma=sigma, psi=0.2, **state, **pid)
        differences.append(max(abs(float(exact[k]) - float(approx[k])) for k in ("phi_d", "theta_d")))
        assert float(exact["mu_d"]) == pytest.approx(float(approx["mu_d"]), rel=1e-3)
    ratios = [differences[k] / differences[k + 1] for k in range(2)]
    assert all(3.5 < r < 4.5 for r in ratios), ratios


def test_paper_altitude_mode_is_hover_thrust(rng):
    pid = tracker_parameters(preset("ardrone2"), "pid")
    out = pid_function("paper")(sigma=rng.uniform(-1, 1, 3), psi=0.1, **_scenario(rng), **pid)
    assert float(out["mu_d"]) == pytest.approx(pid["m"] * pid["g"], rel=1e-15)
    assert float(out["w_d_dot"]) == pytest.approx(0.0, abs=1e-15)


def test_printed_body_frame_error_is_not_the_derived_law(rng):
    """(37)-(38) with e_B = R e (31) agree with the derived law only at phi = theta = 0.

    (34)-(36) assume the same gains on x and y, so the design used has them.
    """
    design = preset("crazyflie")
    pid = tracker_parameters(design, "pid")
    p = np.array(pid["p"])
    rot = model_functions().rotation
    state = dict(xi=np.zeros(3), xi_dot=np.zeros(3), xi_d=np.array([0.3, -0.2, 0.4]),
                 xi_dot_d=np.zeros(3), xi_ddot_d=np.zeros(3))
    e = state["xi_d"]
    psi = 0.7
    derived = pid_function("pid")(sigma=np.zeros(3), psi=psi, **state, **pid)

    def printed(phi, theta):
        e_b = np.array(paper.body_frame_error_printed(np.array(rot([phi, theta, psi])), e.reshape(3, 1))).ravel()
        # (37)-(38) with zero rates, integrals and feed-forward
        return np.array([-p[1] * e_b[1], p[0] * e_b[0]])

    level = np.array([float(derived["phi_d"]), float(derived["theta_d"])])
    np.testing.assert_allclose(printed(0.0, 0.0), level, rtol=1e-12)
    tilted = printed(0.3, 0.2)
    assert np.max(np.abs(tilted - level)) > 1e-2


def test_flown_attitude_realises_the_acceleration_and_expands_to_22_23(rng):
    """pid_flown_attitude, checked against the rigid-body rotation (4) and not against its own formula: at
    its (phi_d, theta_d) a thrust whose vertical share is m v gives exactly the horizontal acceleration
    (a_x, a_y) asked for, at any yaw and v; at v = g, to first order in a / g, it is the small-angle
    (22)-(23), which over-accelerates by g tan(a_x / g) - a_x at a tilt."""
    from quadsym.laws import equations as eq
    from quadsym.laws.backend import casadi_ops

    ops, g = casadi_ops(), 9.80665  # on numbers, CasADi's operations return numbers
    for _ in range(200):
        acc = rng.uniform(-6.0, 6.0, 3)
        psi, vertical = rng.uniform(-np.pi, np.pi), rng.uniform(1.0, 20.0)
        phi, theta = (float(v) for v in eq.pid_flown_attitude(ops, acc, psi, vertical))
        R = np.array(eq.rotation_matrix(ops, phi, theta, psi), dtype=float)  # Earth to body
        thrust_dir = R.T @ np.array([0.0, 0.0, 1.0])  # the body z axis in the Earth frame
        realised = vertical * thrust_dir / thrust_dir[2]  # vertical share m v, per unit mass
        np.testing.assert_allclose(realised[0:2], acc[0:2], rtol=0, atol=1e-12)
    small = np.array([1e-4, -2e-4, 0.0])
    for psi in (0.0, 0.7):
        phi, theta = (float(v) for v in eq.pid_flown_attitude(ops, small, psi, g))
        phi_s, theta_s = (float(v) for v in eq.pid_attitude(ops, small, psi, 1.0, g)[0:2])
        assert abs(phi - phi_s) < 1e-11 and abs(theta - theta_s) < 1e-11
    # and the small-angle form does over-accelerate: 2 m/s^2 asked, g tan(2 / g) flown
    _, theta_s, _, _ = eq.pid_attitude(ops, [2.0, 0.0, 0.0], 0.0, 1.0, g)
    assert g * np.tan(float(theta_s)) - 2.0 > 0.02
