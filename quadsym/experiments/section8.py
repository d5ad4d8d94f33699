"""Section 8 of the paper in simulation: Table 1, Fig. 12 (sparse way-points), Fig. 13 (square).

    python -m quadsym.experiments.section8 --out out/paper [--vehicle NAME | --design FILE ...] [--force]

Writes ``experiments.json``, ``experiments.md`` (the comparison with the
paper's numbers) and, per flight, the CSV and the figures like Figs. 8-13.
"""

import json
from pathlib import Path

from quadsym.common.escape import markdown_code

__all__ = ["PAPER", "FLIGHTS", "run_experiments", "experiments_markdown"]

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


#: The laws of the goal-point figures, in the order of their tables.
LAWS = ("backstepping", "pid", "pid-as-printed")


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
    from quadsym.outputs.flight_files import write_flight
    from quadsym.sim.metrics import err_percent_shifted
    from quadsym.sim.scenario_metrics import scenario_metrics
    from quadsym.missions.mission import simulate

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
    from quadsym.common.markdown import table

    by = {(r["scenario"], r["law"]): r for r in rows}
    lines = [
        f"# Section 8 in simulation (design {markdown_code(design_name)})",
        "",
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
    lines += [
        "",
        "## Fig. 12: sparse way-points (0,0,0.75) -> (-1,-1,0.75) -> (1,1,0.75)",
        "",
        *table(["law", "overshoot (m)", "max tilt (rad)"],
               [(law, f"{r['overshoot_m']:.3f}", f"{r['max_tilt_rad']:.3f}") for law in LAWS
                for r in [by[("waypoints", law)]]]),
        "",
        "## Fig. 13: square of goal points 0.5 m apart",
        "",
        *table(["law", "max cross-track error (m)", "overshoot (m)"],
               [(law, f"{r['cross_track_max_m']:.3f}", f"{r['overshoot_m']:.3f}") for law in LAWS
                for r in [by[("square", law)]]]
               + [("paper, flown", PAPER["square_max_error_m"], ""),
                  ("fuzzy PID of the paper's ref. [21]", PAPER["square_fuzzy_pid_max_error_m"], "")]),
    ]
    lines += [
        "",
        "## Where simulation and paper disagree, and why",
        "",
        "- The PID *as printed* (integrating e from 0 and nothing else) overshoots every goal-point step. As",
        "  flown, the derivative acts on the measured velocity (the goal points have no velocity), so the",
        "  loop from x_d to x is (gP s + gI)/(s^3 + gD s^2 + gP s + gI): 36.5 % for a step (ERRATA.md,",
        "  erratum (Sec. 8.2)); on the paper's 2.8 m step 0.98 m by linear theory, 1.004 m simulated, the",
        "  command inside the tilt limit. The paper's claim that the",
        "  backstepping-derived PID 'eliminates positional overshoot' holds for the PID that *equals* the",
        "  backstepping law: a reference jump must re-initialise the integrator by -jump/lambda, exactly",
        "  as at start-up (quadsym.sim.closed_loop). That PID ('pid' above) overshoots as little as backstepping;",
        "  on the paper's step, more with a larger lambda (0.059 / 0.23 / 0.43 m for lambda = zeta wn / 1 / 1.5).",
        "- The paper flew steps between the goal points; the missions here move to each goal along a cubic",
        "  segment of (52) (quadsym.sim.trajectories.WAYPOINT_BLEND, SQUARE_BLEND), because a step asks the",
        "  attitude loop for the whole tilt at once (the crazyflie preset of the time went to 1.04 rad against",
        "  a 0.52 rad command). Along segments the printed PID overshoots far less; on the paper's 2.8 m step it",
        "  overshoots by more than 0.56 m and the derived one by less than 0.1 m (tests/test_scenarios.py).",
        "- Err% depends on the path's size and on how it starts: here the paths start at the hover point",
        "  with a velocity step, whose transient dominates the one-period window. The paper does not give",
        "  the path sizes (radius / amplitude 1 m here) nor the vehicle's inner loop, so only the order of",
        "  magnitude and the PID = backstepping equality are comparable.",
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

    parser = DesignParser(prog="python -m quadsym.experiments.section8", description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", default="out/paper")
    parser.add_argument("--force", action="store_true", help="overwrite existing files")
    args, design = parser.parse_design(argv)
    if design is None:
        return 2
    from quadsym.common.files import check_out, write_staged

    def write(directory):  # the flights and the tables, staged and renamed into --out as one set
        directory.mkdir(parents=True, exist_ok=True)
        rows = run_experiments(design, directory, False)
        out = Path(args.out)
        for row in rows:
            row["paths"] = {key: str(out / Path(path).name) for key, path in row["paths"].items()}
        (directory / "experiments.json").write_text(json.dumps(rows, indent=2) + "\n")
        text = experiments_markdown(rows, design.name)
        (directory / "experiments.md").write_text(text)
        written.append(text)
        return {"json": directory / "experiments.json", "markdown": directory / "experiments.md"}

    written = []
    try:
        check_out(args.out, ("experiments.json", "experiments.md"), args.force)
        write_staged(args.out, args.force, write, command="experiments.section8")
    except (QuadsymError, OSError) as exc:
        return parser.fail(exc)
    print(written[0])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
