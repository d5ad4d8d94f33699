"""Design tuning (issue #14): the best wn, zeta, lambda per axis that keeps the verification certificate.

:func:`tune` searches with CasADi (IPOPT) what is smooth, validates by the
missions flown and by :func:`quadsym.verify.certificate.certify`, and backs off
until the certificate passes. :func:`claim_values` maps a design to the value
of every constraint; :mod:`quadsym.tune.inner` holds the inner-loop models
(builtin, an attitude lag, or an identified one).

Rank 9 (beside ``report``): may import every room below, ``quadsym.verify``
included; casadi, scipy, control and matplotlib only inside functions.
"""

from .claims import claim_values
from .constraints import CONSTRAINTS, parse_constraints
from .search import NoFeasibleDesign, TuneResult, tune

__all__ = ["tune", "TuneResult", "NoFeasibleDesign", "claim_values", "CONSTRAINTS", "parse_constraints"]
