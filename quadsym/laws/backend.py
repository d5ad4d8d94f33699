"""The two symbolic backends the equations are written for: CasADi SX and SymPy.

An ops object offers the few operations :mod:`quadsym.laws.equations` uses. Each
backend is imported only when its ops are asked for, so importing quadsym
costs neither.
"""

from types import SimpleNamespace

__all__ = ["casadi_ops", "sympy_ops", "LAW_DOCS"]

#: Parameters that the backend-neutral equations document alike (``quadsym.common.docs``).
LAW_DOCS = {
    "ops": """ops : SimpleNamespace
    Backend operations, :func:`quadsym.laws.backend.casadi_ops` or
    :func:`quadsym.laws.backend.sympy_ops`.""",
    "eta": """eta : sequence of 3 scalars
    Euler angles (phi, theta, psi) (rad).""",
    "thrust": """thrust : scalar
    Total thrust mu (N).""",
    "mass": """mass : scalar
    Mass m (kg).""",
    "gravity": """gravity : scalar
    Gravitational acceleration g (m/s^2).""",
    "angles": """phi, theta : scalar
    Roll and pitch angles (rad).""",
    "e": """e : sequence of 3 scalars
    Position error xi_d - xi (m).""",
    "e_dot": """e_dot : sequence of 3 scalars
    Velocity error (m/s).""",
}


def _ops(name, module, **special):
    """The operations both backends spell alike (``module.sin`` ...), and ``special``."""
    return SimpleNamespace(name=name, sin=module.sin, cos=module.cos, atan2=module.atan2, sqrt=module.sqrt, **special)


def casadi_ops():
    """Operations on ``casadi.SX``.

    Returns
    -------
    types.SimpleNamespace
        ``name`` ("casadi") and ``sin``, ``cos``, ``atan2``, ``sqrt``,
        ``fmax``, ``fmin``, ``if_else(c, a, b)``, ``matrix(rows)``,
        ``column(items)``, ``cross(a, b)`` on ``casadi.SX``.
    """
    import casadi as ca

    return _ops(
        "casadi",
        ca,
        fmax=ca.fmax,
        fmin=ca.fmin,
        if_else=lambda c, a, b: ca.if_else(c, a, b),
        matrix=lambda rows: ca.vertcat(*[ca.horzcat(*row) for row in rows]),
        column=lambda items: ca.vertcat(*items),
        cross=ca.cross,
    )


def sympy_ops():
    """Operations on SymPy expressions and ``Matrix``.

    Returns
    -------
    types.SimpleNamespace
        The same names as :func:`casadi_ops` (``name`` is "sympy"); ``fmax``
        and ``fmin`` are ``Max`` and ``Min``, ``if_else`` a ``Piecewise``.
    """
    import sympy as sp

    return _ops(
        "sympy",
        sp,
        fmax=sp.Max,
        fmin=sp.Min,
        if_else=lambda c, a, b: sp.Piecewise((a, c), (b, True)),
        matrix=sp.Matrix,
        column=lambda items: sp.Matrix(list(items)),
        cross=lambda a, b: a.cross(b),
    )
