"""Faults the simulated vehicle can suffer: what differs between the design and the real thing.

A :class:`Faults` value is part of a :class:`quadsym.sim.closed_loop.LoopConfig`:
the controller is always built from the design, the simulated vehicle from
the design *with the faults*. So a mass error is a plant whose mass is not
the one the gains were computed for, and a weak rotor is one the mixer does
not know about.

- ``mass_scale``: the vehicle's real mass over the design mass (payload,
  battery; the paper's mass is identified, Sec. 7).
- ``rotor_efficiency``: per rotor, the fraction of its nominal thrust (and
  drag torque) it produces at a given speed (a chipped propeller, a tired
  motor). Both scale with the blade's lift, so ``t Omega^2`` and
  ``d Omega^2`` are scaled together.
- ``gust``: a horizontal "1 - cosine" gust, the discrete gust shape of
  aircraft certification: a force ``peak (1 - cos(2 pi (t - start)/duration))/2``
  (N, Earth frame) on the body during ``[start, start + duration]``.
- ``position_outage``: the motion-capture link is down during
  ``[start, start + duration]`` (``duration`` may be ``inf``). Altitude and
  velocity keep coming from the vehicle's own sensors, and x, y are
  dead-reckoned from the last estimate with that velocity, as an onboard
  estimator would. ASSUMPTION: the AR.Drone 2.0 has an ultrasound altimeter
  and an optical-flow velocity estimate on board (Parrot's navdata); a
  vehicle without them would fly blind. Holding x, y frozen instead lets
  the PID drift: its integral of a frozen error is a constant force, while
  the backstepping integral of r = e_dot + lambda e still integrates the
  velocity.
- The mass fault leaves the inertia as it is (a payload at the centre of mass).
- ``inertia_scale``, ``thrust_scale``, ``drag_scale``, ``arm_scale``,
  ``motor_lag_scale``: the real vehicle's principal moments, rotor thrust and
  drag factors, arm length and motor time constant over the design's (an
  identification that is off, a different propeller). Uncertainty campaigns
  (``quadsym.campaign``) draw them per flight. A scaled inertia must still be
  that of a rigid body (each moment at most the sum of the other two).

Sensor noise and random packet loss are per-sample draws, given to
:func:`quadsym.missions.mission.simulate` (``noise_std``, ``drop_rate``).
"""

from dataclasses import dataclass

from quadsym.common.errors import ParameterError
from quadsym.common.checks import finite as _finite
from quadsym.common.docs import shared_doc

__all__ = ["Gust", "Faults", "NO_FAULTS"]

#: The times parameter of every schedule (``quadsym.common.docs``).
TIMES_DOC = """t : array_like
    Times (s)."""


@dataclass(frozen=True)
class Gust:
    """A "1 - cosine" force gust on the body.

    Parameters
    ----------
    start : float
        When it begins (s).
    duration : float
        How long it lasts (s), > 0.
    peak : tuple of 3 float
        The largest force (N, Earth frame), reached at mid-gust.
    """

    start: float
    duration: float
    peak: tuple

    def __post_init__(self):
        object.__setattr__(self, "start", _finite("gust start", self.start, "s"))
        duration = _finite("gust duration", self.duration, "s")
        if duration <= 0:
            raise ParameterError("gust duration", duration, "a duration > 0 (s)")
        object.__setattr__(self, "duration", duration)
        try:
            peak = tuple(_finite("gust peak", p, "N") for p in self.peak)
        except TypeError:
            raise ParameterError("gust peak", self.peak, "three forces (N)") from None
        if len(peak) != 3:
            raise ParameterError("gust peak", self.peak, "three forces (N)")
        object.__setattr__(self, "peak", peak)

    @shared_doc(t=TIMES_DOC)
    def force(self, t):
        """The gust's 1-cosine force at times ``t`` (s).

        {{Parameters: t}}

        Returns
        -------
        numpy.ndarray, shape ``t.shape + (3,)``
            Force (N, Earth frame), zero outside [start, start + duration].
        """
        import numpy as np

        t = np.asarray(t, dtype=float)
        phase = (t - self.start) / self.duration
        inside = (phase >= 0) & (phase <= 1)
        shape = np.where(inside, 0.5 * (1 - np.cos(2 * np.pi * phase)), 0.0)
        return shape[..., None] * np.asarray(self.peak)


@dataclass(frozen=True)
class Faults:
    """What is wrong with the simulated vehicle (all default to nothing).

    Parameters
    ----------
    mass_scale : float
        Real mass over design mass (-), > 0. 1.3 is a vehicle 30 % heavier
        than the gains assume.
    rotor_efficiency : tuple of 4 float
        Thrust fraction of each rotor (-), in (0, 1.5]. ``(0.9, 1, 1, 1)``: rotor 1
        lost 10 % of its thrust.
    gust : Gust or None
        A force gust (see :class:`Gust`).
    position_outage : tuple of 2 float or None
        ``(start, duration)`` (s) of a motion-capture outage; ``duration`` may be
        ``inf`` (the link never comes back).
    inertia_scale : tuple of 3 float
        Real principal moments over the design's, per axis (-), each > 0.
    thrust_scale : float
        Real rotor thrust factor over the design's (-), > 0.
    drag_scale : float
        Real rotor drag factor over the design's (-), > 0.
    arm_scale : float
        Real arm length over the design's (-), > 0.
    motor_lag_scale : float
        Real motor time constant over the design's (-), > 0.
    """

    mass_scale: float = 1.0
    rotor_efficiency: tuple = (1.0, 1.0, 1.0, 1.0)
    gust: Gust = None
    position_outage: tuple = None
    inertia_scale: tuple = (1.0, 1.0, 1.0)
    thrust_scale: float = 1.0
    drag_scale: float = 1.0
    arm_scale: float = 1.0
    motor_lag_scale: float = 1.0

    def __post_init__(self):
        for name in ("mass_scale", "thrust_scale", "drag_scale", "arm_scale", "motor_lag_scale"):
            scale = _finite(name, getattr(self, name), "-")
            if scale <= 0:
                raise ParameterError(name, scale, "a ratio > 0")
            object.__setattr__(self, name, scale)
        try:
            inertia = tuple(_finite("inertia_scale", e, "-") for e in self.inertia_scale)
        except TypeError:
            raise ParameterError("inertia_scale", self.inertia_scale, "three ratios > 0") from None
        if len(inertia) != 3 or not all(e > 0 for e in inertia):
            raise ParameterError("inertia_scale", self.inertia_scale, "three ratios > 0")
        object.__setattr__(self, "inertia_scale", inertia)
        try:
            eff = tuple(_finite("rotor_efficiency", e, "-") for e in self.rotor_efficiency)
        except TypeError:
            raise ParameterError("rotor_efficiency", self.rotor_efficiency, "four thrust fractions") from None
        if len(eff) != 4 or not all(0 < e <= 1.5 for e in eff):
            raise ParameterError("rotor_efficiency", self.rotor_efficiency, "four thrust fractions in (0, 1.5]")
        object.__setattr__(self, "rotor_efficiency", eff)
        if self.gust is not None and not isinstance(self.gust, Gust):
            raise ParameterError("gust", self.gust, "a quadsym.sim.faults.Gust or None")
        if self.position_outage is not None:
            try:
                start, duration = self.position_outage
            except (TypeError, ValueError):
                raise ParameterError("position_outage", self.position_outage, "(start, duration) in s") from None
            start = _finite("position_outage start", start, "s")
            try:
                duration = float(duration)
            except (TypeError, ValueError):
                raise ParameterError("position_outage duration", duration, "a duration > 0 (s)") from None
            if not duration > 0:  # also rejects NaN
                raise ParameterError("position_outage duration", duration, "a duration > 0 (s), inf allowed")
            object.__setattr__(self, "position_outage", (start, duration))

    @property
    def any(self):
        """Whether anything differs from the design."""
        return self != NO_FAULTS

    def plant_vehicle(self, vehicle):
        """The vehicle that is flown: ``vehicle`` with its mass, inertia, rotor factors, arm and motor lag scaled.

        Parameters
        ----------
        vehicle : Vehicle
            The design's vehicle.

        Returns
        -------
        Vehicle
            ``vehicle`` itself if every scale is 1, else a copy with each
            quantity multiplied by its scale (the mass fault alone leaves the
            inertia unchanged; the largest rotor speed is the design's).

        Raises
        ------
        ParameterError
            ``inertia_scale`` makes moments no rigid body has.
        """
        from dataclasses import replace

        scales = dict(mass=self.mass_scale, thrust_factor=self.thrust_scale, drag_factor=self.drag_scale,
                      arm_length=self.arm_scale, motor_time_constant=self.motor_lag_scale)
        if all(v == 1.0 for v in scales.values()) and self.inertia_scale == (1.0, 1.0, 1.0):
            return vehicle
        changed = {name: getattr(vehicle, name) * v for name, v in scales.items() if v != 1.0}
        if self.inertia_scale != (1.0, 1.0, 1.0):
            changed["inertia"] = tuple(i * s for i, s in zip(vehicle.inertia, self.inertia_scale))
        try:
            return replace(vehicle, **changed)
        except ParameterError as exc:
            if exc.parameter == "inertia":
                raise ParameterError("inertia_scale", self.inertia_scale, "scales that leave a rigid body's "
                                     "moments (each <= the sum of the other two)") from None
            raise

    @shared_doc(t=TIMES_DOC)
    def outage(self, t):
        """Whether the position link is down at times ``t`` (s): a boolean array.

        {{Parameters: t}}

        Returns
        -------
        numpy.ndarray of bool
            True where start <= t < start + duration; all False without an outage.
        """
        import numpy as np

        t = np.asarray(t, dtype=float)
        if self.position_outage is None:
            return np.zeros(t.shape, dtype=bool)
        start, duration = self.position_outage
        return (t >= start) & (t < start + duration)

    @shared_doc(t=TIMES_DOC)
    def force(self, t):
        """External force at times ``t`` (s): shape ``t.shape + (3,)`` (N, Earth frame).

        {{Parameters: t}}

        Returns
        -------
        numpy.ndarray
            The gust's force (N, Earth frame); zeros without a gust.
        """
        import numpy as np

        t = np.asarray(t, dtype=float)
        return np.zeros(t.shape + (3,)) if self.gust is None else self.gust.force(t)


NO_FAULTS = Faults()
