"""The gains table that ``quadsym gains`` prints and the report quotes."""

__all__ = ["format_roots", "gains_table"]


def format_roots(roots):
    """Real roots as numbers, each complex pair once as re±imj.

    Parameters
    ----------
    roots : sequence of complex
        Roots (1/s).

    Returns
    -------
    str
        Comma-separated, 4 decimals.
    """
    out = []
    for z in roots:
        if abs(z.imag) < 1e-12:
            out.append(f"{z.real:.4f}")
        elif z.imag > 0:
            out.append(f"{z.real:.4f}±{z.imag:.4f}j")
    return ", ".join(out)


def gains_table(gains):
    """The human-readable gains table `quadsym gains` prints.

    Parameters
    ----------
    gains : DesignGains
        Gains of a design (:func:`quadsym.design_gains`).

    Returns
    -------
    str
        The table, lines separated by newlines, without a final newline.
    """
    vehicle = gains.design.vehicle
    lines = [
        f"design {gains.design.name}: m = {vehicle.mass:g} kg, g = {vehicle.gravity:g} m/s^2",
        f"{'axis':<5}{'wn':>7}{'zeta':>7}{'lam':>7}{'Kr':>9}{'Ki':>9}{'P':>9}{'I':>9}{'D':>9}   closed-loop roots",
    ]
    for axis, g in gains.axes.items():
        lines.append(
            f"{axis:<5}{g.natural_frequency:>7.3f}{g.damping_ratio:>7.3f}{g.lam:>7.3f}"
            f"{g.kr:>9.4f}{g.ki:>9.4f}{g.p:>9.4f}{g.i:>9.4f}{g.d:>9.4f}   {format_roots(g.roots)}"
        )
    lines += [
        "units: wn rad/s, lam 1/s, Kr kg/s, Ki kg/s^2 (eq. 15); P rad/m, I rad/(m s), D rad s/m on x, y",
        "       (eq. 29; on z the same gains act on mu_d/(m g)); roots 1/s of s^3 + gD s^2 + gP s + gI",
        "       = (s + lam)(s^2 + 2 zeta wn s + wn^2)",
    ]
    return "\n".join(lines)


