"""The ``quadsym`` command line.

Bad input of any kind exits with code 2 and one line on stderr; no
traceback. This module imports neither SymPy, python-control nor matplotlib
(nor CasADi) on the ``gains`` path, so that command starts fast.
"""

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .errors import ParameterError, QuadsymError, _short_repr

__all__ = ["main", "add_design_options", "design_from_args", "gains_table", "ModuleParser"]


#: The fault cases of ``quadsym.fault_cases.FAULT_CASES`` (not imported here: `quadsym gains` starts fast).
_FAULT_NAMES = "packet_loss, sensor_noise, weak_rotor, heavy, light, gust, position_outage"

#: Inner (plant) rate of every command (Hz); --rate must divide it.
_INNER_RATE = 500.0
#: Longest --duration (s): an hour, beyond any micro-UAV battery; longer runs only exhaust memory.
_MAX_DURATION = 3600.0


class UsageError(QuadsymError):
    """Bad command-line usage (unknown option, missing value, ...)."""

    def __init__(self, message, prog=None):
        super().__init__(message)
        self.prog = prog


class ModuleParser(argparse.ArgumentParser):
    """The parser of the ``python -m quadsym.*`` entry points: a usage error is one line on stderr, exit 2.

    Parameters
    ----------
    *args, **kwargs
        As for :class:`argparse.ArgumentParser`.
    design_options : bool, optional
        Add the design options of ``quadsym gains`` (:func:`add_design_options`). Default False.
    """

    def __init__(self, *args, design_options=False, **kwargs):
        super().__init__(*args, **kwargs)
        if design_options:
            add_design_options(self)

    def fail(self, exc):
        """Report ``exc`` as one line on stderr; the exit code to return (2).

        Parameters
        ----------
        exc : Exception
            The error (a :class:`quadsym.QuadsymError`), its message on one line.

        Returns
        -------
        int
            2.
        """
        print(f"{self.prog}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2

    def error(self, message):
        """Print ``message`` as one line and exit 2.

        Parameters
        ----------
        message : str
            argparse's error text.
        """
        self.exit(2, f"{self.prog}: error: {' '.join(str(message).split())}\n")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise UsageError(message, prog=self.prog)


def _number(option, text):
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{option} expects a number, got {_short_repr(text)}") from None
    if not math.isfinite(value):
        raise UsageError(f"{option} must be a finite number, got {_short_repr(text)}")
    return value


def _positive_number(option, text, unit):
    """A finite number > 0 from ``text`` (None stays None); errors name ``option``."""
    from .params import _positive

    return None if text is None else _positive(option, _number(option, text), unit)


def _per_axis(option, text, unit=""):
    """'1.26' -> [1.26]*3; '1.26,1.22,1.0' -> x, y, z, each > 0; anything else is an error."""
    if text is None:
        return None
    parts = [part.strip() for part in text.split(",")]
    if len(parts) not in (1, 3):
        raise UsageError(f"{option} takes 1 value or 3 comma-separated values (x,y,z), got {len(parts)}")
    values = [_positive_number(option, part, unit) for part in parts]
    return values * 3 if len(values) == 1 else values


def _rate(text):
    """--rate: a divisor of the inner rate, at least 1 Hz (at most 500 inner steps per outer step)."""
    rate = _number("--rate", text)
    steps = _INNER_RATE / rate if rate > 0 else 0.0
    if not 1.0 <= rate <= _INNER_RATE or abs(steps - round(steps)) > 1e-9:
        raise ParameterError("--rate", rate, f"a divisor of the inner rate {_INNER_RATE:g} Hz, from 1 to "
                                             f"{_INNER_RATE:g} Hz")
    return rate


def _existing_ancestor(path):
    """``path`` itself or its nearest ancestor that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _check_out(out, names=(), force=False, where=None):
    """Fail before any work if directory ``out`` cannot take the files ``names``.

    ``where``: the directory the files are staged in before they are renamed
    into place (default: ``out`` itself, or its nearest existing ancestor).
    """
    from .flight_output import OutputExistsError

    if not out:  # "" would silently mean the current directory
        raise ParameterError("--out", out, "a directory name")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise OutputExistsError(f"--out: {out!r} exists and is not a directory")
    existing = [path / name for name in names if (path / name).exists()]
    if existing and not force:
        raise OutputExistsError(f"--out: {existing[0]} exists (use --force to overwrite)")
    anchor = _existing_ancestor(path if where is None else where)
    if not anchor.is_dir():
        raise OutputExistsError(f"--out: cannot create {out!r}: {str(anchor)!r} is not a directory")
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise OutputExistsError(f"--out: cannot write in {str(anchor)!r}: permission denied")


def _write_staged(out, force, write):
    """Write the files of ``write(directory)`` into ``out`` all at once, or nothing on failure.

    ``write`` writes into an empty staging directory (beside or inside ``out``,
    on the same file system) and returns ``{key: path}``; only when it is done
    are the files renamed into place. Returns ``{key: path in out}``.
    """
    import shutil
    import tempfile

    from .flight_output import OutputExistsError

    out = Path(out)
    staging = Path(tempfile.mkdtemp(prefix=".quadsym-", dir=out if out.is_dir() else _existing_ancestor(out)))
    try:
        payload = staging / "out"
        written = {key: Path(path).name for key, path in write(payload).items()}
        if out.is_dir():
            clash = [out / name for name in written.values() if (out / name).exists()]
            if clash and not force:
                raise OutputExistsError(f"--out: {clash[0]} exists (use --force to overwrite)")
            for name in written.values():
                os.replace(payload / name, out / name)
        else:
            out.parent.mkdir(parents=True, exist_ok=True)
            os.replace(payload, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return {key: str(out / name) for key, name in written.items()}


def add_design_options(parser):
    """Add --vehicle/--design/--mass/--g/--wn/--zeta/--lam to an argparse parser.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (or subcommand parser) to add the options to.
    """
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
    """The Design that parsed design options describe.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_design_options` (strings, as typed).

    Returns
    -------
    Design
        The preset or design file, with the options' overrides.

    Raises
    ------
    QuadsymError
        A bad option value, an unknown vehicle or a bad design file; the
        message names the option, key or file.
    """
    from .designfile import load_design
    from .presets import preset

    overrides = {
        "mass": _positive_number("--mass", args.mass, "kg"),
        "gravity": _positive_number("--g", args.g, "m/s^2"),
        "wn": _per_axis("--wn", args.wn, "rad/s"),
        "zeta": _per_axis("--zeta", args.zeta),
        "lam": _per_axis("--lam", args.lam, "1/s"),
    }
    if args.design is not None:
        design = load_design(args.design)
    else:
        design = preset("ardrone2" if args.vehicle is None else args.vehicle)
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
    """The human-readable gains table `quadsym gains` prints.

    Parameters
    ----------
    gains : DesignGains
        Gains of a design (:func:`quadsym.design_gains`).

    Returns
    -------
    str
        The table, lines separated by newlines, without a final newline.
    """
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
    from .flight_output import flight_files
    from .simulation import TRACK_START

    design = design_from_args(args)
    rate = _rate(args.rate)
    duration = None if args.duration is None else _number("--duration", args.duration)
    if duration is not None and not TRACK_START <= duration <= _MAX_DURATION:
        raise ParameterError("--duration", duration, f"from {TRACK_START:g} s (when the path starts) to "
                                                     f"{_MAX_DURATION:g} s")
    noise = _number("--noise", args.noise)  # its range, and --drop-rate's, simulate() checks
    drop = _number("--drop-rate", args.drop_rate)
    if args.seed < 0:
        raise ParameterError("--seed", args.seed, "an integer >= 0")
    if args.out is not None:
        names = [path.name for path in flight_files(".", args.scenario, args.controller).values()]
        _check_out(args.out, names, args.force)
    from .flight_output import write_flight
    from .scenario_metrics import scenario_metrics
    from .simulation import simulate

    options = dict(rate=rate, duration=duration, noise_std=noise, drop_rate=drop, seed=args.seed, mixer=args.mixer,
                   motor_lag=not args.no_motor_lag)
    if args.fault is not None:
        from .fault_cases import fault_case_kwargs

        try:
            fault = fault_case_kwargs(design, args.fault)
        except ParameterError:
            raise ParameterError("--fault", args.fault, "one of " + _FAULT_NAMES) from None
        clash = [("--noise", "noise_std"), ("--drop-rate", "drop_rate")]
        for option, key in clash:
            if key in fault and options[key] != 0:
                raise ParameterError(option, options[key], f"0 with --fault {args.fault} (it sets {key} itself)")
        options.update(fault)
    result = simulate(design, args.scenario, args.controller, backend=args.backend, **options)
    metrics = scenario_metrics(result, args.scenario)
    if args.backend == "c":
        import numpy as np

        python = simulate(design, args.scenario, args.controller, backend="python", **options)
        metrics["max_abs_diff_vs_python"] = float(np.max(np.abs(result.state - python.state)))
    paths = {}
    if args.out is not None:
        paths = _write_staged(args.out, args.force,
                              lambda directory: write_flight(result, directory, args.scenario, args.controller))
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
    design = design_from_args(args)
    rate = _rate(args.rate)
    lag = _number("--attitude-lag", args.attitude_lag)
    if lag < 0:
        raise UsageError(f"--attitude-lag must be >= 0 (s), got {args.attitude_lag!r}")
    if args.out is not None:
        from .verify.certificate import CERTIFICATE_FILES

        _check_out(args.out, CERTIFICATE_FILES, args.force)
    from .verify.certificate import certify, write_certificate

    cert = certify(design, rate=rate, attitude_lag=lag, fly=not args.no_flights)
    paths = {}
    if args.out is not None:
        paths = _write_staged(args.out, args.force, lambda directory: write_certificate(cert, directory))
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
    design = design_from_args(args)
    rate = _rate(args.rate)
    _check_out(args.out, where=Path(os.path.abspath(args.out)).parent)  # export_c stages beside DIR
    target, here = Path(args.out).resolve(), Path.cwd().resolve()
    if target == here or target in here.parents:  # export_c removes DIR before renaming the export into place
        raise ParameterError("--out", args.out, "a directory that does not contain the current directory")
    from .export_c import export_c

    files = export_c(design, args.out, law=args.law, precision=args.precision, force=args.force, rate=rate)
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
    sim.add_argument("--fault", metavar="NAME", help=f"fly with a fault case of quadsym.fault_cases: {_FAULT_NAMES}")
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
    """Run the CLI.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit code: 0 done, 1 a verification claim failed, 2 bad input (one
        line on stderr names what is wrong; nothing is written).
    """
    parser = _build_parser()
    command = "quadsym"
    try:
        args = parser.parse_args(argv)
        command = f"quadsym {args.command}"
        return args.run(args)
    except (QuadsymError, OSError) as exc:  # OSError: a file that cannot be read or written
        if isinstance(exc, BrokenPipeError):
            return 0
        message = " ".join(str(exc).split())  # one line, whatever the message held
        print(f"{getattr(exc, 'prog', None) or command}: error: {message}", file=sys.stderr)
        return 2
