"""The two symbolic backends the equations are written for: CasADi SX and SymPy.

An ops object offers the few operations :mod:`quadsym.laws.equations` uses. Each
backend is imported only when its ops are asked for, so importing quadsym
costs neither.
"""

from types import SimpleNamespace

__all__ = ["casadi_ops", "sympy_ops"]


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

    return SimpleNamespace(
        name="casadi",
        sin=ca.sin,
        cos=ca.cos,
        atan2=ca.atan2,
        sqrt=ca.sqrt,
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

    return SimpleNamespace(
        name="sympy",
        sin=sp.sin,
        cos=sp.cos,
        atan2=sp.atan2,
        sqrt=sp.sqrt,
        fmax=sp.Max,
        fmin=sp.Min,
        if_else=lambda c, a, b: sp.Piecewise((a, c), (b, True)),
        matrix=sp.Matrix,
        column=lambda items: sp.Matrix(list(items)),
        cross=lambda a, b: a.cross(b),
    )
