"""The smooth part of the tuning: one CasADi NLP (IPOPT) per axis group over (wn, zeta, lambda).

The gains are the closed forms (15), (29) of :mod:`quadsym.design.gains`, fed
CasADi symbols. Every constraint is smooth in (wn, zeta, lambda):

- ``decay_margin``, ``loop_tolerance``: the complete loop's poles near the
  designed ones, found by five Newton steps on the characteristic polynomial
  chi(s) = c0 + P cP + I cI + D cD of :func:`quadsym.tune.loops.loop_polynomial`,
  started at each designed pole: their distance from it (relative) and their
  decay rate;
- ``sampled_loop_tolerance`` (the complete loop sampled at the controller rate)
  and ``sampled_tolerance`` (the certificate's sampled outer loop, ideal or with
  its attitude lag): the same in w = z - 1, mapped back by s = ln(z) / T;
- ``lag_ratio``: the Routh-Hurwitz conditions of tau s^4 + s^3 + gD s^2 + gP s + gI
  at tau = ratio x the inner loop's lag;
- ``phase_margin``: a crossover frequency wc is a variable with |L(j wc)| = 1 and
  Re L(j wc) >= -cos(floor), L = (D s^2 + P s + I)/s H(s).

Objectives: ``decay`` maximises the slowest designed pole's decay rate in the
complete loop; ``tracking`` minimises the linear model's mean-square error on
the missions' sinusoids (the circle and figure-8 references with acceleration
feed-forward, E = (1 - H s^2 / g) / (1 + C H)).
"""

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["AxisProblem", "NlpResult", "solve_group", "NLP_CONSTRAINTS", "TRACKING_FREQUENCIES"]

#: Constraints the NLP states (the others are checked on the validated design only).
NLP_CONSTRAINTS = ("decay_margin", "loop_tolerance", "sampled_loop_tolerance", "sampled_tolerance", "lag_ratio",
                   "phase_margin")

#: Reference sinusoids of the missions per axis, (angular frequency rad/s, mean-square weight m^2):
#: circle of 1 m at 0.5 rad/s on x and y; figure-8 x = sin(w t), y = sin(2 w t) / 2.
TRACKING_FREQUENCIES = {
    "circle": {"x": ((0.5, 0.5),), "y": ((0.5, 0.5),), "z": ()},
    "figure8": {"x": ((0.5, 0.5),), "y": ((1.0, 0.125),), "z": ()},
}

_NEWTON_STEPS = 5
_INSIDE = 2e-3


@dataclass(frozen=True)
class AxisProblem:
    """What the NLP knows of one axis.

    Parameters
    ----------
    axis : str
        ``"x"``, ``"y"`` or ``"z"``.
    complete : AxisModel
        The vehicle's inner loop (the complete-loop claims).
    outer : AxisModel
        The certificate's outer-loop model (ideal, or its attitude lag).
    lag : float
        The inner loop's lag (s) the lag margin is compared with.
    """

    axis: str
    complete: object
    outer: object
    lag: float


@dataclass
class NlpResult:
    """What IPOPT found for one axis group.

    Parameters
    ----------
    wn, zeta, lam : float
        The design (rad/s, dimensionless, 1/s).
    objective : float
        Decay rate (1/s) or the linear tracking mean square (m^2).
    success : bool
        IPOPT converged to a feasible point.
    status : str
        IPOPT's return status.
    slacks : dict
        Constraint name -> smallest normalised slack (>= 0 satisfied, 0 active).
    iterations : int
        IPOPT iterations.
    """

    wn: float
    zeta: float
    lam: float
    objective: float
    success: bool
    status: str
    slacks: dict = field(default_factory=dict)
    iterations: int = 0

    @property
    def active(self):
        """The constraint with the smallest slack (the binding one), or None when all have a slack > 1e-3."""
        if not self.slacks:
            return None
        name = min(self.slacks, key=self.slacks.get)
        return name if self.slacks[name] <= 1e-3 else None


# --- complex arithmetic on (re, im) pairs of CasADi expressions -------------------------------------------
def _mul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def _div(a, b):
    den = b[0] ** 2 + b[1] ** 2
    return ((a[0] * b[0] + a[1] * b[1]) / den, (a[1] * b[0] - a[0] * b[1]) / den)


def _polyval(coefficients, z):
    acc = (coefficients[0], 0 * coefficients[0])
    for c in coefficients[1:]:
        acc = _mul(acc, z)
        acc = (acc[0] + c, acc[1])
    return acc


def _newton(coefficients, z):
    degree = len(coefficients) - 1
    derivative = [c * (degree - k) for k, c in enumerate(coefficients[:-1])]
    for _ in range(_NEWTON_STEPS):
        step = _div(_polyval(coefficients, z), _polyval(derivative, z))
        z = (z[0] - step[0], z[1] - step[1])
    return z


def _shifted_polynomial(model, rate):
    """Rows c0, cP, cI, cD of det(w I - (M - I)), w = z - 1 (better conditioned than z near 1)."""
    from .loops import closed_loop_matrix

    n = model.a.shape[0] + 1
    c0 = np.real(np.poly(closed_loop_matrix(model, 0.0, 0.0, 0.0, rate) - np.eye(n)))
    rows = [c0]
    for gains in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        rows.append(np.real(np.poly(closed_loop_matrix(model, *gains, rate) - np.eye(n))) - c0)
    return np.array(rows)


def _chi(rows, p, i, d):
    return [float(rows[0][k]) + p * float(rows[1][k]) + i * float(rows[2][k]) + d * float(rows[3][k])
            for k in range(rows.shape[1])]


def solve_group(problems, mass, gravity, rate, limits, objective="decay", start=(2.0, 0.7, 1.4),
                missions=("circle", "figure8"), fix=None, bounds=None):
    """Solve the NLP for one group of axes sharing (wn, zeta, lambda).

    Parameters
    ----------
    problems : list of AxisProblem
        The axes of the group (x and y share a design; z alone).
    mass : float
        Vehicle mass m (kg), for (15).
    gravity : float
        g (m/s^2).
    rate : float
        Controller rate (Hz).
    limits : dict
        Bounds of :data:`NLP_CONSTRAINTS` (units of :mod:`quadsym.tune.constraints`); a missing
        name is not imposed.
    objective : {"decay", "tracking"}
        What to optimise; "tracking" on an axis no mission moves falls back to "decay".
    start : (float, float, float)
        Starting wn (rad/s), zeta, lambda (1/s).
    missions : sequence of str
        Missions of the tracking objective (keys of :data:`TRACKING_FREQUENCIES`).
    fix : dict, optional
        ``{"wn": value}`` fixes wn (rad/s); ``{"lam": "default"}`` ties lambda = zeta wn.
    bounds : dict, optional
        ``name -> (low, high)`` for ``wn``, ``zeta``, ``lam``; defaults
        (0.05, 40) rad/s, (0.3, 0.97), (0.05, 40) 1/s.

    Returns
    -------
    NlpResult
        The optimum, IPOPT's status and each constraint's slack.
    """
    import casadi as ca

    from quadsym.design.gains import (derivative_gain, integral_gain, integral_pid_gain, proportional_gain,
                                      sliding_gain)

    from .loops import loop_polynomial, position_tf

    fix = dict(fix or {})
    # a little inside every bound, so that the validated values (computed otherwise) pass too
    limits = {k: (v * (1 - _INSIDE) if k.endswith("tolerance") else v * (1 + _INSIDE)) for k, v in limits.items()}
    box = {"wn": (0.05, 40.0), "zeta": (0.3, 0.97), "lam": (0.05, 40.0)}
    box.update(bounds or {})
    wn, zeta, lam, sig = (ca.SX.sym(n) for n in ("wn", "zeta", "lam", "sigma"))
    kr, ki = sliding_gain(mass, wn, zeta), integral_gain(mass, wn)
    p, i, d = (proportional_gain(mass, gravity, kr, ki, lam), integral_pid_gain(mass, gravity, ki, lam),
               derivative_gain(mass, gravity, kr, lam))
    period = 1.0 / rate
    pair = (-zeta * wn, wn * ca.sqrt(1 - zeta**2))
    real = (-lam, 0 * lam)
    designed = (("pair", pair), ("real", real))
    variables, lower, upper, initial = [wn, zeta, lam], [box["wn"][0], box["zeta"][0], box["lam"][0]], \
        [box["wn"][1], box["zeta"][1], box["lam"][1]], list(start)
    cons, lbg, ubg, names = [], [], [], []

    def add(name, expr, low, high=math.inf):
        cons.append(expr)
        lbg.append(low)
        ubg.append(high)
        names.append(name)

    tracking = objective == "tracking" and any(TRACKING_FREQUENCIES[m][pr.axis] for m in missions for pr in problems)
    decay_terms = []
    track_terms = []
    for pr in problems:
        # complete loop, continuous
        rows = loop_polynomial(pr.complete)
        chi = _chi(rows, p, i, d)
        for label, s_d in designed:
            s_f = _newton(chi, s_d)
            size2 = s_d[0] ** 2 + s_d[1] ** 2
            dev2 = ((s_f[0] - s_d[0]) ** 2 + (s_f[1] - s_d[1]) ** 2) / size2
            if "loop_tolerance" in limits:
                add("loop_tolerance", limits["loop_tolerance"] ** 2 - dev2, 0.0)
            if "decay_margin" in limits:
                add("decay_margin", -s_f[0] - limits["decay_margin"], 0.0)
            decay_terms.append(-s_f[0])
        # sampled loops: the complete one and the certificate's outer one
        for name, model in (("sampled_loop_tolerance", pr.complete), ("sampled_tolerance", pr.outer)):
            if name not in limits:
                continue
            chi_w = _chi(_shifted_polynomial(model, rate), p, i, d)
            # as the certificate: the sampled outer loop is measured from the continuous outer loop's
            # counterparts of the designed poles (the designed ones themselves with an ideal inner loop);
            # how far the inner model moves them is loop_tolerance's
            chi_c = _chi(loop_polynomial(model), p, i, d) if name == "sampled_tolerance" else None
            for label, s_d in designed:
                if chi_c is not None:
                    s_d = _newton(chi_c, s_d)
                mag = ca.exp(s_d[0] * period)
                w_d = (mag * ca.cos(s_d[1] * period) - 1, mag * ca.sin(s_d[1] * period))
                w_f = _newton(chi_w, w_d)
                z_f = (1 + w_f[0], w_f[1])
                s_f = (0.5 * ca.log(z_f[0] ** 2 + z_f[1] ** 2) * rate, ca.atan2(z_f[1], z_f[0]) * rate)
                size2 = s_d[0] ** 2 + s_d[1] ** 2
                dev2 = ((s_f[0] - s_d[0]) ** 2 + (s_f[1] - s_d[1]) ** 2) / size2
                add(name, limits[name] ** 2 - dev2, 0.0)
                if name == "sampled_loop_tolerance" and "decay_margin" in limits:
                    add("decay_margin", -s_f[0] - limits["decay_margin"], 0.0)
        if "lag_ratio" in limits and pr.lag > 0:
            tau = limits["lag_ratio"] * pr.lag * (1 + 1e-3)
            gd, gp, gi = gravity * d, gravity * p, gravity * i
            h2 = gd - tau * gp
            add("lag_ratio", h2 / gd, 0.0)
            add("lag_ratio", (gp * h2 - gi) / (gp * gd), 0.0)
        num, den = position_tf(pr.complete)
        if "phase_margin" in limits:
            from .loops import phase_margin as pm_numeric

            p0, i0, d0 = _numeric_gains(mass, gravity, *start)
            _, wc0 = pm_numeric(pr.complete, p0, i0, d0)
            wc = ca.SX.sym(f"wc_{pr.axis}")
            variables.append(wc)
            lower.append(1e-3)
            upper.append(1e3)
            initial.append(wc0 if math.isfinite(wc0) and wc0 > 0 else 1.0)
            jw = (0 * wc, wc)
            h = _div(_polyval([float(c) for c in num], jw), _polyval([float(c) for c in den], jw))
            c = (p, d * wc - i / wc)
            loop = _mul(c, h)
            add("phase_margin_crossover", loop[0] ** 2 + loop[1] ** 2 - 1.0, 0.0, 0.0)
            add("phase_margin", loop[0] + math.cos(math.radians(limits["phase_margin"])), 0.0)
        if tracking:
            for mission in missions:
                for omega, weight in TRACKING_FREQUENCIES[mission][pr.axis]:
                    n = pr.complete.a.shape[0]
                    h = complex((pr.complete.c[0:1] @ np.linalg.solve(1j * omega * np.eye(n) - pr.complete.a,
                                                                        pr.complete.b))[0, 0])
                    numerator = abs(1 - h * (1j * omega) ** 2 / gravity) ** 2
                    c = (p, d * omega - i / omega)
                    ch = _mul(c, (h.real, h.imag))
                    track_terms.append(weight * numerator / ((1 + ch[0]) ** 2 + ch[1] ** 2))
    if "wn" in fix:
        add("fixed wn", wn - fix["wn"], 0.0, 0.0)
        initial[0] = fix["wn"]
    if fix.get("lam") == "default":
        add("fixed lam", lam - zeta * wn, 0.0, 0.0)
    if tracking:
        f = sum(track_terms)
        scale = 1.0 / max(1e-12, float(ca.Function("f0", [ca.vertcat(*variables)], [f])(initial)))
        cost = f * scale
    else:
        variables.append(sig)
        lower.append(-math.inf)
        upper.append(math.inf)
        initial.append(min(start[1] * start[0], start[2]) * 0.5)
        for term in decay_terms:
            add("objective", term - sig, 0.0)
        cost = -sig
    x = ca.vertcat(*variables)
    g = ca.vertcat(*cons)
    solver = ca.nlpsol("quadsym_tune", "ipopt", {"x": x, "f": cost, "g": g},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": 500,
                        "ipopt.tol": 1e-9, "ipopt.constr_viol_tol": 1e-9})
    init = np.clip(np.array(initial, dtype=float), lower, upper)
    sol = solver(x0=init, lbx=lower, ubx=upper, lbg=lbg, ubg=ubg)
    stats = solver.stats()
    xs = np.array(sol["x"]).ravel()
    gs = np.array(sol["g"]).ravel()
    slacks = {}
    for name, value, low, high in zip(names, gs, lbg, ubg):
        if name in ("objective",) or name.startswith("fixed") or name.endswith("crossover"):
            continue
        slack = min(value - low, high - value) if math.isfinite(high) else value - low
        slacks[name] = min(slacks.get(name, math.inf), float(slack))
    violation = max([max(low - v, v - high, 0.0) for v, low, high in zip(gs, lbg, ubg)], default=0.0)
    success = bool(stats["success"]) or (violation < 1e-7 and stats["return_status"] in (
        "Solved_To_Acceptable_Level", "Maximum_Iterations_Exceeded"))
    value = float(sol["f"])
    value = value / scale if tracking else -value
    return NlpResult(float(xs[0]), float(xs[1]), float(xs[2]), value, bool(success and violation < 1e-6),
                     stats["return_status"], slacks, int(stats.get("iter_count", 0)))


def _numeric_gains(mass, gravity, wn, zeta, lam):
    """P, I, D of (29) for numbers."""
    from quadsym.design.gains import (derivative_gain, integral_gain, integral_pid_gain, proportional_gain,
                                      sliding_gain)

    kr, ki = sliding_gain(mass, wn, zeta), integral_gain(mass, wn)
    return (proportional_gain(mass, gravity, kr, ki, lam), integral_pid_gain(mass, gravity, ki, lam),
            derivative_gain(mass, gravity, kr, lam))
