"""``quadsym campaign``: fly a scenario thousands of times over an uncertain vehicle and disturbances;
success rate with its confidence interval, quantiles, worst flights; or re-fly one flight of a campaign.

Exit 2 with one line on stderr for bad input, and also when the flights cannot be flown: a local
batch that killed its worker again after its retries, a ``--scheduler`` that is not a Dask scheduler
or does not answer within ``--connect-timeout``, a scheduler lost, no Dask worker left for
``--worker-timeout`` (``quadsym.campaign.workers.CampaignFailure``); nothing is written then.
"""

import json
import sys

from quadsym.common.errors import ParameterError
from quadsym.common.files import check_out, write_staged
from quadsym.common.parsing import MAX_DURATION, UsageError, number, outer_rate
from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym campaign``."""
    from quadsym.sim.trajectories import SCENARIOS

    parser.add_argument("--flights", type=int, metavar="N", help="number of flights")
    parser.add_argument("--scenario", choices=SCENARIOS, default="figure8")
    parser.add_argument("--controller", choices=("pid", "backstepping"), default="pid")
    add_design_options(parser)
    parser.add_argument("--rate", default="100", metavar="HZ", help="outer controller rate (Hz), a divisor of 500")
    parser.add_argument("--duration", metavar="S", help="simulated time of each flight (s); default: whole mission")
    parser.add_argument("--uncertainty", metavar="FILE", help="distributions (TOML), see quadsym.campaign.uncertainty")
    parser.add_argument("--seed", type=int, default=0, help="seed of the campaign (flight k: SeedSequence(S).spawn)")
    parser.add_argument("--workers", type=int, metavar="W",
                        help="local processes (default and most: the cores this process may use)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="fly on a Dask distributed cluster (tcp://HOST:PORT, or tls://HOST:PORT); whoever reaches "
                             "the scheduler runs code on its workers: docs/dask-security.md")
    parser.add_argument("--scheduler-security", metavar="FILE",
                        help="TOML of ca_file, cert, key (PEM paths) for a tls:// scheduler; default: Dask's "
                             "configuration (DASK_DISTRIBUTED__COMM__TLS__*)")
    parser.add_argument("--connect-timeout", default="10", metavar="S",
                        help="seconds to reach the scheduler and hear its Dask handshake (s)")
    parser.add_argument("--worker-timeout", default="60", metavar="S",
                        help="seconds the Dask cluster may have no worker before the campaign fails (s)")
    parser.add_argument("--worst", type=int, default=5, metavar="K", help="worst flights re-flown and kept whole")
    parser.add_argument("--tilt-margin", default="0.0872664626", metavar="RAD",
                        help="margin over the tilt limit before a flight fails (rad, default 5 degrees)")
    parser.add_argument("--error-bound", default="1.0", metavar="M", help="position error of a fly-away (m)")
    parser.add_argument("--replay", metavar="DIR", help="re-fly a flight of the campaign written in DIR")
    parser.add_argument("--flight", type=int, metavar="K", help="with --replay: the flight to re-fly")
    parser.add_argument("--out", metavar="DIR", help="write the table, the summary and figures here")
    parser.add_argument("--force", action="store_true", help="overwrite existing output files")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _spec(args):
    """The campaign the options describe."""
    from quadsym.campaign.flights import CampaignSpec
    from quadsym.campaign.uncertainty import DEFAULT_UNCERTAINTY, load_uncertainty
    from quadsym.missions.mission import TRACK_START

    if args.flights is None:
        raise UsageError("--flights N is required (or --replay DIR --flight K)")
    if args.flights < 1:
        raise ParameterError("--flights", args.flights, "an integer >= 1")
    if args.seed < 0:
        raise ParameterError("--seed", args.seed, "an integer >= 0")
    duration = None if args.duration is None else number("--duration", args.duration)
    if duration is not None and not TRACK_START <= duration <= MAX_DURATION:
        raise ParameterError("--duration", duration, f"from {TRACK_START:g} s to {MAX_DURATION:g} s")
    margin = number("--tilt-margin", args.tilt_margin)
    bound = number("--error-bound", args.error_bound)
    for option, value, unit in (("--tilt-margin", margin, "rad"), ("--error-bound", bound, "m")):
        if value <= 0:
            raise ParameterError(option, value, f"a number > 0 ({unit})")
    uncertainty = DEFAULT_UNCERTAINTY if args.uncertainty is None else load_uncertainty(args.uncertainty)
    return CampaignSpec(design_from_args(args), args.flights, args.scenario, args.controller, args.seed, uncertainty,
                        outer_rate(args.rate), duration, tilt_margin=margin, error_bound=bound)


def _replay(args):
    """Re-fly flight ``--flight`` of the campaign in ``--replay``; exit 1 if it differs from its record."""
    from quadsym.campaign.files import read_campaign
    from quadsym.campaign.flights import fly_flight, same_record

    if args.flight is None:
        raise UsageError("--replay DIR needs --flight K")
    if args.flights is not None:
        raise UsageError("--replay re-flies a flight of an existing campaign: drop --flights")
    spec, records = read_campaign(args.replay)
    if not 0 <= args.flight < len(records):
        raise ParameterError("--flight", args.flight, f"an index from 0 to {len(records) - 1}")
    if args.out is not None:
        from quadsym.outputs.flight_files import flight_files

        names = [p.name for p in flight_files(".", spec.scenario, spec.controller).values()]
        check_out(args.out, names, args.force)
    record, result = fly_flight(spec, args.flight, keep=True)
    matches = same_record(record, records[args.flight])
    paths = {}
    if args.out is not None and result is not None:
        from quadsym.outputs.flight_files import write_flight

        paths = write_staged(args.out, args.force,
                             lambda d: write_flight(result, d, spec.scenario, spec.controller))
    if args.json:
        print(json.dumps({"flight": args.flight, "matches_record": matches, "record": _plain(record),
                          "paths": paths}))
    else:
        print(f"flight {args.flight} of {args.replay}: {'matches' if matches else 'DIFFERS FROM'} its record")
        for key in ("seed", "failure", "err_percent", "max_error_m", "max_tilt_rad", "landing_error_m"):
            print(f"  {key:<16} {record[key]}")
        for path in paths.values():
            print(f"  wrote {path}")
    return 0 if matches else 1


def _plain(value):
    import math

    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _run(args):
    """Fly the campaign; print its summary (or one JSON object) and write its files."""
    if args.replay is not None:
        return _replay(args)
    if args.flight is not None:
        raise UsageError("--flight K goes with --replay DIR")
    from quadsym.campaign.run import check_memory, run_campaign, usable_cores

    if args.flights is not None:
        check_memory(args.flights, "--flights")  # before the design or the loop is built
    spec = _spec(args)
    workers = usable_cores() if args.workers is None else args.workers
    if workers < 1:
        raise ParameterError("--workers", workers, "an integer >= 1")
    if args.worst < 0:
        raise ParameterError("--worst", args.worst, "an integer >= 0")
    timeouts = {}
    if args.scheduler is not None:
        import logging

        from quadsym.campaign.cluster import check_scheduler

        check_scheduler(args.scheduler, args.scheduler_security)
        for option in ("--connect-timeout", "--worker-timeout"):
            value = number(option, getattr(args, option[2:].replace("-", "_")))
            if not 0 < value <= 86400:
                raise ParameterError(option, value, "a number of seconds > 0, at most 86400")
            timeouts[option[2:].replace("-", "_")] = value
        logging.getLogger("distributed").setLevel(logging.CRITICAL)  # its warnings would break the one-line errors
    elif args.scheduler_security is not None:
        raise UsageError("--scheduler-security FILE goes with --scheduler tls://HOST:PORT")
    if args.out is not None:
        from quadsym.campaign.files import CAMPAIGN_FILES

        check_out(args.out, CAMPAIGN_FILES, args.force)

    bar = None
    if not args.json and sys.stderr.isatty():
        try:
            from tqdm import tqdm

            bar = tqdm(total=spec.flights, unit="flight", file=sys.stderr)
        except ImportError:
            pass
    try:
        result = run_campaign(spec, workers=workers, scheduler=args.scheduler, keep_worst=args.worst,
                              progress=bar.update if bar is not None else None, security=args.scheduler_security,
                              **timeouts)
    finally:
        if bar is not None:
            bar.close()
    paths = {}
    if args.out is not None:
        from quadsym.campaign.files import write_campaign

        paths = write_staged(args.out, args.force, lambda d: write_campaign(result, d))
    s = result.summary
    sim_seconds = sum(r["sim_time_s"] for r in result.records if r["sim_time_s"] == r["sim_time_s"])  # not NaN
    report = {**s, "wall_time_s": result.wall_time_s, "workers": result.workers,
              "workers_requested": result.workers_requested,
              "flights_per_s": spec.flights / result.wall_time_s,
              "real_time_factor": sim_seconds / result.wall_time_s, "paths": paths}
    if args.json:
        print(json.dumps(_plain(report)))
    else:
        low, high = s["clopper_pearson"]
        print(f"{spec.flights} flights of {spec.scenario} with {spec.controller}, design {spec.design.name}, "
              f"seed {spec.seed}")
        print(f"  success          {s['successes']}/{s['flights']} = {100 * s['success_rate']:.2f} % "
              f"(95 % Clopper-Pearson {100 * low:.2f}-{100 * high:.2f} %, one-sided >= {100 * s['lower_bound']:.2f} %)")
        if s["failures"]:
            print("  failures         " + ", ".join(f"{k} {v}" for k, v in s["failures"].items()))
        for name, q in s["metrics"].items():
            if q["count"]:
                print(f"  {name:<16} median {q['q50']:.4g}, 95 % {q['q95']:.4g}, max {q['max']:.4g} {q['unit']}")
        worst = ", ".join(f"{w['flight']} ({w['failure']}, {w['max_error_m']:.3g} m)" for w in s["worst"][:5])
        print(f"  worst flights    {worst}")
        print(f"  throughput       {report['flights_per_s']:.2f} flights/s, real-time factor "
              f"{report['real_time_factor']:.0f} on {result.workers} worker(s)")
        for path in paths.values():
            print(f"  wrote {path}")
    return 0


COMMAND = Subcommand("campaign", "fly a scenario many times over an uncertain vehicle: success rate, quantiles, "
                                 "worst flights", _arguments, _run)
