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

__all__ = ["claim_values", "worst_claim_values", "resolve_inner", "outer_model", "lag_margin", "DEFAULT_MISSIONS"]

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


def resolve_inner(design, inner):
    """The design the tuner works on and the certificate's attitude lag, from the ``inner`` argument.

    One inner model goes through the whole chain: the design's ``[inner]`` (or the model given in
    its place) is what the complete-loop constraints, the flights and the certificate use.

    Parameters
    ----------
    design : Design
        The design.
    inner : None, float or quadsym.design.inner.InnerModel
        None: the design's own ``[inner]``; a number: a first-order attitude lag (s) the outer-loop
        claims assume (the certificate's ``attitude_lag``; builtin inner loop only); an inner model:
        it replaces the design's (and is carried by the tuned design).

    Returns
    -------
    (Design, float)
        The design (with the inner model) and the attitude lag (s).

    Raises
    ------
    ParameterError
        A lag that is not a number >= 0, or a lag with a parametric inner model.
    """
    from quadsym.common.errors import ParameterError
    from quadsym.design.inner import InnerModel

    if inner is None:
        return design, 0.0
    if isinstance(inner, InnerModel):
        return design.with_inner(inner), 0.0
    if isinstance(inner, bool) or not isinstance(inner, (int, float)) or not (math.isfinite(inner) and inner >= 0):
        raise ParameterError("inner", inner, "None (the design's [inner]), a quadsym.design.inner.InnerModel or "
                                             "an attitude lag >= 0 (s)")
    if inner and not design.inner.builtin:
        raise ParameterError("inner", inner, "None with a design that has its own [inner] model (put the lag there)")
    return design, float(inner)


def outer_model(design, inner):
    """The model of the certificate's outer-loop claims: the design's parametric inner model, or a lag.

    Parameters
    ----------
    design : Design
        The design (its g and ``[inner]``).
    inner : None, float or InnerModel
        The ``inner`` argument of :func:`claim_values` (see :func:`resolve_inner`).

    Returns
    -------
    (LinearInner, float)
        The model and the ``attitude_lag`` (s) to certify with.
    """
    from .inner import lag_inner, linear_inner

    design, lag = resolve_inner(design, inner)
    if not design.inner.builtin:  # a design file's [inner] model: verify's outer claims use it
        return linear_inner(design), 0.0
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
    inner : None, float or quadsym.design.inner.InnerModel
        None: the design's own ``[inner]`` (builtin: the simulated inner loop); a
        number: an attitude lag (s), the certificate's ``attitude_lag``, in the
        outer-loop claims (the complete loop stays builtin); an inner model in
        place of the design's (:func:`resolve_inner`). The flights fly through it
        (``quadsym.missions.inner_mission`` for a parametric one), as the certificate's do.
    missions : sequence of str
        Missions flown for ``tilt``, ``thrust`` and the RMS errors.
    fly : bool
        Fly the missions (without, the flight values are absent).
    models : (LinearInner, LinearInner), optional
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

    from .inner import linear_inner
    from .loops import loop_poles, offset_overshoot, phase_margin, pole_deviation

    design, _ = resolve_inner(design, inner)
    if models is None:
        complete = linear_inner(design)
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
        from quadsym.sim.closed_loop import outer_parameters

        if design.inner.builtin:
            from quadsym.missions.mission import simulate
        else:  # through the design's inner model, as the certificate flies it
            from quadsym.missions.inner_mission import simulate_inner as simulate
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


def worst_claim_values(claims):
    """The worst of several :func:`claim_values` results of one design at different inner models.

    Per constraint (overall and per axis) the worst value by its relation (the largest of a
    ``<=`` constraint, the smallest of a ``>=`` one; ``decay`` the smallest); the poles, the
    tracking objective and the missions are the first result's (the nominal model, the one flown).

    Parameters
    ----------
    claims : list of dict
        :func:`claim_values` results, the nominal model's first.

    Returns
    -------
    dict
        The same shape as one result.
    """
    from .constraints import CONSTRAINTS

    def worst(name, values):
        values = [v for v in values if v is not None]
        if not values:
            return None
        if any(isinstance(v, float) and math.isnan(v) for v in values):
            return math.nan
        relation = CONSTRAINTS[name].relation if name in CONSTRAINTS else ">="
        return max(values) if relation == "<=" else min(values)

    first = claims[0]
    values = dict(first["values"])
    for name in first["values"]:
        if name not in ("tracking", "tilt", "thrust"):
            values[name] = worst(name, [c["values"].get(name) for c in claims])
    axes = {}
    for axis, row in first["axes"].items():
        axes[axis] = dict(row)
        for name, value in row.items():
            if isinstance(value, (int, float)) and name != "crossover_rad_s":
                key = "decay_margin" if name in ("decay", "decay_sampled") else name
                axes[axis][name] = worst(key, [c["axes"][axis][name] for c in claims])
    return {"values": values, "axes": axes, "missions": first["missions"], "models": len(claims)}
