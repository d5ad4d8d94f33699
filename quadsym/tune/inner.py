"""Inner-loop models the tuner designs against: per axis, a linear system from the outer command to position.

The outer law's command per axis is ``u = a / g`` with a = g (P e + D e_dot + I sigma)
(``quadsym.laws.equations.pid_acceleration``): a perfect inner loop gives
pos'' = g u. The inner loop is described once, by :class:`quadsym.design.inner.InnerModel`
(a design's ``[inner]``: builtin, or first/second order with a delay per channel); a
:class:`LinearInner` is its linear view: per axis the state-space model
``x' = A x + B u``, ``[pos, vel] = C x`` of what happens between u and the position, and the
equivalent lag of its angle response (s):

- :func:`builtin_inner`: the simulated inner loop (attitude PID, mixer, motors,
  rigid body) linearised at hover with CasADi, each axis reduced to its
  controllable and observable part;
- :func:`parametric_inner`: a first- or second-order model's channels, as verify's plant
  (``quadsym.linear.loops.axis_plant_state_space``, the delay by Pade);
- :func:`lag_inner`: a first-order attitude lag tau (the ``attitude_lag`` the
  certificate assumes; tau = 0 is the ideal inner loop);
- :func:`linear_inner`: ``None`` -> the design's own ``[inner]``, a number -> lag, an inner model -> its view.
"""

import math
from dataclasses import dataclass

import numpy as np

from quadsym.common.errors import ParameterError
from quadsym.design.params import AXES

__all__ = ["AxisModel", "LinearInner", "builtin_inner", "lag_inner", "parametric_inner", "linear_inner"]


@dataclass(frozen=True)
class AxisModel:
    """One axis: x' = A x + B u (u = acceleration command / g), outputs position and velocity.

    Parameters
    ----------
    a : numpy.ndarray, shape (n, n)
        State matrix (1/s).
    b : numpy.ndarray, shape (n, 1)
        Input matrix (state units per second per unit of u).
    c : numpy.ndarray, shape (2, n)
        Output matrix: row 0 the position (m), row 1 the velocity (m/s).
    lag : float
        Equivalent lag of the angle (or thrust) response G(s) = s^2 H(s) / g, H the
        position response: the time its unit-step response takes to reach
        1 - 1/e (s), a first-order lag's time constant.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    lag: float

    def frequency_response(self, s):
        """Position per unit of u at the complex frequency ``s``.

        Parameters
        ----------
        s : complex
            Laplace variable (1/s).

        Returns
        -------
        complex
            C_pos (s I - A)^-1 B (m per unit of u).
        """
        n = self.a.shape[0]
        return complex((self.c[0:1] @ np.linalg.solve(s * np.eye(n) - self.a, self.b))[0, 0])


@dataclass(frozen=True)
class LinearInner:
    """The linear view of an inner model, per axis, as the tuner's NLP and claims see it.

    Not a second description of an inner loop: the one description is
    :class:`quadsym.design.inner.InnerModel` (a design's ``[inner]``); this holds its state-space
    realisation per axis (:func:`linear_inner`), or the builtin loop's linearisation, or the
    certificate's attitude lag.

    Parameters
    ----------
    name : str
        What it is (``"builtin"``, ``"lag 0.05 s"``, the parametric model's kind).
    axes : dict
        ``"x"``, ``"y"``, ``"z"`` -> :class:`AxisModel`.
    gravity : float
        g (m/s^2) of the plant pos'' = g u.
    model : quadsym.design.inner.InnerModel, optional
        The parametric model it realises (None for the builtin loop and a lag).
    """

    name: str
    axes: dict
    gravity: float
    model: object = None


def _span(a, start, tol):
    """Orthonormal basis of the Krylov space of ``a`` from the vectors ``start`` (Arnoldi, re-orthogonalised)."""
    basis = []
    for vec in start:
        for _ in range(a.shape[0]):
            raw = np.linalg.norm(vec)
            for _ in range(2):
                for q in basis:
                    vec = vec - (q @ vec) * q
            norm = np.linalg.norm(vec)
            if raw == 0 or norm <= tol * raw or len(basis) == a.shape[0]:
                break
            basis.append(vec / norm)
            vec = a @ basis[-1]
    return np.array(basis).T


def _reduce(a, b, c, tol=1e-9):
    """The controllable, then observable, part of (A, B, C) (balanced, then orthogonal projections)."""
    from scipy.linalg import matrix_balance

    _, (scale, perm) = matrix_balance(a, separate=True, permute=False)
    a = a * (1.0 / scale)[:, None] * scale[None, :]
    b = b / scale[:, None]
    c = c * scale[None, :]
    v = _span(a, [b[:, 0]], tol)
    a1, b1, c1 = v.T @ a @ v, v.T @ b, c @ v
    w = _span(a1.T, list(c1), tol)
    return w.T @ a1 @ w, w.T @ b1, c1 @ w


def _lag_of(model_a, model_b, model_c, gravity):
    """Time the acceleration response a/(g u) to a unit step of u takes to reach 1 - 1/e (s).

    For a first-order lag this is its time constant; an attitude loop with
    integral action has no low-frequency lag (-G'(0)/G(0) = 0), so the step
    response's rise is what is compared with the outer loop's lag margin.
    """
    from scipy.linalg import expm

    row = model_c[1:2] @ model_a / gravity
    feedthrough = float((model_c[1:2] @ model_b)[0, 0]) / gravity
    if feedthrough >= 1.0 - math.exp(-1.0):
        return 0.0
    n = model_a.shape[0]
    # augmented [[A, B], [0, 0]] gives the state under a unit step exactly
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n:] = model_a, model_b
    slow = max(1e-3, float(np.min(np.abs(np.linalg.eigvals(model_a))[np.abs(np.linalg.eigvals(model_a)) > 1e-6],
                                  initial=1.0)))
    horizon = 20.0 / slow
    times = np.linspace(0.0, horizon, 4001)
    step = expm(aug * (times[1] - times[0]))
    state = np.zeros(n + 1)
    state[n] = 1.0
    previous = feedthrough
    target = 1.0 - math.exp(-1.0)
    for k in range(1, times.size):
        state = step @ state
        value = float((row @ state[:n])[0]) + feedthrough
        if value >= target:
            return float(times[k - 1] + (times[k] - times[k - 1]) * (target - previous) / (value - previous))
        previous = value
    return math.inf


def builtin_inner(design, mixer="exact", motor_lag=True):
    """The simulated inner loop of ``design``, linearised at hover, per axis.

    Parameters
    ----------
    design : Design
        Vehicle and attitude-loop design (the outer gains do not enter).
    mixer : {"exact", "linear"}, optional
        Mixer of the simulated loop. Default "exact".
    motor_lag : bool, optional
        Simulate the motors' lag. Default True.

    Returns
    -------
    LinearInner
        Per axis the reduced (A, B, C) from u = a/g to position and velocity,
        and the equivalent lag (:class:`AxisModel`) of the angle (x: pitch,
        y: roll) or thrust (z) response (s).
    """
    from quadsym.linear.loops import builtin_matrices

    v = design.vehicle
    a_full, b_acc, _ = builtin_matrices(design, (0.0, 0.0, 0.75), mixer, motor_lag)
    b_full = b_acc * v.gravity  # per u = a / g
    n = a_full.shape[0]
    axes = {}
    for k, axis in enumerate(AXES):
        c = np.zeros((2, n))
        c[0, k], c[1, 3 + k] = 1.0, 1.0
        a, b, cr = _reduce(a_full, b_full[:, k:k + 1], c)
        angle_lag = _lag_of(a, b, cr, v.gravity)
        axes[axis] = AxisModel(a, b, cr, angle_lag)
    return LinearInner("builtin", axes, v.gravity)


def lag_inner(gravity, tau):
    """A first-order attitude lag tau on every axis (tau = 0: the ideal inner loop).

    Parameters
    ----------
    gravity : float
        g (m/s^2).
    tau : float
        The lag (s), >= 0.

    Returns
    -------
    LinearInner
        Per axis pos'' = g theta, theta' = (u - theta)/tau (or pos'' = g u).
    """
    if isinstance(tau, bool) or not isinstance(tau, (int, float)) or not (math.isfinite(tau) and tau >= 0):
        raise ParameterError("inner", tau, "None (the builtin inner loop) or a lag >= 0 (s)")
    if tau > 0:
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, gravity], [0.0, 0.0, -1.0 / tau]])
        b = np.array([[0.0], [0.0], [1.0 / tau]])
        c = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    else:
        a = np.array([[0.0, 1.0], [0.0, 0.0]])
        b = np.array([[0.0], [gravity]])
        c = np.eye(2)
    model = AxisModel(a, b, c, float(tau))
    return LinearInner("ideal" if tau == 0 else f"lag {tau:g} s", {axis: model for axis in AXES}, gravity)


def parametric_inner(gravity, model, pade_order=None):
    """The linear view of a first- or second-order :class:`quadsym.design.inner.InnerModel`, per axis.

    Each axis is verify's own plant of that channel, :func:`quadsym.linear.loops.axis_plant_state_space`
    (x <- pitch, y <- roll, z <- thrust, the delay by Pade), with its input scaled to u = a / g.

    Parameters
    ----------
    gravity : float
        g (m/s^2).
    model : quadsym.design.inner.InnerModel
        A parametric inner model (a design's ``[inner]``).
    pade_order : int, optional
        Pade order of a delay. Default :data:`quadsym.linear.loops.PADE_ORDER` (verify's).

    Returns
    -------
    LinearInner
        Per axis pos'' = g G(s) u, with the equivalent lag of G; named ``model.kind``.
    """
    from quadsym.linear.loops import PADE_ORDER, axis_plant_state_space

    axes = {}
    for axis in AXES:
        plant = axis_plant_state_space(model.channel(axis), PADE_ORDER if pade_order is None else pade_order)
        a, b, c = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (plant.A, plant.B, plant.C))
        b = b * gravity  # per u = a / g
        axes[axis] = AxisModel(a, b, c, _lag_of(a, b, c, gravity))
    return LinearInner(model.kind, axes, gravity, model)


def linear_inner(design, inner=None, pade_order=None):
    """The linear view the tuner uses of the inner model ``inner`` names (by default the design's own).

    Parameters
    ----------
    design : Design
        The design (its vehicle, attitude loop and ``[inner]``).
    inner : None, float or quadsym.design.inner.InnerModel, optional
        None: the design's ``[inner]`` (builtin: the simulated loop linearised; parametric: its
        channels); a number: a first-order attitude lag (s) on every axis; an inner model: that one
        in place of the design's.
    pade_order : int, optional
        Pade order of a parametric channel's delay (:func:`parametric_inner`; default verify's).

    Returns
    -------
    LinearInner
        The model.
    """
    from quadsym.design.inner import InnerModel

    if isinstance(inner, LinearInner):
        return inner
    if isinstance(inner, InnerModel):
        design = design.with_inner(inner)
    elif inner is not None:
        return lag_inner(design.vehicle.gravity, inner)
    if design.inner.builtin:
        return builtin_inner(design)
    return parametric_inner(design.vehicle.gravity, design.inner, pade_order)
