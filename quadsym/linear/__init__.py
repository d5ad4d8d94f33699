"""Linear models: the complete loop linearised about hover, its frequency response, and the linear
outer-loop responses (python-control).

May import ``quadsym.common``, ``quadsym.design``, ``quadsym.laws`` and ``quadsym.sim``.
"""
