"""``quadsym simulate``: fly a scenario in closed loop (Sec. 8 in simulation)."""

import json

from quadsym.common.errors import ParameterError
from quadsym.common.files import check_out, write_staged
from quadsym.common.parsing import MAX_DURATION, number, outer_rate
from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]

#: The fault cases of ``quadsym.experiments.fault_cases.FAULT_CASES`` (not imported here: `quadsym gains`
#: starts fast).
FAULT_NAMES = "packet_loss, sensor_noise, weak_rotor, heavy, light, gust, position_outage"


def _arguments(parser):
    """The options of ``quadsym simulate``."""
    from quadsym.sim.trajectories import SCENARIOS

    parser.add_argument("--scenario", choices=SCENARIOS, default="figure8")
    parser.add_argument("--controller", choices=("pid", "backstepping"), default="pid")
    add_design_options(parser)
    parser.add_argument("--rate", default="100", metavar="HZ", help="outer controller rate (Hz), a divisor of 500")
    parser.add_argument("--duration", metavar="S", help="simulated time (s); default: whole mission")
    parser.add_argument("--noise", default="0", metavar="M", help="position noise standard deviation (m)")
    parser.add_argument("--drop-rate", default="0", metavar="P", help="probability of a lost position packet")
    parser.add_argument("--seed", type=int, default=0, help="seed of noise and packet loss")
    parser.add_argument("--fault", metavar="NAME",
                        help=f"fly with a fault case of quadsym.experiments.fault_cases: {FAULT_NAMES}")
    parser.add_argument("--mixer", choices=("exact", "linear"), default="exact")
    parser.add_argument("--no-motor-lag", action="store_true", help="rotors follow their commands instantly")
    parser.add_argument("--backend", choices=("python", "c"), default="python",
                        help="python: the CasADi loop; c: the exported C controller and vehicle model")
    parser.add_argument("--out", metavar="DIR", help="write CSV and PNG figures here")
    parser.add_argument("--force", action="store_true", help="overwrite existing output files")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _options(args, design):
    """The keyword arguments of :func:`quadsym.missions.mission.simulate` that the options ask for."""
    from quadsym.missions.mission import TRACK_START

    rate = outer_rate(args.rate)
    duration = None if args.duration is None else number("--duration", args.duration)
    if duration is not None and not TRACK_START <= duration <= MAX_DURATION:
        raise ParameterError("--duration", duration, f"from {TRACK_START:g} s (when the path starts) to "
                                                     f"{MAX_DURATION:g} s")
    noise = number("--noise", args.noise)  # its range, and --drop-rate's, simulate() checks
    drop = number("--drop-rate", args.drop_rate)
    if args.seed < 0:
        raise ParameterError("--seed", args.seed, "an integer >= 0")
    options = dict(rate=rate, duration=duration, noise_std=noise, drop_rate=drop, seed=args.seed, mixer=args.mixer,
                   motor_lag=not args.no_motor_lag)
    if args.fault is not None:
        from quadsym.experiments.fault_cases import fault_case_kwargs

        try:
            fault = fault_case_kwargs(design, args.fault)
        except ParameterError:
            raise ParameterError("--fault", args.fault, "one of " + FAULT_NAMES) from None
        clash = [("--noise", "noise_std"), ("--drop-rate", "drop_rate")]
        for option, key in clash:
            if key in fault and options[key] != 0:
                raise ParameterError(option, options[key], f"0 with --fault {args.fault} (it sets {key} itself)")
        options.update(fault)
    return options


def _simulate_inner(args, design, options):
    """Fly through the design file's [inner] model (``quadsym.missions.inner_mission``); 6-DOF options refused."""
    from quadsym.missions.inner_mission import simulate_inner

    refused = [("--backend", args.backend, "python", "'python'"), ("--fault", args.fault, None, "not given"),
               ("--mixer", args.mixer, "exact", "'exact'"), ("--no-motor-lag", args.no_motor_lag, False, "not given")]
    for option, value, default, allowed in refused:
        if value != default:
            raise ParameterError(option, value, f"{allowed} with a design whose [inner] model is "
                                                f"{design.inner.kind!r} (the vehicle is the inner model)")
    keep = ("rate", "duration", "noise_std", "drop_rate", "seed")
    return simulate_inner(design, args.scenario, args.controller, **{k: options[k] for k in keep})


def _run(args):
    """Fly the scenario; print its metrics (or one JSON object) and write its files; 3 if the flight failed."""
    from quadsym.outputs.flight_files import flight_files

    design = design_from_args(args)
    options = _options(args, design)
    if args.out is not None:
        names = [path.name for path in flight_files(".", args.scenario, args.controller).values()]
        check_out(args.out, names, args.force)
    from quadsym.outputs.flight_files import flight_provenance, write_flight
    from quadsym.missions.mission import simulate
    from quadsym.sim.scenario_metrics import scenario_metrics

    if design.inner.builtin:
        result = simulate(design, args.scenario, args.controller, backend=args.backend, **options)
    else:
        result = _simulate_inner(args, design, options)
    metrics = scenario_metrics(result, args.scenario)
    if args.backend == "c":
        import numpy as np

        python = simulate(design, args.scenario, args.controller, backend="python", **options)
        metrics["max_abs_diff_vs_python"] = float(np.max(np.abs(result.state - python.state)))
    provenance = flight_provenance(design, result.config, scenario=args.scenario, controller=args.controller,
                                   backend=args.backend, duration_s=options["duration"], noise_std_m=options["noise_std"],
                                   drop_rate=options["drop_rate"], seed=args.seed, fault=args.fault)
    paths = {}
    if args.out is not None:
        paths = write_staged(args.out, args.force, lambda directory: write_flight(
            result, directory, args.scenario, args.controller, provenance=provenance))
    report = {
        "scenario": args.scenario,
        "controller": args.controller,
        **metrics,
        "sim_time_s": float(result.t[-1]),
        "wall_time_s": result.wall_time_s,
        "failed": result.failed,
        "failures": [failure.to_dict() for failure in result.failures],
        "paths": paths,
    }
    if args.json:
        print(json.dumps({**report, "provenance": provenance}, default=str))
    else:
        print(f"{args.scenario} with {args.controller}, design {design.name}, outer rate {options['rate']:g} Hz"
              + ("" if design.inner.builtin else f", through the inner model ({design.inner.kind})"))
        for key, value in report.items():
            if key not in ("scenario", "controller", "paths", "failures"):
                shown = ("n/a" if value is None else "yes" if value is True else "no" if value is False
                         else f"{value:.6g}" if isinstance(value, float) else value)
                print(f"  {key:<19} {shown}")
        for failure in result.failures:
            print(f"  FAILED {failure.kind} at t = {failure.t:.6g} s: {failure.value:.6g} beyond {failure.bound:.6g}")
        for name, path in paths.items():
            print(f"  wrote {path}")
    return 3 if result.failed else 0


COMMAND = Subcommand("simulate", "fly a scenario in closed loop (Sec. 8 in simulation)", _arguments, _run)
