"""``quadsym verify``: verify a design and write its certificate (exit 1 if a claim fails)."""

import json

from quadsym.common.files import check_out, write_staged
from quadsym.common.parsing import UsageError, number, outer_rate
from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym verify``."""
    add_design_options(parser)
    parser.add_argument("--attitude-lag", default="0", metavar="TAU",
                        help="inner loop as a first-order lag of TAU s on each angle (default 0: ideal); "
                             "a design file's [inner] model replaces it")
    parser.add_argument("--rate", default="100", metavar="HZ", help="controller rate (Hz), a divisor of 500")
    parser.add_argument("--out", metavar="DIR", help="write certificate.md, certificate.json and figures here")
    parser.add_argument("--force", action="store_true", help="overwrite an existing certificate")
    parser.add_argument("--no-flights", action="store_true", help="skip the simulated flights (faster)")
    parser.add_argument("--campaign", type=int, default=0, metavar="N",
                        help="also claim >= 99 %% success with 95 %% confidence over N uncertain figure-8 flights "
                             "(299 without a failure pass)")
    parser.add_argument("--workers", type=int, default=1, metavar="W", help="local processes of --campaign")
    parser.add_argument("--point-estimate", action="store_true",
                        help="with an [inner] interval: certify the point estimate only (labelled so)")
    parser.add_argument("--interval-samples", type=int, default=8, metavar="N",
                        help="with an [inner] interval: Latin-hypercube models certified beside the nominal one and "
                             "the corners (default 8)")
    parser.add_argument("--interval-seed", type=int, default=0, metavar="S", help="seed of those samples (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _margins_line(a):
    """One axis' margins, or that an unstable loop has none (and why)."""
    if not a.get("stable", True):
        return f"{a['reason']}: no gain, phase or delay margin"
    return (f"gain margin {a['gain_margin_db']:.2f} dB, phase margin {a['phase_margin_deg']:.1f} deg, "
            f"delay margin {a['delay_margin_s']:.3f} s, crossover {a['crossover_rad_s']:.3f} rad/s")


def _run(args):
    """Certify the design; print the claims (or one JSON object) and write the certificate."""
    design = design_from_args(args)
    rate = outer_rate(args.rate)
    lag = number("--attitude-lag", args.attitude_lag)
    if lag < 0:
        raise UsageError(f"--attitude-lag must be >= 0 (s), got {args.attitude_lag!r}")
    if lag != 0 and not design.inner.builtin:
        raise UsageError(f"--attitude-lag must be 0 with a design whose [inner] model is {design.inner.kind!r} "
                         "(put the lag in the design file)")
    if args.campaign < 0:
        raise UsageError(f"--campaign must be a number of flights >= 0, got {args.campaign}")
    if args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.out is not None:
        from quadsym.verify.certificate import CERTIFICATE_FILES

        check_out(args.out, CERTIFICATE_FILES, args.force)
    from quadsym.verify.certificate import interval_line, write_certificate
    from quadsym.verify.interval import certify_design

    def show(c):  # each claim as soon as it is decided
        value = "none" if c.value != c.value else f"{c.value:.4g}"  # nan: no value (an unstable loop's margin)
        print(f"{'PASS' if c.passed else 'FAIL'}  {c.name}: {value} ({c.relation} {c.bound:.4g})", flush=True)

    if args.interval_samples < 0:
        raise UsageError(f"--interval-samples must be >= 0, got {args.interval_samples}")
    cert = certify_design(design, rate, lag, not args.no_flights, None if args.json else show, args.campaign,
                          args.workers, args.point_estimate, args.interval_samples, args.interval_seed)
    paths = {}
    if args.out is not None:
        paths = write_staged(args.out, args.force, lambda directory: write_certificate(cert, directory))
    report = cert.to_dict()
    if args.json:
        print(json.dumps({"passed": report["passed"], "inner": report["inner"],
                          "point_estimate": report["point_estimate"], "interval": report["interval"],
                          "claims": report["claims"], "margins": report["margins"], "paths": paths}))
    else:
        m = cert.margins
        print(f"inner loop: {cert.inner}")
        print(interval_line(cert))
        if not cert.point_estimate:
            for w in cert.interval["worst"]:
                if not w["passed_everywhere"]:
                    print(f"  fails at {', '.join(w['failed_at'])}: {w['claim']}")
        margins_of = "" if cert.point_estimate else " (nominal model)"
        print(f"margins{margins_of}: attitude lag {m['attitude_lag_s']:.3f} s, controller rate >= {m['min_rate_hz']:.1f} Hz, "
              f"mass error {m['mass_error_pct']:.1f} %")
        for axis, a in m["axes"].items():
            print(f"  {axis}: {_margins_line(a)}")
        for path in paths.values():
            print(f"wrote {path}")
        print("certificate:", "PASS" if cert.passed else "FAIL")
    return 0 if cert.passed else 1


COMMAND = Subcommand("verify", "verify a design and write its certificate (exit 1 if a claim fails)", _arguments, _run)
