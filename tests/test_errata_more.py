"""Errata in (13)-(48), Table 1 and Sec. 8.2: each corrected form derived independently, the printed form failing.

Library code used here (all else is derived in quadsym.derivations or in the test):
``quadsym.preset``, ``quadsym.missions.mission.simulate``,
``quadsym.sim.scenario_metrics.scenario_metrics``,
``quadsym.sim.trajectories.scenario_trajectory``.
"""

import math

import control as ct
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from quadsym import preset
from quadsym.derivations import bounds, paper
from quadsym.derivations import model as smodel
from quadsym.derivations import step_response as sr
from quadsym.derivations.backstepping import sliding_polynomial
from quadsym.derivations.lyapunov import lyapunov_derivative_before_49
from quadsym.sim.scenario_metrics import scenario_metrics
from quadsym.missions.mission import simulate
from quadsym.sim.trajectories import scenario_trajectory

# ---------------------------------------------------------------- (13)


def test_sliding_bound_on_e_dot_is_twice_r():
    """The L1 gain r -> e_dot of e_dot + lam e = r is 2, not the 1 of (13); r -> e is 1/lam, as printed."""
    gains = bounds.filter_gains()
    lam = gains["lam"]
    assert sp.simplify(gains["e"] - paper.SLIDING_BOUNDS_PRINTED["e"](lam)) == 0
    assert gains["e_dot"] == 2
    assert gains["e_dot"] != paper.SLIDING_BOUNDS_PRINTED["e_dot"](lam)


def test_printed_e_dot_bound_fails_on_a_switching_r():
    """|r| <= R always, yet |e_dot| reaches R (2 - exp(-lam T)) > R just after r switches from +R to -R."""
    sw = bounds.switching_response()
    R, T, lam, t = sw["R"], sw["T"], sw["lam"], sw["t"]
    ratio = sp.simplify(-sw["e_dot_after"] / R)
    assert sp.simplify(ratio - (2 - sp.exp(-lam * T))) == 0
    assert ratio.subs({lam: 0.756, T: 5.0}) > 1.9  # printed: <= 1
    # the corrected bound 2 sup|r| holds for all t > T and is approached as T grows
    later = sp.simplify(-sw["e_dot_later"] / R)
    assert sp.limit(ratio, T, sp.oo) == 2
    assert all(later.subs({lam: 0.756, T: 5.0, t: 5.0 + k / 10}) <= 2 for k in range(50))
    # nor does the e bound hold pointwise: r = 0 after T, e(t) > 0
    assert sw["e_after_zero"].subs({lam: 0.756, T: 5.0, R: 1.0, t: 6.0}) > 0


def test_e_dot_bound_numerically_with_a_smooth_r():
    """A second derivation: integrate e_dot + lam e = r for a smooth r, sup|r| = 1; sup|e_dot| -> 2."""
    lam, width = 0.756, 0.02

    def r(t):
        return math.tanh((10.0 - t) / width)

    sol = solve_ivp(lambda t, e: [r(t) - lam * e[0]], (0.0, 14.0), [0.0], max_step=0.002, rtol=1e-10, atol=1e-12)
    e_dot = np.array([r(t) for t in sol.t]) - lam * sol.y[0]
    assert np.max(np.abs([r(t) for t in sol.t])) <= 1.0
    assert 1.9 < np.max(np.abs(e_dot)) <= 2.0


# ---------------------------------------------------------------- (20)


def test_vertical_acceleration_has_transport_term():
    """w_dot from the Earth-frame model (5) is mu/m - g c(phi) c(theta) - (p v - q u); (20) drops p v - q u."""
    derived = smodel.vertical_acceleration_from_earth_frame()
    s = derived["symbols"]
    u, v, _ = s["U"]
    p, q, _ = s["w"]
    printed = paper.vertical_acceleration_printed(s["mu"], s["phi"], s["theta"], s["m"], s["g"])
    assert sp.simplify(derived["w_dot"] - (printed - (p * v - q * u))) == 0
    assert sp.simplify(derived["w_dot"] - printed) != 0
    # e.g. pitching up at 0.5 rad/s while moving forward at 2 m/s: 1 m/s^2 missing from (20)
    missing = (derived["w_dot"] - printed).subs({p: 0, q: 0.5, u: 2.0, v: 0})
    assert float(missing) == pytest.approx(1.0)


# ---------------------------------------------------------------- (34)-(36) and Sec. 8


def test_identified_values_contradict_scalar_gain_matrices():
    """(15) with Sec. 8's wn, zeta gives K_r, K_i (and lam = zeta wn) that differ by axis: not c_j I (34)-(36)."""
    m = sp.Symbol("m", positive=True)
    x, y = paper.IDENTIFIED_SEC8["pitch"], paper.IDENTIFIED_SEC8["roll"]  # pitch drives x, roll drives y
    # (15) derived from (14): match s^2 + (K_r/m) s + K_i/m with s^2 + 2 zeta wn s + wn^2
    s, kr, ki, wn, zeta = sp.symbols("s K_r K_i omega_n zeta", positive=True)
    poly = sliding_polynomial(m, kr, ki, s)
    (sol,) = sp.solve(sp.Poly(poly.as_expr() - (s**2 + 2 * zeta * wn * s + wn**2), s).all_coeffs(), [kr, ki],
                      dict=True)
    per_axis = [{k: v.subs({wn: a["wn"], zeta: a["zeta"]}) for k, v in sol.items()} for a in (x, y)]
    assert sp.simplify(per_axis[0][kr] / per_axis[1][kr] - 1) > 0.04  # K_r: 5.0 % apart
    assert sp.simplify(per_axis[0][ki] / per_axis[1][ki] - 1) > 0.06  # K_i: 6.7 % apart
    # with unequal per-axis gains, rotating the error before the gains ((31), (37)-(38)) is not
    # rotating the gains' output ((22)-(23)) unless psi = 0
    psi, gx, gy = sp.symbols("psi g_x g_y", real=True)
    rz = sp.Matrix([[sp.cos(psi), sp.sin(psi)], [-sp.sin(psi), sp.cos(psi)]])
    gain = sp.diag(gx, gy)
    commutator = sp.simplify(rz * gain - gain * rz)
    assert commutator == (gy - gx) * sp.sin(psi) * sp.Matrix([[0, 1], [1, 0]])


# ---------------------------------------------------------------- (48)


def test_printed_48_has_wrong_sign_on_p2_term():
    """(47) with (12) substituted has + [int r^T] P2 r; (48) prints it with a minus sign."""
    for dynamics in ("printed", "corrected"):
        d = lyapunov_derivative_before_49(dynamics)
        r, rho, p2 = d["r"], d["rho"], d["P2"]
        term = sp.expand((rho.T * p2 * r)[0])
        assert sp.expand(d["L_dot"]).coeff(p2[0, 0]) == sp.expand(term).coeff(p2[0, 0])  # +, not -
    d = lyapunov_derivative_before_49("printed")  # the paper's own (12), so only the P2 term differs
    r, rho, p1, p2, kr, ki, m = (d[k] for k in ("r", "rho", "P1", "P2", "Kr", "Ki", "m"))
    printed = paper.lyapunov_derivative_printed(r, rho, d["force_error"], p1, p2, kr, ki, m)
    assert sp.expand(d["L_dot"] - printed - 2 * (rho.T * p2 * r)[0]) == 0


def test_printed_48_with_49_does_not_give_50():
    """With P2 = P1 K_i/m (49) the derived L_dot is (50); the printed (48) keeps -2 r^T P1 K_i int r/m."""
    d = lyapunov_derivative_before_49("printed")
    r, rho, p1, p2, kr, ki, m, f = (d[k] for k in ("r", "rho", "P1", "P2", "Kr", "Ki", "m", "force_error"))
    p2_49 = {p2[k, k]: (p1 * ki / m)[k, k] for k in range(3)}
    eq50 = sp.expand((-(r.T * p1 * kr * r) / m + (r.T * p1 * f) / m)[0])  # (50) as printed (its F~_d sign: (12))
    assert sp.expand(d["L_dot"].subs(p2_49) - eq50) == 0
    printed = paper.lyapunov_derivative_printed(r, rho, f, p1, p2, kr, ki, m).subs(p2_49)
    assert sp.expand(printed - eq50 + 2 * (r.T * p1 * ki * rho)[0] / m) == 0
    # the printed (48) reduces to (50) only for P2 = -P1 K_i/m: negative definite, not the positive P2 of (46)
    x = sp.symbols("x_1:4", real=True)
    free = paper.lyapunov_derivative_printed(r, rho, f, p1, sp.diag(*x), kr, ki, m)
    (needed,) = sp.solve([sp.expand(free - eq50).coeff(rho[k]).coeff(r[k]) for k in range(3)], x, dict=True)
    assert all(sp.simplify(needed[x[k]] + (p1 * ki / m)[k, k]) == 0 for k in range(3))


# ---------------------------------------------------------------- Table 1


def test_table_1_pid_figure8_entry_has_an_extra_digit():
    """Three entries have four decimals, the PID's 8-figure entry five; at the table's precision it is 2.3336."""
    t = paper.TABLE_1_PRINTED
    entries = {k: v for k, v in t.items() if isinstance(k, tuple)}
    decimals = {k: len(v.split(".")[1]) for k, v in entries.items()}
    assert decimals == {("figure8", "backstepping"): 4, ("figure8", "pid"): 5,
                        ("circle", "backstepping"): 4, ("circle", "pid"): 4}
    read = round(float(entries[("figure8", "pid")]), 4)
    assert read == 2.3336
    gap_8 = float(entries[("figure8", "backstepping")]) - read
    gap_circle = float(entries[("circle", "backstepping")]) - float(entries[("circle", "pid")])
    assert gap_8 == pytest.approx(0.0020, abs=1e-9) and gap_circle == pytest.approx(0.0001, abs=1e-9)
    # the caption names test cases; the body is Err% (defined only in the text)
    assert "error" not in t["caption"].lower() and t["header"][0] == "Percent of error"


def test_err_percent_depends_on_the_origin():
    """Err% = 100 ||xi_d - xi|| / ||xi_d||: the same tracking error gives a different Err% at another altitude,
    so its fourth decimal says nothing without the frame, the aggregation and the time shift the paper leaves open."""
    t = np.linspace(0.0, 4 * np.pi, 2001)
    w = 2 * np.pi / (4 * np.pi)

    def err(altitude, lag=0.05):
        desired = np.stack([np.cos(w * t), np.sin(w * t), np.full_like(t, altitude)], axis=1)
        flown = np.stack([np.cos(w * (t - lag)), np.sin(w * (t - lag)), np.full_like(t, altitude)], axis=1)
        return 100 * np.mean(np.linalg.norm(desired - flown, axis=1) / np.linalg.norm(desired, axis=1))

    assert abs(err(0.75) - err(1.0)) > 0.1  # 1000 times the 1e-4 the table resolves
    assert abs(err(0.75) - err(0.75, lag=0.0501)) > 1e-3  # a 0.1 ms change of the time shift


# ---------------------------------------------------------------- Sec. 8.2 (erratum 12)

#: Relative tolerance of the simulated way-point overshoot against the linear loop (outer PID + designed
#: attitude PID): the linear model leaves out the motor lag, the 100 Hz zero-order hold and the attitude loop
#: at large angles (the vehicle reaches 0.56-0.63 rad on these steps). Measured: 1.5 % to 3.9 %.
OVERSHOOT_TOLERANCE = 0.05

#: The steps of Fig. 12: (0, 0) -> (-1, -1) -> (1, 1) at 0.75 m; the larger is 2 sqrt(2) m.
LARGE_STEP = 2 * math.sqrt(2)


def _values(design, axis):
    ax = design.axes[axis]
    return ax.natural_frequency, ax.damping_ratio, ax.lam


def test_waypoint_loops_from_the_double_integrator():
    """X/X_d derived from m s^2 X = u with the PID flown (D on the measured velocity), in design terms."""
    loops = sr.designed_loops()
    sym = loops["symbols"]
    s, lam, wn, zeta = sym["s"], sym["lam"], sym["wn"], sym["zeta"]
    poles = (s + lam) * (s**2 + 2 * zeta * wn * s + wn**2)
    assert sp.simplify(loops["printed"] - ((wn**2 + 2 * zeta * wn * lam) * s + wn**2 * lam) / poles) == 0
    assert sp.simplify(loops["derived"] - lam * (2 * zeta * wn * s + wn**2) / poles) == 0
    assert sp.simplify(loops["derivative_on_error"]
                       - ((lam + 2 * zeta * wn) * s**2 + (wn**2 + 2 * zeta * wn * lam) * s + wn**2 * lam) / poles) == 0


def test_derived_step_loop_equals_backstepping_error_dynamics():
    """Second derivation: (12) from e(0) = J, e_dot(0) = 0, int r = 0 gives the same X/X_d as the derived PID."""
    loops = sr.designed_loops()
    sym = loops["symbols"]
    s, lam, wn, zeta = sym["s"], sym["lam"], sym["wn"], sym["zeta"]
    # r'' + 2 zeta wn r' + wn^2 r = 0 (14), r(0) = lam J, r'(0) = -(K_r/m) r(0) (12 with int r = 0)
    jump = sp.Symbol("J", positive=True)
    r0, r0_dot = lam * jump, -2 * zeta * wn * lam * jump
    r_hat = ((s + 2 * zeta * wn) * r0 + r0_dot) / (s**2 + 2 * zeta * wn * s + wn**2)
    e_hat = (r_hat + jump) / (s + lam)  # e' + lam e = r, e(0) = J
    x_over_xd = sp.simplify((jump / s - e_hat) / (jump / s))  # X = X_d - E for X_d = J/s
    assert sp.simplify(x_over_xd - loops["derived"]) == 0


def test_flown_waypoint_reference_has_no_velocity():
    """Between goal points xi_dot_d = 0, so the PID's D term acts on the measured velocity alone."""
    traj = scenario_trajectory("waypoints_step")
    _, velocity, acceleration = traj.evaluate(np.linspace(0.0, traj.duration, 97))
    assert not np.any(velocity) and not np.any(acceleration)


def test_printed_pid_step_overshoot_is_36_5_percent():
    """The printed PID as flown overshoots a step by 36.5 % (x) / 36.9 % (y); 29-30 % is the D-on-error loop."""
    design = preset("ardrone2")
    sym = sr.loop_symbols()
    got = {}
    for axis in ("x", "y"):
        wn, zeta, lam = _values(design, axis)
        values = {sym["wn"]: wn, sym["zeta"]: zeta, sym["lam"]: lam}
        for kind in ("printed", "derivative_on_error", "derived"):
            num, den = sr.coefficients(sr.designed_loops()[kind].subs(values))
            info = ct.step_info(ct.tf(num, den))
            t = np.linspace(0.0, 40.0, 40001)
            y = np.asarray(ct.step_response(ct.tf(num, den), t).outputs).ravel()
            assert info["Overshoot"] == pytest.approx(100 * (y.max() - 1.0), abs=0.05)
            got[axis, kind] = info["Overshoot"]
    assert got["x", "printed"] == pytest.approx(36.5, abs=0.05)
    assert got["y", "printed"] == pytest.approx(36.9, abs=0.05)
    assert 29.0 < got["x", "derivative_on_error"] < 30.0 and 29.0 < got["y", "derivative_on_error"] < 30.0
    assert got["x", "derived"] < 3.0 and got["y", "derived"] < 3.0


def _predicted_overshoot(design, kind, with_attitude=True, step=LARGE_STEP):
    """Way-point overshoot (m) of a diagonal step: the larger step's excursion past the goal along its direction.

    Along the diagonal the excursion is step * ((h_x + h_y)/2 - 1), h the unit step responses of x and y.
    """
    t = np.linspace(0.0, 30.0, 30001)
    responses = []
    for axis, attitude in (("x", design.attitude[1]), ("y", design.attitude[0])):  # pitch -> x, roll -> y
        wn, zeta, lam = _values(design, axis)
        inner = sr.attitude_loop(attitude.natural_frequency, attitude.damping_ratio, attitude.lam) if with_attitude \
            else sp.Integer(1)
        num, den = sr.coefficients(sr.loop_with_attitude(kind, wn, zeta, lam, inner))
        responses.append(np.asarray(ct.step_response(ct.tf(num, den), t).outputs).ravel())
    return float(step * max((0.5 * (responses[0] + responses[1])).max() - 1.0, 0.0))


def test_printed_pid_step_as_flown():
    """Simulated 1.004 m; the linear loop predicts 0.981 m with the attitude PID, 1.04 m with a perfect attitude.

    The pi/6 tilt limit does not act on this step: the flown attitude of the PID's acceleration,
    atan2(g P |e|, g) = atan(0.2785 * 2) = 0.508 rad at the step, stays inside it (the small-angle
    (22)-(23), g P |e| / g = 0.557 rad, was clipped: 0.908 m with the limit and 0.972 m without)."""
    design = preset("ardrone2")
    limited = scenario_metrics(simulate(design, "waypoints_step", "pid", reference_jumps="ignore"), "waypoints_step")
    free = scenario_metrics(simulate(design, "waypoints_step", "pid", reference_jumps="ignore", tilt_limit=None),
                            "waypoints_step")
    # each axis steps by 2 m at once (jumps ignored): the PID's first command is g P 2 m per axis
    from quadsym import design_gains

    steps = np.abs(np.diff(scenario_trajectory("waypoints_step").points, axis=0))
    p_x = design_gains(design).x.p
    assert steps.max() == pytest.approx(2.0)
    assert math.atan(p_x * 2.0) < math.pi / 6 < p_x * 2.0  # inside the limit as flown, beyond it by (22)
    assert limited["overshoot_m"] == pytest.approx(free["overshoot_m"], abs=1e-9)  # the limit does not act
    assert limited["overshoot_m"] == pytest.approx(1.004, abs=0.005)
    predicted = _predicted_overshoot(design, "printed")
    assert predicted == pytest.approx(0.981, abs=0.005)
    assert free["overshoot_m"] == pytest.approx(predicted, rel=OVERSHOOT_TOLERANCE)
    assert _predicted_overshoot(design, "printed", with_attitude=False) == pytest.approx(0.366 * LARGE_STEP, abs=0.005)


@pytest.mark.parametrize("lam", [None, 1.0, 1.5], ids=["zeta_wn", "1.0", "1.5"])
def test_derived_pid_overshoot_depends_on_lambda(lam):
    """Simulated way-point overshoot of the derived PID vs the linear prediction, for lambda = zeta wn, 1, 1.5."""
    base = preset("ardrone2")
    design = base if lam is None else base.with_overrides(lam=[lam] * 3)
    simulated = scenario_metrics(simulate(design, "waypoints_step", "pid"), "waypoints_step")["overshoot_m"]
    predicted = _predicted_overshoot(design, "derived")
    assert simulated == pytest.approx(predicted, rel=OVERSHOOT_TOLERANCE)
    expected = {None: (0.059, 0.058, 0.074), 1.0: (0.229, 0.226, 0.254), 1.5: (0.428, 0.412, 0.449)}[lam]
    assert simulated == pytest.approx(expected[0], abs=0.005)
    assert predicted == pytest.approx(expected[1], abs=0.005)
    assert _predicted_overshoot(design, "derived", with_attitude=False) == pytest.approx(expected[2], abs=0.005)


def test_derived_step_overshoot_grows_with_lambda():
    """Closed form lam (2 zeta wn s + wn^2)/((s + lam)(s^2 + 2 zeta wn s + wn^2)): 2.7, 8.5, 15.5 % on x."""
    loops = sr.designed_loops()
    sym = loops["symbols"]
    wn, zeta = 1.26, 0.60
    percent = []
    for lam in (zeta * wn, 1.0, 1.5, 3.0, 10.0):
        num, den = sr.coefficients(loops["derived"].subs({sym["wn"]: wn, sym["zeta"]: zeta, sym["lam"]: lam}))
        percent.append(ct.step_info(ct.tf(num, den))["Overshoot"])
    assert percent[:3] == pytest.approx([2.72, 8.52, 15.48], abs=0.05)
    assert all(a < b for a, b in zip(percent, percent[1:]))
    # lam -> oo: the second-order loop with the zero of (2 zeta wn s + wn^2)
    num, den = [2 * zeta * wn, wn**2], [1, 2 * zeta * wn, wn**2]
    assert percent[-1] < ct.step_info(ct.tf(num, den))["Overshoot"]


# ---------------------------------------------------------------- assumptions


def test_assumptions_list_the_scenario_constants():
    """The 8 s and 2.5 s holds and the 1 m square are recorded as ASSUMPTIONS, rendered, and are what is flown."""
    from quadsym.derivations.errata import ASSUMPTIONS, render_markdown

    whats = {a.what: a for a in ASSUMPTIONS}
    assert set(whats) >= {"Fig. 12 way-point hold", "Fig. 13 square hold", "Fig. 13 square side"}
    text = render_markdown()
    heading = "## Assumptions: scenario constants the paper does not give"
    assert heading in text
    below = text.split(heading, 1)[1]
    for a in whats.values():
        assert f"**{a.what}: {a.value}** (ASSUMPTION)" in below
    waypoints, square = scenario_trajectory("waypoints"), scenario_trajectory("square")
    assert waypoints.hold == 8.0 and whats["Fig. 12 way-point hold"].value.startswith("8 s")
    assert square.hold == 2.5 and whats["Fig. 13 square hold"].value.startswith("2.5 s")
    side = np.ptp(square.points[:, 0])
    steps = np.linalg.norm(np.diff(square.points, axis=0), axis=1)
    assert side == 1.0 and np.allclose(steps, 0.5) and whats["Fig. 13 square side"].value.startswith("1 m")
