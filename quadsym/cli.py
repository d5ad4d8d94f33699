"""The ``quadsym`` command line.

Bad input of any kind exits with code 2 and one line on stderr; no
traceback. This module imports neither SymPy, python-control nor matplotlib
(nor CasADi) on the ``gains`` path, so that command starts fast.
"""

import argparse
import json
import math
import sys
from pathlib import Path

from .errors import QuadsymError

__all__ = ["main", "add_design_options", "design_from_args", "gains_table"]


class UsageError(QuadsymError):
    """Bad command-line usage (unknown option, missing value, ...)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise UsageError(message)


def _number(option, text):
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{option} expects a number, got {text!r}") from None
    if not math.isfinite(value):
        raise UsageError(f"{option} must be a finite number, got {text!r}")
    return value


def _per_axis(option, text):
    """'1.26' -> [1.26]*3; '1.26,1.22,1.0' -> x, y, z; anything else is an error."""
    if text is None:
        return None
    parts = [part.strip() for part in text.split(",")]
    if len(parts) not in (1, 3):
        raise UsageError(f"{option} takes 1 value or 3 comma-separated values (x,y,z), got {len(parts)}")
    values = [_number(option, part) for part in parts]
    return values * 3 if len(values) == 1 else values


def add_design_options(parser):
    """Add --vehicle/--design/--mass/--g/--wn/--zeta/--lam to an argparse parser."""
    from .presets import preset_names

    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--vehicle", metavar="NAME", help=f"embedded design: {', '.join(preset_names())} (default ardrone2)"
    )
    source.add_argument("--design", metavar="FILE", help="design file (TOML), see quadsym.designfile")
    parser.add_argument("--mass", metavar="KG", help="vehicle mass m (kg), overrides the vehicle's")
    parser.add_argument("--g", metavar="M/S2", help="gravity g (m/s^2), default 9.80665")
    parser.add_argument("--wn", metavar="W[,WY,WZ]", help="natural frequency wn (rad/s), one or x,y,z")
    parser.add_argument("--zeta", metavar="Z[,ZY,ZZ]", help="damping ratio zeta (> 0), one or x,y,z")
    parser.add_argument("--lam", metavar="L[,LY,LZ]", help="sliding weight lambda (1/s); default zeta*wn")


def design_from_args(args):
    """The Design that parsed design options describe (raises QuadsymError)."""
    from .designfile import load_design
    from .presets import preset

    design = load_design(args.design) if args.design else preset(args.vehicle or "ardrone2")
    mass = None if args.mass is None else _number("--mass", args.mass)
    gravity = None if args.g is None else _number("--g", args.g)
    overrides = {
        "mass": mass,
        "gravity": gravity,
        "wn": _per_axis("--wn", args.wn),
        "zeta": _per_axis("--zeta", args.zeta),
        "lam": _per_axis("--lam", args.lam),
    }
    if any(value is not None for value in overrides.values()):
        design = design.with_overrides(**overrides)
    return design


def _format_roots(roots):
    """Real roots as numbers, each complex pair once as re±imj."""
    out = []
    for z in roots:
        if abs(z.imag) < 1e-12:
            out.append(f"{z.real:.4f}")
        elif z.imag > 0:
            out.append(f"{z.real:.4f}±{z.imag:.4f}j")
    return ", ".join(out)


def gains_table(gains):
    """The human-readable gains table `quadsym gains` prints."""
    vehicle = gains.design.vehicle
    lines = [
        f"design {gains.design.name}: m = {vehicle.mass:g} kg, g = {vehicle.gravity:g} m/s^2",
        f"{'axis':<5}{'wn':>7}{'zeta':>7}{'lam':>7}{'Kr':>9}{'Ki':>9}{'P':>9}{'I':>9}{'D':>9}   closed-loop roots",
    ]
    for axis, g in gains.axes.items():
        lines.append(
            f"{axis:<5}{g.natural_frequency:>7.3f}{g.damping_ratio:>7.3f}{g.lam:>7.3f}"
            f"{g.kr:>9.4f}{g.ki:>9.4f}{g.p:>9.4f}{g.i:>9.4f}{g.d:>9.4f}   {_format_roots(g.roots)}"
        )
    lines += [
        "units: wn rad/s, lam 1/s, Kr kg/s, Ki kg/s^2 (eq. 15); P rad/m, I rad/(m s), D rad s/m on x, y",
        "       (eq. 29; on z the same gains act on mu_d/(m g)); roots 1/s of s^3 + gD s^2 + gP s + gI",
        "       = (s + lam)(s^2 + 2 zeta wn s + wn^2)",
    ]
    return "\n".join(lines)


def _cmd_gains(args):
    from .gains import design_gains

    gains = design_gains(design_from_args(args))
    if args.json:
        print(json.dumps(gains.to_dict()))
    else:
        print(gains_table(gains))
    return 0


def _cmd_simulate(args):
    from .flight_output import write_flight
    from .scenario_metrics import scenario_metrics
    from .simulation import simulate

    design = design_from_args(args)
    rate = _number("--rate", args.rate)
    duration = None if args.duration is None else _number("--duration", args.duration)
    noise = _number("--noise", args.noise)
    drop = _number("--drop-rate", args.drop_rate)
    options = dict(rate=rate, duration=duration, noise_std=noise, drop_rate=drop, seed=args.seed, mixer=args.mixer,
                   motor_lag=not args.no_motor_lag)
    result = simulate(design, args.scenario, args.controller, backend=args.backend, **options)
    metrics = scenario_metrics(result, args.scenario)
    if args.backend == "c":
        import numpy as np

        python = simulate(design, args.scenario, args.controller, backend="python", **options)
        metrics["max_abs_diff_vs_python"] = float(np.max(np.abs(result.state - python.state)))
    paths = write_flight(result, args.out, args.scenario, args.controller, args.force) if args.out else {}
    report = {
        "scenario": args.scenario,
        "controller": args.controller,
        **metrics,
        "sim_time_s": float(result.t[-1]),
        "wall_time_s": result.wall_time_s,
        "paths": paths,
    }
    if args.json:
        print(json.dumps(report))
    else:
        print(f"{args.scenario} with {args.controller}, design {design.name}, outer rate {rate:g} Hz")
        for key, value in report.items():
            if key not in ("scenario", "controller", "paths"):
                print(f"  {key:<18} {value if not isinstance(value, float) else f'{value:.6g}'}")
        for name, path in paths.items():
            print(f"  wrote {path}")
    return 0


def _cmd_verify(args):
    from .verify.certificate import certify, write_certificate

    design = design_from_args(args)
    rate = _number("--rate", args.rate)
    lag = _number("--attitude-lag", args.attitude_lag)
    if lag < 0:
        raise UsageError(f"--attitude-lag must be >= 0 (s), got {args.attitude_lag!r}")
    if args.out:
        from .flight_output import OutputExistsError
        from .verify.certificate import CERTIFICATE_FILES

        existing = [name for name in CERTIFICATE_FILES if (Path(args.out) / name).exists()]
        if existing and not args.force:
            raise OutputExistsError(f"--out: {Path(args.out) / existing[0]} exists (use --force to overwrite)")
    cert = certify(design, rate=rate, attitude_lag=lag, fly=not args.no_flights)
    paths = write_certificate(cert, args.out, force=args.force) if args.out else {}
    report = cert.to_dict()
    if args.json:
        print(json.dumps({"passed": report["passed"], "claims": report["claims"], "margins": report["margins"],
                          "paths": paths}))
    else:
        for c in cert.claims:
            print(f"{'PASS' if c.passed else 'FAIL'}  {c.name}: {c.value:.4g} ({c.relation} {c.bound:.4g})")
        m = cert.margins
        print(f"margins: attitude lag {m['attitude_lag_s']:.3f} s, controller rate >= {m['min_rate_hz']:.1f} Hz, "
              f"mass error {m['mass_error_pct']:.1f} %")
        for path in paths.values():
            print(f"wrote {path}")
        print("certificate:", "PASS" if cert.passed else "FAIL")
    return 0 if cert.passed else 1


def _cmd_export_c(args):
    from .export_c import export_c

    design = design_from_args(args)
    files = export_c(design, args.out, law=args.law, precision=args.precision, force=args.force,
                     rate=_number("--rate", args.rate))
    for path in files:
        print(path)
    return 0


def _build_parser():
    parser = _Parser(prog="quadsym", description="Backstepping-designed PID for quadrotors.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    gains = sub.add_parser("gains", help="PID gains and closed-loop roots of a design")
    add_design_options(gains)
    gains.add_argument("--json", action="store_true", help="print one JSON object")
    gains.set_defaults(run=_cmd_gains)

    from .trajectories import SCENARIOS

    sim = sub.add_parser("simulate", help="fly a scenario in closed loop (Sec. 8 in simulation)")
    sim.add_argument("--scenario", choices=SCENARIOS, default="figure8")
    sim.add_argument("--controller", choices=("pid", "backstepping"), default="pid")
    add_design_options(sim)
    sim.add_argument("--rate", default="100", metavar="HZ", help="outer controller rate (Hz), a divisor of 500")
    sim.add_argument("--duration", metavar="S", help="simulated time (s); default: whole mission")
    sim.add_argument("--noise", default="0", metavar="M", help="position noise standard deviation (m)")
    sim.add_argument("--drop-rate", default="0", metavar="P", help="probability of a lost position packet")
    sim.add_argument("--seed", type=int, default=0, help="seed of noise and packet loss")
    sim.add_argument("--mixer", choices=("exact", "linear"), default="exact")
    sim.add_argument("--no-motor-lag", action="store_true", help="rotors follow their commands instantly")
    sim.add_argument("--backend", choices=("python", "c"), default="python",
                     help="python: the CasADi loop; c: the exported C controller and vehicle model")
    sim.add_argument("--out", metavar="DIR", help="write CSV and PNG figures here")
    sim.add_argument("--force", action="store_true", help="overwrite existing output files")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.set_defaults(run=_cmd_simulate)

    ver = sub.add_parser("verify", help="verify a design and write its certificate (exit 1 if a claim fails)")
    add_design_options(ver)
    ver.add_argument("--attitude-lag", default="0", metavar="TAU",
                     help="inner loop as a first-order lag of TAU s on each angle (default 0: ideal)")
    ver.add_argument("--rate", default="100", metavar="HZ", help="controller rate (Hz), a divisor of 500")
    ver.add_argument("--out", metavar="DIR", help="write certificate.md, certificate.json and figures here")
    ver.add_argument("--force", action="store_true", help="overwrite an existing certificate")
    ver.add_argument("--no-flights", action="store_true", help="skip the simulated flights (faster)")
    ver.add_argument("--json", action="store_true", help="print one JSON object")
    ver.set_defaults(run=_cmd_verify)

    exp = sub.add_parser("export-c", help="write a static, malloc-free C controller library with SIL and build files")
    add_design_options(exp)
    exp.add_argument("--law", choices=("pid", "backstepping"), default="pid")
    exp.add_argument("--precision", choices=("double", "float"), default="double")
    exp.add_argument("--rate", default="100", metavar="HZ", help="outer controller rate (Hz), a divisor of 500")
    exp.add_argument("--out", metavar="DIR", required=True, help="directory to write (must be empty, or --force)")
    exp.add_argument("--force", action="store_true", help="replace a non-empty DIR")
    exp.set_defaults(run=_cmd_export_c)
    return parser


def main(argv=None):
    """Run the CLI; return the exit code (0 ok, 2 bad input)."""
    parser = _build_parser()
    command = "quadsym"
    try:
        args = parser.parse_args(argv)
        command = f"quadsym {args.command}"
        return args.run(args)
    except QuadsymError as exc:
        message = " ".join(str(exc).split())  # one line, whatever the message held
        print(f"{command}: error: {message}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
