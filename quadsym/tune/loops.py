"""The outer loop of one axis closed around an inner model: poles, polynomials, margins, responses.

Per axis the PID reads the position and velocity of the inner model
(:class:`quadsym.tune.inner.AxisModel`) and commands u = P e + D e_dot + I sigma
with e = -pos (reference 0) and sigma' = e; sampled at T = 1/rate the plant is
held (zero-order hold) and sigma_{k+1} = sigma_k + T e_k, as in
``quadsym.sim.closed_loop`` and ``quadsym.verify.margins.sampled_axis_poles``.

The command enters through one column, so the characteristic polynomial of the
closed loop is affine in (P, I, D): chi = c0 + P cP + I cI + D cD
(:func:`loop_polynomial`), which is what the CasADi problem of
:mod:`quadsym.tune.nlp` differentiates.
"""

import math

import numpy as np

__all__ = ["closed_loop_matrix", "loop_polynomial", "loop_poles", "position_tf", "phase_margin",
           "offset_overshoot", "pole_deviation"]


def _discrete(model, rate):
    """ZOH discretisation (Phi, Gamma) of the axis model at ``rate`` (Hz)."""
    from scipy.linalg import expm

    n = model.a.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n:] = model.a, model.b
    e = expm(aug / rate)
    return e[:n, :n], e[:n, n:]


def closed_loop_matrix(model, p, i, d, rate=None):
    """State matrix of the closed axis loop on (inner state, sigma).

    Parameters
    ----------
    model : AxisModel
        The inner model of the axis.
    p, i, d : float
        PID gains, eq. (29): P (rad/m), I (rad/(m s)), D (rad s/m).
    rate : float, optional
        Controller rate (Hz); None for the continuous loop.

    Returns
    -------
    numpy.ndarray, shape (n + 1, n + 1)
        A (1/s) of the continuous loop, or the one-period map (dimensionless).
    """
    n = model.a.shape[0]
    k = p * model.c[0:1] + d * model.c[1:2]
    out = np.zeros((n + 1, n + 1))
    if rate is None:
        out[:n, :n] = model.a - model.b @ k
        out[:n, n:] = model.b * i
        out[n, :n] = -model.c[0]
    else:
        phi, gamma = _discrete(model, rate)
        out[:n, :n] = phi - gamma @ k
        out[:n, n:] = gamma * i
        out[n, :n] = -model.c[0] / rate
        out[n, n] = 1.0
    return out


def loop_polynomial(model, rate=None):
    """Coefficients of chi = c0 + P cP + I cI + D cD, highest power first.

    Parameters
    ----------
    model : AxisModel
        The inner model of the axis.
    rate : float, optional
        Controller rate (Hz); None: the polynomial in s, else in z.

    Returns
    -------
    numpy.ndarray, shape (4, n + 2)
        Rows c0, cP, cI, cD (units of s^k or z^k).
    """
    c0 = np.real(np.poly(closed_loop_matrix(model, 0.0, 0.0, 0.0, rate)))
    rows = [c0]
    for gains in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        rows.append(np.real(np.poly(closed_loop_matrix(model, *gains, rate))) - c0)
    return np.array(rows)


def loop_poles(model, p, i, d, rate=None):
    """Poles of the closed axis loop.

    Parameters
    ----------
    model : AxisModel
        The inner model.
    p, i, d : float
        PID gains (rad/m, rad/(m s), rad s/m).
    rate : float, optional
        Controller rate (Hz); None: continuous poles (1/s), else z-plane poles.

    Returns
    -------
    numpy.ndarray of complex
        The n + 1 poles.
    """
    return np.linalg.eigvals(closed_loop_matrix(model, p, i, d, rate))


def pole_deviation(poles, designed, rate=None):
    """Largest relative distance of the designed poles from their one-to-one closest poles.

    Parameters
    ----------
    poles : array_like of complex
        Poles of the loop (1/s, or z with ``rate``).
    designed : iterable of complex
        Designed poles (1/s).
    rate : float, optional
        Rate (Hz) of z-plane poles, mapped by s = ln(z) rate.

    Returns
    -------
    float
        max |s_designed - s_matched| / |s_designed| (dimensionless).
    """
    from scipy.optimize import linear_sum_assignment

    s = np.asarray(poles, dtype=complex)
    if rate is not None:
        s = np.log(s[np.abs(s) > 1e-12]) * rate
    designed = np.asarray(list(designed), dtype=complex)
    cost = np.abs(designed[:, None] - s[None, :]) / np.abs(designed)[:, None]
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def position_tf(model):
    """Numerator and denominator of H(s) = pos / u (highest power first).

    Parameters
    ----------
    model : AxisModel
        The inner model.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        num (m per unit of u, times s^k), den.
    """
    from scipy.signal import ss2tf

    num, den = ss2tf(model.a, model.b, model.c[0:1], np.zeros((1, 1)))
    num = np.trim_zeros(np.where(np.abs(num[0]) < 1e-12 * np.max(np.abs(num[0])), 0.0, num[0]), "f")
    return num, den


def phase_margin(model, p, i, d):
    """Phase margin (deg) of L(s) = (D s^2 + P s + I)/s * H(s), computed with python-control.

    With the ideal inner model H = g/s^2 this is the outer loop
    g (D s^2 + P s + I) / s^3 of the issue.

    Parameters
    ----------
    model : AxisModel
        The inner model, whose position response is H.
    p, i, d : float
        PID gains of C(s) = (D s^2 + P s + I)/s (rad/m, rad/(m s), rad s/m).

    Returns
    -------
    (float, float)
        The phase margin (deg; the smallest over gain crossovers, inf without
        one) and its crossover frequency (rad/s).
    """
    import control as ct

    num, den = position_tf(model)
    loop = ct.tf([d, p, i], [1.0, 0.0]) * ct.tf(num, den)
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(loop)
    return float(pm), float(wgc)


def offset_overshoot(model, p, i, d, lam, duration=None):
    """Overshoot of the guaranteed response: e(0) = 1 m at rest, sigma(0) = -1/lambda (fraction of e(0)).

    The integrator start makes the PID the backstepping law
    (``quadsym.linear.response``); with the inner model the error can pass
    zero, and the largest excursion past it is the overshoot.

    Parameters
    ----------
    model : AxisModel
        The inner model the axis flies through.
    p, i, d : float
        PID gains (rad/m, rad/(m s), rad s/m) of the axis.
    lam : float
        lambda (1/s) of the integrator start.
    duration : float, optional
        Time span (s); default 12 / lambda_min of the loop's slowest decay.

    Returns
    -------
    float
        max(0, -min e(t)) / e(0) (dimensionless); inf if the loop is unstable.
    """
    from scipy.linalg import expm

    a = closed_loop_matrix(model, p, i, d)
    poles = np.linalg.eigvals(a)
    decay = -float(np.max(poles.real))
    if decay <= 0:
        return math.inf
    duration = 12.0 / decay if duration is None else duration
    n = model.a.shape[0]
    x = np.zeros(n + 1)
    # pos = -1 (e = 1), velocity and the inner states at rest
    x[:n] = np.linalg.lstsq(model.c, np.array([-1.0, 0.0]), rcond=None)[0]
    x[n] = -1.0 / lam
    steps = 2000
    step = expm(a * duration / steps)
    worst = 0.0
    for _ in range(steps):
        x = step @ x
        worst = max(worst, float(model.c[0] @ x[:n]))   # pos > 0 is e < 0
    return worst
