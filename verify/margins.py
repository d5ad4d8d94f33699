"""Robustness margins of the outer loop, each computed (python-control), never assumed.

Per axis the outer loop is the PID acting through the tilt (or thrust) on a
double integrator, e_ddot = -g theta for x, with the inner loop modelled as
a first-order lag tau on the angle, theta_dot = (theta_d - theta)/tau
(tau = 0: a perfect inner loop). The characteristic polynomial is
tau s^4 + s^3 + gD s^2 + gP s + gI.

- :func:`attitude_lag_margin`: the largest tau that keeps it stable.
- :func:`min_rate`: the lowest controller rate at which the sampled loop
  (plant discretised with zero-order hold by ``control.c2d``, PID on the
  sampled state, integrator by forward Euler) keeps every designed pole
  within 5 % of its continuous-time value.
- :func:`inner_axis_poles`, :func:`sampled_inner_axis_poles`: the same
  loops through a parametric inner model (first- or second-order set-point
  to angle, with its delay by Pade; ``quadsym.design.inner``) instead of the lag.
- :func:`frequency_lag_margin`: the lag at which the frequency-domain loop
  (``quadsym.linear.loops``) loses its phase margin, beside the Routh bound.
- :func:`mass_margin`: the mass error the fixed gains tolerate while stable
  and within 10 % of the designed zeta. x and y do not depend on the mass
  (the thrust settles at m' g, so a tilt theta accelerates by g theta for
  any m'); z does: a vehicle of mass m' = m (1 + delta) sees the z loop gain
  scaled by 1/(1 + delta).
"""

import math

import numpy as np

from quadsym.common.docs import shared_doc

#: The parameters of one axis' loop, documented alike (``quadsym.common.docs``).
AXIS_DOCS = {
    "gravity": """gravity : float
    Gravitational acceleration g (m/s^2).""",
    "pid": """p, i, d : float
    PID gains of the axis, eq. (29): P (rad/m), I (rad/(m s)), D (rad s/m).""",
}

__all__ = [
    "outer_axis_poles",
    "attitude_lag_margin",
    "sampled_axis_poles",
    "pole_deviation",
    "min_rate",
    "mass_margin",
    "dominant_damping",
    "inner_axis_poles",
    "sampled_inner_axis_poles",
    "frequency_lag_margin",
    "counterparts",
]


@shared_doc(**AXIS_DOCS)
def outer_axis_poles(gravity, p, i, d, tau=0.0, gain=1.0):
    """Closed-loop poles of one axis: loop PID (D s^2 + P s + I)/s times g gain / (s^2 (tau s + 1)).

    Parameters
    ----------
    {{gravity, pid}}
    tau : float, optional
        First-order attitude lag (s); 0 is a perfect inner loop. Default 0.
    gain : float, optional
        Factor on the plant gain (dimensionless), e.g. m / m' for a mass
        error on z. Default 1.

    Returns
    -------
    numpy.ndarray of complex
        The poles (1/s): 3 without a lag, 4 with one.
    """
    import control as ct

    pid = ct.tf([d, p, i], [1, 0])
    plant = ct.tf([gravity * gain], [tau, 1, 0, 0] if tau > 0 else [1, 0, 0])
    return np.asarray(ct.poles(ct.feedback(pid * plant, 1)))


def _bisect(predicate, low, high, iterations=60, rtol=1e-11):
    """Largest x in [low, high] with predicate(x) true, given predicate(low) true and predicate(high) false.

    Stops after ``iterations`` halvings or once the bracket is within ``rtol`` of its size (relative);
    each predicate may cost a discretisation, and 60 halvings resolve far below what is reported.
    """
    for _ in range(iterations):
        if high - low <= rtol * max(abs(low), abs(high)):
            break
        mid = 0.5 * (low + high)
        if predicate(mid):
            low = mid
        else:
            high = mid
    return low


@shared_doc(**AXIS_DOCS)
def attitude_lag_margin(gravity, p, i, d):
    """Largest first-order attitude lag tau (s) for which the axis stays stable.

    Found by bisection on the computed poles (tests compare it with the
    Hurwitz closed form).

    Parameters
    ----------
    {{gravity, pid}}

    Returns
    -------
    float
        The margin tau (s); ``math.inf`` if the axis is stable for every lag
        up to 1e6 s.
    """
    stable = lambda tau: np.max(outer_axis_poles(gravity, p, i, d, tau).real) < 0  # noqa: E731
    high = 1.0
    while stable(high):
        high *= 2.0
        if high > 1e6:
            return math.inf
    return _bisect(stable, 0.0, high)


@shared_doc(**AXIS_DOCS)
def sampled_axis_poles(gravity, p, i, d, rate, tau=0.0):
    """z-plane poles of one axis with the controller at ``rate`` (Hz).

    The plant (position, velocity[, angle]) driven by the held command is
    discretised with ``control.c2d(..., "zoh")``; the PID reads the sampled
    position and velocity, its integrator is sigma_{k+1} = sigma_k + T e_k
    (as ``quadsym.sim.closed_loop`` does).

    Parameters
    ----------
    {{gravity, pid}}
    rate : float
        Controller rate (Hz); the sample period is T = 1 / rate (s).
    tau : float, optional
        First-order attitude lag (s). Default 0.

    Returns
    -------
    numpy.ndarray of complex
        Eigenvalues of the sampled closed loop (dimensionless z): 3 without a
        lag, 4 with one.
    """
    import control as ct

    period = 1.0 / rate
    if tau > 0:
        a = np.array([[0, 1, 0], [0, 0, gravity], [0, 0, -1 / tau]])
        b = np.array([[0], [0], [1 / tau]])
    else:
        a = np.array([[0, 1], [0, 0]])
        b = np.array([[0], [gravity]])
    n = a.shape[0]
    plant = ct.c2d(ct.ss(a, b, np.eye(n), np.zeros((n, 1))), period, "zoh")
    ad, bd = np.asarray(plant.A), np.asarray(plant.B)
    # closed loop on (plant, sigma); reference 0 so e = -x, e_dot = -v
    k = np.zeros((1, n))
    k[0, 0], k[0, 1] = p, d
    closed = np.zeros((n + 1, n + 1))
    closed[:n, :n] = ad - bd @ k
    closed[:n, n:] = bd * i
    closed[n, 0] = -period
    closed[n, n] = 1.0
    return np.linalg.eigvals(closed)


def pole_deviation(z_poles, designed, rate):
    """Largest relative distance between the designed poles and their best-matched sampled poles.

    Each z is mapped by s = ln(z) / T; with more sampled poles than designed
    ones (an attitude lag adds one) the designed poles are matched one-to-one
    to the closest.

    Parameters
    ----------
    z_poles : array_like of complex
        Sampled poles (z-plane).
    designed : iterable of complex
        Designed continuous poles (1/s).
    rate : float
        Controller rate (Hz) of the sampled poles.

    Returns
    -------
    float
        max |s_designed - s_matched| / |s_designed| (dimensionless).
    """
    from scipy.optimize import linear_sum_assignment

    s = np.log(np.asarray(z_poles, dtype=complex)) * rate
    designed = np.asarray(list(designed), dtype=complex)
    cost = np.abs(designed[:, None] - s[None, :]) / np.abs(designed)[:, None]
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def _closed_matrix(a, b, gravity, p, i, d):
    """State matrix of (plant, sigma) with a = g (P e + D e_dot + I sigma), e = -position, reference 0."""
    n = a.shape[0]
    closed = np.zeros((n + 1, n + 1))
    k = np.zeros((1, n))
    k[0, 0], k[0, 1] = gravity * p, gravity * d
    closed[:n, :n] = a - b @ k
    closed[:n, n:] = b * gravity * i
    return closed


@shared_doc(**AXIS_DOCS)
def inner_axis_poles(gravity, p, i, d, channel, pade_order=None):
    """Continuous closed-loop poles of one axis through a parametric inner channel.

    The PID's acceleration command a = g (P e + D e_dot + I sigma) drives the
    channel G (:class:`quadsym.design.inner.InnerAxis`), whose output is the
    acceleration of the double integrator; a delay is replaced by its Pade
    approximation (:func:`quadsym.linear.loops.axis_plant_state_space`).

    Parameters
    ----------
    {{gravity, pid}}
    channel : InnerAxis
        The channel carrying the axis (x: pitch, y: roll, z: thrust).
    pade_order : int, optional
        Pade order of the delay. Default :data:`quadsym.linear.loops.PADE_ORDER`.

    Returns
    -------
    numpy.ndarray of complex
        The poles (1/s): 3, plus the channel's and the Pade approximation's.
    """
    from quadsym.linear.loops import PADE_ORDER, axis_plant_state_space

    plant = axis_plant_state_space(channel, PADE_ORDER if pade_order is None else pade_order)
    closed = _closed_matrix(np.asarray(plant.A), np.asarray(plant.B), gravity, p, i, d)
    closed[-1, 0] = -1.0  # sigma_dot = e = -position
    return np.linalg.eigvals(closed)


@shared_doc(**AXIS_DOCS)
def sampled_inner_axis_poles(gravity, p, i, d, rate, channel, pade_order=None):
    """z-plane poles of one axis through a parametric inner channel, the controller at ``rate`` (Hz).

    As :func:`sampled_axis_poles`, with the plant ``channel`` x double
    integrator (delay by Pade) discretised with ``control.c2d(..., "zoh")``.
    For a first-order channel without delay and gain 1 it is
    :func:`sampled_axis_poles` with ``tau`` (the tests check).

    Parameters
    ----------
    {{gravity, pid}}
    rate : float
        Controller rate (Hz); T = 1 / rate (s).
    channel : InnerAxis
        The channel carrying the axis.
    pade_order : int, optional
        Pade order of the delay. Default :data:`quadsym.linear.loops.PADE_ORDER`.

    Returns
    -------
    numpy.ndarray of complex
        Eigenvalues of the sampled closed loop (dimensionless z).
    """
    import control as ct

    from quadsym.linear.loops import PADE_ORDER, axis_plant_state_space

    period = 1.0 / rate
    plant = ct.c2d(axis_plant_state_space(channel, PADE_ORDER if pade_order is None else pade_order), period, "zoh")
    closed = _closed_matrix(np.asarray(plant.A), np.asarray(plant.B), gravity, p, i, d)
    closed[-1, 0] = -period
    closed[-1, -1] = 1.0
    return np.linalg.eigvals(closed)


def frequency_lag_margin(design, axis):
    """The first-order lag tau (s) at which the frequency-domain loop of ``axis`` loses its phase margin.

    The design's outer law is flown through a first-order inner model of
    time constant tau (gain 1, no delay) and tau is bisected on the sign of
    the phase margin of :func:`quadsym.linear.loops.loop_transfer`. Where
    the models coincide it equals :func:`attitude_lag_margin` (the Routh
    bound; the tests check).

    Parameters
    ----------
    design : Design
        The design (its outer gains).
    axis : {"x", "y", "z"}
        Outer axis.

    Returns
    -------
    float
        tau (s); ``math.inf`` if the phase margin stays positive up to 1e3 s.
    """
    from quadsym.design.inner import first_order_inner
    from quadsym.linear.loops import loop_transfer

    def stable(tau):
        margins = loop_transfer(design.with_inner(first_order_inner(tau)), axis).margins(1e-4, 1e4)
        return margins.phase_margin_deg > 0

    high = 1.0
    while stable(high):
        high *= 2.0
        if high > 1e3:
            return math.inf
    return _bisect(stable, 0.0, high, iterations=50)


def counterparts(poles, designed):
    """The poles of a loop best matched one-to-one (relative distance) to the designed ones.

    Parameters
    ----------
    poles : array_like of complex
        Continuous poles of the loop (1/s), at least as many as ``designed``.
    designed : iterable of complex
        Designed poles (1/s).

    Returns
    -------
    numpy.ndarray of complex
        For each designed pole, in order, its counterpart (1/s); with an
        ideal inner loop these are the designed poles themselves.
    """
    from scipy.optimize import linear_sum_assignment

    poles = np.asarray(poles, dtype=complex)
    designed = np.asarray(list(designed), dtype=complex)
    cost = np.abs(designed[:, None] - poles[None, :]) / np.abs(designed)[:, None]
    rows, cols = linear_sum_assignment(cost)
    out = np.empty(designed.size, dtype=complex)
    out[rows] = poles[cols]
    return out


def _sampled(gravity, p, i, d, rate, tau, channel):
    if channel is None:
        return sampled_axis_poles(gravity, p, i, d, rate, tau)
    return sampled_inner_axis_poles(gravity, p, i, d, rate, channel)


@shared_doc(**AXIS_DOCS)
def min_rate(gravity, p, i, d, designed, tolerance=0.05, tau=0.0, channel=None):
    """Lowest controller rate (Hz) at which every designed pole is within ``tolerance`` (relative).

    Found by bisection on a log scale between 1e-2 Hz (halved while it
    still passes) and 1e4 Hz.

    Parameters
    ----------
    {{gravity, pid}}
    designed : iterable of complex
        Designed continuous poles (1/s).
    tolerance : float, optional
        Allowed :func:`pole_deviation` (relative). Default 0.05.
    tau : float, optional
        First-order attitude lag (s). Default 0.
    channel : InnerAxis, optional
        A parametric inner channel instead of the lag (:func:`sampled_inner_axis_poles`).

    Returns
    -------
    float
        The rate (Hz); ``math.inf`` if even 1e4 Hz does not meet the tolerance.
    """
    def ok(rate):
        return pole_deviation(_sampled(gravity, p, i, d, rate, tau, channel), designed, rate) <= tolerance

    high = 1e4
    if not ok(high):
        return math.inf
    low = 1e-2
    while ok(low):
        low /= 2
    # ok is monotone in the rate: find the boundary on a log scale
    log_boundary = _bisect(lambda lr: not ok(math.exp(lr)), math.log(low), math.log(high))
    return math.exp(log_boundary)


def dominant_damping(poles):
    """Damping ratio of the complex pair with the largest imaginary part (1.0 if all poles are real).

    Parameters
    ----------
    poles : array_like of complex
        Continuous poles (1/s).

    Returns
    -------
    float
        -Re(z) / |z| of that pole (dimensionless).
    """
    poles = np.asarray(poles)
    complex_ = poles[np.abs(poles.imag) > 1e-9]
    if complex_.size == 0:
        return 1.0
    z = complex_[np.argmax(complex_.imag)]
    return float(-z.real / abs(z))


@shared_doc(**AXIS_DOCS)
def mass_margin(gravity, p, i, d, damping_ratio, tolerance=0.10):
    """Mass errors (fractions) the z loop tolerates: stable and within ``tolerance`` of the designed zeta.

    Parameters
    ----------
    {{gravity, pid}}
    damping_ratio : float
        Designed zeta (dimensionless).
    tolerance : float, optional
        Allowed relative change of the dominant damping ratio. Default 0.10.

    Returns
    -------
    (float, float)
        The largest under-estimate and over-estimate of the actual mass,
        as fractions delta_low < 0 < delta_high of the design mass;
        delta_high is ``math.inf`` if 100 still passes, delta_low -0.999 if
        that still passes.
    """
    def ok(delta):
        poles = outer_axis_poles(gravity, p, i, d, gain=1.0 / (1.0 + delta))
        return np.max(poles.real) < 0 and abs(dominant_damping(poles) - damping_ratio) <= tolerance * damping_ratio

    heavier = _bisect(ok, 0.0, 100.0) if not ok(100.0) else math.inf
    lighter = -_bisect(lambda x: ok(-x), 0.0, 0.999) if not ok(-0.999) else -0.999
    return lighter, heavier
