"""``quadsym identify``: the closed-loop attitude response of a vehicle from its flight logs."""

import json

from quadsym.cli.subcommand import Subcommand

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
    parser.add_argument("--vehicle", metavar="FILE|NAME",
                        help="your vehicle: a design file with its [vehicle] (docs/design-file.md) or a preset name; "
                             "without it identified.toml falls back to the ardrone2 preset, with a warning")
    parser.add_argument("--mass", metavar="KG", help="the vehicle's mass (kg), over the file's or preset's")
    parser.add_argument("--out", metavar="DIR", help="write identified.toml, identify.json, figures and report.md")
    parser.add_argument("--force", action="store_true", help="replace quadsym's own files in --out")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run(args):
    """Identify each axis; print the models (or one JSON object) and write the outputs."""
    from quadsym.identify.command import identify, summary, write_outputs

    if args.out is not None:  # before the work: a file, a dangling link, a read-only folder, a clash
        from quadsym.common.files import check_out
        from quadsym.identify.command import output_names

        axes = [a.strip() for a in args.axis.split(",") if a.strip() in ("roll", "pitch")]
        check_out(args.out, output_names(axes), args.force)
    import sys

    from quadsym.common.parsing import positive_number
    from quadsym.design.airframe import derived_notes
    from quadsym.identify.command import choose_vehicle

    # an unknown vehicle or a bad design file is refused before the work
    choice = choose_vehicle(args.vehicle, positive_number("--mass", args.mass, "kg"))
    result = identify(args.paths, axes=args.axis, model=args.model, window_s=args.window)
    written = str(write_outputs(result, args.out, force=args.force, vehicle=choice)) if args.out else None
    derived = derived_notes(choice.design.vehicle)
    if choice.fallback and written:
        print(f"WARNING: {choice.warning()}", file=sys.stderr)
    if args.json:
        vehicle = {**choice.design.vehicle.to_dict(), "preset": choice.preset, "design_file": choice.path,
                   "fallback": choice.fallback, "derived": derived}
        print(json.dumps({**result.to_json(), "vehicle": vehicle, "out": written}))
    else:
        print(summary(result))
        if derived:
            print(f"vehicle {choice.design.vehicle.name}: values derived from the airframe")
            print("\n".join(f"  {key}: {text}" for key, text in derived.items()))
        if written:
            print(f"wrote {written}")
    return 0


COMMAND = Subcommand("identify", "fit the closed-loop attitude response (setpoint -> angle) of flight logs",
                     _arguments, _run)
