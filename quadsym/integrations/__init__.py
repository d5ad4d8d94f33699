"""quadsym in other simulators and stacks: :mod:`quadsym.integrations.rotorpy` (RotorPy 3).

May import common … verify (rank 9, the rank of ``report``); the simulators themselves (rotorpy, an
optional extra) only inside functions.
"""
