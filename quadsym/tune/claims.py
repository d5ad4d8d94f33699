"""One function from a design to the values of every tuning constraint: :func:`claim_values`.

The linear values come from each axis' loop closed around the inner model
(:mod:`quadsym.tune.loops`): with the builtin model these are the poles of the
complete loop of ``quadsym.verify.full_loop`` (the axes decouple at hover), with
an identified model they are that model's. The sampled complete loop of the
builtin model is verify's own (``sampled_loop_poles``: the inner loop at its
500 Hz, which the continuous model only approximates, to about 0.1 %). The flight values come from
:func:`quadsym.missions.mission.simulate` on the chosen missions.
"""

import math

import numpy as np

from quadsym.design.gains import design_gains, designed_roots

__all__ = ["claim_values", "outer_model", "lag_margin", "DEFAULT_MISSIONS"]

#: Missions flown to check the flight constraints and measured for the comparison.
DEFAULT_MISSIONS = ("circle", "figure8")


def lag_margin(gravity, p, i, d):
    """Largest attitude lag tau (s) keeping tau s^4 + s^3 + gD s^2 + gP s + gI stable (Routh-Hurwitz).

    The conditions gD - tau gP > 0 and gP (gD - tau gP) - gI > 0 give
    tau < D/P - I/(g P^2), the closed form of
    :func:`quadsym.verify.margins.attitude_lag_margin`'s bisection.

    Parameters
    ----------
    gravity : float
        g (m/s^2).
    p, i, d : float
        PID gains (rad/m, rad/(m s), rad s/m).

    Returns
    -------
    float
        The margin (s); 0 if the loop is unstable without a lag.
    """
    return max(0.0, d / p - i / (gravity * p * p))


def outer_model(design, inner):
    """The model of the certificate's outer-loop claims: the ideal inner loop, or ``inner``'s lag.

    Parameters
    ----------
    design : Design
        The design (its g).
    inner : None, float or InnerModel
        The ``inner`` argument of :func:`claim_values`.

    Returns
    -------
    (InnerModel, float)
        The model and the ``attitude_lag`` (s) to certify with.
    """
    from .inner import InnerModel, inner_model, lag_inner

    if inner is None and not design.inner.builtin:  # a design file's [inner] model: verify's outer claims use it
        return inner_model(design), 0.0
    lag = 0.0 if inner is None or isinstance(inner, InnerModel) else float(inner)
    return lag_inner(design.vehicle.gravity, lag), lag


def claim_values(design, rate=100.0, inner=None, missions=DEFAULT_MISSIONS, fly=True, models=None,
                 extra_flights=()):
    """The value of every constraint of :data:`quadsym.tune.constraints.CONSTRAINTS` for ``design``.

    Parameters
    ----------
    design : Design
        The design.
    rate : float
        Controller rate (Hz).
    inner : None, float or InnerModel
        None: the builtin simulated inner loop (today's complete loop); a
        number: an attitude lag (s), the certificate's ``attitude_lag``, in the
        outer-loop claims (the complete loop stays builtin); an
        :class:`~quadsym.tune.inner.InnerModel`: an identified inner loop in
        place of the builtin one.
    missions : sequence of str
        Missions flown for ``tilt``, ``thrust`` and the RMS errors.
    fly : bool
        Fly the missions (without, the flight values are absent).
    models : (InnerModel, InnerModel), optional
        The complete and outer models, when already built (they do not depend
        on the outer gains).
    extra_flights : sequence of str, optional
        More scenarios flown for ``tilt`` and ``thrust`` only (e.g. the
        certificate's :data:`quadsym.verify.certificate.TILT_SCENARIOS`).

    Returns
    -------
    dict
        ``values``: constraint name -> value (units of the constraints) and
        ``decay`` (1/s, the decay objective), ``tracking`` (m, mean RMS over the
        missions); ``axes``: per axis the same linear values and the poles;
        ``missions``: per mission flown ``rms_error_m``, ``err_percent``,
        ``max_tilt_rad``, ``max_thrust_ratio``.
    """
    from quadsym.verify.margins import counterparts

    from .inner import InnerModel, builtin_inner, inner_model
    from .loops import loop_poles, offset_overshoot, phase_margin, pole_deviation

    if models is None:
        complete = (inner if isinstance(inner, InnerModel)
                    else inner_model(design) if inner is None else builtin_inner(design))
        outer, _ = outer_model(design, inner)
    else:
        complete, outer = models
    grav = design.vehicle.gravity
    gains = design_gains(design)
    axes = {}
    for axis, g in gains.axes.items():
        designed = designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
        cm = complete.axes[axis]
        cont = loop_poles(cm, g.p, g.i, g.d)
        samp = loop_poles(cm, g.p, g.i, g.d, rate)
        outer_samp = loop_poles(outer.axes[axis], g.p, g.i, g.d, rate)
        alive = np.abs(samp) > 1e-12
        # the inner loop's lag: the attitude lag the certificate assumes if one is given, else the model's
        lag = outer.axes[axis].lag if outer.axes[axis].lag > 0 else cm.lag
        margin = lag_margin(grav, g.p, g.i, g.d)
        pm, wc = phase_margin(cm, g.p, g.i, g.d)
        axes[axis] = {
            "decay": float(-np.max(cont.real)),
            "decay_sampled": float(-np.max(np.log(np.abs(samp[alive]))) * rate),
            "loop_tolerance": pole_deviation(cont, designed),
            "sampled_loop_tolerance": pole_deviation(samp, designed, rate),
            # as the certificate: sampling must keep the continuous outer loop's counterparts of the designed poles
            "sampled_tolerance": pole_deviation(
                outer_samp, counterparts(loop_poles(outer.axes[axis], g.p, g.i, g.d), designed), rate),
            "lag_margin_s": margin,
            "inner_lag_s": lag,
            "lag_ratio": margin / lag if lag > 0 else math.inf,
            "phase_margin": pm,
            "crossover_rad_s": wc,
            "overshoot": offset_overshoot(cm, g.p, g.i, g.d, g.lam),
            "poles": [[float(z.real), float(z.imag)] for z in sorted(cont, key=lambda z: (z.real, z.imag))],
            "designed": [[z.real, z.imag] for z in designed],
        }
    values = {
        "decay_margin": min(min(a["decay"], a["decay_sampled"]) for a in axes.values()),
        "decay": min(a["decay"] for a in axes.values()),
    }
    for name, worst in (("loop_tolerance", max), ("sampled_loop_tolerance", max), ("sampled_tolerance", max),
                        ("lag_ratio", min), ("phase_margin", min), ("overshoot", max)):
        values[name] = worst(a[name] for a in axes.values())
    if complete.name == "builtin":
        # the sampled complete loop as simulated (inner loop at 500 Hz, not continuous): verify's own Jacobian
        from quadsym.sim.closed_loop import LoopConfig
        from quadsym.verify.full_loop import sampled_loop_poles

        sampled = sampled_loop_poles(LoopConfig(design, "pid", rate=rate))
        alive = np.abs(sampled.poles) > 1e-12
        values["sampled_loop_tolerance"] = sampled.max_deviation
        values["decay_margin"] = min(values["decay_margin"],
                                     float(-np.max(np.log(np.abs(sampled.poles[alive]))) * rate))
    flights = {}
    if fly:
        from quadsym.missions.mission import simulate
        from quadsym.sim.closed_loop import outer_parameters
        from quadsym.sim.scenario_metrics import scenario_metrics

        for mission in dict.fromkeys((*missions, *extra_flights)):
            result = simulate(design, mission, "pid", rate=rate)
            metrics = scenario_metrics(result, mission)
            thrust_max = outer_parameters(result.config)["thrust_max"]
            flights[mission] = {
                "rms_error_m": metrics["rms_error_m"],
                "err_percent": metrics["err_percent"],
                "max_error_m": metrics["max_error_m"],
                "max_tilt_rad": metrics["max_tilt_rad"],
                "max_thrust_ratio": float(np.max(result.command[:, 3]) / thrust_max),
            }
        if flights:
            values["tilt"] = max(f["max_tilt_rad"] for f in flights.values())
            values["thrust"] = max(f["max_thrust_ratio"] for f in flights.values())
            tracked = [flights[m]["rms_error_m"] for m in missions]
            if tracked:
                values["tracking"] = float(np.mean(tracked))
    return {"values": values, "axes": axes, "missions": flights}
