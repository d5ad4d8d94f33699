"""``quadsym identify``: the closed-loop attitude response of a vehicle from its flight logs."""

import json

from quadsym.cli.subcommand import Subcommand
from quadsym.common.errors import OutputExistsError, ParameterError

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym identify``."""
    parser.add_argument("paths", nargs="+", metavar="PATH",
                        help="PX4 .ulg, ulog2csv CSVs (or their folder), or a CSV with t, roll_sp, roll, pitch_sp, pitch")
    parser.add_argument("--axis", default="roll,pitch", metavar="AXES", help="roll, pitch or roll,pitch (default both)")
    parser.add_argument("--model", choices=("second-order", "first-order"), default="second-order",
                        help="setpoint -> angle model with gain and dead time (default second-order)")
    parser.add_argument("--window", type=float, default=30.0, metavar="S",
                        help="length of the overlapping windows fitted for the interval (s, default 30)")
    parser.add_argument("--vehicle", default="ardrone2", metavar="NAME",
                        help="preset whose vehicle and outer design identified.toml starts from (default ardrone2)")
    parser.add_argument("--out", metavar="DIR", help="write identified.toml, identify.json, figures and report.md")
    parser.add_argument("--force", action="store_true", help="replace an existing --out")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run(args):
    """Identify each axis; print the models (or one JSON object) and write the outputs."""
    from pathlib import Path

    from quadsym.identify.command import identify, summary, write_outputs

    if args.out is not None:
        if not args.out:
            raise ParameterError("--out", args.out, "a directory name")
        if Path(args.out).exists() and not args.force:
            raise OutputExistsError(f"--out: {args.out} exists (use --force to replace it)")
    from quadsym.design.presets import preset

    preset(args.vehicle)  # an unknown vehicle is refused before the work
    result = identify(args.paths, axes=args.axis, model=args.model, window_s=args.window)
    written = str(write_outputs(result, args.out, force=args.force, vehicle=args.vehicle)) if args.out else None
    if args.json:
        print(json.dumps({**result.to_json(), "out": written}))
    else:
        print(summary(result))
        if written:
            print(f"wrote {written}")
    return 0


COMMAND = Subcommand("identify", "fit the closed-loop attitude response (setpoint -> angle) of flight logs",
                     _arguments, _run)
