"""Figures of the certificate: pole maps, the Lyapunov function, the error step response. Drawing only."""

import numpy as np

__all__ = ["pole_plot", "lyapunov_plot", "step_plot"]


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
    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    t = np.linspace(0, 15, 600)
    for axis, g in gains.axes.items():
        a = np.array([[-g.kr / m, -g.ki / m], [1.0, 0.0]])
        states = np.array([expm(a * tt) @ np.array([1.0, 0.0]) for tt in t])
        lyap = 0.5 * states[:, 0] ** 2 + 0.5 * g.ki / m * states[:, 1] ** 2
        ax.semilogy(t, lyap, label=f"error dynamics (12), {axis}, r(0) = 1")
    if "flight" in cert.figures:
        f = cert.figures["flight"]
        ax.semilogy(f["t"] - f["t"][0], np.maximum(f["L"], 1e-16), color="k", lw=1,
                    label="figure-8 flight, backstepping, from hover (F~_d != 0; jumps: velocity steps of the path)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("L")
    ax.set_title("Lyapunov function (46) with P1 = I, P2 = K_i/m (49)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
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
        states, _ = run_loop(cfg, s, np.tile(goal, (periods, 1)))
        t = np.arange(1, periods + 1) / cfg.rate
        ax.plot(t, goal[k] - states[:, k], color="tab:red", label="complete loop, simulated")
        ax.plot(ideal[axis]["t"], step * ideal[axis]["error_from_offset"], "k--",
                label="ideal third-order (designed poles)")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_ylabel(f"{axis} error (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title(f"Position error after a {step} m reference step (PID, {cert.rate:g} Hz)")
    fig.savefig(path, dpi=110)
