"""The design: vehicle and per-axis parameters (validated), presets, design files, the design options
of the commands, and the gain closed forms (15), (29).

May import ``quadsym.common``. Plain arithmetic: no CasADi, SymPy or python-control at import.
"""
