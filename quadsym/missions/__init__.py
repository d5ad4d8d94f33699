"""Missions: a scenario flown from the ground as in the paper (take-off, hover, track, land), driven by
the flight-mode machine, with the CasADi loop or the exported C controller.

May import ``quadsym.common``, ``quadsym.design``, ``quadsym.laws``, ``quadsym.sim``, ``quadsym.linear``
and ``quadsym.export``.
"""
