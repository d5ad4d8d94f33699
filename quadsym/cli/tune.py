"""``quadsym tune``: the best wn, zeta, lambda per axis that keeps the certificate (exit 1 if none does)."""

import json
import sys

from quadsym.common.files import check_out, write_staged
from quadsym.common.parsing import UsageError, number, outer_rate
from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym tune``."""
    from quadsym.tune.constraints import CONSTRAINTS

    add_design_options(parser)
    parser.add_argument("--rate", default="100", metavar="HZ", help="controller rate (Hz), a divisor of 500")
    parser.add_argument("--objective", default="decay", choices=("decay", "tracking"),
                        help="decay: the slowest pole's decay rate (default); tracking: the missions' RMS error")
    parser.add_argument("--constraint", action="append", default=[], metavar="NAME=VALUE",
                        help="a bound over its default; NAME one of " + ", ".join(
                            f"{c.name} ({c.relation} {c.default:.4g}{' ' + c.unit if c.unit else ''})"
                            for c in CONSTRAINTS.values()))
    parser.add_argument("--attitude-lag", metavar="TAU",
                        help="certify with a first-order attitude lag of TAU s (default: the builtin inner loop, "
                             "ideal in the outer-loop claims)")
    parser.add_argument("--missions", default="circle,figure8", metavar="LIST",
                        help="missions flown for the flight constraints and the tracking objective")
    parser.add_argument("--groups", default="xy+z", choices=("xy+z", "xyz"),
                        help="x and y share a design, z its own (default), or one design for all")
    parser.add_argument("--no-flights", action="store_true",
                        help="certify without the certificate's flights (faster; the missions are still flown)")
    parser.add_argument("--out", metavar="DIR", help="write design.toml, gains.json, tune.md/json, figures and "
                                                     "the certificate here")
    parser.add_argument("--force", action="store_true", help="overwrite existing files")
    parser.add_argument("--point-estimate", action="store_true",
                        help="with an [inner] interval: optimise and certify the point estimate only (labelled so)")
    parser.add_argument("--interval-samples", type=int, default=8, metavar="N",
                        help="with an [inner] interval: Latin-hypercube models beside the nominal one and the "
                             "corners, as verify's (default 8)")
    parser.add_argument("--interval-seed", type=int, default=0, metavar="S", help="seed of those samples (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run(args):
    """Tune the design; print the comparison (or one JSON object) and write the outputs."""
    from quadsym.tune.constraints import parse_constraints

    design = design_from_args(args)
    rate = outer_rate(args.rate)
    constraints = parse_constraints(args.constraint)
    lag = None
    if args.attitude_lag is not None:
        lag = number("--attitude-lag", args.attitude_lag)
        if lag < 0:
            raise UsageError(f"--attitude-lag must be >= 0 (s), got {args.attitude_lag!r}")
    missions = tuple(m.strip() for m in args.missions.split(",") if m.strip())
    if not missions:
        raise UsageError("--missions needs at least one scenario")
    from quadsym.sim.trajectories import SCENARIOS

    for mission in missions:
        if mission not in SCENARIOS or mission == "hover":
            raise UsageError(f"--missions: unknown mission {mission!r} (allowed: "
                             f"{', '.join(s for s in SCENARIOS if s != 'hover')})")
    if args.interval_samples < 0:
        raise UsageError(f"--interval-samples must be >= 0, got {args.interval_samples}")
    if args.out is not None:
        from quadsym.tune.outputs import TUNE_FILES
        from quadsym.verify.certificate import CERTIFICATE_FILES

        check_out(args.out, TUNE_FILES + CERTIFICATE_FILES, args.force)
    from quadsym.tune.outputs import result_dict, summary_lines, write_tune
    from quadsym.tune.search import NoFeasibleDesign, tune

    try:
        result = tune(design, rate=rate, objective=args.objective, constraints=constraints, inner=lag,
                      missions=missions, groups=args.groups, fly_certificate=not args.no_flights,
                      point_estimate=args.point_estimate, interval_samples=args.interval_samples,
                      interval_seed=args.interval_seed)
    except NoFeasibleDesign as exc:
        message = " ".join(str(exc).split())
        print(f"quadsym tune: no feasible design: binding constraint {exc.constraint}: {message}", file=sys.stderr)
        if args.json:
            print(json.dumps({"passed": False, "binding": exc.constraint, "message": message}))
        return 1
    paths = {}
    if args.out is not None:
        paths = write_staged(args.out, args.force, lambda directory: write_tune(result, directory, args.force))
    if args.json:
        print(json.dumps({"passed": result.certificate.passed, **result_dict(result), "paths": paths}))
    else:
        for line in summary_lines(result):
            print(line)
        for path in paths.values():
            print(f"wrote {path}")
    return 0 if result.certificate.passed else 1


COMMAND = Subcommand("tune", "find the best wn, zeta, lambda per axis that keeps the certificate (exit 1 if none)",
                     _arguments, _run)
