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
    header = ("wn", "zeta", "lam", "Kr", "Ki", "P", "I", "D")
    widths = [7, 7, 7, 9, 9, 9, 9, 9]
    rows = []
    for axis, g in gains.axes.items():
        values = (g.natural_frequency, g.damping_ratio, g.lam, g.kr, g.ki, g.p, g.i, g.d)
        rows.append((axis, [f"{v:.3f}" if k < 3 else f"{v:.4f}" for k, v in enumerate(values)], format_roots(g.roots)))
    for _, cells, _ in rows:  # a column widens for a large value: at least one space between any two
        widths = [max(w, len(c) + 1) for w, c in zip(widths, cells)]
    lines = [
        f"design {gains.design.name}: m = {vehicle.mass:g} kg, g = {vehicle.gravity:g} m/s^2",
        f"{'axis':<5}" + "".join(f"{h:>{w}}" for h, w in zip(header, widths)) + "   closed-loop roots",
    ]
    for axis, cells, roots in rows:
        lines.append(f"{axis:<5}" + "".join(f"{c:>{w}}" for c, w in zip(cells, widths)) + f"   {roots}")
    lines += [
        "units: wn rad/s, lam 1/s, Kr kg/s, Ki kg/s^2 (eq. 15); P rad/m, I rad/(m s), D rad s/m on x, y",
        "       (eq. 29; on z the same gains act on mu_d/(m g)); roots 1/s of s^3 + gD s^2 + gP s + gI",
        "       = (s + lam)(s^2 + 2 zeta wn s + wn^2)",
    ]
    return "\n".join(lines)


