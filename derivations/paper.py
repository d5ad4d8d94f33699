"""The paper's equations exactly as printed, where they differ from the derivation.

These are transcriptions of the printed text (read through the PDF
extraction's garbling), kept so the tests can show each erratum: the
printed form fails an identity the corrected form passes. Nothing in
quadsym uses them.
"""

import sympy as sp

__all__ = [
    "euler_rate_matrix_printed",
    "rotational_dynamics_printed",
    "body_translational_dynamics_printed",
    "error_dynamics_printed",
    "body_frame_error_printed",
    "SLIDING_BOUNDS_PRINTED",
    "vertical_acceleration_printed",
    "lyapunov_derivative_printed",
    "IDENTIFIED_SEC8",
    "TABLE_1_PRINTED",
    "EQUATIONS_SEC4",
    "SEC73_PID_CITATION_PRINTED",
]


def euler_rate_matrix_printed(phi, theta):
    """Eq. (1) as printed: [[1, 0, -s th], [0, c th, c th s ph], [0, -s ph, c th c ph]] (also (42)).

    Parameters
    ----------
    phi, theta : sympy.Expr
        Roll and pitch (rad).

    Returns
    -------
    sympy.Matrix
        The printed W (3x3).
    """
    s, c = sp.sin, sp.cos
    return sp.Matrix([[1, 0, -s(theta)], [0, c(theta), c(theta) * s(phi)], [0, -s(phi), c(theta) * c(phi)]])


def rotational_dynamics_printed(w, torque, inertia):
    """Eq. (2) as printed: I w_dot = S(w) I w + tau, with S(w) x = w x x.

    Parameters
    ----------
    w : sympy.Matrix
        Body rates (p, q, r) (rad/s).
    torque : sequence of 3 sympy.Expr
        Body torques (N m).
    inertia : sequence of 3 sympy.Expr
        Principal moments (kg m^2).

    Returns
    -------
    sympy.Matrix
        w_dot by the printed equation (rad/s^2).
    """
    iw = sp.Matrix([inertia[k] * w[k] for k in range(3)])
    rhs = w.cross(iw) + sp.Matrix(torque)
    return sp.Matrix([rhs[k] / inertia[k] for k in range(3)])


def body_translational_dynamics_printed(rotation, thrust, mass, gravity):
    """Eq. (3) as printed: m U_dot = [0, 0, mu]^T - R F_g (no transport term).

    Parameters
    ----------
    rotation : sympy.Matrix
        R of (4), Earth to body (3x3).
    thrust : sympy.Expr
        Total thrust mu (N).
    mass : sympy.Expr
        Mass m (kg).
    gravity : sympy.Expr
        Gravitational acceleration g (m/s^2).

    Returns
    -------
    sympy.Matrix
        U_dot by the printed equation (m/s^2).
    """
    return (sp.Matrix([0, 0, thrust]) - rotation * sp.Matrix([0, 0, mass * gravity])) / mass


def error_dynamics_printed(r, rho, force_error, mass, kr, ki):
    """Eq. (12) as printed: m r_dot = -K_r r - K_i int r dt + F~_d; returns r_dot.

    Parameters
    ----------
    r : sympy.Matrix
        Sliding variable (m/s).
    rho : sympy.Matrix
        Its integral int r dt (m).
    force_error : sympy.Matrix
        Force error F~_d (N).
    mass : sympy.Expr
        Mass m (kg).
    kr : sequence of 3 sympy.Expr
        K_r per axis (kg/s).
    ki : sequence of 3 sympy.Expr
        K_i per axis (kg/s^2).

    Returns
    -------
    sympy.Matrix
        r_dot by the printed equation (m/s^2).
    """
    return sp.Matrix([(-kr[k] * r[k] - ki[k] * rho[k] + force_error[k]) / mass for k in range(3)])


def body_frame_error_printed(rotation, e):
    """Eq. (31) as printed: e_B = R e, with the full attitude R of (4).

    Parameters
    ----------
    rotation : sympy.Matrix
        R of (4) (3x3).
    e : sympy.Matrix
        Earth-frame position error (m).

    Returns
    -------
    sympy.Matrix
        The printed body-frame error e_B (m).
    """
    return rotation @ e


#: Eq. (13) as printed: ||e|| <= ||r|| / sigma_min(lambda), ||e_dot|| <= ||r||, as the factors
#: c_e, c_edot of ||e|| <= c_e ||r||, ||e_dot|| <= c_edot ||r|| for a scalar lambda (sigma_min = lambda).
SLIDING_BOUNDS_PRINTED = {"e": lambda lam: 1 / lam, "e_dot": lambda lam: 1}


def vertical_acceleration_printed(thrust, phi, theta, mass, gravity):
    """Eq. (20) as printed: w_dot = mu / m - g cos(phi) cos(theta) (from the printed (3)).

    Parameters
    ----------
    thrust : sympy.Expr
        Total thrust mu (N).
    phi, theta : sympy.Expr
        Roll and pitch (rad).
    mass, gravity : sympy.Expr
        m (kg), g (m/s^2).

    Returns
    -------
    sympy.Expr
        The body-frame vertical acceleration w_dot by (20) (m/s^2).
    """
    return thrust / mass - gravity * sp.cos(phi) * sp.cos(theta)


def lyapunov_derivative_printed(r, rho, force_error, p1, p2, kr, ki, mass):
    """Eq. (48) as printed.

    L_dot = -r^T (P1 K_r/m) r - r^T (P1 K_i/m) [int r] + r^T P1 F~_d/m - [int r^T] P2 r.
    (The PDF extraction gives "+ r^T P1 F~_d/m - [int_0^t r^T dt] P2 r": the
    last term carries a minus sign.)

    Parameters
    ----------
    r, rho, force_error : sympy.Matrix
        r, int r dt, F~_d (3x1).
    p1, p2, kr, ki : sympy.Matrix
        P1, P2, K_r, K_i (3x3).
    mass : sympy.Expr
        m (kg).

    Returns
    -------
    sympy.Expr
        The printed L_dot.
    """
    return sp.expand((-(r.T * p1 * kr * r) / mass - (r.T * p1 * ki * rho) / mass + (r.T * p1 * force_error) / mass
                      - (rho.T * p2 * r))[0])


#: Sec. 8: "we get the wn as 1.26-1.22 rad/s and zeta as 0.60-0.59 to control the quadrotor's
#: pitch and roll angles respectively. These values are substituted in (15) and (34)-(36)".
IDENTIFIED_SEC8 = {"pitch": {"wn": 1.26, "zeta": 0.60}, "roll": {"wn": 1.22, "zeta": 0.59}}

#: Table 1 as printed, entries as strings (their printed digits), with its caption.
TABLE_1_PRINTED = {
    "caption": "Table 1 The four test cases used to generate the experimental results for this section.",
    "header": ("Percent of error", "8-figure", "Circle"),
    ("figure8", "backstepping"): "2.3356",
    ("figure8", "pid"): "2.33357",
    ("circle", "backstepping"): "1.8655",
    ("circle", "pid"): "1.8654",
}

#: What the equations around the PID define, as printed (Sec. 4): (34)-(36) are the gain assumptions,
#: (37)-(38) the body-frame PID, "the final PID gains in equations (37) and (38)" (Sec. 4, twice).
EQUATIONS_SEC4 = {
    "(34)": "lambda = c1 I",
    "(35)": "K_r = c2 I",
    "(36)": "K_i = c3 I",
    "(37)": "theta_d = x_Bdd/g + (c2 c1 + c3)/(m g) e_Bx + (m c1 + c2)/(m g) e_Bx_dot + c1 c3/(m g) int e_Bx dt",
    "(38)": "phi_d = -(y_Bdd/g + (c2 c1 + c3)/(m g) e_By + (m c1 + c2)/(m g) e_By_dot + c1 c3/(m g) int e_By dt)",
}

#: Sec. 7.3: "if the proposed control algorithms in Section 4 used, functions (36), (37) used": the
#: equations it cites as the Section-4 law, as printed.
SEC73_PID_CITATION_PRINTED = ("(36)", "(37)")
