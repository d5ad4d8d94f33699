"""Figures of the certificate: pole maps, the Lyapunov function, the error step response. Drawing only."""

import numpy as np

__all__ = ["pole_plot", "lyapunov_plot", "step_plot", "bode_plot", "nyquist_plot"]

_COLOURS = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}
#: One line style per axis as well as a colour: equal loops (x and y often are) draw one curve over another.
_STYLES = {"x": "-", "y": "--", "z": ":"}


def pole_plot(cert, path):
    """s-plane poles of the complete loop and z-plane poles of the sampled loop, designed ones marked.

    Parameters
    ----------
    cert : Certificate
        From :func:`quadsym.verify.certificate.certify` (its ``full`` and ``sampled`` pole reports).
    path : str or os.PathLike
        PNG file to write.
    """
    from matplotlib.figure import Figure

    full, sampled = cert.figures["full"], cert.figures["sampled"]
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    left, right = fig.subplots(1, 2)
    colours = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}
    left.scatter(full.poles.real, full.poles.imag, marker="x", color="0.4", label="complete loop")
    for axis, rows in full.designed.items():
        d = np.array([r[0] for r in rows])
        left.scatter(d.real, d.imag, marker="o", s=90, facecolors="none", edgecolors=colours[axis],
                     label=f"designed, {axis}")
    left.axvline(0, color="k", lw=0.8)
    left.set_xlabel("Re s (1/s)")
    left.set_ylabel("Im s (1/s)")
    left.set_title("Continuous: all poles (x), designed (o)")
    left.grid(True, alpha=0.3)
    left.legend(fontsize=8, loc="upper left")
    inset = left.inset_axes([0.13, 0.1, 0.3, 0.33])  # room for its own tick labels inside the axes
    inset.scatter(full.poles.real, full.poles.imag, marker="x", color="0.4")
    for axis, rows in full.designed.items():
        d = np.array([r[0] for r in rows])
        inset.scatter(d.real, d.imag, marker="o", s=60, facecolors="none", edgecolors=colours[axis])
    inset.set_xlim(-2.5, 0.2)
    inset.set_ylim(-1.8, 1.8)
    inset.set_title("near the origin", fontsize=7)
    inset.tick_params(labelsize=6)
    theta = np.linspace(0, 2 * np.pi, 400)
    right.plot(np.cos(theta), np.sin(theta), "k", lw=0.8)
    right.scatter(sampled.poles.real, sampled.poles.imag, marker="x", color="0.4", label="sampled loop")
    for axis, rows in sampled.designed.items():
        d = np.array([r[0] for r in rows])
        right.scatter(d.real, d.imag, marker="o", s=90, facecolors="none", edgecolors=colours[axis],
                      label=f"exp(sT), {axis}")
    right.set_aspect("equal")
    zoom = right.inset_axes([0.2, 0.1, 0.36, 0.36])  # room for its own tick labels inside the axes
    zoom.scatter(sampled.poles.real, sampled.poles.imag, marker="x", color="0.4")
    for axis, rows in sampled.designed.items():
        d = np.array([r[0] for r in rows])
        zoom.scatter(d.real, d.imag, marker="o", s=60, facecolors="none", edgecolors=colours[axis])
    zoom.plot(np.cos(theta), np.sin(theta), "k", lw=0.8)
    zoom.set_xlim(0.975, 1.002)
    zoom.set_ylim(-0.015, 0.015)
    zoom.set_title("near z = 1", fontsize=7)
    zoom.tick_params(labelsize=6)
    right.set_xlabel("Re z")
    right.set_ylabel("Im z")
    right.set_title(f"Sampled at {cert.rate:g} Hz: z-plane")
    right.grid(True, alpha=0.3)
    right.legend(fontsize=8, loc="upper left")
    fig.savefig(path, dpi=110)


def lyapunov_plot(cert, path):
    """L(t) on a log scale: along the error dynamics (12) and along a simulated flight.

    The flight curve is drawn only if the certificate was made with ``fly=True``.

    Parameters
    ----------
    cert : Certificate
        From :func:`quadsym.verify.certificate.certify`.
    path : str or os.PathLike
        PNG file to write.
    """
    from scipy.linalg import expm

    from matplotlib.figure import Figure

    gains = cert.figures["gains"]
    m = gains.design.vehicle.mass
    fig = Figure(figsize=(7, 4.8), layout="constrained")
    ax = fig.subplots()
    t = np.linspace(0, 15, 600)
    for axis, g in gains.axes.items():
        a = np.array([[-g.kr / m, -g.ki / m], [1.0, 0.0]])
        states = np.array([expm(a * tt) @ np.array([1.0, 0.0]) for tt in t])
        lyap = 0.5 * states[:, 0] ** 2 + 0.5 * g.ki / m * states[:, 1] ** 2
        ax.semilogy(t, lyap, color=_COLOURS[axis], ls=_STYLES[axis], lw={"x": 2.4, "y": 1.6, "z": 1.6}[axis],
                    label=f"error dynamics (12), {axis}, r(0) = 1")
    if "flight" in cert.figures:
        f = cert.figures["flight"]
        ax.semilogy(f["t"] - f["t"][0], np.maximum(f["L"], 1e-16), color="k", lw=1,
                    label="figure-8 flight, backstepping, from hover (F~_d != 0; jumps: velocity steps of the path)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("L")
    ax.set_title("Lyapunov function (46) with P1 = I, P2 = K_i/m (49)")
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(fontsize=8, loc="outside lower center")  # below the axes: never on the curves
    fig.savefig(path, dpi=110)


def step_plot(cert, path):
    """Position error after a 0.5 m step of the reference: complete simulated loop vs the ideal third-order response.

    Parameters
    ----------
    cert : Certificate
        From :func:`quadsym.verify.certificate.certify` (its gains and rate).
    path : str or os.PathLike
        PNG file to write.
    """
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.linear.linearize import hover_equilibrium
    from quadsym.linear.response import outer_loop_responses
    from quadsym.sim.run_loop import run_loop

    from matplotlib.figure import Figure

    gains = cert.figures["gains"]
    design = gains.design
    cfg = LoopConfig(design, "pid", rate=cert.rate)
    s, ref = hover_equilibrium(cfg)
    step = 0.5
    ideal = outer_loop_responses(gains)
    duration = ideal["x"]["t"][-1]
    periods = int(duration * cfg.rate)
    fig = Figure(figsize=(7, 6.4), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True, sharey=True)  # one panel per axis: equal designs draw equal curves
    for k, (ax, axis) in enumerate(zip(axes, "xyz")):
        goal = ref.copy()
        goal[k] += step
        if design.inner.builtin:
            positions = run_loop(cfg, s, np.tile(goal, (periods, 1)))[0][:, 0:3]
        else:
            from quadsym.missions.inner_mission import run_inner_loop

            positions = run_inner_loop(design, np.tile(goal, (periods, 1)), rate=cert.rate)
        t = np.arange(1, periods + 1) / cfg.rate
        ax.plot(t, goal[k] - positions[:, k], color="tab:red", label="complete loop, simulated")
        ax.plot(ideal[axis]["t"], step * ideal[axis]["error_from_offset"], "k--",
                label="ideal third-order (designed poles)")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_ylabel(f"{axis} error (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title(f"Position error after a {step} m reference step (PID, {cert.rate:g} Hz)")
    fig.savefig(path, dpi=110)


def _frequencies(cert):
    loops = cert.figures["loops"]
    crossovers = [m["crossover_rad_s"] for m in cert.margins["axes"].values() if np.isfinite(m["crossover_rad_s"])]
    centre = np.median(crossovers) if crossovers else 1.0
    return loops, np.logspace(np.log10(centre) - 2.5, np.log10(centre) + 2.5, 1500)


def bode_plot(cert, path):
    """Bode plot of each axis' loop L(j omega), crossovers and margins marked.

    Parameters
    ----------
    cert : Certificate
        From :func:`quadsym.verify.certificate.certify` (its loops and ``margins["axes"]``).
    path : str or os.PathLike
        PNG file to write.
    """
    from matplotlib.figure import Figure

    loops, w = _frequencies(cert)
    fig = Figure(figsize=(8, 7.2), layout="constrained")
    mag_ax, phase_ax = fig.subplots(2, 1, sharex=True)
    for axis, loop in loops.items():
        response = loop.response(w)
        # unwrapped, on the branch that starts near -270 deg (the integrator and the double integrator)
        phase = np.degrees(np.unwrap(np.angle(response)))
        phase -= 360.0 * np.round((phase[0] + 270.0) / 360.0)
        m = cert.margins["axes"][axis]
        colour = _COLOURS[axis]
        magnitude = 20 * np.log10(np.abs(response))
        label = (f"{axis}: GM {m['gain_margin_db']:.1f} dB (lower {m['gain_reduction_margin_db']:.1f} dB), "
                 f"PM {m['phase_margin_deg']:.1f} deg, delay margin {m['delay_margin_s']:.3f} s"
                 if m.get("stable", True) else f"{axis}: {m['reason']}, no margins")
        mag_ax.semilogx(w, magnitude, color=colour, ls=_STYLES[axis], lw=1.4, label=label)
        phase_ax.semilogx(w, phase, color=colour, ls=_STYLES[axis], lw=1.4)
        if m.get("stable", True):
            _margin_markers(mag_ax, phase_ax, axis, w, magnitude, phase, m["crossover_rad_s"])
    mag_ax.axhline(0, color="k", lw=0.8)
    phase_ax.axhline(-180, color="k", lw=0.8)
    mag_ax.set_ylabel("|L| (dB)")
    phase_ax.set_ylabel("arg L (deg)")
    phase_ax.set_xlabel("omega (rad/s)")
    mag_ax.set_title("Loop transfer per axis, broken at the acceleration command (continuous, delays exact)")
    mag_ax.grid(True, which="both", alpha=0.3)
    phase_ax.grid(True, which="both", alpha=0.3)
    fig.legend(fontsize=7, loc="outside lower center")  # below the axes: never on the curves
    fig.savefig(path, dpi=110)


def _margin_markers(mag_ax, phase_ax, axis, w, magnitude, phase, crossover):
    """GM and PM drawn where they are read: a bar from |L| to 0 dB at each -180 deg crossing (the upper and the
    lower gain margin), a bar from -180 deg to arg L at the gain crossover; gid ``gm-<axis>`` / ``pm-<axis>``."""
    colour = _COLOURS[axis]
    shift = (4, {"x": 9, "y": 0, "z": -9}[axis])  # the axes' labels stacked, not on top of one another
    logw = np.log(w)
    gap = phase + 180.0
    for i in np.flatnonzero(np.sign(gap[:-1]) * np.sign(gap[1:]) < 0):
        share = gap[i] / (gap[i] - gap[i + 1])
        at = float(np.exp(logw[i] + share * (logw[i + 1] - logw[i])))
        level = float(magnitude[i] + share * (magnitude[i + 1] - magnitude[i]))
        mag_ax.plot([at, at], [level, 0.0], color=colour, lw=2.2, marker="_", ms=8, gid=f"gm-{axis}")
        mag_ax.annotate(f"GM {-level:.1f} dB", (at, level / 2), xytext=shift, textcoords="offset points",
                        fontsize=6, color=colour, va="center")
    if np.isfinite(crossover):
        at_phase = float(np.interp(np.log(crossover), logw, phase))
        phase_ax.plot([crossover, crossover], [-180.0, at_phase], color=colour, lw=2.2, marker="_", ms=8,
                      gid=f"pm-{axis}")
        phase_ax.annotate(f"PM {at_phase + 180:.1f} deg", (crossover, (at_phase - 180) / 2), xytext=shift,
                          textcoords="offset points", fontsize=6, color=colour, va="center")


def nyquist_plot(cert, path):
    """Nyquist plot of each axis' loop near -1, with the unit circle.

    Parameters
    ----------
    cert : Certificate
        From :func:`quadsym.verify.certificate.certify` (its loops).
    path : str or os.PathLike
        PNG file to write.
    """
    from matplotlib.figure import Figure

    loops, w = _frequencies(cert)
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    ax = fig.subplots()
    theta = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(theta), np.sin(theta), color="0.6", lw=0.8, label="|L| = 1")
    for axis, loop in loops.items():
        response = loop.response(w)
        ax.plot(response.real, response.imag, color=_COLOURS[axis], label=f"{axis}: L(j omega), omega > 0")
        ax.plot(response.real, -response.imag, color=_COLOURS[axis], lw=0.6, ls="--")
    ax.plot([-1], [0], "r+", ms=12, mew=2, label="-1")
    ax.set_xlim(-3, 1.5)
    ax.set_ylim(-2.5, 2.5)
    ax.set_aspect("equal")
    ax.set_xlabel("Re L")
    ax.set_ylabel("Im L")
    ax.set_title("Nyquist plot near -1 (dashed: omega < 0)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.savefig(path, dpi=110)
