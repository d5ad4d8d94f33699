"""The ``quadsym`` command line: the parser of every subcommand, and one-line errors.

Bad input of any kind exits with code 2 and one line on stderr; no traceback.

Exit codes:

- 0: done;
- 1: ``quadsym verify``: a claim of the certificate failed;
- 2: bad input (one line on stderr names what is wrong; nothing is written);
- 3: ``quadsym simulate``: the flight failed (tilt beyond the limit, flip, ground strike,
  fly-away or rotor saturation, ``quadsym.sim.failures``); the metrics and files are still
  written, and ``--json`` has ``"failed": true`` and the ``"failures"``.
"""

import sys

from quadsym.cli import campaign, export_c, gains, identify, simulate, tune, verify
from quadsym.common import progress
from quadsym.common.errors import CompileError, QuadsymError
from quadsym.common.parsing import CommandParser

__all__ = ["main", "build_parser", "COMMANDS"]

#: The subcommands, in the order of the flow.
COMMANDS = tuple(module.COMMAND for module in (identify, gains, simulate, campaign, verify, tune, export_c))


def build_parser():
    """The parser of ``quadsym`` and its subcommands.

    Returns
    -------
    CommandParser
        The parser; each subcommand sets ``args.run``.
    """
    from quadsym.common.version import __version__

    parser = CommandParser(prog="quadsym", description="Backstepping-designed PID for quadrotors.")
    parser.add_argument("--version", action="version", version=f"quadsym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=CommandParser)
    sub.required = True
    for command in COMMANDS:
        command.add_to(sub)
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
        line on stderr names what is wrong; nothing is written), 3 a simulated
        flight failed (``quadsym.sim.failures``).
    """
    parser = build_parser()
    command = "quadsym"
    try:
        args = parser.parse_args(argv)
        command = f"quadsym {args.command}"
        progress.enable(progress.wanted(getattr(args, "json", False), args.quiet))
        return args.run(args)
    except CompileError as exc:  # an environment problem, not bad input: one line all the same
        print(f"{command}: error: {' '.join(str(exc).split()[:40])} (a C compiler `cc` is needed here: install gcc or "
              f"clang, or use --backend python)", file=sys.stderr)
        return 2
    except (QuadsymError, OSError) as exc:  # OSError: a file that cannot be read or written
        if isinstance(exc, BrokenPipeError):
            return 0
        message = " ".join(str(exc).split())  # one line, whatever the message held
        print(f"{getattr(exc, 'prog', None) or command}: error: {message}", file=sys.stderr)
        return 2
    finally:
        progress.enable(False)
