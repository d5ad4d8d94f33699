"""``quadsym gains``: PID gains and closed-loop roots of a design."""

import json

from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym gains``."""
    add_design_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run(args):
    """Print the gains table, or one JSON object."""
    from quadsym.design.gains import design_gains
    from quadsym.outputs.gains_text import gains_table

    from quadsym.design.airframe import derived_notes

    design = design_from_args(args)
    gains = design_gains(design)
    derived = derived_notes(design.vehicle)
    if args.json:
        print(json.dumps({**gains.to_dict(), **({"vehicle_derived": derived} if derived else {})}))
    else:
        if derived:  # values the design file's [vehicle] did not give: say where they come from
            print(f"vehicle {design.vehicle.name}: values derived from the airframe (docs/design-file.md)")
            print("\n".join(f"  {key}: {text}" for key, text in derived.items()) + "\n")
        print(gains_table(gains))
    return 0


COMMAND = Subcommand("gains", "PID gains and closed-loop roots of a design", _arguments, _run)
