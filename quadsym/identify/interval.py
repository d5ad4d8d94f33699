"""The interval of each identified parameter over the windows of a flight, and when windows disagree.

One fit over the whole flight gives a point estimate and a standard error from its Jacobian; on
a real flight the same parameter fitted on different windows varies far more than that standard
error says (on the S250 log, pitch wn from 12 to 36 rad/s over 30 s windows, each with a
standard error of 0.5 to 8 rad/s). The vehicle changes within a flight (battery voltage,
operating point, wind) and the residuals are correlated in time, so the standard error of one
fit does not describe what the log pins down.

The interval here is the hull of the window estimates, each widened by its own standard error,
joined with the pooled estimate widened by its own:

    lo = min_i (p_i - u_i),    hi = max_i (p_i + u_i),    u_i = sqrt(s_i^2 + f^2),

over the windows i and the pooled fit, clipped to the search bounds of the fit. ``f`` is the
method's own resolution, which no standard error sees: for the dead time ``dt / sqrt(12)``, the
standard deviation of the timing of a setpoint change held onto the grid of step ``dt``
(uniform within a step); for the others :data:`RESOLUTION` times the value, the systematic error
of the fit measured on synthetic vehicles whose truth is known (the setpoint's changes rounded
onto the grid bias wn by up to 1.1 %, tau 0.6 %, zeta 0.4 %, gain 0.15 %, with or without noise),
with a margin. A plain CSV whose logger held the setpoint onto the attitude clock adds a dead
time of up to one sample of its own, which no interval here can know about.
A window *informs* a parameter when its fit did not end on that parameter's search bound and
``u_i <= 0.5 max(|p_i|, dt)`` (dt for the dead time only): a window that pins a parameter down
to no better than a factor of about two (wn and zeta of an overdamped response trade against
each other) says nothing about it, and widening by its standard error would make the interval
whatever its ill-conditioning gives. Its estimate still lies in the interval (unwidened): the
interval covers every window's estimate. Why this and not a bootstrap: a bootstrap over windows
resamples them to estimate the uncertainty of their *mean*, which narrows as 1/sqrt(windows)
however much the windows differ; a design certified over it would still be certified for a
vehicle the log does not pin down. What a certificate needs is a set holding every model the
log is consistent with: each window's own value (up to its own noise, the widening), whatever
stretch of the flight the design will meet. The hull covers the spread across windows by
construction, and it reduces to the pooled estimate +- its standard error for a steady vehicle.

Windows *disagree* on a parameter when two informing windows that share no data differ by more
than :data:`DISAGREE_SIGMA` of their combined uncertainty ``sqrt(u_i^2 + u_j^2)``: the spread
is then the vehicle changing (or the model missing something), not noise, and it is reported.
"""

import numpy as np

__all__ = ["DISAGREE_SIGMA", "RESOLUTION", "disagreement", "hull", "informs", "uncertainty"]

#: Two windows farther apart than this many combined uncertainties disagree. The Jacobian's
#: standard errors hold for white residuals; the timing of a setpoint held onto the attitude
#: clock (a plain CSV) alone puts the windows of a steady synthetic vehicle 3.4 of them apart
#: on wn (measured), so 4 keeps a margin above that; the S250 flight's pitch wn windows are 14 apart.
DISAGREE_SIGMA = 4.0


#: Relative resolution of the fit per parameter (the systematic error measured on synthetic logs,
#: see the module text): wn 1.1 %, tau 0.6 %, zeta 0.4 %, gain 0.15 %, each with a margin.
RESOLUTION = {"wn": 0.015, "tau_s": 0.01, "zeta": 0.01, "gain": 0.005}


def _floor(name, value, dt):
    return dt / np.sqrt(12.0) if name == "delay_s" else RESOLUTION[name] * abs(value)


def uncertainty(name, value, std, dt):
    """``u = sqrt(s^2 + f^2)``: the standard error ``std`` of a parameter with the resolution ``f``."""
    return float(np.hypot(std, _floor(name, value, dt)))


def informs(name, params, std, at_bounds, dt):
    """Whether a window's fit pins parameter ``name`` down (see the module text)."""
    scale = max(abs(params[name]), dt) if name == "delay_s" else abs(params[name])
    return name not in at_bounds and uncertainty(name, params[name], std[name], dt) <= 0.5 * scale


def hull(estimate, std, windows, bounds, dt):
    """The interval of each parameter: the hull of the window estimates widened by their uncertainty.

    Parameters
    ----------
    estimate, std : dict
        Pooled estimate and its standard error by parameter name.
    windows : list of tuple
        ``(params, std, at_bounds)`` of each window's fit (dicts and a list of names).
    bounds : dict
        ``{name: (lo, hi)}`` search bounds of the fit; the interval is clipped to them.
    dt : float
        Grid step (s), for the dead time's resolution floor.

    Returns
    -------
    dict
        ``{name: (lo, hi)}`` with ``lo <= estimate[name] <= hi``.
    """
    out = {}
    for name, value in estimate.items():
        points = [(value, uncertainty(name, value, std[name], dt))]
        points += [(p[name], uncertainty(name, p[name], s[name], dt) if informs(name, p, s, b, dt) else 0.0)
                   for p, s, b in windows]
        lo = min(v - u for v, u in points)
        hi = max(v + u for v, u in points)
        b_lo, b_hi = bounds[name]
        out[name] = (float(min(max(lo, b_lo), value)), float(max(min(hi, b_hi), value)))
    return out


def disagreement(windows, spans, dt):
    """How far apart, in combined uncertainties, the most distant two informing windows without shared data are.

    Parameters
    ----------
    windows : list of tuple
        ``(params, std, at_bounds)`` of each window's fit.
    spans : list of tuple
        ``(source, t0, t1)`` of each window: windows of one source overlapping in time share data
        and are not compared.
    dt : float
        Grid step (s).

    Returns
    -------
    dict
        ``{name: ratio}``, the largest ``|p_i - p_j| / sqrt(u_i^2 + u_j^2)`` over the pairs (0.0
        with fewer than two disjoint informing windows).
    """
    names = list(windows[0][0]) if windows else []
    out = {name: 0.0 for name in names}
    for i in range(len(windows)):
        for j in range(i + 1, len(windows)):
            (src_i, a0, a1), (src_j, b0, b1) = spans[i], spans[j]
            if src_i == src_j and a0 < b1 and b0 < a1:
                continue
            (p_i, s_i, b_i), (p_j, s_j, b_j) = windows[i], windows[j]
            for name in names:
                if not (informs(name, p_i, s_i, b_i, dt) and informs(name, p_j, s_j, b_j, dt)):
                    continue
                scale = float(np.hypot(uncertainty(name, p_i[name], s_i[name], dt),
                                       uncertainty(name, p_j[name], s_j[name], dt)))
                if scale > 0:  # always, with the resolution floor; kept finite for the JSON
                    out[name] = max(out[name], abs(p_i[name] - p_j[name]) / scale)
    return out
