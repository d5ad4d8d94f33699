"""C export: the Functions exported (parameters as run-time inputs), the generated and post-processed
CasADi C with its hand-written API, SIL runner and build files, and the C backend driven by ctypes.

May import ``quadsym.common``, ``quadsym.design``, ``quadsym.laws`` and ``quadsym.sim``.
"""
