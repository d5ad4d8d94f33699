"""Typed, validated parameters: the vehicle and the per-axis design.

Every number is checked when the object is made, so an object that exists is
valid: positive, finite, of the right count. Bad values raise
:class:`~quadsym.common.errors.ParameterError` (a ``ValueError``) naming the
parameter, the value and what is allowed.
"""

import math
from dataclasses import dataclass, field, replace
from numbers import Real

from quadsym.common.checks import positive as _positive
from quadsym.common.errors import ParameterError
from quadsym.common.escape import check_name
from quadsym.common.parsing import INNER_RATE, MAX_DURATION
from quadsym.design.inner import AXIS_CHANNEL, BUILTIN, InnerModel

__all__ = ["STANDARD_GRAVITY", "AXES", "DEFAULT_ATTITUDE", "INERTIA_TOLERANCE", "InertiaWarning", "Vehicle",
           "AxisDesign", "Design", "default_lam", "VEHICLE_RANGES", "AXIS_RANGES", "SETTLING_SPANS",
           "settling_time", "check_physical", "fastest_pole", "check_sampled"]

#: Standard gravity (m/s^2), the conventional value (CGPM 1901, ISO 80000-3).
STANDARD_GRAVITY = 9.80665

#: Axis names in the order used everywhere: Earth-frame x, y, z.
AXES = ("x", "y", "z")


#: How far a principal moment may exceed the sum of the other two (a fraction of that sum) and still be
#: accepted, with an :class:`InertiaWarning`: identified or CAD inertias (RotorPy's Crazyflie: Izz
#: 1 % above Ixx + Iyy) break the rigid-body triangle inequality by rounding and measurement error.
INERTIA_TOLERANCE = 0.02


class InertiaWarning(UserWarning):
    """An inertia breaks the triangle inequality by less than :data:`INERTIA_TOLERANCE`: accepted."""


#: Physical range (low, high, unit; both ends included) of each vehicle number a command accepts
#: (:func:`check_physical`). The dataclasses themselves take any finite positive value (the gain
#: algebra holds for all of them); a command refuses, before any numeric work, a vehicle that no
#: quadrotor is, whose products (m g, t Omega^2, I wn^2) leave the double range or whose simulation
#: cannot be sampled.
#:
#: - mass: insect-scale robots weigh ~0.1 g (RoboBee 80 mg), the heaviest multirotors carry people
#:   (~600 kg loaded): 1e-4 .. 1e4 kg keeps a factor 10 beyond both;
#: - g: the bodies a rotorcraft could fly on, from Ceres (0.28) and the Moon (1.62) to Jupiter's
#:   cloud tops (24.8): 0.1 .. 100 m/s^2;
#: - arm_length: 1 mm .. 10 m, the scale of the masses above;
#: - thrust_factor t = T / Omega^2: a 0.1 g vehicle hovering at 10^4 rad/s has t ~ 2.5e-12, a
#:   metre-sized rotor ~ 1e-3: 1e-13 .. 1 N s^2; drag_factor d (~ t times a rotor radius) 1e-15 .. 1;
#: - inertia: 0.1 g at 1 mm (1e-10) to 600 kg at 2 m (2.4e3): 1e-12 .. 1e4 kg m^2;
#: - max_rotor_speed: 1 .. 1e5 rad/s (1e5 rad/s is ~950 000 rpm, beyond any motor);
#: - motor_time_constant: 0 .. 1 s (real motors 10-100 ms; 1 s is slower than the outer loop).
VEHICLE_RANGES = {
    "mass": (1e-4, 1e4, "kg"), "gravity": (0.1, 100.0, "m/s^2"), "arm_length": (1e-3, 10.0, "m"),
    "thrust_factor": (1e-13, 1.0, "N s^2"), "drag_factor": (1e-15, 1.0, "N m s^2"),
    "inertia": (1e-12, 1e4, "kg m^2"), "max_rotor_speed": (1.0, 1e5, "rad/s"),
    "motor_time_constant": (0.0, 1.0, "s"),
}

#: Physical range of each axis design number (outer x, y, z and the attitude loop), as
#: :data:`VEHICLE_RANGES`:
#:
#: - wn and lam at most pi * INNER_RATE (1571 rad/s): a mode faster than the Nyquist limit of the
#:   fastest loop quadsym samples (the 500 Hz inner loop) cannot be represented by it; at least
#:   0.01 rad/s (wn) and 0.001 1/s (lam): slower loops never settle within a flight
#:   (:data:`SETTLING_SPANS`);
#: - zeta in [0.01, 10]: the paper's designs use 0.5-0.9 (Sec. 8: 0.59, 0.6); 0.01 overshoots by 97 %;
#:   beyond 10 the slow pole wn / (zeta + sqrt(zeta^2 - 1)) < wn / 20 makes the loop twenty times
#:   slower than designed with no gain in damping (zeta = 1e6 asked for a 1.3e9-sample step response).
AXIS_RANGES = {
    "wn": (0.01, math.pi * INNER_RATE, "rad/s"), "zeta": (0.01, 10.0, ""),
    "lam": (1e-3, math.pi * INNER_RATE, "1/s"),
}

#: Spans of the slowest designed pole's time constant a step response is computed over (the default
#: of :func:`quadsym.linear.response.outer_loop_responses`: 8 / decay); a design must settle in
#: that many time constants within :data:`quadsym.common.parsing.MAX_DURATION` (an hour).
SETTLING_SPANS = 8.0


def _in_range(name, value, low, high, unit):
    """``value`` if ``low <= value <= high``, else a ParameterError naming ``name`` and the range."""
    if not low <= value <= high:
        raise ParameterError(name, value, f"within [{low:g}, {high:g}]{' ' + unit if unit else ''} "
                                          "(the physical range, quadsym.design.params)")
    return value


def settling_time(axis):
    """SETTLING_SPANS / (the decay rate of the slowest designed pole) of one axis design (s).

    The designed error polynomial is ``(s + lam)(s^2 + 2 zeta wn s + wn^2)`` (eqs. 9, 14); its
    slowest pole decays at ``min(lam, zeta wn)`` for zeta < 1, ``min(lam, wn (zeta - sqrt(zeta^2 - 1)))``
    otherwise (:func:`default_lam`'s root).

    Parameters
    ----------
    axis : AxisDesign
        The axis design.

    Returns
    -------
    float
        Seconds.
    """
    pair = default_lam(axis.natural_frequency, axis.damping_ratio)  # the pair's slowest decay rate
    return SETTLING_SPANS / min(axis.lam, pair)


def check_physical(design):
    """``design`` unchanged if every number is within its physical range, else a ParameterError.

    The commands call this before any numeric work (:func:`quadsym.design.options.design_from_args`),
    so a well-formed but extreme value (a mass of 1e-308 kg, wn = 1e-300 rad/s, zeta = 1e6) is one
    line and exit 2 instead of an overflow, a NaN in a solver or an allocation of gigabytes.

    Parameters
    ----------
    design : Design
        The design.

    Returns
    -------
    Design
        ``design``.

    Raises
    ------
    ParameterError
        The first number outside :data:`VEHICLE_RANGES` or :data:`AXIS_RANGES`, or an axis whose
        slowest designed pole does not settle (:data:`SETTLING_SPANS` time constants) within
        :data:`~quadsym.common.parsing.MAX_DURATION`; the message names the value and the range.
    """
    vehicle = design.vehicle
    for name, (low, high, unit) in VEHICLE_RANGES.items():
        values = getattr(vehicle, name)
        for k, value in enumerate(values if name == "inertia" else (values,)):
            label = {"gravity": "g", "motor_time_constant": "motor lag"}.get(name, name)
            _in_range(f"{label}[{k}]" if name == "inertia" else label, value, low, high, unit)
    axes = [(f"{a} axis", getattr(design, a)) for a in AXES]
    axes += [(f"attitude {name}", a) for name, a in zip(("roll", "pitch", "yaw"), design.attitude)]
    for where, axis in axes:
        for name, value in (("wn", axis.natural_frequency), ("zeta", axis.damping_ratio), ("lam", axis.lam)):
            low, high, unit = AXIS_RANGES[name]
            _in_range(f"{name} ({where})", value, low, high, unit)
        settle = settling_time(axis)
        if settle > MAX_DURATION:
            raise ParameterError(f"design ({where})", f"wn={axis.natural_frequency:g}, zeta={axis.damping_ratio:g}, "
                                 f"lam={axis.lam:g}", f"a design that settles within {MAX_DURATION:g} s "
                                 f"({SETTLING_SPANS:g} time constants of its slowest pole; this one takes {settle:.3g} s)")
    return design


def _three(name, values):
    """``values`` as a list of 3 (x, y, z), or None; one number stands for all three; anything else raises."""
    if values is None:
        return None
    if isinstance(values, Real) and not isinstance(values, bool):
        return [values] * 3
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") or len(values) != 3:
        raise ParameterError(name, values, "one number or three (x, y, z)")
    return list(values)


def default_lam(natural_frequency, damping_ratio):
    """Default sliding-surface weight lambda of eq. (9): ``zeta * wn`` (1/s).

    Why this value: the outer loop's error polynomial is
    ``(s + lam)(s^2 + 2 zeta wn s + wn^2)`` (see ``derivations.pid``). With
    ``lam = zeta wn`` the real pole sits under the designed complex pair, so
    the integral mode decays exactly as fast as the designed envelope
    ``exp(-zeta wn t)``: no slower tail spoils the designed settling time,
    while P and D stay as small as that allows (both grow with lam, and with
    them the sensitivity to attitude lag and position noise).
    For ``zeta >= 1`` the slowest designed pole ``wn(zeta - sqrt(zeta^2-1))``
    is used instead, for the same reason.

    Parameters
    ----------
    natural_frequency : float
        Designed natural frequency wn (rad/s).
    damping_ratio : float
        Designed damping ratio zeta (dimensionless).

    Returns
    -------
    float
        lambda (1/s).
    """
    natural_frequency = _positive("wn", natural_frequency, "rad/s")
    damping_ratio = _positive("zeta", damping_ratio, "")
    if damping_ratio < 1.0:
        return damping_ratio * natural_frequency
    # wn (zeta - sqrt(zeta^2 - 1)) written without cancellation or overflow of zeta^2
    return natural_frequency / (damping_ratio + math.sqrt(damping_ratio - 1.0) * math.sqrt(damping_ratio + 1.0))


def fastest_pole(axis):
    """The modulus of the fastest designed pole of one axis design (rad/s).

    The roots of ``(s + lam)(s^2 + 2 zeta wn s + wn^2)`` (eqs. 9, 14): ``lam``, and the pair of modulus
    ``wn`` (zeta < 1) or the real roots ``wn (zeta -+ sqrt(zeta^2 - 1))`` (zeta >= 1), the faster one
    ``wn (zeta + sqrt(zeta^2 - 1))``.

    Parameters
    ----------
    axis : AxisDesign
        The axis design.

    Returns
    -------
    float
        rad/s.
    """
    wn, zeta = axis.natural_frequency, axis.damping_ratio
    pair = wn if zeta < 1.0 else wn * (zeta + math.sqrt(zeta - 1.0) * math.sqrt(zeta + 1.0))
    return max(axis.lam, pair)


def check_sampled(design, rate):
    """``design`` unchanged if every outer pole is within the Nyquist limit of the outer rate, else a ParameterError.

    The outer law runs every 1/rate s; a designed pole of modulus |s| maps to z = exp(s / rate),
    which represents the mode only while |s| / rate < pi (the Nyquist limit: faster modes alias).

    Parameters
    ----------
    design : Design
        The design (its outer x, y, z axes; the attitude loop runs at the inner rate, bounded by
        :data:`AXIS_RANGES`).
    rate : float
        The outer rate (Hz).

    Returns
    -------
    Design
        ``design``.

    Raises
    ------
    ParameterError
        The first axis with a pole beyond pi * rate, naming its wn, zeta and lam and the limit.
    """
    limit = math.pi * rate
    for name in AXES:
        axis = getattr(design, name)
        fastest = fastest_pole(axis)
        if fastest > limit:
            raise ParameterError(f"design ({name} axis)", f"wn={axis.natural_frequency:g}, "
                                 f"zeta={axis.damping_ratio:g}, lam={axis.lam:g}",
                                 f"a design whose poles are within the Nyquist limit pi * rate = "
                                 f"{limit:.4g} rad/s of the {rate:g} Hz outer loop (its fastest is "
                                 f"{fastest:.4g} rad/s)")
    return design


@dataclass(frozen=True)
class Vehicle:
    """Rigid quadrotor parameters (eqs. 2, 3, 39, 40).

    Parameters
    ----------
    name : str
        Short name, for tables and file names.
    mass : float
        Mass m (kg).
    arm_length : float
        Distance l from the centre of mass to each rotor axis (m).
    thrust_factor : float
        Rotor thrust factor t: thrust = t * Omega^2 (N s^2 = N/(rad/s)^2).
    drag_factor : float
        Rotor drag factor d: reaction torque = d * Omega^2 (N m s^2).
    inertia : tuple of 3 floats
        Principal moments of inertia (Ixx, Iyy, Izz) in the body frame (kg m^2).
    gravity : float, optional
        Gravitational acceleration g (m/s^2). Default: standard gravity.
    max_rotor_speed : float, optional
        Largest rotor speed (rad/s). Default: sqrt(2) Omega_h, a
        thrust-to-weight ratio of 2 (ASSUMPTION where no figure is known).
    motor_time_constant : float, optional
        First-order lag of the rotor speed behind its command (s); 0 means
        the rotors follow instantly. Default 0.
    notes : dict, optional
        Where each value comes from; not validated, not compared.

    Examples
    --------
    >>> Vehicle("toy", mass=0.5, arm_length=0.2, thrust_factor=1e-5,
    ...         drag_factor=2e-7, inertia=(3e-3, 3e-3, 5e-3)).mass
    0.5
    """

    name: str
    mass: float
    arm_length: float
    thrust_factor: float
    drag_factor: float
    inertia: tuple
    gravity: float = STANDARD_GRAVITY
    max_rotor_speed: float = None
    motor_time_constant: float = 0.0
    notes: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        check_name("vehicle name", self.name)
        set_ = object.__setattr__
        set_(self, "mass", _positive("mass", self.mass, "kg"))
        set_(self, "arm_length", _positive("arm_length", self.arm_length, "m"))
        set_(self, "thrust_factor", _positive("thrust_factor", self.thrust_factor, "N s^2"))
        set_(self, "drag_factor", _positive("drag_factor", self.drag_factor, "N m s^2"))
        set_(self, "gravity", _positive("g", self.gravity, "m/s^2"))
        inertia = self.inertia
        if isinstance(inertia, (str, bytes)) or not hasattr(inertia, "__len__") or len(inertia) != 3:
            raise ParameterError("inertia", inertia, "three numbers (Ixx, Iyy, Izz) in kg m^2")
        inertia = tuple(_positive(f"inertia[{i}]", v, "kg m^2") for i, v in enumerate(inertia))
        # Rigid-body law: each principal moment is at most the sum of the other two; within
        # INERTIA_TOLERANCE of it (measurement and rounding error) accepted with a warning.
        for k, axis in enumerate(("Ixx", "Iyy", "Izz")):
            rest = sum(inertia) - inertia[k]
            excess = inertia[k] / rest - 1.0
            if excess > INERTIA_TOLERANCE:
                raise ParameterError(
                    "inertia", inertia, f"principal moments of a rigid body: {axis} exceeds the sum of the "
                    f"other two by {100 * excess:.3g} %, more than the {100 * INERTIA_TOLERANCE:g} % tolerated"
                )
            if excess > 0:
                import warnings

                warnings.warn(f"inertia {inertia}: {axis} exceeds the sum of the other two by {100 * excess:.3g} % "
                              f"(a rigid body has at most the sum); accepted, within the "
                              f"{100 * INERTIA_TOLERANCE:g} % tolerance", InertiaWarning, stacklevel=3)
        set_(self, "inertia", inertia)
        hover = math.sqrt(self.mass * self.gravity / (4.0 * self.thrust_factor))
        if self.max_rotor_speed is None:
            set_(self, "max_rotor_speed", math.sqrt(2.0) * hover)
        else:
            set_(self, "max_rotor_speed", _positive("max_rotor_speed", self.max_rotor_speed, "rad/s"))
        lag = self.motor_time_constant
        try:
            valid = not isinstance(lag, bool) and isinstance(lag, Real) and math.isfinite(lag) and lag >= 0
        except OverflowError:  # an int too large for a float
            valid = False
        if not valid:
            raise ParameterError("motor_time_constant", lag, "a finite number >= 0 (s)")
        set_(self, "motor_time_constant", float(lag))

    @property
    def hover_rotor_speed(self):
        """Rotor speed at hover, Omega_h = sqrt(m g / (4 t)) (rad/s)."""
        return math.sqrt(self.mass * self.gravity / (4.0 * self.thrust_factor))

    def to_dict(self):
        """Plain-JSON view of the numbers (SI units).

        Returns
        -------
        dict
            ``name``, ``mass`` (kg), ``g`` (m/s^2), ``arm_length`` (m),
            ``thrust_factor`` (N s^2), ``drag_factor`` (N m s^2), ``inertia``
            (list of 3, kg m^2), ``max_rotor_speed`` (rad/s) and
            ``motor_time_constant`` (s).
        """
        return {
            "name": self.name,
            "mass": self.mass,
            "g": self.gravity,
            "arm_length": self.arm_length,
            "thrust_factor": self.thrust_factor,
            "drag_factor": self.drag_factor,
            "inertia": list(self.inertia),
            "max_rotor_speed": self.max_rotor_speed,
            "motor_time_constant": self.motor_time_constant,
        }


@dataclass(frozen=True)
class AxisDesign:
    """Design of one outer-loop axis: eq. (15) and the lambda of eq. (9).

    Parameters
    ----------
    natural_frequency : float
        wn (rad/s) of the sliding-variable dynamics (14).
    damping_ratio : float
        zeta (dimensionless) of (14).
    lam : float, optional
        lambda (1/s) of the sliding variable r = de/dt + lambda e (9).
        Default: :func:`default_lam`.
    axis : str, optional
        Axis name, used in error messages only.
    """

    natural_frequency: float
    damping_ratio: float
    lam: float = None
    axis: str = field(default="", compare=False)

    def __post_init__(self):
        where = f" ({self.axis} axis)" if self.axis else ""
        wn = _positive(f"wn{where}", self.natural_frequency, "rad/s")
        zeta = _positive(f"zeta{where}", self.damping_ratio, "")
        lam = default_lam(wn, zeta) if self.lam is None else _positive(f"lam{where}", self.lam, "1/s")
        object.__setattr__(self, "natural_frequency", wn)
        object.__setattr__(self, "damping_ratio", zeta)
        object.__setattr__(self, "lam", lam)


#: Default inner-loop design (roll, pitch, yaw). ASSUMPTION: an attitude loop about ten
#: times faster than the outer loops' ~1 rad/s (roll/pitch 8 rad/s, yaw 4 rad/s), well damped.
DEFAULT_ATTITUDE = (
    AxisDesign(8.0, 0.8, axis="roll"),
    AxisDesign(8.0, 0.8, axis="pitch"),
    AxisDesign(4.0, 0.8, axis="yaw"),
)


@dataclass(frozen=True)
class Design:
    """A complete design: the vehicle and one :class:`AxisDesign` per axis.

    Parameters
    ----------
    vehicle : Vehicle
        The rigid vehicle: mass, arm, rotor factors, inertia.
    x, y, z : AxisDesign
        Per-axis designs. x is driven by pitch, y by roll, z by thrust.
    name : str, optional
        Design name (defaults to the vehicle's).
    attitude : tuple of 3 AxisDesign, optional
        Inner attitude loop (41) designs for roll, pitch and yaw: the same
        third-order pole placement as the outer loop, on the rotor-speed
        input. Default :data:`DEFAULT_ATTITUDE`.
    inner : InnerModel, optional
        The inner loop the outer law flies through (:mod:`quadsym.design.inner`):
        ``"builtin"`` (the default: the attitude loop above, the mixer, rotors
        and 6-DOF plant) or an identified first- or second-order model per axis.
    """

    vehicle: Vehicle
    x: AxisDesign
    y: AxisDesign
    z: AxisDesign
    name: str = ""
    attitude: tuple = None
    inner: InnerModel = None

    def __post_init__(self):
        if not isinstance(self.vehicle, Vehicle):
            raise ParameterError("vehicle", self.vehicle, "a quadsym.Vehicle")
        for axis in AXES:
            if not isinstance(getattr(self, axis), AxisDesign):
                raise ParameterError(f"design.{axis}", getattr(self, axis), "a quadsym.AxisDesign")
        if self.name == "":
            object.__setattr__(self, "name", self.vehicle.name)
        check_name("design name", self.name)
        attitude = DEFAULT_ATTITUDE if self.attitude is None else tuple(self.attitude)
        if len(attitude) != 3 or not all(isinstance(a, AxisDesign) for a in attitude):
            raise ParameterError("attitude", self.attitude, "three AxisDesign (roll, pitch, yaw)")
        object.__setattr__(self, "attitude", attitude)
        inner = BUILTIN if self.inner is None else self.inner
        if not isinstance(inner, InnerModel):
            raise ParameterError("inner", self.inner, "a quadsym.design.inner.InnerModel")
        object.__setattr__(self, "inner", inner)

    @property
    def axes(self):
        """The three axis designs as a dict keyed ``"x"``, ``"y"``, ``"z"``."""
        return {axis: getattr(self, axis) for axis in AXES}

    def with_overrides(self, *, mass=None, gravity=None, wn=None, zeta=None, lam=None, thrust_factor=None,
                       drag_factor=None, max_rotor_speed=None, motor_time_constant=None, arm_length=None,
                       inertia=None):
        """Return a copy with some values replaced.

        Per-axis values take the forms the command line takes: one number for all three axes, or
        three (x, y, z).

        Parameters
        ----------
        mass : float, optional
            New mass (kg).
        gravity : float, optional
            New g (m/s^2).
        wn : float or sequence of 3 floats, optional
            New natural frequencies, one for all axes or per axis (x, y, z) (rad/s).
        zeta : float or sequence of 3 floats, optional
            New damping ratios, one or per axis (x, y, z) (dimensionless).
        lam : float or sequence of 3 floats, optional
            New sliding-surface weights lambda, one or per axis (x, y, z) (1/s).
            When wn or zeta is given and lam is not, lam is recomputed from
            the new values by :func:`default_lam`: the old lam was chosen
            for the old poles.
        thrust_factor : float, optional
            New rotor thrust factor t (N s^2).
        drag_factor : float, optional
            New rotor drag factor d (N m s^2).
        max_rotor_speed : float, optional
            New largest rotor speed (rad/s).
        motor_time_constant : float, optional
            New first-order motor lag (s), >= 0.
        arm_length : float, optional
            New arm length l (m).
        inertia : float or sequence of 3 floats, optional
            New principal moments (Ixx, Iyy, Izz), one for all three or each (kg m^2); see
            :data:`INERTIA_TOLERANCE`.

        Returns
        -------
        Design
            A new design; this one is unchanged (it is frozen).
        """
        wn, zeta, lam = (_three(name, values) for name, values in (("wn", wn), ("zeta", zeta), ("lam", lam)))
        inertia = _three("inertia", inertia)
        vehicle = self.vehicle
        changes = {key: value for key, value in (
            ("mass", mass), ("gravity", gravity), ("thrust_factor", thrust_factor), ("drag_factor", drag_factor),
            ("max_rotor_speed", max_rotor_speed), ("motor_time_constant", motor_time_constant),
            ("arm_length", arm_length), ("inertia", None if inertia is None else tuple(inertia))) if value is not None}
        if changes:
            vehicle = replace(vehicle, **changes)
        axes = {}
        for i, axis in enumerate(AXES):
            old = getattr(self, axis)
            new_wn = old.natural_frequency if wn is None else wn[i]
            new_zeta = old.damping_ratio if zeta is None else zeta[i]
            if lam is not None:
                new_lam = lam[i]
            elif wn is None and zeta is None:
                new_lam = old.lam
            else:
                new_lam = None
            axes[axis] = AxisDesign(new_wn, new_zeta, new_lam, axis=axis)
        return Design(vehicle, name=self.name, attitude=self.attitude, inner=self.inner, **axes)

    def with_inner(self, inner):
        """Return a copy flying through another inner model.

        Parameters
        ----------
        inner : InnerModel
            The new inner model (:mod:`quadsym.design.inner`).

        Returns
        -------
        Design
            A new design with the same vehicle and outer design.
        """
        return replace(self, inner=inner)

    def with_outer_from_inner(self):
        """The paper's way: the identified pitch and roll (wn, zeta) become the outer x and y design (15).

        The paper (Sec. 8) identifies set-point to angle of pitch and roll as
        second-order systems and substitutes their wn and zeta into (15) for x
        (pitch) and y (roll); lambda is recomputed by :func:`default_lam`; z
        and the inner model are kept. Loading a design file never does this:
        it is asked for (``--outer-from-inner``).

        Returns
        -------
        Design
            The design with x from pitch, y from roll.

        Raises
        ------
        ParameterError
            If the inner model is builtin or pitch or roll is not second-order.
        """
        if self.inner.builtin:
            raise ParameterError("inner.model", self.inner.kind, "an identified model to take the outer design from")
        axes = {}
        for axis in ("x", "y"):
            channel = getattr(self.inner, AXIS_CHANNEL[axis])
            if channel.kind != "second-order":
                raise ParameterError(f"inner.{AXIS_CHANNEL[axis]}.model", channel.kind,
                                     "'second-order' to take the outer design's wn, zeta from it")
            axes[axis] = AxisDesign(channel.natural_frequency, channel.damping_ratio, axis=axis)
        return replace(self, **axes)
