"""The design options of every command (--vehicle/--design/--mass/--g/--wn/--zeta/--lam and every
vehicle field: --thrust-factor/--drag-factor/--max-rotor-speed/--motor-lag/--arm/--inertia) and the
Design they describe."""

from quadsym.common.errors import QuadsymError
from quadsym.common.parsing import ModuleParser, per_axis, positive_number

__all__ = ["add_design_options", "design_from_args", "DesignParser"]

#: The vehicle options beside --mass and --g: (option, metavar, help).
_VEHICLE_OPTIONS = (
    ("--thrust-factor", "N_S2", "rotor thrust factor t (N s^2)"),
    ("--drag-factor", "N_M_S2", "rotor drag factor d (N m s^2)"),
    ("--max-rotor-speed", "RAD/S", "largest rotor speed (rad/s)"),
    ("--motor-lag", "S", "first-order motor time constant (s), 0: none"),
    ("--arm", "M", "arm length l (m)"),
    ("--inertia", "I[,IYY,IZZ]", "principal moments Ixx,Iyy,Izz (kg m^2), one or three; a triangle-inequality "
                                  "excess up to 2 %% is accepted with a warning"),
)


def add_design_options(parser):
    """Add --vehicle/--design/--mass/--g/--wn/--zeta/--lam/--outer-from-inner and the vehicle options to an argparse parser.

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
    # the vehicle: every field (issue #12)
    for option, metavar, text in _VEHICLE_OPTIONS:
        parser.add_argument(option, metavar=metavar, help=text)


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
        "thrust_factor": positive_number("--thrust-factor", getattr(args, "thrust_factor", None), "N s^2"),
        "drag_factor": positive_number("--drag-factor", getattr(args, "drag_factor", None), "N m s^2"),
        "max_rotor_speed": positive_number("--max-rotor-speed", getattr(args, "max_rotor_speed", None), "rad/s"),
        "motor_time_constant": _lag(getattr(args, "motor_lag", None)),
        "arm_length": positive_number("--arm", getattr(args, "arm", None), "m"),
        "inertia": per_axis("--inertia", getattr(args, "inertia", None), "kg m^2"),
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
    from quadsym.design.params import check_physical, check_sampled

    check_physical(design)  # extreme values: one line before any numeric work (issue #23)
    if isinstance(getattr(args, "rate", None), str):  # the command's --rate: poles within its Nyquist limit
        from quadsym.common.parsing import outer_rate

        check_sampled(design, outer_rate(args.rate))
    return design




def _lag(text):
    """--motor-lag: a finite number >= 0 (s), or None."""
    from quadsym.common.parsing import UsageError, number

    if text is None:
        return None
    value = number("--motor-lag", text)
    if value < 0:
        raise UsageError(f"--motor-lag must be >= 0 (s), got {text}")
    return value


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
