"""Lyapunov checks, numerically: L of (46) with P2 of (49), along (12) and along flights.

(a) :func:`check_error_dynamics`: many random valid designs and initial
    conditions at once (CasADi ``map``): the error dynamics (12) are stepped
    exactly (matrix exponential), L never increases, and L_dot computed by
    differentiating L along the dynamics matches -r^T (P1 K_r / m) r.
(b) :func:`along_flight`: along a full nonlinear closed-loop flight, where the
    inner loop makes F~_d = F - F_d non-zero, L_dot is evaluated from the
    model, compared with its decomposition (50) -r^T P1 K_r r/m - r^T P1 F~_d/m,
    and the samples with L_dot > 0 are reported with the size of F~_d there.
"""

from functools import lru_cache

import numpy as np
from scipy.linalg import expm

__all__ = ["lyapunov_function", "check_error_dynamics", "check_error_dynamics_loop", "along_flight"]


@lru_cache(maxsize=None)
def lyapunov_function():
    """CasADi Function (r, rho, p1, kr, ki, m) -> (L, L_dot along (12) with F~_d = 0, closed form of L_dot).

    All per-axis vectors (3); P1, K_r, K_i diagonal.

    Returns
    -------
    casadi.Function
        ``quadsym_lyapunov``: inputs ``r`` (m/s), ``rho`` (m), ``p1``, ``kr``
        (kg/s), ``ki`` (kg/s^2), ``m`` (kg); outputs ``L``, ``L_dot`` and
        ``L_dot_closed`` = -r^T (P1 K_r / m) r, (51). Built once, then cached.
    """
    import casadi as ca

    r, rho, p1, kr, ki = (ca.SX.sym(n, 3) for n in ("r", "rho", "p1", "kr", "ki"))
    m = ca.SX.sym("m")
    p2 = p1 * ki / m  # (49)
    lyap = 0.5 * ca.dot(r, p1 * r) + 0.5 * ca.dot(rho, p2 * rho)  # (46)
    r_dot = (-kr * r - ki * rho) / m  # (12), corrected, F~_d = 0
    state = ca.vertcat(r, rho)
    l_dot = ca.jacobian(lyap, state) @ ca.vertcat(r_dot, r)
    closed = -ca.dot(r, p1 * kr * r) / m  # (51)
    return ca.Function("quadsym_lyapunov", [r, rho, p1, kr, ki, m], [lyap, l_dot, closed],
                       ["r", "rho", "p1", "kr", "ki", "m"], ["L", "L_dot", "L_dot_closed"])


def _random_batch(n, rng):
    m = rng.uniform(0.02, 5.0, n)
    wn = rng.uniform(0.2, 10.0, (n, 3))
    zeta = rng.uniform(0.1, 2.0, (n, 3))
    kr = 2 * m[:, None] * zeta * wn  # (15)
    ki = m[:, None] * wn**2
    p1 = rng.uniform(0.1, 10.0, (n, 3))
    r = rng.normal(scale=1.0, size=(n, 3))
    rho = rng.normal(scale=1.0, size=(n, 3))
    return m, kr, ki, p1, r, rho


def check_error_dynamics(samples=2000, steps=200, seed=0):
    """Batched check of (a).

    Parameters
    ----------
    samples : int, optional
        Number of random designs and initial conditions. Default 2000.
    steps : int, optional
        Exact steps of (12) per sample, each a tenth of its slowest time
        scale. Default 200.
    seed : int, optional
        Seed of the NumPy generator. Default 0.

    Returns
    -------
    dict
        ``max_increase`` (largest relative step-to-step increase of L),
        ``max_rate_error`` (largest |L_dot - closed form| / (|closed form| + scale)),
        ``samples``, ``steps``.
    """
    rng = np.random.default_rng(seed)
    m, kr, ki, p1, r, rho = _random_batch(samples, rng)
    from quadsym.sim.buffers import evaluate

    fn = lyapunov_function().map(samples)
    # exact step of each axis' (r, rho) system over a tenth of its slowest time scale
    dt = 0.1 / np.max(np.sqrt(ki / m[:, None]) + kr / m[:, None], axis=1)
    a = np.zeros((samples, 3, 2, 2))
    a[..., 0, 0] = -kr / m[:, None]
    a[..., 0, 1] = -ki / m[:, None]
    a[..., 1, 0] = 1.0
    step = expm(a * dt[:, None, None, None])
    state = np.stack([r, rho], axis=-1)  # (n, 3, 2)
    max_increase, max_rate_error = 0.0, 0.0
    previous = None
    for _ in range(steps):
        lyap, l_dot, closed = evaluate(fn, [state[..., 0], state[..., 1], p1, kr, ki, m], [(samples,)] * 3)
        scale = np.abs(closed) + 1e-300 + np.abs(lyap) * (kr.sum(axis=1) / m) * 1e-3
        max_rate_error = max(max_rate_error, float(np.max(np.abs(l_dot - closed) / scale)))
        if previous is not None:
            max_increase = max(max_increase, float(np.max((lyap - previous) / previous)))
        previous = lyap
        state = np.einsum("naij,naj->nai", step, state)
    return {"max_increase": max_increase, "max_rate_error": max_rate_error, "samples": samples, "steps": steps}


def check_error_dynamics_loop(samples=200, seed=0):
    """The same L and L_dot evaluation one sample at a time, in Python (the benchmark's baseline).

    Parameters
    ----------
    samples : int, optional
        Number of random samples. Default 200.
    seed : int, optional
        Seed of the NumPy generator. Default 0.

    Returns
    -------
    float
        Largest |L_dot - closed form| over the samples (absolute).
    """
    rng = np.random.default_rng(seed)
    m, kr, ki, p1, r, rho = _random_batch(samples, rng)
    fn = lyapunov_function()
    worst = 0.0
    for k in range(samples):
        lyap, l_dot, closed = fn(r[k], rho[k], p1[k], kr[k], ki[k], m[k])
        worst = max(worst, abs(float(l_dot) - float(closed)))
    return worst


def along_flight(result, p1=(1.0, 1.0, 1.0)):
    """Lyapunov function and derivative along a simulated flight of the backstepping law.

    Parameters
    ----------
    result : SimulationResult
        From :func:`quadsym.missions.mission.simulate` with ``controller="backstepping"``.
    p1 : 3 floats
        Diagonal of P1.

    Returns
    -------
    dict
        ``t``, ``L``, ``L_dot`` (arrays over the flying samples), ``decomposition_error``
        (largest |L_dot - (50)| relative to the terms of (50)), ``positive_fraction`` (share of samples with
        L_dot > 0), ``max_L_dot``, ``force_error_where_positive`` and ``force_error_elsewhere``
        (median |F~_d| in N).
    """
    from quadsym.laws.backstepping import backstepping_function
    from quadsym.laws.model import model_functions
    from quadsym.laws.tracker_params import tracker_parameters
    from quadsym.common.errors import ParameterError

    cfg = result.config
    if cfg.controller != "backstepping":
        raise ParameterError("result", cfg.controller, "a flight of the backstepping law")
    design = cfg.design
    params = tracker_parameters(design, "backstepping")
    m, g = params["m"], params["g"]
    lam, kr, ki = (np.array(params[k]) for k in ("lam", "kr", "ki"))
    p1 = np.asarray(p1, dtype=float)
    flying = np.array([mode in ("HOVER", "PATH_TRACK") for mode in result.mode])
    x, ref, rho = result.state[flying], result.reference[flying], result.integrator[flying]
    n = len(x)
    law = backstepping_function().map(n)
    out = law(x[:, 0:3].T, x[:, 3:6].T, ref[:, 0:3].T, ref[:, 3:6].T, ref[:, 6:9].T, rho.T, np.zeros(n), m, g,
              lam, kr, ki, params["fz_min"])
    force_d = np.asarray(out[4]).T
    v = design.vehicle
    thrust = v.thrust_factor * np.sum(x[:, 12:16] ** 2, axis=1)
    force = np.asarray(model_functions().force.map(n)(x[:, 6:9].T, thrust)).T
    e = ref[:, 0:3] - x[:, 0:3]
    e_dot = ref[:, 3:6] - x[:, 3:6]
    r = e_dot + lam * e
    acc = force / m - np.array([0.0, 0.0, g])  # (5)
    r_dot = (ref[:, 6:9] - acc) + lam * e_dot
    p2 = p1 * ki / m
    lyap = 0.5 * np.sum(p1 * r * r, axis=1) + 0.5 * np.sum(p2 * rho * rho, axis=1)
    l_dot = np.sum(p1 * r * r_dot, axis=1) + np.sum(p2 * rho * r, axis=1)
    force_error = force - force_d
    terms = -np.sum(p1 * kr * r * r, axis=1) / m, -np.sum(p1 * r * force_error, axis=1) / m
    scale = np.abs(terms[0]) + np.abs(terms[1]) + 1e-12
    decomposition = float(np.max(np.abs(l_dot - terms[0] - terms[1]) / scale))
    positive = l_dot > 0
    size = np.linalg.norm(force_error, axis=1)
    return {
        "t": result.t[flying],
        "L": lyap,
        "L_dot": l_dot,
        "decomposition_error": decomposition,
        "positive_fraction": float(np.mean(positive)),
        "max_L_dot": float(l_dot.max()),
        "force_error_where_positive": float(np.median(size[positive])) if positive.any() else 0.0,
        "force_error_elsewhere": float(np.median(size[~positive])) if (~positive).any() else 0.0,
    }
