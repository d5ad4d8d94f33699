"""The ``quadsym`` command: one module per subcommand, each defining its ``COMMAND`` (``quadsym.cli.subcommand``).

Top of the flow: may import every room of ``quadsym`` and ``quadsym.verify``.
Nothing below imports it. Argument parsing it shares with the ``python -m``
entry points lives in ``quadsym.common.parsing`` and ``quadsym.design.options``.
The ``gains`` path imports neither SymPy, python-control, matplotlib nor
CasADi, so that command starts fast.
"""
