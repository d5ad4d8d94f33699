"""The faults the controller is flown through, each with what it promises under it.

Every case flies the paper's figure-8 mission (take-off, hover, track from
10 s, hover, land) with one thing wrong, next to the same mission without it
(same seed). What each case promises, and where the promise comes from:

- ``packet_loss``: 10 % of the position packets lost at random (the paper's
  link budget, Sec. 7.1). A lost packet repeats the previous one, one period
  (10 ms) of extra delay against a loop of about 1.3 rad/s: Err% within 5 %
  of the nominal flight, and no spurious position timeout.
- ``sensor_noise``: 5 mm position noise (and 0.05 m/s on velocity), several
  times a motion-capture system's. The loop's bandwidth is far below the
  100 Hz sampling, so the noise is averaged out: the RMS tracking error rises
  by less than the noise's own standard deviation.
- ``weak_rotor``: rotor 1 makes 10 % less thrust (and drag torque). Balance
  of forces and torques in hover needs equal thrusts from all four rotors, so
  the attitude integrators must bring rotor 1 to Omega_h / sqrt(0.9) and the
  others to Omega_h. Err% within 5 % of nominal.
- ``heavy`` / ``light``: the real mass 30 % above / below the design's. In
  hover the integral action must find Omega_h sqrt(m_real/m); horizontally a
  tilt gives g tan(theta) whatever the mass, so Err% stays within 5 % of
  nominal.
- ``gust``: a 1-cosine gust of 0.1 m g (N) along x over 2 s at t = 14 s.
  The deviation from the nominal flight must follow the linear closed loop
  x/F = s / (m p(s)), p the designed error polynomial
  (s + lambda)(s^2 + 2 zeta wn s + wn^2): peak within 10 % of it.
- ``position_outage``: the motion capture stops at t = 15 s for good. The
  flight-mode machine hovers after ``position_timeout``, lands after
  ``land_timeout`` more, reaches IDLE; the landing spot within 0.1 m of the
  point it chose to hover at.

The tests (``tests/test_faults.py``) check these promises against their own
closed forms; :func:`fault_report` gathers the same numbers for the report.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from quadsym.common.escape import markdown_code
from quadsym.sim.faults import Faults, Gust

__all__ = ["fault_markdown", "FAULT_CASES", "FaultRun", "fault_case_kwargs", "run_fault_case", "gust_prediction", "fault_report",
           "fault_check"]

#: The cases, in the order of the report.
FAULT_CASES = ("packet_loss", "sensor_noise", "weak_rotor", "heavy", "light", "gust", "position_outage")

_TITLES = {
    "packet_loss": "10 % of position packets lost",
    "sensor_noise": "5 mm position noise",
    "weak_rotor": "rotor 1 at 90 % thrust",
    "heavy": "mass 30 % above the design",
    "light": "mass 30 % below the design",
    "gust": "1-cosine gust of 0.1 m g along x",
    "position_outage": "motion capture lost at 15 s",
}

GUST_START, GUST_DURATION, GUST_FRACTION = 14.0, 2.0, 0.1
OUTAGE_START = 15.0
NOISE_STD = 0.005


def fault_case_kwargs(design, name):
    """Keyword arguments of :func:`quadsym.missions.mission.simulate` for fault case ``name``.

    Parameters
    ----------
    design : Design
        The design flown (the gust is scaled by its m g).
    name : str
        One of :data:`FAULT_CASES`.

    Returns
    -------
    dict
        ``drop_rate``, ``noise_std`` (m) or ``faults`` (:class:`Faults`).

    Raises
    ------
    ParameterError
        If ``name`` is not a fault case.
    """
    from quadsym.common.errors import ParameterError

    v = design.vehicle
    cases = {
        "packet_loss": {"drop_rate": 0.1},
        "sensor_noise": {"noise_std": NOISE_STD},
        "weak_rotor": {"faults": Faults(rotor_efficiency=(0.9, 1.0, 1.0, 1.0))},
        "heavy": {"faults": Faults(mass_scale=1.3)},
        "light": {"faults": Faults(mass_scale=0.7)},
        "gust": {"faults": Faults(gust=Gust(GUST_START, GUST_DURATION, (GUST_FRACTION * v.mass * v.gravity, 0, 0)))},
        "position_outage": {"faults": Faults(position_outage=(OUTAGE_START, math.inf))},
    }
    if name not in cases:
        raise ParameterError("fault case", name, "one of " + ", ".join(FAULT_CASES))
    return cases[name]


@dataclass
class FaultRun:
    """One fault case flown, with its nominal twin.

    Parameters
    ----------
    name : str
        The case, one of :data:`FAULT_CASES`.
    title : str
        Its one-line description, for the report.
    result : SimulationResult
        The faulty flight.
    nominal : SimulationResult
        The same mission without the fault (same seed).
    metrics : dict
        ``err_percent``, ``nominal_err_percent``, ``rms_error_m``,
        ``nominal_rms_error_m`` (PATH_TRACK window), ``max_deviation_m`` (from
        the nominal flight, whole flight), ``max_tilt_rad``, ``landed`` (IDLE
        reached) and the case's own figures.
    """

    name: str
    title: str
    result: object
    nominal: object
    metrics: dict = field(default_factory=dict)


def gust_prediction(design, t, force):
    """Position deviation (m) of the linear loop x/F = s / (m p(s)) under ``force`` (N) at times ``t`` (s).

    ``p`` is the x axis' designed error polynomial (s + lambda)(s^2 + 2 zeta wn s + wn^2):
    the PID (and the backstepping law) on the double integrator, force in, position out.

    Parameters
    ----------
    design : Design
        The design: mass and the x axis' wn, zeta, lambda.
    t : (n,) array
        Uniformly spaced times (s).
    force : (n,) array
        Force along x (N).

    Returns
    -------
    (n,) array
        Deviation of x from the unforced flight (m).
    """
    import control as ct

    ax = design.x
    wn, zeta = ax.natural_frequency, ax.damping_ratio
    poly = np.polymul([1.0, ax.lam], [1.0, 2 * zeta * wn, wn**2])
    response = ct.forced_response(ct.tf([1.0 / design.vehicle.mass, 0.0], poly), T=t, U=force)
    return np.asarray(response.outputs)


def _window_errors(result):
    from quadsym.sim.metrics import error_norms, window_mask

    mask = window_mask(result.t, result.track_window)
    return error_norms(result.position[mask], result.desired_position[mask])


def run_fault_case(design, name, controller="pid", seed=1, nominal=None):
    """Fly fault case ``name`` and its nominal twin, and measure them.

    Parameters
    ----------
    design : Design
        The design flown (figure-8 mission).
    name : str
        One of :data:`FAULT_CASES`.
    controller : {"pid", "backstepping"}
        The outer law.
    seed : int
        Seed of the noise and packet-loss draws (both flights).
    nominal : SimulationResult, optional
        The nominal flight, if already flown (the same design, controller and seed).

    Returns
    -------
    FaultRun
        Both flights and their metrics.
    """
    from quadsym.sim.metrics import err_percent
    from quadsym.missions.mission import simulate

    kwargs = fault_case_kwargs(design, name)
    result = simulate(design, "figure8", controller, seed=seed, **kwargs)
    if nominal is None:
        nominal = simulate(design, "figure8", controller, seed=seed)
    errors, nominal_errors = _window_errors(result), _window_errors(nominal)
    m = {
        "err_percent": err_percent(result.t, result.position, result.desired_position, result.track_window),
        "nominal_err_percent": err_percent(nominal.t, nominal.position, nominal.desired_position,
                                           nominal.track_window),
        "rms_error_m": float(np.sqrt(np.mean(errors**2))),
        "nominal_rms_error_m": float(np.sqrt(np.mean(nominal_errors**2))),
        "max_deviation_m": float(np.max(np.linalg.norm(result.position - nominal.position, axis=1))),
        "max_tilt_rad": float(np.max(np.abs(result.state[:, 6:8]))),
        "landed": result.mode[-1] == "IDLE",
        "timeouts": sum(1 for _, _, _, why in result.transitions if why == "position timeout"),
        "failed": result.failed,
        "failures": [failure.to_dict() for failure in result.failures],
    }
    if name in ("weak_rotor", "heavy", "light"):
        from quadsym.missions.mission import TRACK_START

        k = int(np.searchsorted(result.t, TRACK_START - 1e-9)) - 1
        m["hover_rotor_ratio"] = [float(w) for w in result.state[k, 12:16] / design.vehicle.hover_rotor_speed]
    if name == "gust":
        force = result.config.faults.force(result.t)[:, 0]
        predicted = gust_prediction(design, result.t, force)
        m["gust_peak_deviation_m"] = float(np.max(np.abs(result.position[:, 0] - nominal.position[:, 0])))
        m["gust_predicted_peak_m"] = float(np.max(np.abs(predicted)))
    if name == "position_outage":
        hover = [(t, why) for t, _, b, why in result.transitions if t >= OUTAGE_START]
        m["transitions"] = [(round(t, 3), why) for t, why in hover]
        landing = [t for t, _, b, why in result.transitions if why == "position lost"]
        if landing:
            during = (result.t > landing[0] + 0.5) & (result.position[:, 2] > 0.2)
            m["descent_speed_m_s"] = float(-np.median(result.state[during, 5])) if during.any() else float("nan")
        m["landing_offset_m"] = _landing_offset(result)
    return FaultRun(name, _TITLES[name], result, nominal, m)


def _landing_offset(result):
    """Horizontal distance from the point chosen at the position timeout to where the vehicle came down (m)."""
    timeouts = [k for k, (_, _, _, why) in enumerate(result.transitions) if why == "position timeout"]
    if not timeouts:
        return float("nan")
    t_timeout = result.transitions[timeouts[0]][0]
    k = int(np.searchsorted(result.t, t_timeout + 1e-9))
    hover_point = result.desired_position[min(k, len(result.t) - 1), 0:2]
    return float(np.linalg.norm(result.position[-1, 0:2] - hover_point))


def fault_report(design, controller="pid", names=FAULT_CASES):
    """Fly every fault case: ``{name: FaultRun}``.

    Parameters
    ----------
    design : Design
        The design flown.
    controller : {"pid", "backstepping"}
        The outer law.
    names : sequence of str
        Which cases (default all of :data:`FAULT_CASES`).

    Returns
    -------
    dict
        name -> :class:`FaultRun`.
    """
    from quadsym.missions.mission import simulate

    nominal = simulate(design, "figure8", controller, seed=1)  # one nominal flight serves every case
    return {name: run_fault_case(design, name, controller, nominal=nominal) for name in names}


def fault_check(run, design):
    """The case's promise as ``(bound, measured, passed)``: two texts and whether it holds.

    Every case also promises a flight that does not fail (``quadsym.sim.failures``).

    Parameters
    ----------
    run : FaultRun
        A case flown by :func:`run_fault_case`.
    design : Design
        The design it was flown with.

    Returns
    -------
    tuple of (str, str, bool)
        The promise (bound) as text, the measured value as text, and whether
        the promise holds.
    """
    bound, measured, passed = _promise(run)
    if run.result.failed:
        kinds = ", ".join(f"{f.kind} at {f.t:.2f} s" for f in run.result.failures)
        return bound + "; no failure", measured + f"; FAILED: {kinds}", False
    return bound + "; no failure", measured + "; no failure", passed


def _promise(run):
    """The case's own promise as ``(bound, measured, passed)``."""
    m = run.metrics
    ratio = m["err_percent"] / m["nominal_err_percent"]
    if run.name == "packet_loss":
        return ("Err% <= 1.05 x nominal, no timeout", f"{ratio:.3f} x, {m['timeouts']} timeouts",
                ratio <= 1.05 and m["timeouts"] == 0)
    if run.name == "sensor_noise":
        rise = m["rms_error_m"] - m["nominal_rms_error_m"]
        return (f"RMS error rise < {1000 * NOISE_STD:g} mm", f"{1000 * rise:.2f} mm", rise < NOISE_STD)
    if run.name in ("weak_rotor", "heavy", "light"):
        if run.name == "weak_rotor":
            expected = [1 / math.sqrt(0.9), 1.0, 1.0, 1.0]
        else:
            expected = [math.sqrt(run.result.config.faults.mass_scale)] * 4
        worst = max(abs(a / b - 1) for a, b in zip(m["hover_rotor_ratio"], expected))
        mass_free = run.result.config.controller == "pid" or run.name == "weak_rotor"
        limit = 1.05 if mass_free else 3.0
        return (f"hover Omega/Omega_h = ({', '.join(f'{e:.4f}' for e in expected)}) to 0.1 % at 10 s; "
                f"Err% <= {limit:g} x nominal",
                f"({', '.join(f'{e:.4f}' for e in m['hover_rotor_ratio'])}); {ratio:.3f} x",
                worst < 1e-3 and ratio <= limit)
    if run.name == "gust":
        peak, predicted = m["gust_peak_deviation_m"], m["gust_predicted_peak_m"]
        return (f"peak deviation = {predicted:.4f} m (x/F = s/(m p(s))) to 5 %", f"{peak:.4f} m",
                abs(peak / predicted - 1) < 0.05)
    if run.name == "position_outage":
        reasons = [why for _, why in m["transitions"]]
        ok = reasons == ["position timeout", "position lost", "landed"] and m["landing_offset_m"] < 0.1
        return ("HOVER after the timeout, LAND_SAFE, IDLE; lands < 0.1 m from the hover point",
                " -> ".join(f"{why} {t:.1f} s" for t, why in m["transitions"]) + f"; {m['landing_offset_m']:.3f} m",
                ok)
    raise ValueError(run.name)


def fault_markdown(record, prefix=""):
    """The fault table and figures in Markdown, from the record ``faults.json`` holds.

    Parameters
    ----------
    record : dict
        ``{name: {"title", "bound", "measured", "passed", "metrics"}}``.
    prefix : str, optional
        Folder of the figures, relative to the Markdown file (e.g. "faults/").

    Returns
    -------
    list of str
        The table, then one image line per case.
    """
    from quadsym.common.markdown import escape, table

    rows = [(f"[{escape(c['title'])}]({prefix}{name}.png)",
             f"{c['metrics']['err_percent']:.2f} ({c['metrics']['nominal_err_percent']:.2f})", c["bound"],
             c["measured"], "pass" if c["passed"] else "FAIL") for name, c in record.items()]
    lines = table(["fault", "Err% (nominal)", "promise", "measured", "result"], rows, raw={0})
    return lines + [""] + [f"![{escape(c['title'])}]({prefix}{name}.png)" for name, c in record.items()] + [""]


def main(argv=None):
    """Fly every fault case and write ``faults.json``, ``faults.md`` and one figure per case into --out.

    ``argv``: the command line without the program (default ``sys.argv[1:]``); returns the exit
    code (0 when every promise holds, 1 when one fails, 2 on bad input)."""
    import json
    from pathlib import Path

    from quadsym.design.options import DesignParser
    from quadsym.common.errors import QuadsymError
    from quadsym.outputs.fault_plots import fault_plot

    parser = DesignParser(prog="python -m quadsym.experiments.fault_cases", description=main.__doc__.splitlines()[0])
    parser.add_argument("--controller", choices=("pid", "backstepping"), default="pid")
    parser.add_argument("--out", metavar="DIR", default="out/faults")
    parser.add_argument("--force", action="store_true", help="replace quadsym's own files in --out")
    args, design = parser.parse_design(argv)
    if design is None:
        return 2
    from quadsym.common.files import check_out, write_staged

    out = Path(args.out)
    record = {}

    def write(staging):  # the figures and the tables, staged and renamed into --out as one set
        staging.mkdir(parents=True, exist_ok=True)
        for name, run in fault_report(design, args.controller).items():
            fault_plot(run, staging / f"{name}.png")
            bound, measured, passed = fault_check(run, design)
            record[name] = {"title": run.title, "bound": bound, "measured": measured, "passed": passed,
                            "metrics": run.metrics}
        (staging / "faults.json").write_text(json.dumps(record, indent=2, default=float))
        lines = [f"# Faults: design {markdown_code(design.name)}, {args.controller} law, figure-8 mission", ""]
        (staging / "faults.md").write_text("\n".join(lines + fault_markdown(record)))
        return {"json": staging / "faults.json", "markdown": staging / "faults.md"}

    try:
        check_out(out, ("faults.json", "faults.md"), args.force)
        write_staged(out, args.force, write, command="experiments.fault_cases")
    except (QuadsymError, OSError) as exc:
        return parser.fail(exc)
    print(out / "faults.md")
    return 0 if all(r["passed"] for r in record.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
