"""Least-squares fit of the closed-loop attitude response setpoint -> angle.

Models, with dead time ``delay_s`` and static gain ``gain``:

* ``"second-order"``: ``gain wn^2 / (s^2 + 2 zeta wn s + wn^2) exp(-s delay_s)``;
* ``"first-order"``: ``gain / (tau_s s + 1) exp(-s delay_s)``.

The continuous model is simulated exactly on the uniform grid for an input held constant
between grid instants: zero-order-hold discretisation, the dead time split into whole steps
(a shift) and a fraction of a step (the modified z-transform: the held input switches inside
the step). Each segment starts at rest at its first measured angle.
"""

from dataclasses import dataclass

import numpy as np

from . import IdentificationError

__all__ = ["MODELS", "BOUNDS", "AxisFit", "fit_axis", "fit_percent", "frequency_response", "simulate"]

#: Parameter names of each model, in the order of the parameter vector.
MODELS = {"second-order": ("wn", "zeta", "delay_s", "gain"), "first-order": ("tau_s", "delay_s", "gain")}
#: Search bounds of each parameter (wn rad/s, tau_s and delay_s s).
BOUNDS = {"wn": (0.5, 300.0), "zeta": (0.05, 2.0), "delay_s": (0.0, 0.5), "gain": (0.1, 10.0), "tau_s": (0.002, 5.0)}


def _check_model(model):
    if model not in MODELS:
        raise IdentificationError(f"model must be one of {sorted(MODELS)}, got {model!r}")
    return MODELS[model]


def _state_space(model, p):
    if model == "second-order":
        wn, zeta, _, gain = p
        return np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]]), np.array([0.0, wn * wn]), np.array([gain, 0.0])
    tau, _, gain = p
    return np.array([[-1.0 / tau]]), np.array([1.0 / tau]), np.array([gain])


def _expm(m):
    """Matrix exponential of a small matrix: scaling and squaring of a degree-18 Taylor series
    (accurate to rounding for norms up to 0.5; here faster than scipy.linalg.expm's Pade path)."""
    norm = float(np.abs(m).sum(axis=1).max())
    squarings = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    a = m / 2.0 ** squarings
    term = result = np.eye(m.shape[0])
    for k in range(1, 19):
        term = term @ a / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def _filter(model, p, dt):
    """(b, a) in powers of 1/z of the exact discretisation on the grid ``dt`` (s)."""
    from scipy.signal import ss2tf

    a_c, b_c, c = _state_space(model, p)
    n = a_c.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = a_c, b_c

    def hold(h):  # state transition and input integral over h seconds of constant input
        e = _expm(aug * h)
        return e[:n, :n], e[:n, n:]

    delay = p[MODELS[model].index("delay_s")]
    whole = int(np.floor(delay / dt + 1e-12))
    frac = min(max(delay - whole * dt, 0.0), dt)
    phi, _ = hold(dt)
    phi_rest, gam_rest = hold(dt - frac)
    _, gam_frac = hold(frac)
    # x[k+1] = phi x[k] + phi_rest gam_frac u[k-whole-1] + gam_rest u[k-whole]
    num_late, den = ss2tf(phi, phi_rest @ gam_frac, c[None, :], np.zeros((1, 1)))
    num_now, _ = ss2tf(phi, gam_rest, c[None, :], np.zeros((1, 1)))
    b = np.zeros(whole + n + 2)
    b[whole:whole + n + 1] += num_now[0]
    b[whole + 1:whole + n + 2] += num_late[0]
    return b, den


def simulate(model, params, u, y0, dt):
    """Response of the model to a held input, starting at rest at ``y0``.

    Parameters
    ----------
    model : {"second-order", "first-order"}
        The model structure.
    params : sequence of float
        Parameters in the order of ``MODELS[model]`` (rad/s, -, s, - or s, s, -).
    u : array_like
        Input (setpoint, rad) on the grid, held between grid instants.
    y0 : float
        Initial output (rad); the input before the first instant is ``y0 / gain``.
    dt : float
        Grid step (s).

    Returns
    -------
    numpy.ndarray
        Output (rad) at the grid instants.
    """
    b, a = _filter(model, params, dt)
    return _response(b, a, params[-1], u, y0)


def _response(b, a, gain, u, y0):
    from scipy.signal import lfilter

    return y0 + lfilter(b, a, np.asarray(u, dtype=float) - y0 / gain)


def fit_percent(measured, modelled):
    """Normalised-root-mean-square fit, as MATLAB's ``compare``, pooled over segments.

    Parameters
    ----------
    measured : list of numpy.ndarray
        Measured output of each segment.
    modelled : list of numpy.ndarray
        Model output of each segment.

    Returns
    -------
    float
        ``100 (1 - ||y - yhat|| / ||y - mean(y)||)`` (%), each segment about its own mean.
    """
    err = sum(float(np.sum((y - m) ** 2)) for y, m in zip(measured, modelled))
    spread = sum(float(np.sum((y - np.mean(y)) ** 2)) for y in measured)
    return 100.0 * (1.0 - np.sqrt(err / spread)) if spread > 0 else float("-inf")


@dataclass
class AxisFit:
    """The fitted model of one axis.

    Parameters
    ----------
    model : str
        ``"second-order"`` or ``"first-order"``.
    params : dict
        Fitted parameters by name (wn rad/s, zeta, tau_s s, delay_s s, gain).
    std : dict
        Standard error of each parameter, from the Jacobian: ``s^2 (J^T J)^-1`` with
        ``s^2`` the residual variance. Residuals are correlated in time, so these are optimistic.
    fit_percent : float
        NRMSE fit (%) over all segments, see :func:`fit_percent`.
    segment_fits : list of float
        NRMSE fit (%) of each segment.
    modelled : list of numpy.ndarray
        Model output (rad) of each segment.
    at_bounds : list of str
        Names of the parameters that ended on a bound of the search (``BOUNDS``).
    """

    model: str
    params: dict
    std: dict
    fit_percent: float
    segment_fits: list
    modelled: list
    at_bounds: list


def fit_axis(data, dt, model="second-order"):
    """Fit the model to the setpoint -> angle response of one axis, over one or more segments.

    A coarse grid of starting points is tried first, then
    :func:`scipy.optimize.least_squares` refines the best one within bounds.

    Parameters
    ----------
    data : list of tuple
        ``(u, y)`` per segment: setpoint and measured angle (rad) on the grid.
    dt : float
        Grid step (s).
    model : {"second-order", "first-order"}
        The model structure.

    Returns
    -------
    AxisFit
        The parameters, their standard errors and the fit quality.

    Raises
    ------
    IdentificationError
        Unknown model, or fewer samples than parameters.
    """
    from scipy.optimize import least_squares

    names = _check_model(model)
    data = [(np.asarray(u, float), np.asarray(y, float)) for u, y in data]
    samples = sum(y.size for _, y in data)
    if samples <= len(names):
        raise IdentificationError(f"data must hold more than {len(names)} samples, got {samples}")

    def residuals(p):
        b, a = _filter(model, p, dt)
        return np.concatenate([_response(b, a, p[-1], u, y[0]) - y for u, y in data])

    delays = (0.0, 0.02, 0.05, 0.1)
    if model == "second-order":
        starts = [(wn, z, d, 1.0) for wn in np.geomspace(3.0, 60.0, 7) for z in (0.4, 0.7, 1.0) for d in delays]
    else:
        starts = [(tau, d, 1.0) for tau in np.geomspace(0.01, 1.0, 8) for d in delays]
    x0 = min(starts, key=lambda p: float(np.sum(residuals(p) ** 2)))
    lower, upper = zip(*(BOUNDS[n] for n in names))
    result = least_squares(residuals, x0, bounds=(lower, upper), x_scale=np.maximum(np.abs(x0), 0.01))
    p = result.x
    dof = max(samples - len(names), 1)
    cov = (2.0 * result.cost / dof) * np.linalg.pinv(result.jac.T @ result.jac)
    modelled = [simulate(model, p, u, y[0], dt) for u, y in data]
    measured = [y for _, y in data]
    at_bounds = [n for n, v, lo, hi in zip(names, p, lower, upper)
                 if v >= hi * 0.999 or (v <= lo * 1.001 and n != "delay_s")]  # no dead time is no bound
    return AxisFit(model, dict(zip(names, map(float, p))), dict(zip(names, map(float, np.sqrt(np.abs(np.diag(cov)))))),
                   fit_percent(measured, modelled), [fit_percent([y], [m]) for y, m in zip(measured, modelled)],
                   modelled, at_bounds)


def frequency_response(model, params, w):
    """Frequency response of the model, dead time exact.

    Parameters
    ----------
    model : {"second-order", "first-order"}
        The model structure.
    params : dict
        Parameters by name, as :attr:`AxisFit.params`.
    w : array_like
        Angular frequencies (rad/s).

    Returns
    -------
    numpy.ndarray
        Complex response ``G(j w)``.
    """
    s = 1j * np.asarray(w, dtype=float)
    _check_model(model)
    if model == "second-order":
        wn, zeta = params["wn"], params["zeta"]
        g = wn * wn / (s * s + 2.0 * zeta * wn * s + wn * wn)
    else:
        g = 1.0 / (params["tau_s"] * s + 1.0)
    return params["gain"] * g * np.exp(-s * params["delay_s"])
