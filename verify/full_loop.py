"""Poles of the complete closed loop (plant + inner attitude loop + outer law) about hover.

The continuous-time loop is assembled from the same pieces the simulation
uses (``quadsym.sim.closed_loop.inner_law``, ``outer_law``, ``quadsym.sim.plant``),
linearised with CasADi Jacobians, and its poles and damping computed with
python-control (``poles``, ``damp``). The designed poles (-lambda and the
pair, per axis) are identified among them by a best one-to-one matching;
the rest (attitude, yaw, motors) are reported. The sampled-data loop at the
controller rate is the Jacobian of the outer-period map
(``quadsym.linear.linearize``), whose z-plane poles are compared with exp(s T).

With a parametric inner model (``quadsym.design.inner``) the complete loop is,
per axis, the outer law x the inner channel x the double integrator, its delay
by Pade (:func:`inner_model_loop_poles`); quadsym's own attitude loop, which
such a vehicle does not fly, takes no part.
"""

import numpy as np
from scipy.optimize import linear_sum_assignment

from quadsym.sim.closed_loop import inner_law, outer_law
from quadsym.design.gains import design_gains, designed_roots
from quadsym.sim.plant import plant_rhs

__all__ = ["continuous_loop_matrix", "PoleReport", "full_loop_poles", "sampled_loop_poles",
           "inner_model_loop_poles"]


def continuous_loop_matrix(cfg, point=(0.0, 0.0, 0.75)):
    """A of the continuous closed loop linearised at hover at ``point``.

    State: plant (12), rotor speeds (4, if the motors lag), attitude
    integrators (3), outer integrator (3).

    Parameters
    ----------
    cfg : LoopConfig
        The closed loop (design, law, mixer, motor lag).
    point : sequence of 3 floats, optional
        Hover position (m). Default (0, 0, 0.75).

    Returns
    -------
    numpy.ndarray, shape (n, n)
        A, n = 18 without motor lag, 22 with it (eigenvalues in 1/s).

    Raises
    ------
    ArithmeticError
        If hover at ``point`` is not an equilibrium (residual above 1e-9).
    """
    import casadi as ca

    from quadsym.laws.backend import casadi_ops

    v = cfg.design.vehicle
    lag = cfg.motor_lag and v.motor_time_constant > 0
    n = 12 + (4 if lag else 0) + 6
    xc = ca.SX.sym("xc", n)
    body = xc[0:12]
    omega = xc[12:16] if lag else None
    att = xc[n - 6:n - 3]
    integ = xc[n - 3:n]
    ref = ca.DM([*point, 0, 0, 0, 0, 0, 0])
    cmd, integ_rate, _ = outer_law(cfg, body[0:6], ref, integ)
    plant_state = ca.vertcat(body, omega if lag else ca.SX.zeros(4))
    omega_cmd, att_rate = inner_law(cfg, plant_state, att, cmd)
    actual = omega if lag else omega_cmd
    rigid = plant_rhs(casadi_ops(), body, actual, v)
    parts = [rigid]
    if lag:
        parts.append((omega_cmd - omega) / v.motor_time_constant)
    parts += [att_rate, integ_rate]
    f = ca.vertcat(*parts)
    jac = ca.Function("quadsym_continuous_loop_jacobian", [xc], [ca.jacobian(f, xc), f])
    eq = np.zeros(n)
    eq[0:3] = point
    if lag:
        eq[12:16] = v.hover_rotor_speed
    a, residual = jac(eq)
    if np.max(np.abs(np.array(residual))) > 1e-9:
        raise ArithmeticError("hover is not an equilibrium of the continuous loop")
    return np.array(a)


class PoleReport:
    """Poles of a loop and the designed ones identified among them.

    Parameters
    ----------
    poles : numpy.ndarray
        All poles (1/s, or z for a sampled loop).
    designed : dict
        axis -> list of (designed pole, matched pole, relative deviation).
    others : list of (pole, natural frequency, damping)
        Poles not matched to a designed one; natural frequency in rad/s.

    Attributes
    ----------
    poles, designed, others
        As given.
    max_deviation : float
        Largest relative deviation of a matched pole.
    """

    def __init__(self, poles, designed, others):
        self.poles = poles
        self.designed = designed
        self.others = others
        self.max_deviation = max(dev for rows in designed.values() for _, _, dev in rows)

    def to_dict(self):
        """Plain-JSON view.

        Returns
        -------
        dict
            ``max_deviation``; ``designed``: axis -> list of {"designed",
            "found", "deviation"}; ``others``: list of {"pole", "wn", "zeta"};
            complex numbers as ``[re, im]``.
        """
        c = lambda z: [float(np.real(z)), float(np.imag(z))]  # noqa: E731
        return {
            "max_deviation": self.max_deviation,
            "designed": {a: [{"designed": c(d), "found": c(f), "deviation": dev} for d, f, dev in rows]
                         for a, rows in self.designed.items()},
            "others": [{"pole": c(p), "wn": w, "zeta": z} for p, w, z in self.others],
        }


def _identify(poles, targets_by_axis, mapping=lambda z: z):
    flat = [(axis, t) for axis, targets in targets_by_axis.items() for t in targets]
    mapped = np.array([mapping(t) for _, t in flat])
    cost = np.abs(mapped[:, None] - poles[None, :]) / np.abs(mapped)[:, None]
    rows, cols = linear_sum_assignment(cost)
    designed = {axis: [] for axis in targets_by_axis}
    for r, c in zip(rows, cols):
        axis, target = flat[r]
        designed[axis].append((mapping(target), poles[c], float(cost[r, c])))
    others = [p for k, p in enumerate(poles) if k not in set(cols)]
    return designed, others


def _targets(cfg):
    return {axis: designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
            for axis, g in design_gains(cfg.design).axes.items()}


def full_loop_poles(cfg):
    """Continuous-time poles of the complete loop, with the designed ones identified.

    Parameters
    ----------
    cfg : LoopConfig
        The closed loop, linearised at hover at (0, 0, 0.75) m by
        :func:`continuous_loop_matrix`.

    Returns
    -------
    PoleReport
        Poles in 1/s; the others with their wn (rad/s) and zeta from ``control.damp``.
    """
    import control as ct

    a = continuous_loop_matrix(cfg)
    system = ct.ss(a, np.zeros((a.shape[0], 1)), np.zeros((1, a.shape[0])), 0)
    poles = np.asarray(ct.poles(system))
    designed, others = _identify(poles, _targets(cfg))
    wn, zeta, _ = ct.damp(system, doprint=False)
    info = {complex(p): (float(w), float(z)) for p, w, z in zip(poles, wn, zeta)}
    others = [(p, *info.get(complex(p), (abs(p), -np.real(p) / abs(p) if abs(p) else 1.0))) for p in others]
    return PoleReport(poles, designed, others)


def sampled_loop_poles(cfg):
    """z-plane poles of the sampled loop at the controller rate.

    The designed poles are matched in the s-plane: each z is mapped by
    s = ln(z) / T (poles at z = 0, the loop's pure delays, are kept out of the
    matching) and compared with the designed s, so the deviation means the same
    as for :func:`full_loop_poles`.

    Parameters
    ----------
    cfg : LoopConfig
        The closed loop; its outer-period map is linearised by
        :func:`quadsym.linear.linearize.linearized_loop`, T = 1 / ``cfg.rate`` (s).

    Returns
    -------
    PoleReport
        ``poles`` and the ``found`` values are z; ``designed`` holds exp(s T).
    """
    from quadsym.linear.linearize import linearized_loop

    a, _, _, _ = linearized_loop(cfg)
    z = np.linalg.eigvals(a)
    period = 1.0 / cfg.rate
    alive = np.abs(z) > 1e-12
    s_equivalent = np.log(z[alive].astype(complex)) / period
    designed_s, others_s = _identify(s_equivalent, _targets(cfg))
    designed = {axis: [(np.exp(d * period), np.exp(f * period), dev) for d, f, dev in rows]
                for axis, rows in designed_s.items()}
    others = [(np.exp(p * period), float(abs(p)), float(-np.real(p) / abs(p)) if abs(p) else 1.0) for p in others_s]
    others += [(complex(0.0), float("inf"), 1.0)] * int(np.count_nonzero(~alive))
    return PoleReport(z, designed, others)


def _others_with_damping(others):
    return [(p, float(abs(p)), float(-np.real(p) / abs(p)) if abs(p) else 1.0) for p in others]


def inner_model_loop_poles(design, rate):
    """Poles of the complete loop through the design's parametric inner model: continuous and sampled.

    Per axis the outer PID, the inner channel (x: pitch, y: roll, z: thrust)
    with its delay by Pade (:data:`quadsym.linear.loops.PADE_ORDER`) and the
    double integrator (``quadsym.verify.margins.inner_axis_poles`` and
    ``sampled_inner_axis_poles``); the designed poles are identified among
    them as in :func:`full_loop_poles`.

    Parameters
    ----------
    design : Design
        A design whose inner model is first- or second-order.
    rate : float
        Controller rate (Hz) of the sampled loop.

    Returns
    -------
    (PoleReport, PoleReport)
        Continuous (1/s) and sampled (z) poles.
    """
    from .margins import inner_axis_poles, sampled_inner_axis_poles

    gains = design_gains(design)
    grav = design.vehicle.gravity
    targets = {axis: designed_roots(g.natural_frequency, g.damping_ratio, g.lam) for axis, g in gains.axes.items()}
    period = 1.0 / rate
    poles, z = [], []
    designed, others, designed_z, others_z = {}, [], {}, []
    for axis, g in gains.axes.items():  # each axis' poles are its own: the designed ones matched per axis
        channel = design.inner.channel(axis)
        continuous = inner_axis_poles(grav, g.p, g.i, g.d, channel)
        found, rest = _identify(continuous, {axis: targets[axis]})
        designed.update(found)
        others += _others_with_damping(rest)
        poles.append(continuous)
        sampled = sampled_inner_axis_poles(grav, g.p, g.i, g.d, rate, channel)
        alive = np.abs(sampled) > 1e-12
        found_s, rest_s = _identify(np.log(sampled[alive].astype(complex)) / period, {axis: targets[axis]})
        designed_z.update({a: [(np.exp(d * period), np.exp(f * period), dev) for d, f, dev in rows]
                           for a, rows in found_s.items()})
        others_z += [(np.exp(p * period), w, zeta) for p, w, zeta in _others_with_damping(rest_s)]
        others_z += [(complex(0.0), float("inf"), 1.0)] * int(np.count_nonzero(~alive))
        z.append(sampled)
    return PoleReport(np.concatenate(poles), designed, others), PoleReport(np.concatenate(z), designed_z, others_z)
