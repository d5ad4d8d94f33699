"""The design options of every command (--vehicle/--design/--mass/--g/--wn/--zeta/--lam) and the
Design they describe."""

from quadsym.common.errors import QuadsymError
from quadsym.common.parsing import ModuleParser, per_axis, positive_number

__all__ = ["add_design_options", "design_from_args", "DesignParser"]


def add_design_options(parser):
    """Add --vehicle/--design/--mass/--g/--wn/--zeta/--lam/--outer-from-inner to an argparse parser.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (or subcommand parser) to add the options to.
    """
    from quadsym.design.presets import preset_names

    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--vehicle", metavar="NAME", help=f"embedded design: {', '.join(preset_names())} (default ardrone2)"
    )
    source.add_argument("--design", metavar="FILE", help="design file (TOML), see quadsym.design.design_file")
    parser.add_argument("--mass", metavar="KG", help="vehicle mass m (kg), overrides the vehicle's")
    parser.add_argument("--g", metavar="M/S2", help="gravity g (m/s^2), default 9.80665")
    parser.add_argument("--wn", metavar="W[,WY,WZ]", help="natural frequency wn (rad/s), one or x,y,z")
    parser.add_argument("--zeta", metavar="Z[,ZY,ZZ]", help="damping ratio zeta (> 0), one or x,y,z")
    parser.add_argument("--lam", metavar="L[,LY,LZ]", help="sliding weight lambda (1/s); default zeta*wn")
    parser.add_argument("--outer-from-inner", action="store_true",
                        help="the paper's way: the design file's identified [inner] pitch/roll wn, zeta "
                             "become the outer x/y design (15)")


def design_from_args(args):
    """The Design that parsed design options describe.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_design_options` (strings, as typed).

    Returns
    -------
    Design
        The preset or design file; with ``--outer-from-inner`` its x and y
        design taken from the identified inner model
        (:meth:`~quadsym.design.params.Design.with_outer_from_inner`); then
        the options' overrides.

    Raises
    ------
    QuadsymError
        A bad option value, an unknown vehicle or a bad design file; the
        message names the option, key or file.
    """
    from quadsym.design.design_file import load_design
    from quadsym.design.presets import preset

    overrides = {
        "mass": positive_number("--mass", args.mass, "kg"),
        "gravity": positive_number("--g", args.g, "m/s^2"),
        "wn": per_axis("--wn", args.wn, "rad/s"),
        "zeta": per_axis("--zeta", args.zeta),
        "lam": per_axis("--lam", args.lam, "1/s"),
    }
    if args.design is not None:
        design = load_design(args.design)
    else:
        design = preset("ardrone2" if args.vehicle is None else args.vehicle)
    if getattr(args, "outer_from_inner", False):
        from quadsym.common.errors import ParameterError

        try:
            design = design.with_outer_from_inner()
        except ParameterError as exc:
            raise ParameterError("--outer-from-inner", exc.value, f"a design file whose {exc.parameter} is "
                                 f"{exc.allowed}") from None
    if any(value is not None for value in overrides.values()):
        design = design.with_overrides(**overrides)
    return design




class DesignParser(ModuleParser):
    """The parser of a ``python -m quadsym.*`` entry point that takes the design options.

    Parameters
    ----------
    *args, **kwargs
        As for :class:`quadsym.common.parsing.ModuleParser`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        add_design_options(self)

    def parse_design(self, argv):
        """Parse ``argv`` and build its design; a bad design is reported as one line.

        Parameters
        ----------
        argv : list of str or None
            Command-line arguments (default ``sys.argv[1:]``).

        Returns
        -------
        args : argparse.Namespace
            The parsed options.
        design : Design or None
            The design, or None when it was refused (the error is printed; exit 2).
        """
        args = self.parse_args(argv)
        try:
            return args, design_from_args(args)
        except QuadsymError as exc:
            self.fail(exc)
            return args, None
