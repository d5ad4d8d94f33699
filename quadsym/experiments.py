"""Section 8 of the paper in simulation: Table 1, Fig. 12 (sparse way-points), Fig. 13 (square).

    python -m quadsym.experiments --out out/paper [--vehicle NAME | --design FILE ...] [--force]

Writes ``experiments.json``, ``experiments.md`` (the comparison with the
paper's numbers) and, per flight, the CSV and the figures like Figs. 8-13.
"""

import json
from pathlib import Path

__all__ = ["PAPER", "FLIGHTS", "run_experiments", "experiments_markdown", "main"]

#: The paper's flown numbers (Table 1, Sec. 8.3).
PAPER = {
    ("figure8", "backstepping"): 2.3356,
    ("figure8", "pid"): 2.33357,
    ("circle", "backstepping"): 1.8655,
    ("circle", "pid"): 1.8654,
    "square_max_error_m": 0.10,
    "square_fuzzy_pid_max_error_m": 0.18,
}

#: (scenario, controller, reference_jumps) flown.
FLIGHTS = (
    ("figure8", "backstepping", "compensate"),
    ("figure8", "pid", "compensate"),
    ("circle", "backstepping", "compensate"),
    ("circle", "pid", "compensate"),
    ("waypoints", "backstepping", "compensate"),
    ("waypoints", "pid", "compensate"),
    ("waypoints", "pid", "ignore"),
    ("square", "backstepping", "compensate"),
    ("square", "pid", "compensate"),
    ("square", "pid", "ignore"),
)


def _label(controller, jumps):
    if controller == "backstepping":
        return "backstepping"
    return "pid" if jumps == "compensate" else "pid-as-printed"


def run_experiments(design, out=None, force=False):
    """Fly every flight of :data:`FLIGHTS`; return their metrics (and write files to ``out``).

    Parameters
    ----------
    design : Design
        The design flown.
    out : str or os.PathLike, optional
        Directory for CSV and figures.
    force : bool
        Overwrite existing files.

    Returns
    -------
    list of dict
        One per flight: scenario, controller, law label, metrics, Err% with
        the best time shift, wall time.
    """
    from .flight_output import write_flight
    from .metrics import err_percent_shifted
    from .scenario_metrics import scenario_metrics
    from .simulation import simulate

    rows = []
    for scenario, controller, jumps in FLIGHTS:
        result = simulate(design, scenario, controller, reference_jumps=jumps)
        metrics = scenario_metrics(result, scenario)
        label = _label(controller, jumps)
        row = {"scenario": scenario, "controller": controller, "law": label, **metrics,
               "wall_time_s": result.wall_time_s, "sim_time_s": float(result.t[-1])}
        if scenario in ("figure8", "circle"):
            shifted, shift = err_percent_shifted(result.t, result.position, result.desired_position,
                                                 result.track_window)
            row.update(err_percent_shifted=shifted, shift_s=shift, paper_err_percent=PAPER[(scenario, controller)])
        if out is not None:
            row["paths"] = write_flight(result, out, scenario, label, force)
        rows.append(row)
    return rows


def experiments_markdown(rows, design_name):
    """The comparison as Markdown: Table 1, the way-point overshoot, the square's error, with the paper's numbers.

    Parameters
    ----------
    rows : list of dict
        From :func:`run_experiments`.
    design_name : str
        For the title.

    Returns
    -------
    str
        The Markdown text of ``experiments.md``.
    """
    by = {(r["scenario"], r["law"]): r for r in rows}
    lines = [
        f"# Section 8 in simulation (design `{design_name}`)",
        "",
        "Err% = 100 * mean over the window of ||xi_d - xi|| / ||xi_d||, sampled at the 100 Hz controller rate,",
        "window from entering PATH_TRACK at 10 s to 10 + 4 pi s (the paper's), no time shift; the shifted",
        "column lets the flown path lag by up to 1 s, as the paper shifted its data. Flights start on the",
        "ground (IDLE), take off, hover at (0, 0, 0.75) and track from t = 10 s.",
        "",
        "## Table 1",
        "",
        "| path | law | Err% (sim) | Err% shifted | paper, flown | max error (m) | max tilt (rad) |",
        "|---|---|---|---|---|---|---|",
    ]
    for scenario in ("figure8", "circle"):
        for law in ("backstepping", "pid"):
            r = by[(scenario, law)]
            lines.append(f"| {scenario} | {law} | {r['err_percent']:.4f} | {r['err_percent_shifted']:.4f} "
                         f"| {r['paper_err_percent']} | {r['max_error_m']:.3f} | {r['max_tilt_rad']:.3f} |")
    for scenario in ("figure8", "circle"):
        a, b = by[(scenario, "pid")]["err_percent"], by[(scenario, "backstepping")]["err_percent"]
        lines.append(f"\n{scenario}: PID and backstepping differ by {100 * abs(a - b) / b:.2f} % of the "
                     f"backstepping Err% (paper: {100 * abs(PAPER[(scenario, 'pid')] - PAPER[(scenario, 'backstepping')]) / PAPER[(scenario, 'backstepping')]:.2f} %).")
    lines += [
        "",
        "## Fig. 12: sparse way-points (0,0,0.75) -> (-1,-1,0.75) -> (1,1,0.75)",
        "",
        "| law | overshoot (m) | max tilt (rad) |",
        "|---|---|---|",
    ]
    for law in ("backstepping", "pid", "pid-as-printed"):
        r = by[("waypoints", law)]
        lines.append(f"| {law} | {r['overshoot_m']:.3f} | {r['max_tilt_rad']:.3f} |")
    lines += [
        "",
        "## Fig. 13: square of goal points 0.5 m apart",
        "",
        "| law | max cross-track error (m) | overshoot (m) |",
        "|---|---|---|",
    ]
    for law in ("backstepping", "pid", "pid-as-printed"):
        r = by[("square", law)]
        lines.append(f"| {law} | {r['cross_track_max_m']:.3f} | {r['overshoot_m']:.3f} |")
    lines += [
        f"| paper, flown | {PAPER['square_max_error_m']} | |",
        f"| fuzzy PID of the paper's ref. [21] | {PAPER['square_fuzzy_pid_max_error_m']} | |",
        "",
        "## Where simulation and paper disagree, and why",
        "",
        "- The PID *as printed* (integrating e from 0 and nothing else) overshoots every goal-point step: its",
        "  zeros (the closed loop from x_d to x is (gD s^2 + gP s + gI)/(s^3 + gD s^2 + gP s + gI)) give",
        "  about 30 % for a step, and the tilt limit makes a large step worse. The paper's claim that the",
        "  backstepping-derived PID 'eliminates positional overshoot' holds for the PID that *equals* the",
        "  backstepping law: a reference jump must re-initialise the integrator by -jump/lambda, exactly",
        "  as at start-up (quadsym.closed_loop). That PID ('pid' above) overshoots as little as backstepping.",
        "- Err% depends on the path's size and on how it starts: here the paths start at the hover point",
        "  with a velocity step, whose transient dominates the one-period window. The paper does not give",
        "  the path sizes (radius / amplitude 1 m here) nor the vehicle's inner loop, so only the order of",
        "  magnitude and the PID = backstepping equality are comparable.",
        "- The inner loop, motor lag and inertia are assumptions (quadsym.presets), not the AR.Drone's own.",
        "",
    ]
    return "\n".join(lines)


def main(argv=None):
    """Run the experiments and write experiments.json, experiments.md and the flights into --out.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit code: 0, or 2 on bad input.
    """
    from .cli import ModuleParser, design_from_args
    from .errors import QuadsymError

    parser = ModuleParser(prog="python -m quadsym.experiments", description=__doc__.splitlines()[0],
                          design_options=True)
    parser.add_argument("--out", metavar="DIR", default="out/paper")
    parser.add_argument("--force", action="store_true", help="overwrite existing files")
    args = parser.parse_args(argv)
    try:
        design = design_from_args(args)
        rows = run_experiments(design, args.out, args.force)
    except QuadsymError as exc:
        return parser.fail(exc)
    out = Path(args.out)
    (out / "experiments.json").write_text(json.dumps(rows, indent=2) + "\n")
    text = experiments_markdown(rows, design.name)
    (out / "experiments.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
