"""Figures of the fault cases (``quadsym.experiments.fault_cases``): what the fault did, next to the nominal flight."""

from quadsym.common.docs import shared_doc
from quadsym.outputs.plots import FIGURE_DOCS

__all__ = ["fault_plot"]


@shared_doc(**FIGURE_DOCS)
def fault_plot(run, path):
    """One fault case: the path seen from above, and the tracking error (or altitude) against time.

    Parameters
    ----------
    run : FaultRun
        From :func:`quadsym.experiments.fault_cases.run_fault_case`.
    {{path}}

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure
    import numpy as np

    from quadsym.sim.metrics import window_mask

    r, n = run.result, run.nominal
    fig = Figure(figsize=(10, 4), layout="constrained")
    top, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.5]})
    track = window_mask(n.t, n.track_window)
    top.plot(*n.desired_position[track, 0:2].T, "k--", lw=1.0, label="desired")
    top.plot(*n.position[:, 0:2].T, color="0.6", lw=1.0, label="nominal flight")
    top.plot(*r.position[:, 0:2].T, color="tab:red", lw=1.2, label="with the fault")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=8)
    if run.name == "position_outage":
        speed = right.twinx()  # m/s on an axis of its own, not beside metres on one scale
        right.plot(n.t, n.position[:, 2], color="0.6", lw=1.0, label="z, nominal")
        right.plot(r.t, r.position[:, 2], color="tab:red", lw=1.2, label="z, with the fault")
        speed.plot(r.t, np.linalg.norm(r.state[:, 3:5], axis=1), color="tab:blue", lw=1.0,
                   label="horizontal speed, with the fault")
        speed.set_ylabel("horizontal speed (m/s)", color="tab:blue")
        speed.tick_params(axis="y", colors="tab:blue")
        start = r.config.faults.position_outage[0]
        right.axvspan(start, r.t[-1], color="0.92", zorder=0, label="no position data")
        for t, _, target, why in r.transitions:
            if t >= start:
                right.axvline(t, color="k", lw=0.6, ls=":")
                right.text(t, right.get_ylim()[1] * 0.95, f" {target.name}", fontsize=7, rotation=90, va="top")
        right.set_ylabel("z (m)")
        handles = [h for ax in (right, speed) for h in ax.get_legend_handles_labels()[0]]
        right.legend(handles, [h.get_label() for h in handles], fontsize=8, loc="center left")
    else:
        err_n = np.linalg.norm(n.position - n.desired_position, axis=1)
        err_r = np.linalg.norm(r.position - r.desired_position, axis=1)
        right.plot(n.t, err_n, color="0.6", lw=1.0, label="error, nominal")
        right.plot(r.t, err_r, color="tab:red", lw=1.0, label="error, with the fault")
        right.axvspan(*r.track_window, color="0.92", zorder=0, label="PATH_TRACK")
        gust = r.config.faults.gust
        if gust is not None:
            right.axvspan(gust.start, gust.start + gust.duration, color="tab:orange", alpha=0.25, label="gust")
        right.set_ylabel("|position error| (m)")
        right.legend(fontsize=8)
    right.set_xlabel("t (s)")
    m = run.metrics
    fig.suptitle(f"{run.title}: Err% {m['err_percent']:.2f} (nominal {m['nominal_err_percent']:.2f})")
    path = Path(path)
    fig.savefig(path, dpi=100)
    return path
