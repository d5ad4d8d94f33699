"""Which printed equations a cross-reference should name: the Section-4 PID cited in Sec. 7.3.

Sec. 7.3 says the Section-4 law calls "functions (36), (37)"; (36) is the gain assumption
K_i = c3 I and (37) gives theta_d alone. The law that produces the attitude commands is the pair
whose left-hand sides are theta_d and phi_d: (37) and (38), as Sec. 4 itself says twice ("the final
PID gains in equations (37) and (38)").
"""

from quadsym.derivations.paper import EQUATIONS_SEC4

__all__ = ["attitude_command_equations"]


def attitude_command_equations(equations=None):
    """The labels of the equations that define an attitude command (theta_d or phi_d).

    Parameters
    ----------
    equations : dict, optional
        Label -> "lhs = rhs" in plain text (default :data:`quadsym.derivations.paper.EQUATIONS_SEC4`).

    Returns
    -------
    dict
        Command name ("theta_d", "phi_d") -> label, read from each equation's left-hand side.
    """
    equations = EQUATIONS_SEC4 if equations is None else equations
    found = {}
    for label, text in equations.items():
        lhs = text.split("=", 1)[0].strip()
        if lhs in ("theta_d", "phi_d"):
            found[lhs] = label
    return found
