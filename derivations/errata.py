"""The record of where the paper's printed equations differ from the derivation.

One entry per discrepancy, each naming the test that shows it. ``ERRATA.md``
at the top of the repository is generated from this list::

    python -m quadsym.derivations.errata           # rewrite ERRATA.md
    python -m quadsym.derivations.errata --check   # exit 1 if it is stale

and a test keeps the two in step. Later work adds its entries here.
"""

import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Erratum", "ERRATA", "Assumption", "ASSUMPTIONS", "render_markdown", "main"]


@dataclass(frozen=True)
class Erratum:
    """One discrepancy between the paper and the derivation.

    Parameters
    ----------
    equations : str
        Equation numbers concerned, e.g. "(1), (42)".
    printed : str
        What the paper prints (plain-text maths).
    corrected : str
        What the derivation gives, and quadsym uses.
    why : str
        How the derivation shows it.
    tests : tuple of str
        pytest node ids of the tests that show it.
    where : str
        The code that implements the corrected form.
    """

    equations: str
    printed: str
    corrected: str
    why: str
    tests: tuple
    where: str


ERRATA = (
    Erratum(
        equations="(1), (42)",
        printed="w_B = [[1, 0, -s th], [0, c th, c th s ph], [0, -s ph, c th c ph]] eta_dot",
        corrected="w_B = [[1, 0, -s th], [0, c ph, s ph c th], [0, -s ph, c ph c th]] eta_dot",
        why=(
            "The body rates of the 3-2-1 sequence satisfy S(w_B) = -R_dot R^T for the R of (4). "
            "The corrected matrix satisfies it identically; the printed (2,2) entry cos(theta) "
            "leaves q wrong by theta_dot (cos(theta) - cos(phi))."
        ),
        tests=(
            "tests/test_model.py::test_euler_rates_satisfy_rotation_identity",
            "tests/test_model.py::test_printed_euler_rates_fail_rotation_identity",
        ),
        where="quadsym/laws/equations.py: euler_rate_matrix",
    ),
    Erratum(
        equations="(2)",
        printed="I_B w_dot = S(w_B) I_B w_B + tau_B",
        corrected="I_B w_dot = -S(w_B) I_B w_B + tau_B   (S(w) x = w x x, the S that (1) implies)",
        why=(
            "Without torque the angular momentum R^T I w in the Earth frame is constant (Euler). "
            "With the corrected sign its time derivative along the model is zero; with the "
            "printed sign it is 2 R^T (w x I w), non-zero for any asymmetric spin."
        ),
        tests=(
            "tests/test_model.py::test_angular_momentum_conserved",
            "tests/test_model.py::test_printed_rotational_dynamics_break_angular_momentum",
        ),
        where="quadsym/laws/equations.py: rotational_dynamics",
    ),
    Erratum(
        equations="(3)",
        printed="m U_dot = [0 0 mu]^T - R F_g",
        corrected="m U_dot = [0 0 mu]^T - R F_g - m w_B x U",
        why=(
            "U is measured in the rotating body frame, so d/dt (R^T U) = R^T (U_dot + w x U). "
            "With the transport term the body-frame model reproduces the Earth-frame (5) "
            "exactly; without it the two disagree whenever the vehicle rotates while moving."
        ),
        tests=(
            "tests/test_model.py::test_body_and_earth_translational_dynamics_agree",
            "tests/test_model.py::test_printed_body_dynamics_disagree_with_earth_frame",
        ),
        where="quadsym/laws/equations.py: body_translational_dynamics",
    ),
    Erratum(
        equations="(12), (48), (50)",
        printed="m r_dot = -K_r r - K_i int r dt + F~_d",
        corrected="m r_dot = -K_r r - K_i int r dt - F~_d, hence L_dot = -r^T (P1 K_r/m) r - r^T P1 F~_d/m",
        why=(
            "Substituting (7) with F~_d = F - F_d and the force (11) into the derivative of (9) "
            "gives -F~_d (the force error enters m xi_ddot with +, and e = xi_d - xi with -). "
            "The sign carries into (48) and (50)."
        ),
        tests=(
            "tests/test_backstepping.py::test_error_dynamics_derived",
            "tests/test_backstepping.py::test_printed_error_dynamics_sign",
            "tests/test_lyapunov.py::test_lyapunov_derivative_closed_form",
        ),
        where="derivations/backstepping.py: error_dynamics",
    ),
    Erratum(
        equations="(29), (30)",
        printed=(
            "theta_d = [1 0 0][xi_dd/g + (K_r lam + K_i)/(mg) e + (m lam + K_r)/(mg) e_dot + "
            "K_i lam/(mg) int e dt], phi_d = -[0 1 0][...]"
        ),
        corrected=(
            "the same P, I, D, plus the constant -K_i (e(0) + lam sigma(0))/(mg) from "
            "int_0^t r = e - e(0) + lam (sigma - sigma(0)); zero only if the integrator starts at "
            "sigma(0) = -e(0)/lam. The Earth-frame components are right only for psi_d = 0: in "
            "general theta_d = (a_x cos psi + a_y sin psi)/g, phi_d = (a_x sin psi - a_y cos psi)/g "
            "with a = xi_dd + g (P e + D e_dot + I int e)."
        ),
        why=(
            "Coefficient extraction of (11) substituted into (22)-(23) with f_z,d = mg gives "
            "exactly the printed P, I, D (they are right), a constant term the paper drops, and "
            "cos/sin psi_d factors. With the integrator started at 0 the PID and the backstepping "
            "law differ by K_i e(0)/(mg) rad, for ever. Replacing f_z,d by m g (26) is an "
            "approximation, not an error; its exact size is derived as well."
        ),
        tests=(
            "tests/test_pid_derivation.py::test_derived_gains_equal_closed_form",
            "tests/test_pid_derivation.py::test_dropped_constant_vanishes_only_for_integrator_start",
            "tests/test_pid_law.py::test_pid_equals_small_angle_backstepping_with_integrator_start",
            "tests/test_pid_law.py::test_pid_with_zero_integrator_start_is_offset",
            "tests/test_pid_derivation.py::test_yaw_coefficients",
        ),
        where="quadsym/laws/equations.py: pid_acceleration, pid_attitude; quadsym/laws/pid.py: integrator_initial_condition",
    ),
    Erratum(
        equations="(31), (37), (38)",
        printed="e_B = R e with the full attitude R of (4); (37)-(38) apply P, I, D to e_B and its derivative and integral",
        corrected=(
            "rotate the Earth-frame PID output by the yaw alone: [theta_d, -phi_d] g = Rz(psi)^T "
            "[a_x, a_y]; the integral is of the Earth-frame error"
        ),
        why=(
            "(22)-(23) contain psi_d only. The full R also mixes the altitude error into theta_d "
            "and phi_d through the current roll and pitch, and d/dt (R e) != R e_dot when the "
            "vehicle rotates, so (37)-(38) are not the derived law unless phi = theta = 0 and "
            "psi is constant."
        ),
        tests=("tests/test_pid_law.py::test_printed_body_frame_error_is_not_the_derived_law",),
        where="quadsym/laws/equations.py: pid_attitude",
    ),
    Erratum(
        equations="(51)",
        printed="L_dot = -r^T (P1 K_r/m) r, 'which is negative definite'",
        corrected=(
            "negative semi-definite in the state (r, int r): it is 0 for r = 0, int r != 0. "
            "Asymptotic stability follows by LaSalle (r = 0 for all t forces int r = 0 through "
            "(12)), and needs P1 to commute with K_i (e.g. diagonal) for (49) to be symmetric."
        ),
        why="The derived L_dot does not depend on int r; on r = 0 it vanishes while L > 0.",
        tests=(
            "tests/test_lyapunov.py::test_lyapunov_derivative_is_only_semidefinite",
            "tests/test_lyapunov.py::test_lasalle_invariant_set_is_origin",
            "tests/test_lyapunov.py::test_general_p1_breaks_cancellation",
        ),
        where="derivations/lyapunov.py",
    ),
    Erratum(
        equations="(43)",
        printed="Omega_2d = Omega_h + dO_net + dO_phi - dO_psi, Omega_4d = Omega_h + dO_net - dO_phi - dO_psi",
        corrected="Omega_2d = Omega_h + dO_net - dO_phi - dO_psi, Omega_4d = Omega_h + dO_net + dO_phi - dO_psi",
        why=(
            "By (39) tau_phi = l t (Omega_4^2 - Omega_2^2): the printed column gives tau_phi = -4 l t Omega_h dO_phi "
            "to first order, a roll torque opposite to the roll command, and an unstable roll loop. The theta and "
            "psi columns agree with (39)."
        ),
        tests=(
            "tests/test_mixer.py::test_printed_mixer_gives_wrong_roll_sign",
            "tests/test_mixer.py::test_linear_mixer_first_order",
            "tests/test_mixer.py::test_exact_mixer_reproduces_thrust_and_torques",
        ),
        where="quadsym/laws/mixer.py: linear_mixer, exact_mixer",
    ),
    Erratum(
        equations="(44)",
        printed="Omega_h = m g / (4 t)",
        corrected="Omega_h = sqrt(m g / (4 t))",
        why="Four rotors of thrust t Omega^2 carry m g; the printed form has units of 1/s^2, not rad/s.",
        tests=("tests/test_mixer.py::test_printed_hover_speed_has_wrong_units",
               "tests/test_closed_loop.py::test_hover_is_held_with_rotors_at_hover_speed"),
        where="quadsym/laws/rotors.py: hover_rotor_speed",
    ),
    Erratum(
        equations="Sec. 5, text after (39)",
        printed="'while first and fourth rotor turn anti-clockwise, the other two turn clockwise'",
        corrected=(
            "the yaw torque d (Omega_1^2 + Omega_3^2 - Omega_2^2 - Omega_4^2) of (39) needs rotors 1 and 3 to spin "
            "one way and 2 and 4 the other (1, 3 clockwise seen from above in the + layout (39) implies)"
        ),
        why="The reaction torques -spin_i d Omega_i^2 of the printed spins do not sum to (39)'s tau_psi.",
        tests=("tests/test_rotor_layout.py::test_torques_39_are_r_cross_f_of_the_documented_layout",
               "tests/test_rotor_layout.py::test_printed_spin_directions_contradict_39"),
        where="quadsym/laws/rotors.py (module docstring)",
    ),
    Erratum(
        equations="(53)",
        printed="[[1, t, t^2, t^3], [(0,) 1, 2t, 3t^2], [(0, 0,) 2, 6t], [(0, 0, 0,) 6]] [a b c d]^T = [xi_ti, xi_ti+1, xi_dot_ti, xi_dot_ti+1]^T",
        corrected=(
            "[[1, 0, 0, 0], [1, T, T^2, T^3], [0, 1, 0, 0], [0, 1, 2T, 3T^2]] [a b c d]^T = "
            "[xi_i, xi_i+1, xi_dot_i, xi_dot_i+1]^T for the segment xi(tau) = a + b tau + c tau^2 + d tau^3, tau in [0, T]"
        ),
        why=(
            "The printed rows are position, velocity, acceleration and jerk at one instant; the conditions (52) "
            "are position and velocity at both ends. Solving the printed system does not meet (52)."
        ),
        tests=("tests/test_trajectories.py::test_cubic_segments_meet_end_conditions",
               "tests/test_trajectories.py::test_printed_segment_matrix_is_not_the_system"),
        where="quadsym/sim/trajectories.py: hermite_coefficients; derivations/trajectory.py",
    ),
    Erratum(
        equations="Sec. 8.2 (claim)",
        printed="'the backstepping derived PID position control loop eliminates positional overshoot' (Fig. 12)",
        corrected=(
            "true only of the PID that equals the backstepping law, whose integrator is re-initialised by "
            "-jump/lambda at every reference jump (as at start-up), and even then the overshoot is not zero and "
            "grows with lambda: between goal points xi_dot_d = 0, so D acts on the measured velocity, and the "
            "step loop from m s^2 X = u is X/X_d = lam (2 zeta wn s + wn^2)/((s + lam)(s^2 + 2 zeta wn s + wn^2)): "
            "2.7 / 8.5 / 15.5 % (x axis) for lambda = zeta wn / 1.0 / 1.5; on the 2.83 m step of Fig. 12 "
            "0.058 / 0.226 / 0.412 m by the linear loop with the designed attitude PID, 0.059 / 0.229 / 0.428 m "
            "simulated. The PID as printed, integrating e alone, with D on the measured velocity as flown, has "
            "X/X_d = (gP s + gI)/(s^3 + gD s^2 + gP s + gI) and overshoots a step by 36.5 % (x; 36.9 % y), not "
            "'about 30 %' (29.4 % is the loop with D on the error, (gD s^2 + gP s + gI)/(...), which is not how "
            "it is flown); on the 2.83 m step: 1.04 m linear (perfect attitude), 0.98 m linear with the attitude "
            "PID, 1.004 m simulated (`python -m quadsym.experiments.section8 --only fig12`: 1.004 m, against 0.059 m "
            "for the derived PID and 0.060 m for backstepping; along quadsym's cubic segments, where the reference "
            "does not jump, the printed and derived PID are one law and overshoot 0.010 m alike). The pi/6 tilt limit does not act on that step: the attitude flown for the "
            "PID's acceleration (atan2(a, g), quadsym.laws.equations.pid_flown_attitude) is 0.508 rad at the step"
        ),
        why=(
            "int r is continuous across a reference jump while e + lambda int e jumps with it, so after a jump the "
            "printed PID differs from backstepping by K_i times the jump. The transfer functions are derived from "
            "the double integrator with the PID as flown and, for the compensated PID, again from the error "
            "dynamics (12)-(14); the overshoots come from those closed forms (python-control step_info), "
            "independently of the simulator. The simulated way-point overshoot agrees with the linear loop (outer PID "
            "and designed attitude PID) within 5 % (1.5 to 3.9 %) for the derived PID at each lambda and for the "
            "printed one; the linear loop leaves out the motor lag, the 100 Hz hold and the attitude loop at "
            "large angles (the vehicle reaches 0.31 to 0.63 rad on these steps)."
        ),
        tests=("tests/test_scenarios.py::test_printed_pid_overshoots_goal_points_and_compensated_does_not",
               "tests/test_closed_loop.py::test_pid_reference_jump_compensation_matches_backstepping",
               "tests/test_errata_more.py::test_waypoint_loops_from_the_double_integrator",
               "tests/test_errata_more.py::test_derived_step_loop_equals_backstepping_error_dynamics",
               "tests/test_errata_more.py::test_flown_waypoint_reference_has_no_velocity",
               "tests/test_errata_more.py::test_printed_pid_step_overshoot_is_36_5_percent",
               "tests/test_errata_more.py::test_printed_pid_step_as_flown",
               "tests/test_errata_more.py::test_derived_pid_overshoot_depends_on_lambda",
               "tests/test_errata_more.py::test_derived_step_overshoot_grows_with_lambda",
               "tests/test_errata_section8.py::test_fig12_figures_are_the_commands_output",
               "tests/test_errata_section8.py::test_fig12_step_and_segment_tables_agree_with_the_text"),
        where=("quadsym/sim/closed_loop.py (reference_jumps); derivations/step_response.py; "
               "quadsym/experiments/section8.py (flies the printed PID on the paper's step)"),
    ),
    Erratum(
        equations="(17), (18)",
        printed="theta_d = tan^-1((f_x cos psi + f_y sin psi)/f_z), phi_d = tan^-1(cos theta_d (...)/f_z)",
        corrected=(
            "undefined at f_z,d = 0 and, for f_z,d < 0, tan^-1 of the ratio silently points the "
            "thrust the wrong way. quadsym raises f_z,d to a floor f_z,min > 0 (default 0.1 m g) "
            "before solving with atan2: tilt < pi/2, finite outputs, a flag raised; exact (17)-(19) "
            "wherever f_z,d >= f_z,min"
        ),
        why="Not a misprint but an unstated domain; the behaviour is defined and tested.",
        tests=(
            "tests/test_backstepping.py::test_inverse_kinematics_reproduce_desired_force",
            "tests/test_backstepping.py::test_small_or_negative_fz_is_defined",
        ),
        where="quadsym/laws/equations.py: inverse_kinematics",
    ),
    Erratum(
        equations="(13)",
        printed="||e|| <= ||r|| / sigma_min(lambda), ||e_dot|| <= ||r||",
        corrected=(
            "in sup norms, for ||e(0)|| <= sup ||r|| / sigma_min(lambda): sup ||e|| <= sup ||r|| / sigma_min(lambda) "
            "(as printed) but sup ||e_dot|| <= (1 + sigma_max(lambda)/sigma_min(lambda)) sup ||r||, i.e. "
            "2 sup ||r|| for lambda = c I (34), and the 2 is reached. Read pointwise in t neither bound holds "
            "(after r drops to 0, e decays but is not 0)"
        ),
        why=(
            "Per axis e = r/(s + lam) and e_dot = r s/(s + lam) = r (1 - lam/(s + lam)); the L1 norms of their "
            "impulse responses, the gains between sup norms, are 1/lam and 1 + 1 = 2. With r = +R for a time T, "
            "then -R, e_dot jumps to -R (2 - exp(-lam T)) just after the switch: |e_dot| > ||r|| for every T > 0."
        ),
        tests=("tests/test_errata_more.py::test_sliding_bound_on_e_dot_is_twice_r",
               "tests/test_errata_more.py::test_printed_e_dot_bound_fails_on_a_switching_r",
               "tests/test_errata_more.py::test_e_dot_bound_numerically_with_a_smooth_r"),
        where="derivations/bounds.py (quadsym relies on no bound of (13))",
    ),
    Erratum(
        equations="(20)",
        printed="w_d_dot = mu_d/m - g cos(phi_d) cos(theta_d), 'calculated by using (3)'",
        corrected=(
            "w_dot = mu/m - g cos(phi) cos(theta) - (p v - q u), the z row of the corrected (3); (20) is exact only "
            "where p v = q u (at hover, or without rotation); its linearisation (25) is unaffected"
        ),
        why=(
            "Derived a second way, from the Earth-frame (5): w = (R xi_dot)_z differentiated along the motion with "
            "xi_ddot of (5) and R_dot of (4), then written in U and the body rates of (1). The printed form "
            "follows from the printed (3) and inherits its missing transport term (erratum (3)): pitching at "
            "0.5 rad/s while moving forward at 2 m/s, it leaves out 1 m/s^2."
        ),
        tests=("tests/test_errata_more.py::test_vertical_acceleration_has_transport_term",),
        where=(
            "derivations/model.py: vertical_acceleration_from_earth_frame (quadsym/laws/equations.py: "
            "desired_vertical_acceleration and quadsym/laws/backstepping.py still use the printed (20); the value "
            "reaches only the linear mixer's (45))"
        ),
    ),
    Erratum(
        equations="(34)-(36), with the values of Sec. 8",
        printed=(
            "lambda = c1 I, K_r = c2 I, K_i = c3 I, and Sec. 8: 'wn as 1.26-1.22 rad/s and zeta as 0.60-0.59' "
            "(pitch, roll) 'are substituted in (15) and (34)-(36)'"
        ),
        corrected=(
            "(15) with the identified values gives per-axis gains: K_r = 2 m zeta wn = 1.512 m / 1.440 m (5.0 % "
            "apart), K_i = m wn^2 = 1.588 m / 1.488 m (6.7 %), lambda = zeta wn = 0.756 / 0.720 1/s: not multiples "
            "of I, so (37)-(38) with common c1, c2, c3 cannot carry the identified design. With unequal gains the "
            "Earth-frame PID output must be rotated by the yaw, (22)-(23); rotating the error first differs by "
            "(g_y - g_x) sin(psi)"
        ),
        why=(
            "Matching (14)'s s^2 + (K_r/m) s + K_i/m with s^2 + 2 zeta wn s + wn^2 gives (15) per axis. The "
            "commutator of the yaw rotation with diag(g_x, g_y) is (g_y - g_x) sin(psi) [[0, 1], [1, 0]], zero "
            "only for equal gains or psi = 0: (34)-(36) are what the body-frame form (37)-(38) needs, and the "
            "paper's own values violate them."
        ),
        tests=("tests/test_errata_more.py::test_identified_values_contradict_scalar_gain_matrices",),
        where="quadsym/design/presets.py (per-axis x, y designs); quadsym/laws/equations.py: pid_attitude (rotates the output)",
    ),
    Erratum(
        equations="(48), the P2 term",
        printed=(
            "L_dot = -r^T (P1 K_r/m) r - r^T (P1 K_i/m) [int r dt] + r^T P1 F~_d/m - [int r^T dt] P2 r"
        ),
        corrected=(
            "... + [int_0^t r^T dt] P2 r (plus; the sign of the F~_d term is erratum (12), (48), (50)); with it "
            "P2 = P1 K_i/m (49) cancels the cross terms and gives (50)"
        ),
        why=(
            "(47) is r^T P1 r_dot + [int r^T] P2 r, and substituting (12) changes only its first term. With the "
            "printed minus, (49) leaves -2 r^T P1 K_i [int r]/m in (50), and (48) reduces to (50) only for "
            "P2 = -P1 K_i/m, which is negative definite, contradicting (46)."
        ),
        tests=("tests/test_errata_more.py::test_printed_48_has_wrong_sign_on_p2_term",
               "tests/test_errata_more.py::test_printed_48_with_49_does_not_give_50"),
        where="derivations/lyapunov.py: lyapunov_derivative_before_49, lyapunov_derivative",
    ),
    Erratum(
        equations="Table 1 (caption, precision)",
        printed=(
            "caption 'The four test cases used to generate the experimental results for this section.'; "
            "Percent of error, 8-figure / circle: classical backstepping 2.3356 / 1.8655, backstepping with PID "
            "tracker 2.33357 / 1.8654"
        ),
        corrected=(
            "the table gives Err% = 100 ||xi_d - xi|| / |xi_d| (defined only in the text; its aggregation over time "
            "is not stated) for two controllers on two paths. The PID's 8-figure entry has five decimals where the "
            "others have four: at the table's precision it reads 2.3336 (as quadsym's README reads it), a gap of "
            "0.0020 (0.09 %) to backstepping, not the 0.0001 of the circle. A fourth decimal of Err% means "
            "nothing without the frame origin, the time aggregation and the time shift, which the paper leaves open"
        ),
        why=(
            "Counting the printed digits. Err% divides by |xi_d|, the desired point's distance from the Earth-frame "
            "origin: the same tracking (a 0.05 s lag on a 1 m circle) gives Err% 2.00 at 0.75 m altitude and 1.77 "
            "at 1 m, and a 0.1 ms change of the time shift moves it by 0.004, 40 times the 1e-4 printed."
        ),
        tests=("tests/test_errata_more.py::test_table_1_pid_figure8_entry_has_an_extra_digit",
               "tests/test_errata_more.py::test_err_percent_depends_on_the_origin"),
        where="quadsym/sim/metrics.py (aggregation stated); quadsym/experiments/section8.py: PAPER (keeps the printed 2.33357)",
    ),
    Erratum(
        equations="(45) with (20)",
        printed=(
            "Delta Omega_net = m w_d_dot / (8 t Omega_h) (45), 'the outcome of desired vertical speed', fed with "
            "w_d_dot = mu_d/m - g cos(phi_d) cos(theta_d) (20), which the inner loop tracks (Theorem 1); Sec. 6: "
            "tracking (20) 'guarantees mu_d in (19) is the same as mu_d in (40)'"
        ),
        corrected=(
            "(45) is the first-order expansion of (40) at hover (d mu / d dO_net = 8 t Omega_h, m g = 4 t Omega_h^2 "
            "by the corrected (44)): it makes mu = m g + m w_d_dot, which is mu_d only for the w_d_dot of (25), "
            "mu_d/m - g. Fed with (20) it gives mu = mu_d + m g (1 - cos phi_d cos theta_d). The increment "
            "consistent with (20) is dO_net = (mu_d - m g)/(8 t Omega_h) = m (w_d_dot - g (1 - cos phi_d cos "
            "theta_d))/(8 t Omega_h); with (25), as the PID of Sec. 4 uses it, the printed (45) is right"
        ),
        why=(
            "(20) already counts gravity's projection at the tilt, (45) linearises the thrust about m g, the "
            "untilted hover: the two count cos(phi) cos(theta) differently. The excess is second order in the tilt "
            "while the expansion's own remainder 4 t dO_net^2 is fourth order: 0.25 m g at Assumption 3's pi/6 on "
            "both axes (with f_z,d = m g, to first order, the vehicle climbs at 1.8 m/s^2 where it should hold), 0.045 m g "
            "at a 0.3 rad pitch. A central-difference Jacobian of (39)-(40) confirms 8 t Omega_h; the exact (40) "
            "at the rotor speeds of (43) with (45) shows the excess, and that (25) or the corrected increment "
            "leave only the remainder."
        ),
        tests=("tests/test_errata_paper.py::test_45_is_the_hover_jacobian_of_the_thrust",
               "tests/test_errata_paper.py::test_45_with_20_misses_the_thrust_at_a_tilt"),
        where=(
            "derivations/collective.py (quadsym uses (45) only in the optional linear mixer, quadsym/sim/closed_loop.py "
            "mixer='linear': the PID feeds it mu/m - g (25), right; the backstepping law feeds it (20), "
            "quadsym/laws/backstepping.py, and inherits the excess; the default exact mixer takes mu_d itself)"
        ),
    ),
    Erratum(
        equations="(26)-(28), (25)",
        printed=(
            "theta_d = f_x,d/(m g), phi_d = -f_y,d/(m g), mu_d = m g (28), 'guaranteed by equating f_z,d to m g', "
            "so that by (25) w_d_dot 'becomes zero' (Sec. 7.3 again: the 'time rate of vertical speed command is "
            "set to zero')"
        ),
        corrected=(
            "mu_d = f_z,d (24) with f_z,d the z row of (11): mu_d = m (g + xi_dd,z + g (P e_z + D e_dot_z + "
            "I int e_z dt)), the gains of (29) on z (quadsym flies it tilt-compensated, divided by cos(phi_d) "
            "cos(theta_d)). (28) leaves the altitude without feedback; the paper's flights held it with the "
            "AR.Drone's own altitude hold (Sec. 7.1), which is not part of the derived law"
        ),
        why=(
            "Closing m z_ddot = mu - m g + F at hover on each thrust law taken from the code: with (28) mu_d does "
            "not depend on (int e_z, e_z, e_dot_z), the characteristic polynomial is s^3 (every pole at 0) and a "
            "constant force F moves z by F t^2/(2 m) without bound (10 % more mass than designed: 4.0 m down in "
            "3 s); with (24) it is s^3 + g D s^2 + g P s + g I = (s + lam)(s^2 + 2 zeta wn s + wn^2) by (15) and "
            "(29), the designed poles, and z returns to z_d under F."
        ),
        tests=("tests/test_errata_paper.py::test_printed_26_28_have_no_altitude_feedback",
               "tests/test_errata_paper.py::test_quadsym_altitude_keeps_the_designed_poles",
               "tests/test_errata_paper.py::test_altitude_with_a_mass_error_simulated"),
        where=(
            "quadsym/laws/equations.py: pid_attitude (altitude='pid' is flown; 'paper' is (28), kept for "
            "comparison); derivations/altitude.py"
        ),
    ),
    Erratum(
        equations="Sec. 7.3 (citation of (37), (38))",
        printed="'if the proposed control algorithms in Section 4 used, functions (36), (37) used'",
        corrected=(
            "functions (37), (38) used: the body-frame PID, theta_d (37) and phi_d (38). (36) is the gain "
            "assumption K_i = c3 I, and (37) alone gives no roll command"
        ),
        why=(
            "Of the equations of Sec. 4 only (37) and (38) have an attitude command on their left-hand side, and "
            "Sec. 4 itself twice calls them 'the final PID gains in equations (37) and (38)'. (The law is derived "
            "in the Earth-frame form (29)-(30); quadsym flies the yaw-rotated (22)-(23), erratum (31), (37), (38).)"
        ),
        tests=("tests/test_errata_paper.py::test_sec73_cites_a_gain_assumption_as_the_pid",
               "tests/test_errata_paper.py::test_sec73_citation_in_the_paper_text"),
        where="derivations/citations.py; derivations/paper.py: EQUATIONS_SEC4, SEC73_PID_CITATION_PRINTED",
    ),
)


@dataclass(frozen=True)
class Assumption:
    """A number a scenario needs that the paper does not give (not an erratum: a choice, labelled).

    Parameters
    ----------
    what : str
        The quantity.
    value : str
        The value quadsym uses, with its unit.
    paper : str
        What the paper says about it.
    where : str
        Where it is defined.
    effect : str
        Which reported numbers it sets.
    """

    what: str
    value: str
    paper: str
    where: str
    effect: str


ASSUMPTIONS = (
    Assumption(
        what="Fig. 12 way-point hold",
        value="8 s at each goal point",
        paper="Sec. 8.2 gives the goal points (0, 0, 0.75), (-1, -1, 0.75), (1, 1, 0.75) but no timing",
        where="quadsym/sim/trajectories.py: scenario_trajectory ('waypoints', GoalPoints(..., hold=8.0))",
        effect=(
            "the window in which each step's overshoot is measured (Fig. 12 numbers, erratum Sec. 8.2); 8 s is "
            "about six time constants of the slowest designed pole (lambda = 0.72 1/s), so each step settles"
        ),
    ),
    Assumption(
        what="Fig. 13 square hold",
        value="2.5 s at each goal point",
        paper="Sec. 8.3 gives goal points 0.5 m apart and an infrequently sampled trajectory, but no timing",
        where="quadsym/sim/trajectories.py: scenario_trajectory ('square', GoalPoints(square_goal_points(), hold=2.5))",
        effect="the square's maximum cross-track error and overshoot (Fig. 13, compared with the paper's 0.10 m)",
    ),
    Assumption(
        what="Fig. 13 square side",
        value="1 m (two 0.5 m steps per side, a corner at the hover point)",
        paper="Sec. 8.3 gives 0.5 m between goal points, not the square's size",
        where=(
            "quadsym/sim/trajectories.py: square_goal_points(side=1.0, spacing=0.5); quadsym/sim/scenario_metrics.py: "
            "the corners used for the cross-track error"
        ),
        effect="the square's path and so its cross-track error (Fig. 13)",
    ),
)


def render_markdown():
    """The text of ERRATA.md.

    Returns
    -------
    str
        Markdown: a header, one section per entry of :data:`ERRATA`, then the list of :data:`ASSUMPTIONS`.
    """
    lines = [
        "# Errata: where quadsym departs from the paper",
        "",
        "Kartal, Kolaric, Lopez, Dogan, Lewis, \"Backstepping approach for design of PID controller with",
        "guaranteed performance for micro-air UAV\", Control Theory and Technology 18(1):4-18, 2020.",
        "",
        "Generated by `python -m quadsym.derivations.errata` from `derivations/errata.py`; do not edit by hand.",
        "Each entry names the tests that show it: the printed form fails a check the corrected form passes.",
        "",
    ]
    for n, item in enumerate(ERRATA, 1):
        lines += [
            f"## {n}. Eq. {item.equations}",
            "",
            f"- **Printed:** {item.printed}",
            f"- **Derived (used):** {item.corrected}",
            f"- **Why:** {item.why}",
            f"- **Code:** `{item.where}`",
            "- **Tests:** " + ", ".join(f"`{t}`" for t in item.tests),
            "",
        ]
    lines += [
        "## Assumptions: scenario constants the paper does not give",
        "",
        "Not errata: numbers the simulated scenarios need and the paper leaves open, labelled ASSUMPTION.",
        "",
    ]
    for item in ASSUMPTIONS:
        lines += [
            f"- **{item.what}: {item.value}** (ASSUMPTION). Paper: {item.paper}. Defined in `{item.where}`. "
            f"Sets: {item.effect}.",
        ]
    lines.append("")
    return "\n".join(lines)


def main(argv=None):
    """Write ERRATA.md (or, with --check, report whether it is current).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (``--out PATH``, ``--check``); default
        ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0, or 1 when ``--check`` finds the file stale.
    """
    from quadsym.common.parsing import ModuleParser

    parser = ModuleParser(prog="python -m quadsym.derivations.errata")
    parser.add_argument("--out", default="ERRATA.md", help="file to write (default ERRATA.md)")
    parser.add_argument("--check", action="store_true", help="exit 1 if the file differs from the record")
    args = parser.parse_args(argv)
    path = Path(args.out)
    text = render_markdown()
    if args.check:
        current = path.read_text() if path.exists() else ""
        if current != text:
            print(f"{path} is stale: run python -m quadsym.derivations.errata", file=sys.stderr)
            return 1
        return 0
    path.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
