"""The sampled closed loop linearised about hover, and its frequency response.

The outer-period map s_{k+1} = F(s_k, ref_k) of ``quadsym.sim.closed_loop`` is
differentiated with CasADi at the hover equilibrium, giving the discrete
LTI system of the *complete* loop (plant, motor lag, inner attitude loop,
mixer, outer law, zero-order hold). Its response to a sinusoidal reference
predicts the steady tracking error of a circle or figure-8 independently of
the nonlinear simulation.
"""

import numpy as np

from quadsym.sim.closed_loop import LOOP_STATE_SIZE, REFERENCE_SIZE, outer_period_function
from quadsym.sim.plant import hover_state
from quadsym.common.docs import shared_doc
from quadsym.sim.closed_loop import LOOP_DOCS

__all__ = ["hover_equilibrium", "linearized_loop", "reference_phasor", "steady_error_amplitude", "linear_prediction"]


@shared_doc(**LOOP_DOCS)
def hover_equilibrium(cfg, point=(0.0, 0.0, 0.75)):
    """Loop state and reference at which the loop hovers at ``point`` (m): a fixed point of F.

    {{Parameters: cfg2, point}}

    Returns
    -------
    s : numpy.ndarray, shape (31,)
        Loop state: the plant hovering at ``point`` (rotors at Omega_h),
        zero integrators, last measurement = hover position and zero
        velocity, previous reference = ``point``.
    ref : numpy.ndarray, shape (9,)
        Reference: position ``point`` (m), zero velocity and acceleration.
    """
    x = hover_state(cfg.design.vehicle, point)
    s = np.zeros(LOOP_STATE_SIZE)
    s[:16] = x
    s[22:28] = x[:6]
    s[28:31] = point
    ref = np.zeros(REFERENCE_SIZE)
    ref[0:3] = point
    return s, ref


@shared_doc(**LOOP_DOCS)
def linearized_loop(cfg, point=(0.0, 0.0, 0.75)):
    """A = dF/ds and B = dF/dref at hover (motors on, no noise, no drop).

    {{Parameters: cfg2, point}}

    Returns
    -------
    (A, B, s_eq, ref_eq)
        A (31, 31), B (31, 9) and the equilibrium.
    """
    import casadi as ca

    fn = outer_period_function(cfg)
    s = ca.SX.sym("s", LOOP_STATE_SIZE)
    ref = ca.SX.sym("ref", REFERENCE_SIZE)
    s_next, _ = fn(s, ref, ca.SX.zeros(6), 0, 1, ca.SX.zeros(3))
    jac = ca.Function("quadsym_loop_jacobian", [s, ref], [ca.jacobian(s_next, s), ca.jacobian(s_next, ref)])
    s_eq, ref_eq = hover_equilibrium(cfg, point)
    a, b = jac(s_eq, ref_eq)
    return np.array(a), np.array(b), s_eq, ref_eq


def reference_phasor(amplitudes, omega):
    """Reference vector phasor for per-axis position phasors (m) at frequency ``omega`` (rad/s).

    ``amplitudes`` are complex numbers X_k with xi_d,k(t) = Re(X_k exp(j omega t));
    velocity and acceleration follow as j omega X and -omega^2 X.

    Parameters
    ----------
    amplitudes : sequence of 3 complex
        Position phasors X of x, y, z (m).
    omega : float
        Angular frequency (rad/s).

    Returns
    -------
    numpy.ndarray, shape (9,), complex
        Phasors of position (m), velocity (m/s) and acceleration (m/s^2).
    """
    x = np.asarray(amplitudes, dtype=complex)
    return np.concatenate([x, 1j * omega * x, -(omega**2) * x])


def steady_error_amplitude(cfg, amplitudes, omega, point=(0.0, 0.0, 0.75)):
    """Predicted steady position-error phasors (m) for a sinusoidal reference, from the linear loop.

    Uses python-control's discrete state-space model evaluated at
    z = exp(j omega T).

    Parameters
    ----------
    cfg : LoopConfig
        The closed loop; T = 1 / ``cfg.rate`` (s).
    amplitudes : sequence of 3 complex
        Reference position phasors of x, y, z (m), see :func:`reference_phasor`.
    omega : float
        Reference angular frequency (rad/s).
    point : sequence of 3 floats, optional
        Hover position the loop is linearised at (m).

    Returns
    -------
    (numpy.ndarray, float)
        Error phasors of x, y, z, and the largest error norm over a period (m).
    """
    import control as ct

    a, b, _, _ = linearized_loop(cfg, point)
    period = 1.0 / cfg.rate
    c = np.zeros((3, LOOP_STATE_SIZE))
    c[:, 0:3] = np.eye(3)
    system = ct.ss(a, b, c, np.zeros((3, REFERENCE_SIZE)), period)
    z = np.exp(1j * omega * period)
    r_hat = reference_phasor(amplitudes, omega)
    # C (zI - A)^-1 B maps ref_k to the position at the start of period k, when ref_k is sampled
    position = system(z) @ r_hat
    error = np.asarray(amplitudes, dtype=complex) - position
    phases = np.linspace(0, 2 * np.pi, 721)
    norms = np.linalg.norm(np.real(np.outer(np.exp(1j * phases), error)), axis=1)
    return error, float(norms.max())


def linear_prediction(cfg, references, point=(0.0, 0.0, 0.75)):
    """Positions the linearised loop predicts for a reference sequence, from hover at ``point``.

    Parameters
    ----------
    cfg : LoopConfig
        The closed loop, linearised by :func:`linearized_loop`.
    references : (K, 9) array
        As for :func:`quadsym.sim.run_loop.run_loop`.
    point : sequence of 3 floats, optional
        Hover position the loop is linearised at and starts from (m).

    Returns
    -------
    (K, 3) array
        Position at the end of each period (m), as ``run_loop`` reports it.
    """
    import control as ct

    a, b, s_eq, ref_eq = linearized_loop(cfg, point)
    c = np.zeros((3, LOOP_STATE_SIZE))
    c[:, 0:3] = np.eye(3)
    system = ct.ss(a, b, c, np.zeros((3, REFERENCE_SIZE)), 1.0 / cfg.rate)
    deviation = np.asarray(references, dtype=float) - ref_eq
    inputs = np.vstack([deviation, deviation[-1:]]).T  # one more sample to reach the end of the last period
    response = ct.forced_response(system, U=inputs)
    return np.asarray(response.outputs).T[1:] + s_eq[0:3]
