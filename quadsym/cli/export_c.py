"""``quadsym export-c``: write a static, malloc-free C controller library with SIL and build files."""

import os
from pathlib import Path

from quadsym.common.errors import ParameterError
from quadsym.common.files import check_out
from quadsym.common.parsing import outer_rate
from quadsym.cli.subcommand import Subcommand
from quadsym.design.options import add_design_options, design_from_args

__all__ = ["COMMAND"]


def _arguments(parser):
    """The options of ``quadsym export-c``."""
    add_design_options(parser)
    parser.add_argument("--law", choices=("pid", "backstepping"), default="pid")
    parser.add_argument("--precision", choices=("double", "float"), default="double")
    parser.add_argument("--rate", default="100", metavar="HZ", help="outer controller rate (Hz), a divisor of 500")
    parser.add_argument("--out", metavar="DIR", required=True, help="directory to write (its export files must not exist, or --force)")
    parser.add_argument("--force", action="store_true", help="replace quadsym's own files in DIR (never others)")
    parser.add_argument("--prefix", default="quadsym", metavar="NAME",
                        help="name of every C symbol, macro and file (NAME_outer_step): exports with different "
                             "prefixes link into one binary (default quadsym)")


def _run(args):
    """Export the controller; print the files written."""
    design = design_from_args(args)
    rate = outer_rate(args.rate)
    check_out(args.out, where=Path(os.path.abspath(args.out)).parent)  # export_c stages beside DIR
    target, here = Path(args.out).resolve(), Path.cwd().resolve()
    if target == here or target in here.parents:  # never the folder we stand in, or one containing it
        raise ParameterError("--out", args.out, "a directory that does not contain the current directory")
    from quadsym.export.c_export import attitude_loop_statement, export_c

    files = export_c(design, args.out, law=args.law, precision=args.precision, force=args.force, rate=rate,
                     prefix=args.prefix)
    for path in files:
        print(path)
    print(attitude_loop_statement(design))  # which attitude loop the C carries (the design's [inner] or not)
    return 0


COMMAND = Subcommand("export-c", "write a static, malloc-free C controller library with SIL and build files", _arguments, _run)
