"""Figures. Computing lives elsewhere; these functions only draw (matplotlib, imported here)."""

from quadsym.common.docs import shared_doc

__all__ = ["pole_map_plot", "outer_loop_response_plot", "flight_plots", "attitude_plot", "rotor_plot", "FIGURE_DOCS"]

#: The output file of every figure function, documented alike (``quadsym.common.docs``).
FIGURE_DOCS = {
    "path": """path : str or os.PathLike
    PNG file to write.""",
    "written": """pathlib.Path
    The file written.""",
}


@shared_doc(**FIGURE_DOCS)
def pole_map_plot(gains, path):
    """Draw the outer-loop poles of every axis on the s-plane, the designed ones marked, and save.

    Parameters
    ----------
    gains : DesignGains
        Gains whose computed roots are drawn, with the design's roots.
    {{path}}

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from quadsym.design.gains import designed_roots

    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    markers = {"x": ("o", "tab:blue"), "y": ("s", "tab:orange"), "z": ("^", "tab:green")}
    for axis, g in gains.axes.items():
        marker, colour = markers[axis]
        ax.scatter([z.real for z in g.roots], [z.imag for z in g.roots], marker=marker, s=60,
                   facecolors="none", edgecolors=colour, label=f"{axis}: computed from P, I, D")
        want = designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
        ax.scatter([z.real for z in want], [z.imag for z in want], marker="+", s=120, color=colour,
                   label=f"{axis}: designed (wn={g.natural_frequency:g}, zeta={g.damping_ratio:g}, lam={g.lam:.3g})")
    ax.axvline(0, color="0.5", lw=0.8)
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("Re s (1/s)")
    ax.set_ylabel("Im s (1/s)")
    ax.set_title(f"Outer-loop poles, design {gains.design.name}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    path = Path(path)
    fig.savefig(path, dpi=120)
    return path


@shared_doc(**FIGURE_DOCS)
def outer_loop_response_plot(gains, responses, path):
    """Plot :func:`quadsym.linear.response.outer_loop_responses` and save as PNG.

    Parameters
    ----------
    gains : DesignGains
        The gains the responses belong to (for the title).
    responses : dict
        As returned by ``outer_loop_responses``.
    {{path}}

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    # axes with equal designs draw equal curves: distinct dashes and widths keep every one visible
    styles = {"x": dict(ls="-", lw=3.0, alpha=0.6), "y": dict(ls="-", lw=1.3), "z": dict(ls=(0, (4, 3)), lw=1.6)}
    for axis, r in responses.items():
        style = styles.get(axis, {})
        top.plot(r["t"], r["error_from_offset"], label=f"{axis}", **style)
        bottom.plot(r["t"], r["reference_step"], label=f"{axis}: overshoot {100 * r['overshoot_m']:.0f} %", **style)
    top.set_ylabel("error e (m)")
    top.set_title("Guaranteed: error after a 1 m offset, integrator at -e(0)/lam", fontsize=10)
    bottom.axhline(1.0, color="0.5", lw=0.8, ls="--")
    bottom.set_ylabel("position (m)")
    bottom.set_xlabel("t (s)")
    bottom.set_title("Reference step of 1 m, no feed-forward: the PID's zeros add overshoot", fontsize=10)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Outer loop, perfect attitude loop, design {gains.design.name}")
    path = Path(path)
    fig.savefig(path, dpi=120)
    return path


@shared_doc(**FIGURE_DOCS)
def flight_plots(result, title, path_3d, path_xyz):
    """Figures like the paper's Figs. 8-13: the flown path over the desired one in 3-D, and x, y, z against time.

    A failed flight (``result.failures``) is marked: FAILED in the titles and a line where each failure began.

    Parameters
    ----------
    result : SimulationResult
        The flight: times, positions, desired positions, PATH_TRACK window.
    title : str
        Figure title.
    path_3d, path_xyz : str or os.PathLike
        PNG files to write.

    Returns
    -------
    list of pathlib.Path
        ``[path_3d, path_xyz]``.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from quadsym.sim.metrics import window_mask

    t, pos, ref = result.t, result.position, result.desired_position
    track = window_mask(t, result.track_window)
    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot(*ref[track].T, "k--", lw=1.2, label="desired (PATH_TRACK)")
    ax.plot(*pos.T, color="tab:blue", lw=1.0, alpha=0.5, label="flown, whole flight")
    ax.plot(*pos[track].T, color="tab:red", lw=1.5, label="flown, PATH_TRACK")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title + (" - FAILED: " + ", ".join(f.kind for f in result.failures)
                          if getattr(result, "failures", None) else ""))
    ax.legend(fontsize=8)
    fig.savefig(Path(path_3d), dpi=110)

    fig = Figure(figsize=(7, 6.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for k, (axis, name) in enumerate(zip(axes, "xyz")):
        axis.plot(t, ref[:, k], "k--", lw=1.0, label="desired")
        axis.plot(t, pos[:, k], color="tab:red", lw=1.2, label="flown")
        axis.axvspan(*result.track_window, color="0.9", zorder=0)
        axis.set_ylabel(f"{name} (m)")
        axis.grid(True, alpha=0.3)
    failures = getattr(result, "failures", None) or []
    for failure in failures:  # a failed flight is marked where each failure began
        for axis in axes:
            axis.axvline(failure.t, color="tab:purple", lw=1.2, ls=":")
        axes[0].annotate(f"FAILED: {failure.kind}", (failure.t, 1.0), xycoords=("data", "axes fraction"),
                         fontsize=7, color="tab:purple", rotation=90, va="top", ha="right")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(title + " (grey: PATH_TRACK" + (", FAILED" if failures else "") + ")")
    axes[-1].set_xlabel("t (s)")
    fig.savefig(Path(path_xyz), dpi=110)
    return [Path(path_3d), Path(path_xyz)]


@shared_doc(**FIGURE_DOCS)
def attitude_plot(result, title, path):
    """Roll, pitch and yaw commanded (the outer law's output) against flown, with the tilt limit.

    A flight whose vehicle tilts beyond its command (the inner loop or the plant not
    keeping up) shows here and nowhere else.

    Parameters
    ----------
    result : SimulationResult
        The flight: times, Euler angles, commands, its loop's tilt limit.
    title : str
        Figure title.
    {{path}}

    {{Returns: written}}
    """
    import math
    from pathlib import Path

    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    limit = getattr(result.config, "tilt_limit", None)
    for k, (axis, name) in enumerate(zip(axes, ("roll phi", "pitch theta", "yaw psi"))):
        axis.plot(result.t, np.degrees(result.command[:, k]), "k--", lw=1.0, label="commanded")
        axis.plot(result.t, np.degrees(result.state[:, 6 + k]), color="tab:red", lw=1.2, label="flown")
        if limit is not None and k < 2 and math.isfinite(limit):
            for sign in (1, -1):
                axis.axhline(sign * math.degrees(limit), color="tab:orange", lw=0.8, ls=":")
        axis.set_ylabel(f"{name} (deg)")
        axis.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{title}: attitude (dotted: tilt limit)")
    fig.savefig(Path(path), dpi=110)
    return Path(path)


@shared_doc(**FIGURE_DOCS)
def rotor_plot(result, title, path, max_speed=None):
    """The four rotor speeds against time, with the vehicle's maximum.

    Parameters
    ----------
    result : SimulationResult
        The flight (rotor speeds are state columns 12-15, rad/s).
    title : str
        Figure title.
    {{path}}
    max_speed : float, optional
        The vehicle's maximum rotor speed (rad/s), drawn as a line.

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 3.6), layout="constrained")
    axis = fig.subplots()
    for k, style in enumerate(("-", "--", "-.", ":")):
        axis.plot(result.t, result.state[:, 12 + k], ls=style, lw=1.1, label=f"rotor {k + 1}")
    if max_speed is not None:
        axis.axhline(max_speed, color="k", lw=0.8, label="maximum")
    axis.set_xlabel("t (s)")
    axis.set_ylabel("rotor speed (rad/s)")
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize=8, ncols=5, loc="lower center")
    axis.set_title(f"{title}: rotor speeds")
    fig.savefig(Path(path), dpi=110)
    return Path(path)
