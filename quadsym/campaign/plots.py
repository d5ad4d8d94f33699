"""Figures of a campaign (matplotlib's Figure API, never pyplot): histograms of the metrics, a metric
against each drawn quantity, the worst flights' paths. Only drawing; the numbers come from the run."""

import math

import numpy as np
from quadsym.common.docs import shared_doc
from quadsym.outputs.plots import FIGURE_DOCS

__all__ = ["histogram_plot", "parameter_plot", "worst_paths_plot"]


@shared_doc(**FIGURE_DOCS)
def histogram_plot(result, path):
    """Histograms of each metric over the flights, and the failures by kind; saved as PNG.

    Parameters
    ----------
    result : CampaignResult
        The campaign.
    {{path}}

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from quadsym.campaign.flights import METRICS

    table = result.table()
    fig = Figure(figsize=(11, 6.5), layout="constrained")
    axes = fig.subplots(2, 3).ravel()
    for ax, (name, unit) in zip(axes, METRICS.items()):
        values = table[name].astype(float)
        values = values[np.isfinite(values)]
        if values.size:
            ax.hist(values, bins=min(40, max(5, int(math.sqrt(values.size)))), color="tab:blue", alpha=0.8)
        ax.set_xlabel(f"{name} ({unit})")
        ax.set_ylabel("flights")
        ax.grid(True, alpha=0.3)
    s = result.summary
    if s["failures"]:
        axes[-1].bar(list(s["failures"]), list(s["failures"].values()), color="tab:red")
        axes[-1].set_ylabel("failed flights")
    else:  # said, not an empty bar chart
        axes[-1].text(0.5, 0.5, f"no failures\nin {s['flights']} flights", ha="center", va="center",
                      transform=axes[-1].transAxes, fontsize=11)
        axes[-1].set_xticks([])
        axes[-1].set_yticks([])
    axes[-1].set_title("failures by kind", fontsize=9)
    low, high = s["clopper_pearson"]
    fig.suptitle(f"{s['flights']} flights, {result.spec.scenario}, {result.spec.controller}: success "
                 f"{100 * s['success_rate']:.1f} % (95 % CI {100 * low:.1f}-{100 * high:.1f} %)")
    path = Path(path)
    fig.savefig(path, dpi=100)
    return path


def parameter_plot(result, path, metric="max_error_m"):
    """``metric`` against each drawn quantity that varies, failed flights in red; saved as PNG.

    Parameters
    ----------
    result : CampaignResult
        The campaign.
    path : str or os.PathLike
        PNG file to write.
    metric : str
        The record's metric on the vertical axes.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from quadsym.campaign.uncertainty import draw_flight

    table = result.table()
    drawn = [name for name in draw_flight(result.spec.uncertainty, 0, 0) if name != "seed"]
    varying = [name for name in drawn if np.ptp(table[name].astype(float)) > 0] or drawn[:1]
    cols = 4
    rows = max(1, math.ceil(len(varying) / cols))
    fig = Figure(figsize=(3.2 * cols, 2.6 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    failed = table["failed"].astype(bool)
    y = table[metric].astype(float)
    for ax, name in zip(axes, varying):
        x = table[name].astype(float)
        ax.scatter(x[~failed], y[~failed], s=6, color="tab:blue", label="succeeded")
        ax.scatter(x[failed], y[failed], s=10, color="tab:red", label="failed")
        ax.set_xlabel(name, fontsize=8)
        ax.set_ylabel(metric, fontsize=8)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(varying):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7)
    path = Path(path)
    fig.savefig(path, dpi=90)
    return path


@shared_doc(**FIGURE_DOCS)
def worst_paths_plot(result, path):
    """The x-y paths of the worst flights against their references; saved as PNG.

    Parameters
    ----------
    result : CampaignResult
        The campaign, its ``worst`` flights kept whole.
    {{path}}

    {{Returns: written}}
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    ax = fig.subplots()
    by_index = {r["flight"]: r for r in result.records}
    for k, flight in result.worst.items():
        r = by_index[k]
        outcome = "succeeded" if r["failure"] in (None, "none") else f"failed ({r['failure']})"
        label = f"flight {k} (seed {r['seed']}): {outcome}, max error {r['max_error_m']:.3g} m"
        line, = ax.plot(flight.position[:, 0], flight.position[:, 1], lw=1, label=label)
        ax.plot(flight.desired_position[:, 0], flight.desired_position[:, 1], lw=0.8, ls="--", color=line.get_color())
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_title("worst flights (dashed: reference)")
    if result.worst:
        ax.legend(fontsize=7)
    path = Path(path)
    fig.savefig(path, dpi=100)
    return path
