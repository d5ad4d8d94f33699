"""The laws: the paper's equations written once for any backend (CasADi SX, SymPy), the model
(1)-(6), the backstepping law (7)-(20), the PID (26)-(38), rotors, mixers and the attitude loop
(39)-(45).

May import ``quadsym.common`` and ``quadsym.design``.
"""
