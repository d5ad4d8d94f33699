"""The CasADi Functions ``quadsym export-c`` generates C for, with run-time parameter vectors.

Three Functions, built from the same pieces as the simulation
(``quadsym.sim.closed_loop.outer_update``, ``inner_update``, ``quadsym.sim.plant``):

- ``quadsym_outer``: (meas[6], ref[9], integ[3], prev_ref[3], armed, prm[28], dt, psi_d) ->
  (cmd[5], integ_next[3], status, prev_ref_next[3]): the outer law with the
  setpoint envelope, tilt and thrust limits (altitude first), one-sided
  conditional integration, integrator bounds and reference-jump compensation;
  ``prev_ref_next`` is the reference position flown (the held one after a
  BAD_SETPOINT); ``dt`` (s) is the time since the previous step (it replaces
  ``prm``'s period, which stays the nominal one), ``psi_d`` the desired yaw (rad).
- ``quadsym_bumpless``: (meas[6], ref[9], integ[3], prm[28], prm_new[28]) ->
  integ_new[3]: the integrator that makes the new parameters give the same
  command as the old ones at those inputs (bumpless retuning; the yaw only
  rotates what is matched).
- ``quadsym_inner``: (eta[3], w[3], att[3], cmd[5], armed, prm[17]) ->
  (omega_cmd[4], att_next[3]): attitude PID (41)-(42), mixer, rotor limits;
  disarmed, the rotors get 0 and the integrators hold.
- ``quadsym_plant``: (x[16], omega_cmd[4]) -> x_next[16]: one RK4 step of the
  vehicle (its constants baked in), for software-in-the-loop.

Gains and limits are inputs (``prm``), not constants: firmware retunes at run
time without regenerating code, and one library serves every design. The
design's own values are written into the export as ``quadsym_params_default``.
"""

import math
from functools import lru_cache

from quadsym.sim.closed_loop import inner_parameters, inner_update, outer_parameters, outer_update
from quadsym.sim.plant import plant_step

__all__ = ["OUTER_LAYOUT", "INNER_LAYOUT", "STATUS_BITS", "outer_vector", "inner_vector", "export_functions",
           "bumpless_function", "outer_index", "OUTER_RULES", "INNER_RULES", "parameter_name", "check_parameters",
           "rules_c", "rules_text"]

#: Layout of the outer parameter vector: (name, size, unit).
OUTER_LAYOUT = (
    ("m", 1, "kg"), ("g", 1, "m/s^2"), ("lam", 3, "1/s"), ("kr", 3, "kg/s"), ("ki", 3, "kg/s^2"),
    ("p", 3, "rad/m"), ("i", 3, "rad/(m s)"), ("d", 3, "rad s/m"), ("fz_min", 1, "N"), ("tilt", 1, "rad"),
    ("thrust_min", 1, "N"), ("thrust_max", 1, "N"), ("period", 1, "s"),
    ("max_speed", 1, "m/s"), ("max_accel", 1, "m/s^2"), ("max_distance", 1, "m"),
)
#: Layout of the inner parameter vector.
INNER_LAYOUT = (
    ("att_p", 3, "rad/s per rad"), ("att_i", 3, "rad/s per rad s"), ("att_d", 3, "rad/s per rad/s"),
    ("arm", 1, "m"), ("thrust_factor", 1, "N s^2"), ("drag_factor", 1, "N m s^2"), ("mass", 1, "kg"),
    ("omega_h", 1, "rad/s"), ("omega_max", 1, "rad/s"), ("att_limit", 1, "rad s"), ("dt", 1, "s"),
)
#: Status bits of the outer step (the C wrapper adds its own above these; ``bad_setpoint`` is the wrapper's
#: QUADSYM_STATUS_BAD_SETPOINT bit: a setpoint outside the envelope, the last valid position held).
STATUS_BITS = {"tilt_x": 1, "tilt_y": 2, "thrust": 4, "fz_floor": 8, "bad_setpoint": 0x200}


def _values(layout, params):
    out = []
    for name, size, _ in layout:
        value = params[name]
        out.extend(list(value) if size > 1 else [float(value)])
    return [float(v) for v in out]


def outer_vector(cfg):
    """The outer parameter vector of ``cfg``'s design (floats, in :data:`OUTER_LAYOUT` order).

    Parameters
    ----------
    cfg : LoopConfig
        The loop: design, controller rate, limits.

    Returns
    -------
    list of float
        28 numbers, each in the unit :data:`OUTER_LAYOUT` gives it.
    """
    from quadsym.design.gains import design_gains
    from quadsym.laws.tracker_params import DEFAULT_FZ_MIN_RATIO

    q = outer_parameters(cfg)
    gains = design_gains(cfg.design)
    v = cfg.design.vehicle
    full = {"m": v.mass, "g": v.gravity, "lam": gains.vector("lam"), "kr": gains.vector("kr"),
            "ki": gains.vector("ki"), "p": gains.vector("p"), "i": gains.vector("i"), "d": gains.vector("d"),
            "fz_min": DEFAULT_FZ_MIN_RATIO * v.mass * v.gravity, "tilt": q["tilt"],
            "thrust_min": q["thrust_min"], "thrust_max": q["thrust_max"], "period": 1.0 / cfg.rate,
            "max_speed": q["max_speed"], "max_accel": q["max_accel"], "max_distance": q["max_distance"]}
    return _values(OUTER_LAYOUT, full)


def inner_vector(cfg):
    """The inner parameter vector of ``cfg``'s design (floats, in :data:`INNER_LAYOUT` order).

    Parameters
    ----------
    cfg : LoopConfig
        The loop: design, inner rate, mixer.

    Returns
    -------
    list of float
        17 numbers, each in the unit :data:`INNER_LAYOUT` gives it.
    """
    from quadsym.sim.closed_loop import ATTITUDE_INTEGRAL_LIMIT

    q = inner_parameters(cfg)
    full = {**q, "omega_max": cfg.design.vehicle.max_rotor_speed, "att_limit": ATTITUDE_INTEGRAL_LIMIT,
            "dt": 1.0 / cfg.inner_rate}
    return _values(INNER_LAYOUT, full)


def _split(ca, vector, layout):
    out, k = {}, 0
    for name, size, _ in layout:
        out[name] = vector[k:k + size] if size > 1 else vector[k]
        k += size
    return out


@lru_cache(maxsize=None)
def export_functions(cfg):
    """The three Functions to generate for ``cfg`` (its controller, mixer, rates and vehicle).

    Parameters
    ----------
    cfg : LoopConfig
        The loop to export; it must have a tilt limit. Results are cached
        per ``cfg``.

    Returns
    -------
    dict
        ``outer``, ``inner``, ``plant``: casadi.Function.

    Raises
    ------
    ParameterError
        If ``cfg.tilt_limit`` is None.
    """
    import casadi as ca

    if cfg.tilt_limit is None:
        from quadsym.common.errors import ParameterError

        raise ParameterError("tilt_limit", None, "a limit (firmware needs one)")
    n_outer = sum(size for _, size, _ in OUTER_LAYOUT)
    n_inner = sum(size for _, size, _ in INNER_LAYOUT)
    meas, ref = ca.SX.sym("meas", 6), ca.SX.sym("ref", 9)
    integ, prev_ref = ca.SX.sym("integ", 3), ca.SX.sym("prev_ref", 3)
    prm = ca.SX.sym("prm", n_outer)
    armed = ca.SX.sym("armed")
    # issue #12: dt per step (replaces the nominal period) and the desired yaw
    dt, psi_d = ca.SX.sym("dt"), ca.SX.sym("psi_d")
    q = {**_split(ca, prm, OUTER_LAYOUT), "period": dt}
    cmd, integ_next, hold, flown = outer_update(cfg, meas, ref, integ, prev_ref, q, active=armed, psi_d=psi_d)
    status = _status(hold, flown)
    outer = ca.Function("quadsym_outer", [meas, ref, integ, prev_ref, armed, prm, dt, psi_d],
                        [cmd, integ_next, status, flown["reference"]],
                        ["meas", "ref", "integ", "prev_ref", "armed", "prm", "dt", "psi_d"],
                        ["cmd", "integ_next", "status", "prev_ref_next"], {"cse": True})

    eta, w, att, command = ca.SX.sym("eta", 3), ca.SX.sym("w", 3), ca.SX.sym("att", 3), ca.SX.sym("cmd", 5)
    prm_inner = ca.SX.sym("prm", n_inner)
    qi = _split(ca, prm_inner, INNER_LAYOUT)
    x = ca.vertcat(ca.SX.zeros(6), eta, w, ca.SX.zeros(4))
    armed_inner = ca.SX.sym("armed")
    omega_cmd, att_next = inner_update(cfg, x, att, command, qi, active=armed_inner)
    omega_cmd = armed_inner * ca.fmin(ca.fmax(omega_cmd, 0), qi["omega_max"])
    inner = ca.Function("quadsym_inner", [eta, w, att, command, armed_inner, prm_inner], [omega_cmd, att_next],
                        ["eta", "w", "att", "cmd", "armed", "prm"], ["omega_cmd", "att_next"], {"cse": True})

    step = plant_step(cfg.design.vehicle, 1.0 / cfg.inner_rate, cfg.motor_lag)
    xs, om = ca.SX.sym("x", 16), ca.SX.sym("omega_cmd", 4)
    plant = ca.Function("quadsym_plant", [xs, om], [step(xs, om)], ["x", "omega_cmd"], ["x_next"], {"cse": True})
    return {"outer": outer, "inner": inner, "plant": plant, "bumpless": bumpless_function(cfg)}


def _status(hold, flown):
    """The outer step's status: the sum of :data:`STATUS_BITS` that apply, from what the step flew (the hold
    mask and the flags of :func:`quadsym.sim.closed_loop.outer_update`: the f_z floor of the law as evaluated,
    the setpoint envelope)."""
    return (1 - hold[0]) * STATUS_BITS["tilt_x"] + (1 - hold[1]) * STATUS_BITS["tilt_y"] \
        + (1 - hold[2]) * STATUS_BITS["thrust"] + flown["fz_floor"] * STATUS_BITS["fz_floor"] \
        + flown["bad_setpoint"] * STATUS_BITS["bad_setpoint"]


# ---- issue #12 (additive): bumpless retuning and parameter indices ----

def outer_index(name):
    """Index of a parameter in the outer vector (:data:`OUTER_LAYOUT`).

    Parameters
    ----------
    name : str
        A name of :data:`OUTER_LAYOUT` (e.g. ``"tilt"``).

    Returns
    -------
    int
        Its first index (dimensionless).

    Raises
    ------
    KeyError
        If no parameter has that name.
    """
    k = 0
    for entry, size, _ in OUTER_LAYOUT:
        if entry == name:
            return k
        k += size
    raise KeyError(name)


def _matched_output(ca, cfg, meas, ref, integ, q):
    """What the command is made of, per axis and affine in the integrator: it is matched across a retune.

    PID: the tilt accelerations a_x / v, a_y / v (the flown attitude is atan2 of them,
    quadsym.laws.equations.pid_flown_attitude, v of quadsym.sim.closed_loop.pid_vertical, each with its own
    parameters) and the thrust m (g + a_z) of (24)-(28); backstepping: the
    force F_d of (11). Equal values give equal commands at any yaw (the yaw only rotates them).
    """
    if cfg.controller == "backstepping":
        from quadsym.laws.backstepping import backstepping_function

        out = backstepping_function()(xi=meas[0:3], xi_dot=meas[3:6], xi_d=ref[0:3], xi_dot_d=ref[3:6],
                                      xi_ddot_d=ref[6:9], rho=integ, psi_d=0, m=q["m"], g=q["g"], lam=q["lam"],
                                      kr=q["kr"], ki=q["ki"], fz_min=q["fz_min"])
        return out["F_d"]
    from quadsym.laws.pid import pid_function

    out = pid_function("pid")(xi=meas[0:3], xi_dot=meas[3:6], xi_d=ref[0:3], xi_dot_d=ref[3:6],
                              xi_ddot_d=ref[6:9], sigma=integ, psi=0, m=q["m"], g=q["g"], p=q["p"], i=q["i"],
                              d=q["d"])
    from quadsym.sim.closed_loop import pid_vertical

    acc, vertical = out["acc_cmd"], pid_vertical(q, ref[8])
    return ca.vertcat(acc[0] / vertical, acc[1] / vertical, q["m"] * (q["g"] + acc[2]))


@lru_cache(maxsize=None)
def bumpless_function(cfg):
    """CasADi Function ``quadsym_bumpless``: the integrator after a retune that keeps the command.

    Parameters
    ----------
    cfg : LoopConfig
        The loop (its law); the parameters are inputs.

    Returns
    -------
    casadi.Function
        (meas[6] (m, m/s), ref[9] (m, m/s, m/s^2), integ[3], prm[28], prm_new[28]) ->
        integ_new[3]: per axis, the integrator (m s for the PID's sigma, m for rho) for which the new
        parameters give the old command at those inputs; an axis whose new integral gain is 0 keeps
        its integrator.
    """
    import casadi as ca

    n_outer = sum(size for _, size, _ in OUTER_LAYOUT)
    meas, ref, integ = ca.SX.sym("meas", 6), ca.SX.sym("ref", 9), ca.SX.sym("integ", 3)
    prm, prm_new = ca.SX.sym("prm", n_outer), ca.SX.sym("prm_new", n_outer)
    old = _matched_output(ca, cfg, meas, ref, integ, _split(ca, prm, OUTER_LAYOUT))
    q_new = _split(ca, prm_new, OUTER_LAYOUT)
    zero = _matched_output(ca, cfg, meas, ref, ca.SX.zeros(3), q_new)
    slope = ca.diag(ca.jacobian(_matched_output(ca, cfg, meas, ref, integ, q_new), integ))
    solved = (old - zero) / ca.if_else(slope == 0, 1, slope)
    integ_new = ca.vertcat(*[ca.if_else(slope[k] == 0, integ[k], solved[k]) for k in range(3)])
    return ca.Function("quadsym_bumpless", [meas, ref, integ, prm, prm_new], [integ_new],
                       ["meas", "ref", "integ", "prm", "prm_new"], ["integ_new"], {"cse": True})


# ---- issue #12 (additive): what a valid parameter vector is, once for Python and the C API ----

#: Rule of each outer parameter: "positive" (> 0), "nonnegative" (>= 0), "tilt" (0 < v < pi/2),
#: "above NAME" (> that parameter of the same vector); every value must also be finite and within its
#: physical range (:data:`RANGES`).
OUTER_RULES = {"m": "positive", "g": "positive", "lam": "positive", "kr": "positive", "ki": "nonnegative",
               "p": "positive", "i": "nonnegative", "d": "nonnegative", "fz_min": "positive", "tilt": "tilt",
               "thrust_min": "positive", "thrust_max": "above thrust_min", "period": "positive",
               "max_speed": "positive", "max_accel": "positive", "max_distance": "positive"}
#: Rule of each inner parameter (as :data:`OUTER_RULES`).
INNER_RULES = {"att_p": "positive", "att_i": "nonnegative", "att_d": "nonnegative", "arm": "positive",
               "thrust_factor": "positive", "drag_factor": "positive", "mass": "positive", "omega_h": "positive",
               "omega_max": "above omega_h", "att_limit": "positive", "dt": "positive"}
_RULE_TEXT = {"positive": "> 0", "nonnegative": ">= 0", "tilt": "in (0, pi/2) rad"}

#: Gains (the outer lam, kr, ki, P, I, D and the attitude PID) lie in [1e-12, 1e12] in their units: a
#: design within :data:`quadsym.design.params.VEHICLE_RANGES` and ``AXIS_RANGES`` gives gains of
#: (15) and (29) between ~1e-9 (a 0.1 g vehicle, wn = 0.01 rad/s) and ~1e11 (wn, lam at the Nyquist
#: limit, g = 0.1 m/s^2); outside, a gain is an overflow or a denormal, not a tuning.
GAIN_RANGE = (1e-12, 1e12)


def _ranges():
    """Physical range [low, high] of every parameter (SI units of the layouts); see :data:`RANGES`."""
    from quadsym.design.params import AXIS_RANGES, VEHICLE_RANGES

    def vehicle(name):
        return VEHICLE_RANGES[name][:2]

    gain = GAIN_RANGE
    return {
        # outer
        "m": vehicle("mass"), "g": vehicle("gravity"), "lam": gain, "kr": gain, "ki": gain, "p": gain,
        "i": gain, "d": gain,
        # thrust (N): a 0.1 g vehicle's weight is 1e-5 N at g = 0.1, a 10 t one's 1e6 N at 100 m/s^2; the
        # floor and the limits are fractions and small multiples of the weight
        "fz_min": (1e-9, 1e8), "tilt": (0.0, math.pi / 2), "thrust_min": (1e-9, 1e8), "thrust_max": (1e-9, 1e8),
        # the outer period: 10 us (100 kHz firmware) .. 1 s (the slowest --rate, 1 Hz)
        "period": (1e-5, 1.0),
        # the set-point envelope: speed up to 1 km/s, acceleration up to 1e4 m/s^2 (~1000 g), distance up
        # to 1e7 m (beyond the Earth's radius), each at least 1 mm (/s, /s^2)
        "max_speed": (1e-3, 1e3), "max_accel": (1e-3, 1e4), "max_distance": (1e-3, 1e7),
        # inner
        "att_p": gain, "att_i": gain, "att_d": gain, "arm": vehicle("arm_length"),
        "thrust_factor": vehicle("thrust_factor"), "drag_factor": vehicle("drag_factor"),
        "mass": vehicle("mass"),
        # hover speed sqrt(m g / 4 t) over the vehicle ranges reaches down to ~1e-3 rad/s; the top is the
        # largest rotor speed
        "omega_h": (1e-3, vehicle("max_rotor_speed")[1]), "omega_max": (1e-3, vehicle("max_rotor_speed")[1]),
        # the attitude integrator's bound (rad s) and the inner step (1 us .. 1 s)
        "att_limit": (1e-6, 1e3), "dt": (1e-6, 1.0),
    }


#: Physical range [low, high] (both included) of every parameter, beside the rules: ``set_params``
#: refuses a value outside it (a thrust_max of 1e308 is no limit, a denormal gain no gain), in Python
#: (:func:`check_parameters`) and in C (:func:`rules_c`, the same bounds as exact hexadecimal literals).
#: For "nonnegative" rules 0 is allowed besides the range; "tilt" keeps its open interval (0, pi/2).
RANGES = _ranges()


def _entries(layout):
    k = 0
    for name, size, unit in layout:
        for j in range(size):
            yield k, (f"{name}[{j}]" if size > 1 else name), name, unit
            k += 1


def parameter_name(index):
    """The name of an entry of the joined vector (outer, then inner), e.g. ``"outer lam[1]"``.

    Parameters
    ----------
    index : int
        Index into the outer vector followed by the inner one (dimensionless).

    Returns
    -------
    str
        ``"outer NAME"`` or ``"inner NAME"``, with ``[j]`` for per-axis entries.
    """
    n_outer = sum(size for _, size, _ in OUTER_LAYOUT)
    layout, k, which = (OUTER_LAYOUT, index, "outer") if index < n_outer else (INNER_LAYOUT, index - n_outer, "inner")
    for j, label, _, _ in _entries(layout):
        if j == k:
            return f"{which} {label}"
    raise IndexError(index)


def check_parameters(outer, inner):
    """0 if the vectors are valid, else 1 + the index of the first bad entry (as ``quadsym_check_params``).

    Parameters
    ----------
    outer : sequence of float
        The outer vector (:data:`OUTER_LAYOUT`, its units).
    inner : sequence of float
        The inner vector (:data:`INNER_LAYOUT`, its units).

    Returns
    -------
    int
        0, or 1 + the index into outer followed by inner (dimensionless): all non-finite values are
        found first (outer, then inner), then the rules of :data:`OUTER_RULES` and :data:`INNER_RULES`
        in layout order.
    """
    import math

    outer, inner = [float(v) for v in outer], [float(v) for v in inner]
    joined = outer + inner
    for k, v in enumerate(joined):
        if not math.isfinite(v):
            return 1 + k
    for base, vector, layout, rules in ((0, outer, OUTER_LAYOUT, OUTER_RULES),
                                        (len(outer), inner, INNER_LAYOUT, INNER_RULES)):
        first = {name: k for k, _, name, _ in reversed(list(_entries(layout)))}
        for k, _, name, _ in _entries(layout):
            rule, v = rules[name], vector[k]
            low, high = RANGES[name]
            if rule == "positive":
                ok = low <= v <= high
            elif rule == "nonnegative":
                ok = v == 0 or low <= v <= high
            elif rule == "tilt":
                ok = 0 < v < math.pi / 2
            else:
                ok = v > vector[first[rule.split()[1]]] and v <= high
            if not ok:
                return 1 + base + k
    return 0


def rules_c(precision="double"):
    """The C of :func:`check_parameters`' rule checks (``o``, ``i``: the outer and inner arrays).

    Parameters
    ----------
    precision : {"double", "float"}, optional
        The export's real type. In float the range checks compare ``(double)`` of the value with the
        same double bounds (an explicit conversion: exact, and no ``-Wdouble-promotion`` warning).

    Returns
    -------
    str
        C statements, one ``if (!(...)) return 1 + index;`` per entry.
    """
    lines = []
    n_outer = sum(size for _, size, _ in OUTER_LAYOUT)
    for base, var, layout, rules in ((0, "o", OUTER_LAYOUT, OUTER_RULES), (n_outer, "i", INNER_LAYOUT, INNER_RULES)):
        first = {name: k for k, _, name, _ in reversed(list(_entries(layout)))}
        for k, label, name, _ in _entries(layout):
            rule, v = rules[name], f"{var}[{k}]"
            d = v if precision == "double" else f"(double){v}"  # compared with a double bound
            low, high = (_c_double(b) for b in RANGES[name])
            if rule == "positive":
                cond = f"{d} >= {low} && {d} <= {high}"
            elif rule == "nonnegative":
                cond = f"{v} == 0 || ({d} >= {low} && {d} <= {high})"
            elif rule == "tilt":
                cond = f"{v} > 0 && {v} < (quadsym_real)1.5707963267948966"
            else:
                cond = f"{v} > {var}[{first[rule.split()[1]]}] && {d} <= {high}"
            bounds = "" if rule == "tilt" else f" in [{RANGES[name][0]:g}, {RANGES[name][1]:g}]"
            lines.append(f"    if (!({cond})) return {1 + base + k}; /* {label}{bounds} */")
    return "\n".join(lines)


def _c_double(value):
    """``value`` as an exact C99 hexadecimal double literal (the C bound is the Python one, bit for bit)."""
    return "0.0" if value == 0 else float(value).hex()


def rules_text():
    """The rules in words, for documentation.

    Returns
    -------
    str
        One clause per parameter name, e.g. ``"tilt in (0, pi/2) rad"``.
    """
    parts = []
    for rules in (OUTER_RULES, INNER_RULES):
        for name, rule in rules.items():
            low, high = RANGES[name]
            text = _RULE_TEXT.get(rule, "> " + rule.split()[-1])
            if rule == "nonnegative":
                text = f"0 or in [{low:g}, {high:g}]"
            elif rule == "positive":
                text = f"in [{low:g}, {high:g}]"
            elif rule != "tilt":
                text += f", at most {high:g}"
            parts.append(f"{name} {text}")
    return ", ".join(parts)
