"""A vehicle from what an owner knows: mass, arm length, per-motor maximum thrust (or the hover
throttle), the motor's top speed, its time constant; the rotor factors and, where unknown, the
inertia derived, every derived value labelled.

The relations (SI units; per motor, four motors):

- thrust factor: the rotor's static thrust T = t Omega^2 (eq. (39)), so t = T_max / Omega_max^2.
- maximum thrust from the hover throttle u_h: PX4's thrust model (parameter ``THR_MDL_FAC``, f)
  ``rel_thrust = f rel_signal^2 + (1 - f) rel_signal``, so T_max = (m g / 4) / (f u_h^2 + (1 - f) u_h);
  with PX4's default f = 0 the signal fraction is the thrust fraction (``MPC_THR_HOVER``).
- top rotor speed, when not given, from the motor's KV and the battery: Omega_max = KV V 2 pi / 60,
  the no-load speed (ASSUMPTION: a loaded motor turns slower; t and Omega_max trade against each other,
  T_max = t Omega_max^2 is what the law's thrust depends on).
- drag factor: no thrust figure fixes it; d = r t with the torque-to-thrust ratio r (m), default
  :data:`DEFAULT_TORQUE_THRUST_RATIO` (ASSUMPTION, Foerster's Crazyflie propellers); it acts on yaw only.
- inertia, when not given: a central solid sphere of radius R and mass M plus four point masses m_r
  (motor with propeller) at the arm length l (Beard, "Quadrotor dynamics and control", BYU 2008, Sec. 3):
  Ixx = Iyy = 2/5 M R^2 + 2 m_r l^2, Izz = 2/5 M R^2 + 4 m_r l^2 (the same for + and x layouts).
"""

import math

from quadsym.common.checks import positive
from quadsym.common.errors import DesignFileError, ParameterError

__all__ = ["AIRFRAME_KEYS", "DEFAULT_TORQUE_THRUST_RATIO", "DEFAULT_ROTOR_MASS_FRACTION",
           "DEFAULT_BODY_RADIUS_FRACTION", "point_mass_inertia", "derive_vehicle", "derived_notes"]

#: The owner's keys of a design file's ``[vehicle]`` beside the Vehicle's own: key -> unit.
AIRFRAME_KEYS = {
    "max_thrust": "N",
    "hover_throttle": "",
    "thrust_model_factor": "",
    "motor_kv": "rpm/V",
    "battery_voltage": "V",
    "torque_thrust_ratio": "m",
    "rotor_mass": "kg",
    "body_radius": "m",
}

#: d / t (m): Foerster, "System identification of the Crazyflie 2.0 nano quadrocopter" (ETH 2015),
#: kM / kF = 7.94e-12 / 3.16e-10. ASSUMPTION for another propeller (PX4 SITL's Iris uses 0.06 m).
DEFAULT_TORQUE_THRUST_RATIO = 7.94e-12 / 3.16e-10
#: ASSUMPTION: the four rotor ends (motors, propellers, ESCs, outer arms) as point masses, their share of
#: the mass. Round values (with the radius below) that put the model within 30 % of the
#: Crazyflie's measured inertia and PX4 SITL Iris' (tests/test_airframe.py); replace with yours.
DEFAULT_ROTOR_MASS_FRACTION = 0.4
#: ASSUMPTION: the central sphere's radius as a share of the arm length.
DEFAULT_BODY_RADIUS_FRACTION = 0.5

#: The prefix of a note that marks a derived value (what `quadsym gains` and `identify` print).
_DERIVED = "derived"


def point_mass_inertia(mass, arm_length, rotor_mass, body_radius):
    """Principal moments of a central solid sphere plus four point-mass rotors (Beard 2008, Sec. 3).

    Parameters
    ----------
    mass : float
        Whole vehicle mass (kg); the sphere holds ``mass - 4 rotor_mass``.
    arm_length : float
        Centre to rotor axis (m).
    rotor_mass : float
        One motor with its propeller (kg).
    body_radius : float
        The central sphere's radius (m).

    Returns
    -------
    tuple of 3 floats
        (Ixx, Iyy, Izz) in kg m^2.

    Raises
    ------
    ParameterError
        A value not positive, or four rotors weighing the whole vehicle or more.
    """
    mass = positive("mass", mass, "kg")
    arm_length = positive("arm_length", arm_length, "m")
    rotor_mass = positive("rotor_mass", rotor_mass, "kg")
    body_radius = positive("body_radius", body_radius, "m")
    body = mass - 4.0 * rotor_mass
    if body <= 0:
        raise ParameterError("rotor_mass", rotor_mass, f"less than a quarter of the mass ({mass / 4:.4g} kg)")
    sphere = 0.4 * body * body_radius ** 2
    return (sphere + 2.0 * rotor_mass * arm_length ** 2, sphere + 2.0 * rotor_mass * arm_length ** 2,
            sphere + 4.0 * rotor_mass * arm_length ** 2)


def _number(table, key, unit, source):
    value = table[key]
    try:
        return positive(f"vehicle.{key}", value, unit)
    except ParameterError as exc:
        raise DesignFileError(f"{source}: {exc}") from None


def derive_vehicle(table, base=None, source="vehicle", complete=False):
    """The Vehicle fields of a ``[vehicle]`` table with owner's keys, the derived ones filled in.

    Parameters
    ----------
    table : dict
        The ``[vehicle]`` table's keys (Vehicle keys of the design file and :data:`AIRFRAME_KEYS`).
    base : Vehicle, optional
        A preset's vehicle: mass, g and arm length come from it when the table has none.
    source : str, optional
        Name used in error messages (the file).
    complete : bool, optional
        Derive a missing drag factor and inertia even without owner's keys (a file without a preset).

    Returns
    -------
    table : dict
        ``table`` without the owner's keys, with ``thrust_factor``, ``drag_factor``,
        ``max_rotor_speed`` and ``inertia`` where derived (design-file key names).
    notes : dict
        ``{key: "derived: ..."}`` for each derived value, naming the relation and any ASSUMPTION.

    Raises
    ------
    DesignFileError
        Conflicting or missing keys, or values out of range (the key named).
    """
    own = {k: v for k, v in table.items() if k not in AIRFRAME_KEYS}
    extra = {k: v for k, v in table.items() if k in AIRFRAME_KEYS}
    if not extra and (not complete or not {"mass", "arm_length"} <= set(own)):
        return own, {}  # nothing to derive from: the loader names what is missing
    values = {k: _number(table, k, unit, source) for k, unit in AIRFRAME_KEYS.items()
              if k in extra and k != "thrust_model_factor"}
    notes = {}

    def have(key, fallback):
        if key in own:
            return _number(own, key, "", source)
        if base is not None:
            return fallback
        raise DesignFileError(f"{source}: missing key vehicle.{key} (the airframe's values need it)")

    given = [k for k in ("thrust_factor", "max_thrust", "hover_throttle") if k in table]
    if len(given) > 1:
        raise DesignFileError(f"{source}: vehicle.{given[0]} and vehicle.{given[1]} both given; allowed: one of "
                              "thrust_factor, max_thrust, hover_throttle (with mass)")
    if "thrust_model_factor" in extra:
        factor = extra["thrust_model_factor"]
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not 0 <= factor <= 1:
            raise DesignFileError(f"{source}: vehicle.thrust_model_factor must be in [0, 1] (PX4's THR_MDL_FAC), "
                                  f"got {factor!r}")
        if "hover_throttle" not in table:
            raise DesignFileError(f"{source}: vehicle.thrust_model_factor needs vehicle.hover_throttle")
    else:
        factor = 0.0
    if given and given[0] != "thrust_factor":
        mass = have("mass", base.mass if base is not None else None)
        gravity = _number(own, "g", "m/s^2", source) if "g" in own else (
            base.gravity if base is not None else 9.80665)
        if "hover_throttle" in values:
            u = values["hover_throttle"]
            if u >= 1:
                raise DesignFileError(f"{source}: vehicle.hover_throttle must be in (0, 1), got {u!r}")
            max_thrust = mass * gravity / 4.0 / (factor * u ** 2 + (1.0 - factor) * u)
            notes["max_thrust"] = (f"{_DERIVED}: (m g / 4) / (f u^2 + (1 - f) u) with hover throttle u = {u:g}, "
                                   f"f = {factor:g} (PX4's THR_MDL_FAC model): {max_thrust:.6g} N per motor")
        else:
            max_thrust = values["max_thrust"]
            if 4.0 * max_thrust <= mass * gravity:
                raise DesignFileError(f"{source}: vehicle.max_thrust must exceed m g / 4 = {mass * gravity / 4:.4g} N "
                                      f"(per motor, to hover), got {max_thrust!r}")
        if "max_rotor_speed" in own:
            top = _number(own, "max_rotor_speed", "rad/s", source)
            if "motor_kv" in values or "battery_voltage" in values:
                raise DesignFileError(f"{source}: vehicle.max_rotor_speed and vehicle.motor_kv/battery_voltage both "
                                      "given; allowed: one of them")
        elif "motor_kv" in values and "battery_voltage" in values:
            top = values["motor_kv"] * values["battery_voltage"] * 2.0 * math.pi / 60.0
            own["max_rotor_speed"] = top
            notes["max_rotor_speed"] = (f"{_DERIVED}: KV V 2 pi / 60 = {values['motor_kv']:g} rpm/V x "
                                        f"{values['battery_voltage']:g} V: {top:.6g} rad/s (ASSUMPTION: the no-load "
                                        "speed; loaded motors turn slower)")
        elif base is not None and "motor_kv" not in values and "battery_voltage" not in values:
            top = base.max_rotor_speed  # the preset's
        else:
            raise DesignFileError(f"{source}: vehicle.{given[0]} needs the top rotor speed: vehicle.max_rotor_speed "
                                  "(rad/s), or vehicle.motor_kv (rpm/V) with vehicle.battery_voltage (V)")
        own["thrust_factor"] = max_thrust / top ** 2
        notes["thrust_factor"] = (f"{_DERIVED}: T_max / Omega_max^2 = {max_thrust:.6g} N / ({top:.6g} rad/s)^2 "
                                  f"(T = t Omega^2, eq. (39)): {own['thrust_factor']:.6g} N s^2")
    elif "motor_kv" in values or "battery_voltage" in values:
        raise DesignFileError(f"{source}: vehicle.motor_kv and vehicle.battery_voltage give the top rotor speed of "
                              "vehicle.max_thrust or vehicle.hover_throttle; neither is given")
    thrust_factor = own.get("thrust_factor", base.thrust_factor if base is not None else None)
    if "drag_factor" in own:
        if "torque_thrust_ratio" in values:
            raise DesignFileError(f"{source}: vehicle.drag_factor and vehicle.torque_thrust_ratio both given; "
                                  "allowed: one of them")
    elif thrust_factor is not None and ("thrust_factor" in notes or "torque_thrust_ratio" in values or complete):
        ratio = values.get("torque_thrust_ratio", DEFAULT_TORQUE_THRUST_RATIO)
        own["drag_factor"] = ratio * thrust_factor
        label = (f"torque/thrust ratio {ratio:.4g} m given" if "torque_thrust_ratio" in values else
                 f"ASSUMPTION: torque/thrust ratio {ratio:.4g} m, Foerster's Crazyflie propellers (ETH 2015)")
        notes["drag_factor"] = f"{_DERIVED}: r t ({label}): {own['drag_factor']:.6g} N m s^2"
    inertia_keys = [k for k in ("rotor_mass", "body_radius") if k in values]
    if "inertia" in own:
        if inertia_keys:
            raise DesignFileError(f"{source}: vehicle.inertia and vehicle.{inertia_keys[0]} both given; allowed: "
                                  "the inertia, or the masses it is estimated from")
    elif inertia_keys or complete or (base is None and "thrust_factor" in notes):
        mass = have("mass", base.mass if base is not None else None)
        arm = have("arm_length", base.arm_length if base is not None else None)
        rotor = values.get("rotor_mass", DEFAULT_ROTOR_MASS_FRACTION * mass / 4.0)
        radius = values.get("body_radius", DEFAULT_BODY_RADIUS_FRACTION * arm)
        try:
            own["inertia"] = list(point_mass_inertia(mass, arm, rotor, radius))
        except ParameterError as exc:
            raise DesignFileError(f"{source}: vehicle.{exc.parameter}: {exc.allowed}, got {exc.value!r}") from None
        assumed = [f"rotor_mass {rotor:.4g} kg" + ("" if "rotor_mass" in values else
                                                   f" (ASSUMPTION: {DEFAULT_ROTOR_MASS_FRACTION:g} m / 4)"),
                   f"body_radius {radius:.4g} m" + ("" if "body_radius" in values else
                                                    f" (ASSUMPTION: {DEFAULT_BODY_RADIUS_FRACTION:g} l)")]
        notes["inertia"] = (f"{_DERIVED}: central sphere plus four point-mass rotors (Beard 2008), "
                            f"{', '.join(assumed)}: ({', '.join(f'{i:.4g}' for i in own['inertia'])}) kg m^2")
    return own, notes


def derived_notes(vehicle):
    """The notes of a vehicle's derived values, ``{key: text}`` (empty for a vehicle given whole).

    Parameters
    ----------
    vehicle : Vehicle
        E.g. ``load_design(path).vehicle``.

    Returns
    -------
    dict
        The notes that :func:`derive_vehicle` wrote, in its order.
    """
    return {k: v for k, v in vehicle.notes.items() if isinstance(v, str) and v.startswith(_DERIVED)}
