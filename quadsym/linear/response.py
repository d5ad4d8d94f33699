"""Linear responses of the outer loop with a perfect attitude loop (python-control).

Two responses per axis, both from the gains alone:

- the *guaranteed* one: the position error after an initial offset e(0) = 1 m
  at rest, with the PID's integrator started at -e(0)/lambda so that the PID
  is the backstepping law. Its poles are the designed ones and nothing else.
- a *reference step* without feed-forward (x_d jumps by 1 m): the closed loop
  X/X_d = (gD s^2 + gP s + gI)/(s^3 + gD s^2 + gP s + gI) has the PID's zeros,
  which make it overshoot even though every pole is well damped. This is the
  derivative acting on the error; as flown (the derivative on the measured
  velocity, goal points without velocity) the zero of D is absent and the
  printed PID overshoots more, 36.5 % (``quadsym.derivations.step_response``,
  ERRATA.md).
"""

import numpy as np

__all__ = ["outer_loop_responses"]


def outer_loop_responses(gains, duration=None, samples=1000):
    """Compute both responses for every axis.

    Parameters
    ----------
    gains : DesignGains
        Gains of the three axes (P, I, D and their roots).
    duration : float, optional
        Time span (s). Default: 8 / (slowest real part of the designed roots).
    samples : int, optional
        Number of time samples.

    Returns
    -------
    dict
        axis -> {"t", "error_from_offset", "reference_step", "overshoot_m"}
        (s, m, m, m): overshoot of the reference step per metre of step.
    """
    import control as ct

    if duration is None:
        slowest = min(-max(z.real for z in g.roots) for g in gains.axes.values())
        duration = 8.0 / slowest
    t = np.linspace(0.0, duration, samples)
    grav = gains.design.vehicle.gravity
    result = {}
    for axis, g in gains.axes.items():
        gp, gi, gd = grav * g.p, grav * g.i, grav * g.d
        # state (sigma, e, e_dot): sigma' = e, e'' = -(gP e + gD e' + gI sigma)
        a = np.array([[0, 1, 0], [0, 0, 1], [-gi, -gp, -gd]])
        plant = ct.ss(a, np.zeros((3, 1)), np.array([[0, 1, 0]]), 0)
        offset = ct.initial_response(plant, t, X0=[-1.0 / g.lam, 1.0, 0.0])
        step = ct.step_response(ct.tf([gd, gp, gi], [1, gd, gp, gi]), t)
        y = np.asarray(step.outputs).ravel()
        result[axis] = {
            "t": t,
            "error_from_offset": np.asarray(offset.outputs).ravel(),
            "reference_step": y,
            "overshoot_m": float(max(y.max() - 1.0, 0.0)),
        }
    return result
