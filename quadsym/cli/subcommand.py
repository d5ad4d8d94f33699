"""What a subcommand of ``quadsym`` is: a name, a help line, its options and what it runs."""

from dataclasses import dataclass
from typing import Callable

__all__ = ["Subcommand"]


@dataclass(frozen=True)
class Subcommand:
    """One subcommand of ``quadsym``.

    Parameters
    ----------
    name : str
        What is typed after ``quadsym``.
    help : str
        One line for ``quadsym --help``.
    arguments : callable
        ``arguments(parser)`` adds the subcommand's options to its parser.
    run : callable
        ``run(args) -> int`` does the work and returns the exit code.
    """

    name: str
    help: str
    arguments: Callable
    run: Callable

    def add_to(self, sub):
        """Add this subcommand's parser to the subcommands ``sub``.

        Parameters
        ----------
        sub : argparse._SubParsersAction
            The subcommands of ``quadsym``.

        Returns
        -------
        argparse.ArgumentParser
            The subcommand's parser, its ``run`` set as default; every
            subcommand also takes ``--quiet`` (no progress on the terminal).
        """
        parser = sub.add_parser(self.name, help=self.help)
        self.arguments(parser)
        parser.add_argument("--quiet", action="store_true", help="no progress on the terminal")
        parser.set_defaults(run=self.run)
        return parser
