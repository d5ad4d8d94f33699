"""Loop transfer functions of the outer position loops, per axis, and their stability margins.

Each axis is one single-input loop broken at the outer law's output, the
Earth-frame acceleration command a (m/s^2):

    L(s) = C(s) P(s),   C(s) = g (D s^2 + P s + I) / s   (the PID (29) on the position error),

and P(s) from a to the position, which depends on the design's inner model
(:mod:`quadsym.design.inner`):

- parametric (first- or second-order): P(s) = G(s) / s^2, G the channel's
  set-point-to-angle model (x <- pitch, y <- roll, z <- thrust), its delay
  kept exact in the frequency response and replaced by a Pade
  approximation only where a rational model is needed (poles, ``pade``);
- builtin: P(s) from the *complete* continuous loop linearised about hover,
  the same pieces the simulation flies (``quadsym.sim.closed_loop.inner_law``:
  attitude PID (41), exact mixer, motor lag, 6-DOF plant ``quadsym.sim.plant``),
  differentiated with CasADi; its frequency response is evaluated from the
  full state-space model, and its transfer function is that model's with the
  modes the axis cannot see cancelled.

With a controller ``rate`` the zero-order hold is added as its usual
first-order equivalent, a delay of half a period (exact in frequency), valid
well below the Nyquist frequency; :func:`sampled_loop_margins` gives the
margins of the exact sampled-data loop instead (for the default design they
differ by under 0.1 deg of phase margin at 100 Hz, 0.3 deg at 20 Hz; the tests
compare them), and the sampled-loop poles are in ``quadsym.verify``.

Margins (:func:`loop_margins`, :class:`LoopMargins`) are found on the exact
frequency response: crossovers by bracketing on a dense logarithmic grid and
refining with Brent's method, the gain margin at each -180 degree crossing,
the phase margin at each gain crossover, and the delay margin as the
smallest phase margin (radians, taken in [0, 2 pi)) divided by its crossover
frequency. They mean something only for a loop that is stable closed: a loop
whose closed loop has a right-half-plane pole has none (:meth:`LoopTransfer.margins`
gives them as nan with the pole count, JSON null with the reason).
"""

import math
from dataclasses import dataclass

import numpy as np

from quadsym.common.errors import ParameterError

__all__ = ["builtin_matrices", "PADE_ORDER", "LoopTransfer", "LoopMargins", "outer_controller", "inner_channel_transfer",
           "builtin_plant", "loop_transfer", "loop_margins", "axis_plant_state_space", "sampled_loop_margins"]

#: Order of the Pade approximation of a delay where a rational model is needed (above about 8 the
#: coefficients of python-control's pade are too ill-conditioned for a state-space realisation).
PADE_ORDER = 6

_AXES = ("x", "y", "z")


def _axis(axis):
    if axis not in _AXES:
        raise ParameterError("axis", axis, "'x', 'y' or 'z'")
    return axis


def outer_controller(design, axis):
    """The outer PID of one axis as an acceleration command per metre of error, C(s) = g (D s^2 + P s + I) / s.

    Parameters
    ----------
    design : Design
        The design (its gains (29) and g).
    axis : {"x", "y", "z"}
        Outer axis.

    Returns
    -------
    control.TransferFunction
        C(s) in (m/s^2) per m.
    """
    import control as ct

    from quadsym.design.gains import design_gains

    g = design_gains(design).axes[_axis(axis)]
    grav = design.vehicle.gravity
    return ct.tf([grav * g.d, grav * g.p, grav * g.i], [1.0, 0.0])


def inner_channel_transfer(channel):
    """The rational part of an inner channel and its delay.

    Parameters
    ----------
    channel : InnerAxis
        A first- or second-order channel (:class:`quadsym.design.inner.InnerAxis`).

    Returns
    -------
    (control.TransferFunction, float)
        G(s) without its delay (dimensionless), and the delay (s).
    """
    import control as ct

    num, den = channel.lag_coefficients
    return ct.tf(num, den), channel.delay


def builtin_matrices(design, point=(0.0, 0.0, 0.75), mixer="exact", motor_lag=True):
    """A, B, C of the vehicle with its builtin inner loop linearised at hover: acceleration commands to x, y, z.

    The state is the rigid body (12), the rotor speeds (4, with a motor lag) and the attitude integrators
    (3); the input the outer law's Earth-frame acceleration command (3, m/s^2), turned into attitude and
    thrust commands by the PID's inverse kinematics linearised at hover: (22)-(24), the first-order form
    of the flown attitude (``pid_flown_attitude``) and of the tilt-compensated thrust, whose slope there is 0.

    Parameters
    ----------
    design : Design
        The vehicle and its attitude design.
    point : sequence of 3 floats, optional
        The hover point (m). Default (0, 0, 0.75).
    mixer : {"exact", "linear"}, optional
        The mixer. Default "exact".
    motor_lag : bool, optional
        Model the motors' lag. Default True.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        A (n, n), B (n, 3) per m/s^2, C (3, n) to the position (m).

    Raises
    ------
    ArithmeticError
        If hover is not an equilibrium of the linearised vehicle.
    """
    import casadi as ca

    from quadsym.laws import equations as eq
    from quadsym.laws.backend import casadi_ops
    from quadsym.sim.closed_loop import LoopConfig, inner_law
    from quadsym.sim.plant import plant_rhs

    cfg = LoopConfig(design, "pid", rate=100.0, mixer=mixer, motor_lag=motor_lag)
    v = design.vehicle
    lag = cfg.motor_lag and v.motor_time_constant > 0
    n = 12 + (4 if lag else 0) + 3
    xc = ca.SX.sym("xc", n)
    u = ca.SX.sym("a", 3)
    body = xc[0:12]
    omega = xc[12:16] if lag else None
    att = xc[n - 3:n]
    ops = casadi_ops()
    phi_d, theta_d, mu_d, w_d_dot = eq.pid_attitude(ops, [u[0], u[1], u[2]], 0, v.mass, v.gravity, "pid")
    cmd = ca.vertcat(phi_d, theta_d, 0, mu_d, w_d_dot)
    plant_state = ca.vertcat(body, omega if lag else ca.SX.zeros(4))
    omega_cmd, att_rate = inner_law(cfg, plant_state, att, cmd)
    actual = omega if lag else omega_cmd
    parts = [plant_rhs(ops, body, actual, v)]
    if lag:
        parts.append((omega_cmd - omega) / v.motor_time_constant)
    parts.append(att_rate)
    f = ca.vertcat(*parts)
    jac = ca.Function("quadsym_builtin_plant_jacobian", [xc, u], [ca.jacobian(f, xc), ca.jacobian(f, u), f])
    eq_state = np.zeros(n)
    eq_state[0:3] = point
    if lag:
        eq_state[12:16] = v.hover_rotor_speed
    a, b, residual = jac(eq_state, np.zeros(3))
    if np.max(np.abs(np.array(residual))) > 1e-9:
        raise ArithmeticError("hover is not an equilibrium of the linearised vehicle")
    c = np.zeros((3, n))
    c[:, 0:3] = np.eye(3)
    return np.array(a), np.array(b), c


def _cancel(tf, tol=1e-6):
    """The transfer function with pole-zero pairs closer than ``tol`` (relative) cancelled."""
    import control as ct

    num = np.atleast_1d(np.squeeze(tf.num[0][0])).astype(float)
    den = np.atleast_1d(np.squeeze(tf.den[0][0])).astype(float)
    # leading numerator coefficients that are round-off of ss2tf: negligible against the others up to
    # the fastest pole's frequency (they would put zeros at 1e12 rad/s)
    scale = max(1.0, float(np.max(np.abs(np.roots(den))))) if den.size > 1 else 1.0
    weights = np.abs(num) * scale ** np.arange(num.size - 1, -1, -1)
    while num.size > 1 and weights[0] < 1e-9 * weights.max():
        num, weights = num[1:], weights[1:]
    # trailing coefficients negligible down to 1e-3 rad/s: round-off of the exact integrators (set to 0)
    for coefficients in (num, den):
        low = np.abs(coefficients) * 1e-3 ** np.arange(coefficients.size - 1, -1, -1)
        k = coefficients.size - 1
        while k > 0 and low[k] < 1e-9 * low.max():
            coefficients[k] = 0.0
            k -= 1
    zeros, poles = list(np.roots(num)), list(np.roots(den))
    gain = num[np.flatnonzero(np.abs(num) > 1e-300)[0]] / den[0]
    kept_zeros = []
    for z in zeros:
        distances = [abs(z - p) / max(abs(p), 1.0) for p in poles]
        if distances and min(distances) < tol:
            poles.pop(int(np.argmin(distances)))
        else:
            kept_zeros.append(z)
    return ct.tf(np.real(gain * np.poly(kept_zeros)), np.real(np.poly(poles)))


def _krylov_basis(a, b, tol=1e-9):
    """Orthonormal basis of span{b, A b, A^2 b, ...} (Arnoldi, stopped when a new direction is below ``tol``)."""
    basis = []
    v = b / np.linalg.norm(b)
    for _ in range(a.shape[0]):
        for u in basis:  # twice: re-orthogonalised for accuracy
            v = v - (u @ v) * u
        for u in basis:
            v = v - (u @ v) * u
        norm = np.linalg.norm(v)
        if basis and norm < tol:
            break
        v = v / norm
        basis.append(v)
        v = a @ v
        v = v / max(np.linalg.norm(v), 1e-300)
    return np.array(basis).T


def _minimal(a, b, c):
    """A minimal realisation of the single-input single-output (A, b, c): its controllable, observable part."""
    from scipy.linalg import matrix_balance

    a_bal, t = matrix_balance(a, permute=False, separate=False)
    b_bal = np.linalg.solve(t, b)
    c_bal = c @ t
    v = _krylov_basis(a_bal, b_bal[:, 0])
    a_r, b_r, c_r = v.T @ a_bal @ v, v.T @ b_bal, c_bal @ v
    w = _krylov_basis(a_r.T, c_r[0, :])
    return w.T @ a_r @ w, w.T @ b_r, c_r @ w


def builtin_plant(design, axis):
    """P(s) of one axis with the builtin inner loop: acceleration command to position, linearised at hover.

    Parameters
    ----------
    design : Design
        The design; its vehicle, attitude loop (41), exact mixer and motor lag are linearised.
    axis : {"x", "y", "z"}
        Outer axis.

    Returns
    -------
    (control.StateSpace, control.TransferFunction)
        The full linearised model (every state of vehicle, motors and
        attitude integrators) from a_axis (m/s^2) to the position (m), and
        its transfer function with the modes this axis does not see removed
        (controllable and observable part by Arnoldi on the balanced model,
        then pole-zero pairs within 1e-6 cancelled).
    """
    import control as ct

    k = _AXES.index(_axis(axis))
    a, b, c = builtin_matrices(design)
    system = ct.ss(a, b[:, k:k + 1], c[k:k + 1, :], np.zeros((1, 1)))
    reduced = ct.ss(*_minimal(a, b[:, k:k + 1], c[k:k + 1, :]), np.zeros((1, 1)))
    return system, _cancel(ct.ss2tf(reduced))


def axis_plant_state_space(channel, pade_order=PADE_ORDER):
    """The plant of one axis through a parametric channel, a -> (position, velocity), delay by Pade.

    State (position m, velocity m/s, then the channel's states); the
    channel's output is the acceleration it achieves.

    Parameters
    ----------
    channel : InnerAxis
        First- or second-order channel (:class:`quadsym.design.inner.InnerAxis`).
    pade_order : int, optional
        Order of the Pade approximation of the channel's delay. Default :data:`PADE_ORDER`.

    Returns
    -------
    control.StateSpace
        Input a (m/s^2), outputs position (m) and velocity (m/s).
    """
    import control as ct

    g, delay = inner_channel_transfer(channel)
    inner = ct.ss(g)
    if delay > 0:
        # the Pade approximation realised in scaled time: pade(1, n) with A / delay, B / delay. The
        # coefficients of pade(delay, n) span delay^n, and a short delay made the realisation (and its
        # zero-order-hold discretisation) overflow
        unit = ct.ss(ct.tf(*ct.pade(1.0, pade_order)))
        scaled = ct.ss(np.asarray(unit.A) / delay, np.asarray(unit.B) / delay, unit.C, unit.D)
        inner = ct.series(scaled, inner)
    ai, bi, ci, di = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (inner.A, inner.B, inner.C, inner.D))
    m = ai.shape[0] if ai.size else 0
    n = 2 + m
    a = np.zeros((n, n))
    b = np.zeros((n, 1))
    a[0, 1] = 1.0
    if m:
        a[1, 2:] = ci[0]
        a[2:, 2:] = ai
        b[2:, :] = bi
    b[1, 0] = di[0, 0] if di.size else 0.0
    c = np.zeros((2, n))
    c[0, 0] = c[1, 1] = 1.0
    return ct.ss(a, b, c, np.zeros((2, 1)))


@dataclass(frozen=True)
class LoopMargins:
    """Stability margins of one loop, from its exact frequency response.

    Parameters
    ----------
    gain_margin_db : float
        Gain increase that reaches -1 (dB) at the -180 degree crossing with
        |L| < 1 nearest to 1; ``inf`` if there is none.
    gain_reduction_margin_db : float
        Gain decrease that reaches -1 (dB, <= 0) where the loop is
        conditionally stable (|L| > 1 at a -180 degree crossing, as the
        integrator and the double integrator make it at low frequency);
        ``-inf`` if there is none.
    phase_margin_deg : float
        Smallest 180 + arg L over the gain crossovers, in (-180, 180] (deg).
    crossover_rad_s : float
        Gain-crossover frequency of that phase margin (rad/s).
    delay_margin_s : float
        Smallest extra pure delay that makes the loop marginally stable:
        min over crossovers of (phase margin in [0, 2 pi) rad) / crossover (s).
    phase_crossover_rad_s : float
        Frequency of the gain margin's -180 degree crossing (rad/s); nan if none.
    unstable_poles : int, optional
        Right-half-plane poles of the closed loop 1 / (1 + L) (delay by Pade). Default 0. A loop
        with any has no gain, phase or delay margin: the three are nan (:meth:`LoopTransfer.margins`).
    """

    gain_margin_db: float
    gain_reduction_margin_db: float
    phase_margin_deg: float
    crossover_rad_s: float
    delay_margin_s: float
    phase_crossover_rad_s: float
    unstable_poles: int = 0

    #: The fields that are margins (and mean nothing for an unstable loop).
    MARGINS = ("gain_margin_db", "gain_reduction_margin_db", "phase_margin_deg", "delay_margin_s")

    @property
    def stable(self):
        """True if the closed loop has no right-half-plane pole (the margins mean something)."""
        return self.unstable_poles == 0

    @property
    def reason(self):
        """Why there are no margins (``"unstable (2 right-half-plane poles)"``), or None for a stable loop."""
        if self.stable:
            return None
        n = self.unstable_poles
        return f"unstable ({n} right-half-plane pole{'s' if n != 1 else ''})"

    def to_dict(self):
        """Plain-JSON view (an infinite margin stays a float; the certificate writes it as null).

        Returns
        -------
        dict
            The fields by name, in dB, deg, rad/s and s; ``stable`` (bool), ``unstable_poles``
            (int) and ``reason`` (None, or ``"unstable (N right-half-plane poles)"``). For an
            unstable loop the margins are None.
        """
        out = {k: float(getattr(self, k)) for k in self.__dataclass_fields__ if k != "unstable_poles"}
        if not self.stable:
            out.update({k: None for k in self.MARGINS})
        return {**out, "stable": self.stable, "unstable_poles": int(self.unstable_poles), "reason": self.reason}

    def describe(self):
        """One line: the margins, or that there are none and why.

        Returns
        -------
        str
            E.g. ``"gain margin 23.17 dB, phase margin 55.2 deg, delay margin 0.748 s, crossover 1.288 rad/s"``
            or ``"unstable (2 right-half-plane poles): no gain, phase or delay margin"``.
        """
        if not self.stable:
            return f"{self.reason}: no gain, phase or delay margin"
        return (f"gain margin {self.gain_margin_db:.2f} dB, phase margin {self.phase_margin_deg:.1f} deg, "
                f"delay margin {self.delay_margin_s:.3f} s, crossover {self.crossover_rad_s:.3f} rad/s")


def _wrap(angle):
    """Angle in (-pi, pi]."""
    return np.pi - np.remainder(np.pi - angle, 2 * np.pi)


def loop_margins(response, omega_min=1e-3, omega_max=1e4, samples=20000):
    """Gain, phase and delay margins of a loop given by its frequency response.

    Parameters
    ----------
    response : callable
        omega (rad/s, array) -> L(j omega) (complex array), exact (delays included).
    omega_min, omega_max : float, optional
        Frequency range searched (rad/s). Default 1e-3 to 1e4.
    samples : int, optional
        Points of the logarithmic grid the crossings are bracketed on. Default 20000.

    Returns
    -------
    LoopMargins
        The margins; with no gain crossover in the range the phase and delay
        margins are inf and the crossover nan.
    """
    from scipy.optimize import brentq

    w = np.logspace(math.log10(omega_min), math.log10(omega_max), samples)
    values = np.asarray(response(w), dtype=complex)
    log_mag = np.log(np.abs(values))
    scalar = lambda f: (lambda x: float(f(np.array([x]))[0]))  # noqa: E731
    mod = scalar(lambda x: np.log(np.abs(response(x))))
    arg = scalar(lambda x: np.angle(-np.asarray(response(x))))  # 0 on the negative real axis

    crossovers = []
    for i in np.flatnonzero(np.sign(log_mag[:-1]) != np.sign(log_mag[1:])):
        wc = brentq(mod, w[i], w[i + 1], xtol=1e-14 * w[i], maxiter=200)
        pm = float(_wrap(np.angle(response(np.array([wc]))[0]) + np.pi))
        crossovers.append((wc, pm))
    angle = np.angle(-values)
    upper, lower = [], []
    genuine = (np.sign(angle[:-1]) != np.sign(angle[1:])) & (np.abs(angle[:-1]) < np.pi / 2) & (
        np.abs(angle[1:]) < np.pi / 2)
    for i in np.flatnonzero(genuine):
        w180 = brentq(arg, w[i], w[i + 1], xtol=1e-14 * w[i], maxiter=200)
        k = 1.0 / abs(response(np.array([w180]))[0])
        (upper if k > 1 else lower).append((k, w180))
    if crossovers:
        wc, pm = min(crossovers, key=lambda c: c[1])
        delay = min(np.remainder(p, 2 * np.pi) / w_ for w_, p in crossovers)
        pm_deg = math.degrees(pm)
    else:
        wc, pm_deg, delay = math.nan, math.inf, math.inf
    if upper:
        k, w180 = min(upper)
        gm = 20 * math.log10(k)
    else:
        gm, w180 = math.inf, math.nan
    reduction = 20 * math.log10(max(lower)[0]) if lower else -math.inf
    return LoopMargins(gm, reduction, pm_deg, float(wc), float(delay), float(w180))


class LoopTransfer:
    """The loop transfer function of one outer axis: L(s) = rational(s) exp(-delay s).

    Parameters
    ----------
    axis : str
        ``"x"``, ``"y"`` or ``"z"``.
    controller : control.TransferFunction
        C(s), the outer PID ((m/s^2) per m).
    plant : control.TransferFunction
        P(s) without delay: acceleration command (m/s^2) to position (m).
    delay : float
        Pure delay in the loop (s): the inner channel's, plus T/2 with a rate.
    source : str
        What P is: ``"builtin (linearised complete loop)"`` or the channel's description.
    response_plant : callable, optional
        omega (rad/s) -> P(j omega) evaluated exactly (the builtin's full
        state-space model); default: ``plant`` itself.

    Attributes
    ----------
    rational : control.TransferFunction
        C(s) P(s), the loop without its delay.
    """

    def __init__(self, axis, controller, plant, delay, source, response_plant=None):
        self.axis = axis
        self.controller = controller
        self.plant = plant
        self.delay = float(delay)
        self.source = source
        self.rational = controller * plant
        self._plant_response = response_plant

    def response(self, omega):
        """Exact L(j omega), delay included.

        Parameters
        ----------
        omega : float or numpy.ndarray
            Angular frequency (rad/s), > 0.

        Returns
        -------
        numpy.ndarray of complex
            L(j omega) (dimensionless).
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        s = 1j * w
        c = np.asarray(self.controller(s)).reshape(-1)
        p = (np.asarray(self._plant_response(w)).reshape(-1) if self._plant_response is not None
             else np.asarray(self.plant(s)).reshape(-1))
        return c * p * np.exp(-self.delay * s)

    __call__ = response

    def pade(self, order=PADE_ORDER):
        """L(s) with the delay replaced by its Pade approximation.

        Parameters
        ----------
        order : int, optional
            Pade order. Default :data:`PADE_ORDER`.

        Returns
        -------
        control.TransferFunction
            The rational loop (dimensionless).
        """
        import control as ct

        if self.delay == 0:
            return self.rational
        return self.rational * ct.tf(*ct.pade(self.delay, order))

    def closed_loop_poles(self, order=PADE_ORDER):
        """Poles of the unit feedback loop 1 / (1 + L), the delay by Pade.

        Parameters
        ----------
        order : int, optional
            Order of the Pade approximation of the delay (as :meth:`pade`). Default :data:`PADE_ORDER`.

        Returns
        -------
        numpy.ndarray of complex
            Poles (1/s).
        """
        import control as ct

        return np.asarray(ct.poles(ct.feedback(self.pade(order), 1)))

    def margins(self, omega_min=1e-3, omega_max=1e4):
        """Gain, phase and delay margins and the crossover (:func:`loop_margins`).

        Parameters
        ----------
        omega_min, omega_max : float, optional
            Frequency range searched (rad/s).

        Returns
        -------
        LoopMargins
            The margins (dB, deg, s, rad/s). A loop whose closed loop 1 / (1 + L) (delay by Pade) has a
            right-half-plane pole has none: gain, phase and delay margins nan, ``unstable_poles`` > 0
            (a crossing of -1 measured from an unstable loop says nothing about how far it is from
            instability).
        """
        from dataclasses import replace

        margins = loop_margins(self.response, omega_min, omega_max)
        unstable = self.unstable_poles()
        if unstable:
            return replace(margins, unstable_poles=unstable, **{k: math.nan for k in LoopMargins.MARGINS})
        return margins

    def unstable_poles(self, order=PADE_ORDER):
        """Number of closed-loop poles in the right half-plane (real part > 1e-9 x the largest magnitude).

        Parameters
        ----------
        order : int, optional
            Pade order of the delay. Default :data:`PADE_ORDER`.

        Returns
        -------
        int
            0 for a stable loop.
        """
        poles = self.closed_loop_poles(order)
        scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
        return int(np.count_nonzero(poles.real > 1e-9 * scale))

    def __repr__(self):
        return f"LoopTransfer({self.axis}, {self.source}, delay={self.delay:g} s)"


def loop_transfer(design, axis, rate=None):
    """The loop transfer function of one outer axis of ``design`` (see the module docstring).

    Parameters
    ----------
    design : Design
        The design; its inner model decides the plant (builtin or parametric).
    axis : {"x", "y", "z"}
        Outer axis: x through pitch, y through roll, z through thrust.
    rate : float, optional
        Controller rate (Hz): adds the zero-order hold as a delay of
        1 / (2 rate) s. Default None: the continuous loop.

    Returns
    -------
    LoopTransfer
        L = C P exp(-delay s); ``.response`` exact, ``.pade`` rational.

    Raises
    ------
    ParameterError
        An unknown axis or a rate that is not > 0.
    """
    import control as ct

    from quadsym.common.checks import positive as _positive
    from quadsym.design.params import Design

    if not isinstance(design, Design):
        raise ParameterError("design", design, "a quadsym.Design (e.g. quadsym.preset('ardrone2'))")
    axis = _axis(axis)
    hold = 0.0 if rate is None else 0.5 / _positive("rate", rate, "Hz")
    controller = outer_controller(design, axis)
    if design.inner.builtin:
        system, plant = builtin_plant(design, axis)
        a, b, c = (np.asarray(m) for m in (system.A, system.B, system.C))
        eye = np.eye(a.shape[0])

        def exact(w):
            return np.array([(c @ np.linalg.solve(1j * x * eye - a, b))[0, 0] for x in w])

        return LoopTransfer(axis, controller, plant, hold, "builtin (linearised complete loop)", exact)
    channel = design.inner.channel(axis)
    inner, delay = inner_channel_transfer(channel)
    plant = inner * ct.tf([1.0], [1.0, 0.0, 0.0])
    return LoopTransfer(axis, controller, plant, delay + hold, channel.describe())


def sampled_loop_margins(design, axis, rate, pade_order=PADE_ORDER):
    """Margins of the exact sampled-data loop of one axis, the outer law at ``rate``.

    The plant (to position and velocity) is discretised with a zero-order
    hold (``control.c2d``), the PID reads the sampled position and velocity
    and integrates by forward Euler, sigma_{k+1} = sigma_k + T e_k, as
    ``quadsym.sim.closed_loop`` does; the loop L(z) = g [(P + I T/(z - 1))
    X(z) + D V(z)] is evaluated on z = exp(j omega T) up to the Nyquist
    frequency and its margins found by :func:`loop_margins`. A delay of a
    parametric inner channel is replaced by its Pade approximation.

    Parameters
    ----------
    design : Design
        The design (builtin or parametric inner model).
    axis : {"x", "y", "z"}
        Outer axis.
    rate : float
        Controller rate (Hz); T = 1 / rate (s).
    pade_order : int, optional
        Pade order of a channel's delay. Default :data:`PADE_ORDER`.

    Returns
    -------
    LoopMargins
        The margins (dB, deg, s, rad/s), frequencies below pi / T.
    """
    import control as ct

    from quadsym.common.checks import positive as _positive
    from quadsym.design.gains import design_gains

    axis = _axis(axis)
    period = 1.0 / _positive("rate", rate, "Hz")
    if design.inner.builtin:
        k = _AXES.index(axis)
        a, b, c = builtin_matrices(design)
        outputs = np.vstack([c[k], np.eye(a.shape[0])[3 + k]])  # position, and velocity (state 3 + k)
        continuous = ct.ss(a, b[:, k:k + 1], outputs, np.zeros((2, 1)))
    else:
        continuous = axis_plant_state_space(design.inner.channel(axis), pade_order)
    plant = ct.c2d(continuous, period, "zoh")
    a, b, c = (np.asarray(m) for m in (plant.A, plant.B, plant.C))
    eye = np.eye(a.shape[0])
    g = design_gains(design).axes[axis]
    grav = design.vehicle.gravity

    def response(w):
        out = []
        for x in np.atleast_1d(w):
            z = np.exp(1j * x * period)
            position, velocity = (c @ np.linalg.solve(z * eye - a, b))[:, 0]
            out.append(grav * ((g.p + g.i * period / (z - 1.0)) * position + g.d * velocity))
        return np.array(out)

    return loop_margins(response, 1e-3, 0.999 * math.pi / period, 6000)
