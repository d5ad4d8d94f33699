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
