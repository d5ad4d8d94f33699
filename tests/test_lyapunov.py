"""The Lyapunov function (46)-(51): derivative, definiteness, and what it assumes."""

import sympy as sp

from quadsym.derivations import lyapunov as slyap


def test_lyapunov_derivative_closed_form():
    """Along the corrected (12), L_dot = -r^T (P1 K_r/m) r - r^T P1 F~_d/m, with P2 = P1 K_i/m."""
    d = slyap.lyapunov_derivative()
    assert d["difference"] == 0
    assert d["P2"].is_symmetric()


def test_lyapunov_derivative_is_only_semidefinite():
    """L_dot = 0 on r = 0 with rho != 0, where L > 0: negative semi-definite, not definite (51)."""
    d = slyap.lyapunov_derivative()
    on_surface = {**{v: 0 for v in d["r"]}, **{v: 0 for v in d["force_error"]}}
    assert sp.simplify(d["L_dot"].subs(on_surface)) == 0
    point = {**on_surface, **dict(zip(d["rho"], [1, 0, 0]))}
    assert d["L"].subs(point).is_positive


def test_lasalle_invariant_set_is_origin():
    """r = 0 for all t forces r_dot = 0, so K_i rho = 0 by (12): rho = 0. LaSalle gives asymptotic stability."""
    d = slyap.lyapunov_derivative()
    on_surface = {**{v: 0 for v in d["r"]}, **{v: 0 for v in d["force_error"]}}
    r_dot = d["r_dot"].subs(on_surface)
    assert sp.solve(list(r_dot), list(d["rho"]), dict=True) == [{v: 0 for v in d["rho"]}]


def test_general_p1_breaks_cancellation():
    """For a symmetric but non-diagonal P1, P2 = P1 K_i/m is not symmetric and the cross terms stay."""
    d = slyap.lyapunov_derivative(general_p1=True)
    assert d["difference"] != 0
    assert not d["P2"].is_symmetric()


def test_lyapunov_decreases_at_random_points(rng):
    """With F~_d = 0 and positive gains, L_dot <= 0 everywhere; < 0 off r = 0."""
    d = slyap.lyapunov_derivative()
    args = sorted(d["L_dot"].free_symbols, key=str)
    rate = sp.lambdify(args, d["L_dot"].subs({v: 0 for v in d["force_error"]}))
    for _ in range(500):
        values = {str(a): (rng.uniform(0.01, 5) if (a.is_positive) else rng.normal(scale=2)) for a in args}
        assert rate(**values) <= 1e-12
