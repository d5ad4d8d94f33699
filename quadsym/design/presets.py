"""Embedded vehicles and designs: ``ardrone2`` (the paper's) and ``crazyflie``.

The paper gives the AR.Drone 2.0's identified wn and zeta and nothing else:
every other number here is labelled with where it comes from, and those
marked ASSUMPTION are engineering estimates a user should replace with their
own identification.
"""

import math

from quadsym.common.errors import UnknownPresetError
from quadsym.design.params import AXES, AxisDesign, Design, Vehicle

__all__ = ["PRESETS", "preset", "preset_names"]

_RPM2_PER_RAD2 = (60.0 / (2.0 * math.pi)) ** 2  # (rpm)^2 per (rad/s)^2

# --- AR.Drone 2.0, indoor hull --------------------------------------------------
_ARDRONE2_HOVER_PROP_SPEED = 335.0  # rad/s, ASSUMPTION (see thrust_factor note)
_ARDRONE2_MASS = 0.42
_ARDRONE2 = Vehicle(
    name="ardrone2",
    mass=_ARDRONE2_MASS,
    arm_length=0.18,
    thrust_factor=_ARDRONE2_MASS * 9.80665 / (4.0 * _ARDRONE2_HOVER_PROP_SPEED**2),
    drag_factor=0.025 * _ARDRONE2_MASS * 9.80665 / (4.0 * _ARDRONE2_HOVER_PROP_SPEED**2),
    inertia=(2.2e-3, 2.9e-3, 4.8e-3),
    motor_time_constant=0.03,
    notes={
        "mass": "manufacturer's figure: 420 g with the indoor hull the paper flew with (Sec. 7.1, Fig. 6)",
        "arm_length": "ASSUMPTION: centre-to-rotor distance estimated from the airframe; the paper gives none",
        "thrust_factor": (
            "ASSUMPTION: chosen so that the propellers hover at 335 rad/s (~3200 rpm, the order "
            "reported for the geared AR.Drone propulsion); t = m g / (4 Omega_h^2)"
        ),
        "drag_factor": (
            "ASSUMPTION: d = 0.025 m * t, the torque-to-thrust ratio measured on the Crazyflie's "
            "propellers (below), transferred; the paper gives none"
        ),
        "inertia": (
            "ASSUMPTION: representative of published grey-box identifications of the AR.Drone 2.0 "
            "(order 2e-3, 3e-3, 5e-3 kg m^2); the paper gives none"
        ),
        "max_rotor_speed": "ASSUMPTION: sqrt(2) Omega_h, a thrust-to-weight ratio of 2",
        "motor_time_constant": "ASSUMPTION: 30 ms, the order of small brushless/coreless propulsion",
    },
)
_ARDRONE2_DESIGN = Design(
    _ARDRONE2,
    # Sec. 8: "we get the wn as 1.26-1.22 rad/s and zeta as 0.60-0.59" for pitch and roll;
    # pitch drives x and roll drives y (eqs. 26-27).
    x=AxisDesign(1.26, 0.60, axis="x"),
    y=AxisDesign(1.22, 0.59, axis="y"),
    # ASSUMPTION: the paper identifies no altitude dynamics (it commands w_d-dot = 0 and
    # leaves altitude to the AR.Drone's own loop); z takes the pitch axis' values.
    z=AxisDesign(1.26, 0.60, axis="z"),
    name="ardrone2",
)

# --- Bitcraze Crazyflie 2.x -----------------------------------------------------
_CRAZYFLIE = Vehicle(
    name="crazyflie",
    mass=0.027,
    arm_length=0.046,
    thrust_factor=3.16e-10 * _RPM2_PER_RAD2,
    drag_factor=7.94e-12 * _RPM2_PER_RAD2,
    inertia=(1.395e-5, 1.436e-5, 2.173e-5),
    max_rotor_speed=2500.0,
    motor_time_constant=0.03,
    notes={
        "mass": "Bitcraze: Crazyflie 2.1 take-off weight 27 g",
        "arm_length": "Bitcraze: 92 mm motor-to-motor diagonal, so 46 mm centre to rotor",
        "thrust_factor": (
            "Foerster, 'System identification of the Crazyflie 2.0 nano quadrocopter' (ETH 2015): "
            "kF = 3.16e-10 N/rpm^2, converted to rad/s; the same value open simulators use (cf2x.urdf)"
        ),
        "drag_factor": "Foerster (ETH 2015): kM = 7.94e-12 N m/rpm^2, converted to rad/s",
        "inertia": "Foerster (ETH 2015): Ixx, Iyy, Izz = 1.395e-5, 1.436e-5, 2.173e-5 kg m^2",
        "max_rotor_speed": "about 2500 rad/s, the figure open Crazyflie simulators use (thrust-stand based)",
        "motor_time_constant": "ASSUMPTION: 30 ms for the 7 mm coreless motors",
    },
)
# The axis designs are what `quadsym tune --vehicle crazyflie` (decay objective, 100 Hz, builtin attitude
# loop, default constraints) found from the earlier preset wn = 2 rad/s, zeta = 0.7, lam = zeta wn on every
# axis, rounded to three decimals: the slowest closed-loop pole's decay rate from 1.37 to 1.73 1/s, x and y
# bound by the pi/6 tilt on the figure-8, z by the sampled loop's tolerance (tests/test_tune.py tunes from
# that earlier design and checks the result). The earlier design flew RotorPy's circle at 1.14 x the RMS
# error of RotorPy's SE3Control; this one at well under 1.1 x (tests/test_rotorpy.py).
# ASSUMPTION: the tuner's model of the attitude loop (quadsym's own, below) stands for the Crazyflie's;
# with an identified attitude loop, tune the design file that holds it (quadsym identify, quadsym tune).
# Its certificate holds on every mission (tests/test_safety.py), the way-points moving along cubic segments.
_CRAZYFLIE_DESIGN = Design(
    _CRAZYFLIE,
    x=AxisDesign(2.686, 0.665, 2.049, axis="x"),
    y=AxisDesign(2.686, 0.665, 2.049, axis="y"),
    z=AxisDesign(3.350, 0.554, 2.387, axis="z"),
    name="crazyflie",
    # ASSUMPTION: the Crazyflie's attitude loop is fast (tens of rad/s); 20 rad/s keeps ten
    # times the outer loop's bandwidth and stays inside the 500 Hz inner rate.
    attitude=(AxisDesign(20.0, 0.8, axis="roll"), AxisDesign(20.0, 0.8, axis="pitch"),
              AxisDesign(8.0, 0.8, axis="yaw")),
)

#: Embedded designs by name.
PRESETS = {"ardrone2": _ARDRONE2_DESIGN, "crazyflie": _CRAZYFLIE_DESIGN}


def preset_names():
    """Names of the embedded designs, sorted.

    Returns
    -------
    list of str
        The keys of :data:`PRESETS`, e.g. ``["ardrone2", "crazyflie"]``.
    """
    return sorted(PRESETS)


def preset(name="ardrone2"):
    """Return the embedded :class:`~quadsym.design.params.Design` called ``name``.

    Parameters
    ----------
    name : str
        ``"ardrone2"`` (the paper's vehicle, the default) or ``"crazyflie"``.

    Returns
    -------
    Design
        The embedded design (shared, immutable).

    Raises
    ------
    UnknownPresetError
        If ``name`` is not embedded.
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise UnknownPresetError(
            f"vehicle must be one of {', '.join(preset_names())}, got {name!r}"
        ) from None
