"""Inner-loop models: what the outer position law flies through.

The outer law (PID (26)-(38)) commands an Earth-frame acceleration ``a`` per
axis and turns it into an angle set-point, to first order at hover (psi = 0):
theta_d = a_x / g, phi_d = -a_y / g (:func:`quadsym.laws.equations.pid_attitude`; the law flies
:func:`quadsym.laws.equations.pid_flown_attitude`, whose expansion this is),
and the vehicle answers with x_ddot = g theta, y_ddot = -g phi
(eq. (5) at hover). The signs cancel, so on each axis the acceleration
obtained is the inner loop's set-point-to-angle transfer applied to the
commanded one:

    x_ddot = G_pitch(s) a_x,   y_ddot = G_roll(s) a_y,   z_ddot = G_thrust(s) a_z.

An :class:`InnerModel` says what G is:

- ``"builtin"`` (the default): quadsym's own attitude PID (41), mixer,
  rotors and 6-DOF plant, as simulated; nothing is assumed.
- ``"first-order"``: G(s) = gain exp(-delay s) / (tau s + 1) per axis.
- ``"second-order"``: G(s) = gain wn^2 exp(-delay s) / (s^2 + 2 zeta wn s + wn^2),
  optionally with a first-order lag 1 / (lag s + 1) in series (a motor lag
  behind an attitude loop, as RotorPy's Crazyflie has).

The two parametric forms are what a log identification of set-point to
angle gives (``quadsym.identify``); each axis may have its own form. Yaw is
carried (an identification may give it) but the position law does not use
it (psi_d = 0). The thrust channel is ideal (G = 1) unless given.

Pitch drives x and roll drives y (the paper, eqs. 26-27).
"""

import math
from dataclasses import dataclass, field, replace
from numbers import Real

from quadsym.common.checks import positive as _positive
from quadsym.common.errors import ParameterError

__all__ = ["INNER_KINDS", "AXIS_KINDS", "CHANNELS", "AXIS_CHANNEL", "AXIS_KEYS", "InnerAxis", "InnerModel",
           "BUILTIN", "first_order_inner"]

#: Values of ``[inner] model``.
INNER_KINDS = ("builtin", "first-order", "second-order")

#: Forms of one channel of a parametric inner model.
AXIS_KINDS = ("first-order", "second-order")

#: Channels of an inner model: the attitude angles and the thrust.
CHANNELS = ("roll", "pitch", "yaw", "thrust")

#: Which channel carries which outer axis: pitch drives x, roll drives y (eqs. 26-27), thrust z.
AXIS_CHANNEL = {"x": "pitch", "y": "roll", "z": "thrust"}

#: The TOML keys of each form's parameters, each with its attribute, its unit and whether it must be > 0
#: (otherwise >= 0). The keys an interval may bound.
AXIS_KEYS = {
    "first-order": {"tau_s": ("tau", "s", False), "delay_s": ("delay", "s", False),
                    "gain": ("gain", "dimensionless", True)},
    "second-order": {"wn": ("natural_frequency", "rad/s", True), "zeta": ("damping_ratio", "", True),
                     "lag_s": ("lag", "s", False), "delay_s": ("delay", "s", False),
                     "gain": ("gain", "dimensionless", True)},
}


def _non_negative(name, value, unit):
    try:
        valid = not isinstance(value, bool) and isinstance(value, Real) and math.isfinite(value) and value >= 0
    except OverflowError:  # an int too large for a float
        valid = False
    if not valid:
        raise ParameterError(name, value, f"a finite number >= 0 ({unit})")
    return float(value)


@dataclass(frozen=True)
class InnerAxis:
    """One channel of a parametric inner model: set-point to angle (or thrust) as a lag with a delay.

    ``"first-order"``: G(s) = gain exp(-delay s) / (tau s + 1);
    ``"second-order"``: G(s) = gain wn^2 exp(-delay s) / ((s^2 + 2 zeta wn s + wn^2) (lag s + 1)).

    Parameters
    ----------
    kind : {"first-order", "second-order"}
        The form.
    tau : float, optional
        Time constant of the first-order form (s), >= 0 (0: no lag).
    natural_frequency : float, optional
        wn of the second-order form (rad/s), > 0.
    damping_ratio : float, optional
        zeta of the second-order form (dimensionless), > 0.
    delay : float, optional
        Pure delay (s), >= 0. Default 0.
    gain : float, optional
        Static gain (angle per angle set-point, dimensionless), > 0. Default 1.
    lag : float, optional
        Second-order form only: a first-order lag in series (s), >= 0. Default 0.
    interval : mapping, optional
        The identified interval of some parameters: TOML key of the form's parameter (``tau_s``,
        ``wn``, ``zeta``, ``lag_s``, ``delay_s``, ``gain``; see :data:`AXIS_KEYS`) -> ``(lo, hi)`` in
        the parameter's unit, with lo <= value <= hi, both finite and in the parameter's valid range.
        Empty (the default): the point estimate only. Kept as a dict of float pairs in
        :data:`AXIS_KEYS` order; not part of the hash.
    name : str, optional
        Where the values come from in error messages, e.g. ``"inner.pitch"``.

    Raises
    ------
    ParameterError
        A value out of range, or a parameter the form does not have; the
        message names ``name.key`` (``tau_s``, ``wn``, ``zeta``, ``lag_s``, ``delay_s``, ``gain``),
        or ``name.interval.key`` for a bad interval (unknown key, not a pair, non-finite, inverted,
        not containing the value, or outside the valid range).
    """

    kind: str
    tau: float = None
    natural_frequency: float = None
    damping_ratio: float = None
    delay: float = 0.0
    gain: float = 1.0
    lag: float = 0.0
    interval: dict = field(default_factory=dict, hash=False)
    name: str = field(default="inner", compare=False)

    def __post_init__(self):
        where = self.name
        set_ = object.__setattr__
        if self.kind not in AXIS_KINDS:
            raise ParameterError(f"{where}.model", self.kind, "'first-order' or 'second-order'")
        if self.kind == "first-order":
            if self.tau is None:
                raise ParameterError(f"{where}.tau_s", None, "given for a first-order model (s)")
            for key, value in (("wn", self.natural_frequency), ("zeta", self.damping_ratio)):
                if value is not None:
                    raise ParameterError(f"{where}.{key}", value, "absent from a first-order model (give tau_s)")
            set_(self, "tau", _non_negative(f"{where}.tau_s", self.tau, "s"))
            if self.lag != 0.0:
                raise ParameterError(f"{where}.lag_s", self.lag, "absent from a first-order model (tau_s is its lag)")
        else:
            if self.tau is not None:
                raise ParameterError(f"{where}.tau_s", self.tau, "absent from a second-order model (give wn, zeta)")
            for key, value in (("wn", self.natural_frequency), ("zeta", self.damping_ratio)):
                if value is None:
                    raise ParameterError(f"{where}.{key}", None, "given for a second-order model")
            set_(self, "natural_frequency", _positive(f"{where}.wn", self.natural_frequency, "rad/s"))
            set_(self, "damping_ratio", _positive(f"{where}.zeta", self.damping_ratio, ""))
            set_(self, "lag", _non_negative(f"{where}.lag_s", self.lag, "s"))
        set_(self, "delay", _non_negative(f"{where}.delay_s", self.delay, "s"))
        set_(self, "gain", _positive(f"{where}.gain", self.gain, "dimensionless"))
        set_(self, "interval", self._checked_interval())

    def _checked_interval(self):
        """The interval as a dict ``key -> (lo, hi)`` of floats in :data:`AXIS_KEYS` order, checked."""
        where = f"{self.name}.interval"
        given = self.interval
        if given is None:
            return {}
        if not hasattr(given, "items"):
            raise ParameterError(where, given, "a mapping of parameter keys to (lo, hi) pairs")
        keys = AXIS_KEYS[self.kind]
        unknown = sorted(str(k) for k in given if k not in keys)
        if unknown:
            raise ParameterError(f"{where}.{unknown[0]}", given[unknown[0]],
                                 f"a key of the {self.kind} form ({', '.join(keys)})")
        out = {}
        for key, (attr, unit, strict) in keys.items():
            if key not in given:
                continue
            pair, value = given[key], getattr(self, attr)
            name = f"{where}.{key}"
            if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
                raise ParameterError(name, pair, f"a pair [lo, hi] ({unit or 'dimensionless'})")
            bound = "> 0" if strict else ">= 0"
            allowed = f"[lo, hi] of finite numbers {bound} with lo <= {value!r} <= hi ({unit or 'dimensionless'})"
            try:
                lo, hi = (_non_negative(name, v, unit) for v in pair)
            except ParameterError:
                raise ParameterError(name, pair, allowed) from None
            if (strict and lo <= 0) or not lo <= value <= hi:
                raise ParameterError(name, pair, allowed)
            out[key] = (lo, hi)
        return out

    def value(self, key):
        """The value of a parameter by its TOML key (``wn``, ``zeta``, ``tau_s``, ``lag_s``, ``delay_s``, ``gain``).

        Parameters
        ----------
        key : str
            A key of this form (:data:`AXIS_KEYS`).

        Returns
        -------
        float
            The point value, in the key's unit.
        """
        return getattr(self, AXIS_KEYS[self.kind][key][0])

    def at(self, values):
        """This channel with some parameters replaced (by TOML key), without its interval.

        Parameters
        ----------
        values : mapping
            TOML key -> value, e.g. ``{"wn": 13.8, "delay_s": 0.02}``.

        Returns
        -------
        InnerAxis
            The channel at those values (validated), ``interval`` empty: one model of the interval.
        """
        keys = AXIS_KEYS[self.kind]
        fields = {keys[k][0]: v for k, v in values.items()}
        return replace(self, interval={}, **fields)

    @property
    def lag_coefficients(self):
        """Numerator and denominator of the rational part, highest power first (delay left out).

        Returns
        -------
        (list of float, list of float)
            ``[gain], [tau, 1]`` (s) or ``[gain wn^2], [1, 2 zeta wn, wn^2]`` (rad/s powers),
            times ``[lag, 1]`` with a lag.
        """
        import numpy as np

        if self.kind == "first-order":
            return [self.gain], ([self.tau, 1.0] if self.tau > 0 else [1.0])
        wn, zeta = self.natural_frequency, self.damping_ratio
        den = [1.0, 2.0 * zeta * wn, wn * wn]
        if self.lag > 0:
            den = [float(c) for c in np.polymul(den, [self.lag, 1.0])]
        return [self.gain * wn * wn], den

    def response(self, omega):
        """Exact frequency response G(j omega), delay included.

        Parameters
        ----------
        omega : float or numpy.ndarray
            Angular frequency (rad/s).

        Returns
        -------
        complex or numpy.ndarray of complex
            G(j omega) (dimensionless).
        """
        import numpy as np

        s = 1j * np.asarray(omega, dtype=float)
        num, den = self.lag_coefficients
        return np.polyval(num, s) / np.polyval(den, s) * np.exp(-self.delay * s)

    def to_table(self):
        """The design-file table of this channel (TOML keys and values).

        Returns
        -------
        dict
            ``model`` and ``tau_s`` (s) or ``wn`` (rad/s) and ``zeta``; ``delay_s`` (s), ``gain``;
            ``interval`` (key -> ``[lo, hi]``) when there is one.
        """
        table = {"model": self.kind}
        if self.kind == "first-order":
            table["tau_s"] = self.tau
        else:
            table["wn"] = self.natural_frequency
            table["zeta"] = self.damping_ratio
            if self.lag:
                table["lag_s"] = self.lag
        table["delay_s"] = self.delay
        table["gain"] = self.gain
        if self.interval:
            table["interval"] = {key: list(pair) for key, pair in self.interval.items()}
        return table

    def describe(self):
        """One line: the form and its numbers with units.

        Returns
        -------
        str
            E.g. ``"second-order wn 25 rad/s, zeta 0.7, delay 0.072 s, gain 1"``.
        """
        if self.kind == "first-order":
            head = f"first-order tau {self.tau:g} s"
        else:
            head = f"second-order wn {self.natural_frequency:g} rad/s, zeta {self.damping_ratio:g}"
            if self.lag:
                head += f", lag {self.lag:g} s"
        text = f"{head}, delay {self.delay:g} s, gain {self.gain:g}"
        if self.interval:
            text += " (interval " + ", ".join(f"{k} [{lo:g}, {hi:g}]" for k, (lo, hi) in self.interval.items()) + ")"
        return text


@dataclass(frozen=True)
class InnerModel:
    """The inner loop the outer law flies through (see the module docstring).

    Parameters
    ----------
    kind : {"builtin", "first-order", "second-order"}
        ``"builtin"``: quadsym's own attitude loop and 6-DOF plant (no
        channels). Otherwise the default form of the channels (each
        :class:`InnerAxis` has its own ``kind``; they may differ).
    roll, pitch : InnerAxis, optional
        Required unless builtin: set-point to angle of roll (drives y) and pitch (drives x).
    yaw : InnerAxis, optional
        Carried, not used by the position law (psi_d = 0).
    thrust : InnerAxis, optional
        Thrust command (N) to thrust (N), drives z; None: ideal (G = 1).

    Raises
    ------
    ParameterError
        An unknown kind, a builtin model with channels, or a missing roll or pitch.
    """

    kind: str = "builtin"
    roll: InnerAxis = None
    pitch: InnerAxis = None
    yaw: InnerAxis = None
    thrust: InnerAxis = None

    def __post_init__(self):
        if self.kind not in INNER_KINDS:
            raise ParameterError("inner.model", self.kind, "one of " + ", ".join(repr(k) for k in INNER_KINDS))
        channels = {c: getattr(self, c) for c in CHANNELS}
        if self.kind == "builtin":
            given = [c for c, v in channels.items() if v is not None]
            if given:
                raise ParameterError(f"inner.{given[0]}", channels[given[0]],
                                     "absent with model = 'builtin' (quadsym's own attitude loop)")
            return
        for c in ("roll", "pitch"):
            if channels[c] is None:
                raise ParameterError(f"inner.{c}", None, f"given with model = {self.kind!r}")
        for c, v in channels.items():
            if v is not None and not isinstance(v, InnerAxis):
                raise ParameterError(f"inner.{c}", v, "a quadsym.design.inner.InnerAxis")

    @property
    def builtin(self):
        """True for quadsym's own attitude loop and plant."""
        return self.kind == "builtin"

    @property
    def has_interval(self):
        """True if a channel carries an identified interval (:attr:`InnerAxis.interval`)."""
        return any(getattr(self, c) is not None and getattr(self, c).interval for c in CHANNELS)

    def channel(self, axis):
        """The channel that carries an outer axis: x -> pitch, y -> roll, z -> thrust.

        Parameters
        ----------
        axis : {"x", "y", "z"}
            Outer axis.

        Returns
        -------
        InnerAxis
            Its model; for z without a thrust channel, the ideal one (first-order, tau 0).

        Raises
        ------
        ParameterError
            If the model is builtin (it has no channels) or the axis is unknown.
        """
        if self.builtin:
            raise ParameterError("inner.model", self.kind, "a parametric model (first- or second-order) here")
        if axis not in AXIS_CHANNEL:
            raise ParameterError("axis", axis, "'x', 'y' or 'z'")
        model = getattr(self, AXIS_CHANNEL[axis])
        return model if model is not None else InnerAxis("first-order", tau=0.0, name="inner.thrust")

    def to_table(self):
        """The design file's ``[inner]`` table.

        Returns
        -------
        dict
            ``model`` and one sub-table per given channel (see :meth:`InnerAxis.to_table`).
        """
        table = {"model": self.kind}
        for c in CHANNELS:
            value = getattr(self, c)
            if value is not None:
                sub = value.to_table()
                if sub["model"] == self.kind:
                    del sub["model"]
                table[c] = sub
        return table

    def describe(self):
        """One line per used channel, or "builtin ...".

        Returns
        -------
        str
            A human description (for the certificate).
        """
        if self.builtin:
            return "builtin (quadsym's attitude PID, mixer, rotors and 6-DOF plant)"
        parts = [f"{axis} <- {AXIS_CHANNEL[axis]}: {self.channel(axis).describe()}" for axis in ("x", "y", "z")]
        return "; ".join(parts)


#: The default inner model: quadsym's own attitude loop and plant.
BUILTIN = InnerModel()


def first_order_inner(tau, delay=0.0, gain=1.0, thrust=True):
    """A first-order inner model with the same lag on roll, pitch (and thrust).

    ``verify --attitude-lag TAU`` is this model with delay 0 and gain 1 (on
    every axis, thrust included, as the lag-margin bound assumes).

    Parameters
    ----------
    tau : float
        Time constant (s), >= 0.
    delay : float, optional
        Pure delay (s), >= 0. Default 0.
    gain : float, optional
        Static gain (dimensionless), > 0. Default 1.
    thrust : bool, optional
        Give the thrust channel the same lag (default True); False leaves it ideal.

    Returns
    -------
    InnerModel
        ``kind = "first-order"``.
    """
    axis = {c: InnerAxis("first-order", tau=tau, delay=delay, gain=gain, name=f"inner.{c}")
            for c in ("roll", "pitch") + (("thrust",) if thrust else ())}
    return InnerModel("first-order", **axis)
