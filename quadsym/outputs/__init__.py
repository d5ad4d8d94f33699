"""Outputs: figures (matplotlib's Figure API, no computing), flight files (CSV and figures) and the
gains table.

May import ``quadsym.common``, ``quadsym.design``, ``quadsym.laws``, ``quadsym.sim``,
``quadsym.linear`` and ``quadsym.export``.
"""
