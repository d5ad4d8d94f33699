"""Simulation: the 6-DOF plant, faults, the closed loop as one CasADi Function per outer period,
compiled runs, the flight-mode machine, trajectories, missions and their metrics.

May import ``quadsym.common``, ``quadsym.design`` and ``quadsym.laws``.
"""
