"""Numeric parameter vectors of the two outer-loop laws, from a design."""

from quadsym.design.gains import design_gains

__all__ = ["DEFAULT_FZ_MIN_RATIO", "tracker_parameters"]

#: Smallest upward force the exact law asks for, as a fraction of m g (see
#: ``quadsym.laws.equations.inverse_kinematics``): a tenth of hover thrust keeps
#: the vehicle controllable while it sheds a downward demand.
DEFAULT_FZ_MIN_RATIO = 0.1


def tracker_parameters(design, law="backstepping", fz_min_ratio=DEFAULT_FZ_MIN_RATIO):
    """Numeric parameter inputs of a law's CasADi Function, from a design.

    Parameters
    ----------
    design : Design
        The vehicle and the per-axis design the gains come from.
    law : {"backstepping", "pid"}
        Which Function the parameters are for.
    fz_min_ratio : float, optional
        f_z floor of the exact law as a fraction of m g (dimensionless, > 0).

    Returns
    -------
    dict
        For "backstepping": m (kg), g (m/s^2), lam (1/s), kr (kg/s), ki
        (kg/s^2) per-axis lists and fz_min (N). For "pid": m, g and the
        per-axis p, i, d of eq. (29).

    Examples
    --------
    >>> from quadsym import backstepping_function, preset, tracker_parameters
    >>> params = tracker_parameters(preset("ardrone2"))
    >>> out = backstepping_function()(xi=[0, 0, 0], xi_dot=[0, 0, 0], xi_d=[0, 0, 0],
    ...     xi_dot_d=[0, 0, 0], xi_ddot_d=[0, 0, 0], rho=[0, 0, 0], psi_d=0, **params)
    >>> round(float(out["mu_d"]), 4)  # hover: m g
    4.1188
    """
    from quadsym.common.errors import ParameterError
    from quadsym.common.checks import positive as _positive

    ratio = _positive("fz_min_ratio", fz_min_ratio, "fraction of m g")
    gains = design_gains(design)
    vehicle = design.vehicle
    common = {"m": vehicle.mass, "g": vehicle.gravity}
    if law == "backstepping":
        return {
            **common,
            "lam": gains.vector("lam"),
            "kr": gains.vector("kr"),
            "ki": gains.vector("ki"),
            "fz_min": ratio * vehicle.mass * vehicle.gravity,
        }
    if law == "pid":
        return {**common, "p": gains.vector("p"), "i": gains.vector("i"), "d": gains.vector("d")}
    raise ParameterError("law", law, "'backstepping' or 'pid'")
