"""The CasADi Functions ``quadsym export-c`` generates C for, with run-time parameter vectors.

Three Functions, built from the same pieces as the simulation
(``quadsym.sim.closed_loop.outer_update``, ``inner_update``, ``quadsym.sim.plant``):

- ``quadsym_outer``: (meas[6], ref[9], integ[3], prev_ref[3], armed, prm[28]) ->
  (cmd[5], integ_next[3], status, prev_ref_next[3]): the outer law with the
  setpoint envelope, tilt and thrust limits (altitude first), one-sided
  conditional integration, integrator bounds and reference-jump compensation;
  ``prev_ref_next`` is the reference position flown (the held one after a
  BAD_SETPOINT).
- ``quadsym_inner``: (eta[3], w[3], att[3], cmd[5], armed, prm[17]) ->
  (omega_cmd[4], att_next[3]): attitude PID (41)-(42), mixer, rotor limits;
  disarmed, the rotors get 0 and the integrators hold.
- ``quadsym_plant``: (x[16], omega_cmd[4]) -> x_next[16]: one RK4 step of the
  vehicle (its constants baked in), for software-in-the-loop.

Gains and limits are inputs (``prm``), not constants: firmware retunes at run
time without regenerating code, and one library serves every design. The
design's own values are written into the export as ``quadsym_params_default``.
"""

from functools import lru_cache

from quadsym.sim.closed_loop import inner_parameters, inner_update, outer_parameters, outer_update
from quadsym.sim.plant import plant_step

__all__ = ["OUTER_LAYOUT", "INNER_LAYOUT", "STATUS_BITS", "outer_vector", "inner_vector", "export_functions"]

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
    ref_in = ref
    integ, prev_ref = ca.SX.sym("integ", 3), ca.SX.sym("prev_ref", 3)
    prm = ca.SX.sym("prm", n_outer)
    armed = ca.SX.sym("armed")
    q = _split(ca, prm, OUTER_LAYOUT)
    cmd, integ_next, hold, flown = outer_update(cfg, meas, ref, integ, prev_ref, q, active=armed)
    status = (1 - hold[0]) * STATUS_BITS["tilt_x"] + (1 - hold[1]) * STATUS_BITS["tilt_y"] \
        + (1 - hold[2]) * STATUS_BITS["thrust"] + flown["bad_setpoint"] * STATUS_BITS["bad_setpoint"]
    ref = ca.if_else(flown["bad_setpoint"], ca.vertcat(prev_ref, ca.SX.zeros(6)), ref)  # the flags: of what flew
    if cfg.controller == "backstepping":
        from quadsym.laws.backstepping import backstepping_function

        flags = backstepping_function()(xi=meas[0:3], xi_dot=meas[3:6], xi_d=ref[0:3], xi_dot_d=ref[3:6],
                                        xi_ddot_d=ref[6:9], rho=integ, psi_d=0, m=q["m"], g=q["g"], lam=q["lam"],
                                        kr=q["kr"], ki=q["ki"], fz_min=q["fz_min"])
        status = status + flags["fz_limited"] * STATUS_BITS["fz_floor"]
    outer = ca.Function("quadsym_outer", [meas, ref_in, integ, prev_ref, armed, prm],
                        [cmd, integ_next, status, flown["reference"]],
                        ["meas", "ref", "integ", "prev_ref", "armed", "prm"],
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
    return {"outer": outer, "inner": inner, "plant": plant}
