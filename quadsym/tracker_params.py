"""Numeric parameter vectors of the two outer-loop laws, from a design."""

from .gains import design_gains

__all__ = ["DEFAULT_FZ_MIN_RATIO", "tracker_parameters"]

#: Smallest upward force the exact law asks for, as a fraction of m g (see
#: ``quadsym.equations.inverse_kinematics``): a tenth of hover thrust keeps
#: the vehicle controllable while it sheds a downward demand.
DEFAULT_FZ_MIN_RATIO = 0.1


def tracker_parameters(design, fz_min_ratio=DEFAULT_FZ_MIN_RATIO):
    """Keyword arguments for the backstepping and PID CasADi Functions.

    Parameters
    ----------
    design : Design
    fz_min_ratio : float, optional
        f_z floor of the exact law as a fraction of m g (dimensionless, > 0).

    Returns
    -------
    dict
        m (kg), g (m/s^2), lam (1/s), kr (kg/s), ki (kg/s^2), p, i, d (per
        axis lists) and fz_min (N).
    """
    from .params import _positive

    ratio = _positive("fz_min_ratio", fz_min_ratio, "fraction of m g")
    gains = design_gains(design)
    vehicle = design.vehicle
    return {
        "m": vehicle.mass,
        "g": vehicle.gravity,
        "lam": gains.vector("lam"),
        "kr": gains.vector("kr"),
        "ki": gains.vector("ki"),
        "p": gains.vector("p"),
        "i": gains.vector("i"),
        "d": gains.vector("d"),
        "fz_min": ratio * vehicle.mass * vehicle.gravity,
    }
