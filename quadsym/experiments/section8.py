"""Section 8 of the paper in simulation: Table 1, Fig. 12 (sparse way-points), Fig. 13 (square).

    python -m quadsym.experiments.section8 --out out/paper [--only table1|fig12|fig13] [--vehicle NAME | --design FILE ...] [--force]

Fig. 12 is flown twice: as the paper flew it, steps between the goal points
(scenario ``waypoints_step``, where the PID as printed overshoots), and along
the cubic segments of (52) of quadsym's own mission (``waypoints``), where the
reference never jumps and the printed and derived PID are one law.

Writes ``experiments.json``, ``experiments.md`` (the comparison with the
paper's numbers) and, per flight, the CSV and the figures like Figs. 8-13.
"""

import json
from pathlib import Path

from quadsym.common.errors import ParameterError
from quadsym.common.escape import markdown_code

__all__ = ["PAPER", "FLIGHTS", "SECTIONS", "run_experiments", "experiments_markdown", "fig12_markdown"]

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
    ("waypoints_step", "backstepping", "compensate"),
    ("waypoints_step", "pid", "compensate"),
    ("waypoints_step", "pid", "ignore"),
    ("waypoints", "backstepping", "compensate"),
    ("waypoints", "pid", "compensate"),
    ("waypoints", "pid", "ignore"),
    ("square", "backstepping", "compensate"),
    ("square", "pid", "compensate"),
    ("square", "pid", "ignore"),
)


#: The scenarios of each part of the comparison (``--only``).
SECTIONS = {"table1": ("figure8", "circle"), "fig12": ("waypoints_step", "waypoints"), "fig13": ("square",)}

#: The laws of the goal-point figures, in the order of their tables.
LAWS = ("backstepping", "pid", "pid-as-printed")


def _label(controller, jumps):
    if controller == "backstepping":
        return "backstepping"
    return "pid" if jumps == "compensate" else "pid-as-printed"


def run_experiments(design, out=None, force=False, only=None):
    """Fly the flights of :data:`FLIGHTS`; return their metrics (and write files to ``out``).

    Parameters
    ----------
    design : Design
        The design flown.
    out : str or os.PathLike, optional
        Directory for CSV and figures.
    force : bool
        Overwrite existing files.
    only : str, optional
        A key of :data:`SECTIONS`: fly only that part's scenarios (default all).

    Returns
    -------
    list of dict
        One per flight: scenario, controller, law label, metrics, Err% with
        the best time shift, wall time.
    """
    from quadsym.outputs.flight_files import write_flight
    from quadsym.sim.metrics import err_percent_shifted
    from quadsym.sim.scenario_metrics import scenario_metrics
    from quadsym.missions.mission import simulate

    if only is not None and only not in SECTIONS:
        raise ParameterError("only", only, "one of " + ", ".join(sorted(SECTIONS)))
    rows = []
    scenarios = SECTIONS[only] if only else tuple(sc for sc, _, _ in FLIGHTS)
    for scenario, controller, jumps in (f for f in FLIGHTS if f[0] in scenarios):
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


def _step_length(scenario):
    """The largest distance (m) between consecutive goal points of a goal-point scenario."""
    import numpy as np

    from quadsym.sim.trajectories import scenario_trajectory

    points = np.asarray(scenario_trajectory(scenario).points, dtype=float)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).max())


def fig12_markdown(rows):
    """The Fig. 12 part of ``experiments.md``: the paper's steps, then quadsym's cubic segments.

    Parameters
    ----------
    rows : list of dict
        From :func:`run_experiments` (at least the ``waypoints_step`` and ``waypoints`` flights).

    Returns
    -------
    list of str
        Markdown lines.
    """
    from quadsym.common.markdown import table

    by = {(r["scenario"], r["law"]): r for r in rows}

    def rows_of(scenario):
        return [(law, f"{r['overshoot_m']:.3f}", f"{r['max_tilt_rad']:.3f}") for law in LAWS
                for r in [by[(scenario, law)]]]

    return [
        "## Fig. 12: sparse way-points (0,0,0.75) -> (-1,-1,0.75) -> (1,1,0.75)",
        "",
        f"As the paper flew them: steps between the goal points (scenario `waypoints_step`), the largest "
        f"{_step_length('waypoints_step'):.2f} m.",
        "The PID as printed integrates e from where it stands and overshoots; the derived PID re-initialises",
        "its integrator by -jump/lambda (erratum Sec. 8.2) and overshoots as little as backstepping.",
        "",
        *table(["law", "overshoot (m)", "max tilt (rad)"], rows_of("waypoints_step")),
        "",
        "Along cubic segments of (52) instead (scenario `waypoints`, quadsym's default mission, each move",
        "3 s): the reference does not jump between the goal points, so the PID as printed and the derived",
        "PID are one law there (their flights part only during the take-off, by less than 0.1 mm) and",
        "overshoot alike; this is not the paper's Fig. 12.",
        "",
        *table(["law", "overshoot (m)", "max tilt (rad)"], rows_of("waypoints")),
    ]


def experiments_markdown(rows, design_name):
    """The comparison as Markdown: Table 1, the way-point overshoot, the square's error, with the paper's numbers.

    Only the parts whose flights are in ``rows`` are written (see ``run_experiments(only=...)``).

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
    from quadsym.common.markdown import table

    by = {(r["scenario"], r["law"]): r for r in rows}
    flown = {r["scenario"] for r in rows}
    lines = [f"# Section 8 in simulation (design {markdown_code(design_name)})", ""]
    if "figure8" in flown:
        lines += [
            "Err% = 100 * mean over the window of ||xi_d - xi|| / ||xi_d||, sampled at the 100 Hz controller rate,",
            "window from entering PATH_TRACK at 10 s to 10 + 4 pi s (the paper's), no time shift; the shifted",
            "column lets the flown path lag by up to 1 s, as the paper shifted its data. Flights start on the",
            "ground (IDLE), take off, hover at (0, 0, 0.75) and track from t = 10 s.",
            "",
            "## Table 1",
            "",
            *table(["path", "law", "Err% (sim)", "Err% shifted", "paper, flown", "max error (m)", "max tilt (rad)"],
                   [(sc, law, f"{r['err_percent']:.4f}", f"{r['err_percent_shifted']:.4f}", r["paper_err_percent"],
                     f"{r['max_error_m']:.3f}", f"{r['max_tilt_rad']:.3f}")
                    for sc in ("figure8", "circle") for law in ("backstepping", "pid") for r in [by[(sc, law)]]]),
        ]
        for scenario in ("figure8", "circle"):
            a, b = by[(scenario, "pid")]["err_percent"], by[(scenario, "backstepping")]["err_percent"]
            lines.append(f"\n{scenario}: PID and backstepping differ by {100 * abs(a - b) / b:.2f} % of the "
                         f"backstepping Err% (paper: {100 * abs(PAPER[(scenario, 'pid')] - PAPER[(scenario, 'backstepping')]) / PAPER[(scenario, 'backstepping')]:.2f} %).")
        lines.append("")
    if "waypoints_step" in flown:
        lines += [*fig12_markdown(rows), ""]
    if "square" in flown:
        lines += [
            "## Fig. 13: square of goal points 0.5 m apart",
            "",
            "Along cubic segments of (52) (quadsym's mission; the paper flew steps): no reference jump, so the PID",
            "as printed and the derived PID are one law here.",
            "",
            *table(["law", "max cross-track error (m)", "overshoot (m)"],
                   [(law, f"{r['cross_track_max_m']:.3f}", f"{r['overshoot_m']:.3f}") for law in LAWS
                    for r in [by[("square", law)]]]
                   + [("paper, flown", PAPER["square_max_error_m"], ""),
                      ("fuzzy PID of the paper's ref. [21]", PAPER["square_fuzzy_pid_max_error_m"], "")]),
            "",
        ]
    lines += ["## Where simulation and paper disagree, and why", ""]
    if "waypoints_step" in flown:
        step = _step_length("waypoints_step")
        printed, derived = by[("waypoints_step", "pid-as-printed")], by[("waypoints_step", "pid")]
        segment = by[("waypoints", "pid-as-printed")]
        lines += [
            "- The PID *as printed* (integrating e from 0 and nothing else) overshoots every goal-point step. As",
            "  flown, the derivative acts on the measured velocity (the goal points have no velocity), so the",
            "  loop from x_d to x is (gP s + gI)/(s^3 + gD s^2 + gP s + gI): 36.5 % for a step (ERRATA.md,",
            f"  erratum (Sec. 8.2)); on the paper's {step:.2f} m step 0.98 m by linear theory, "
            f"{printed['overshoot_m']:.3f} m simulated (Fig. 12",
            "  table), the command inside the tilt limit. The paper's claim that the",
            "  backstepping-derived PID 'eliminates positional overshoot' holds for the PID that *equals* the",
            "  backstepping law: a reference jump must re-initialise the integrator by -jump/lambda, exactly",
            "  as at start-up (quadsym.sim.closed_loop). That PID ('pid' above) overshoots as little as backstepping",
            f"  ({derived['overshoot_m']:.3f} m on the paper's step), more with a larger lambda (erratum Sec. 8.2).",
            "- The paper flew steps between the goal points; quadsym's default missions move to each goal along a",
            "  cubic segment of (52) (quadsym.sim.trajectories.WAYPOINT_BLEND, SQUARE_BLEND), because a step asks the",
            "  attitude loop for the whole tilt at once (the crazyflie preset of the time went to 1.04 rad against",
            "  a 0.52 rad command). Along segments the reference does not jump, so the printed and the derived PID",
            f"  are one law: both overshoot {segment['overshoot_m']:.3f} m there, against "
            f"{printed['overshoot_m']:.3f} m and {derived['overshoot_m']:.3f} m on the step.",
        ]
    if "figure8" in flown:
        lines += [
            "- Err% depends on the path's size and on how it starts: here the paths start at the hover point",
            "  with a velocity step, whose transient dominates the one-period window. The paper does not give",
            "  the path sizes (radius / amplitude 1 m here) nor the vehicle's inner loop, so only the order of",
            "  magnitude and the PID = backstepping equality are comparable.",
        ]
    lines += [
        "- The inner loop, motor lag and inertia are assumptions (quadsym.design.presets), not the AR.Drone's own.",
        "",
    ]
    return "\n".join(lines)


def main(argv=None):
    """Run the experiments and write experiments.json, experiments.md and the flights into --out.

    ``argv``: the command line without the program (default ``sys.argv[1:]``); returns the exit
    code (0, or 2 on bad input)."""
    from quadsym.design.options import DesignParser
    from quadsym.common.errors import QuadsymError
    from quadsym.common.files import check_out

    parser = DesignParser(prog="python -m quadsym.experiments.section8", description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", default="out/paper")
    parser.add_argument("--force", action="store_true", help="overwrite existing files")
    parser.add_argument("--only", choices=sorted(SECTIONS), help="fly only Table 1, Fig. 12 or Fig. 13 (default all)")
    args, design = parser.parse_design(argv)
    if design is None:
        return 2
    try:
        check_out(args.out, ("experiments.json", "experiments.md"), args.force)  # before any flight
        rows = run_experiments(design, args.out, args.force, only=args.only)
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
