"""Write a simulated flight to disk: CSV time series and figures, never over a user's files without force."""

from pathlib import Path

import numpy as np

from quadsym.common.errors import OutputExistsError

__all__ = ["OutputExistsError", "CSV_COLUMNS", "flight_files", "write_flight"]

CSV_COLUMNS = (
    ["t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r", "omega1", "omega2", "omega3",
     "omega4", "x_d", "y_d", "z_d", "vx_d", "vy_d", "vz_d", "ax_d", "ay_d", "az_d", "phi_d", "theta_d", "psi_d",
     "mu_d", "w_d_dot", "mode"]
)


def flight_files(out, scenario, controller):
    """The files a flight writes into ``out``: csv, 3-D figure, x/y/z figure.

    Parameters
    ----------
    out : str or os.PathLike
        Output directory (not touched here).
    scenario, controller : str
        Scenario and controller names; the file stem is ``{scenario}_{controller}``.

    Returns
    -------
    dict
        ``csv``, ``path_3d``, ``xyz`` -> :class:`pathlib.Path`.
    """
    out = Path(out)
    stem = f"{scenario}_{controller}"
    return {"csv": out / f"{stem}.csv", "path_3d": out / f"{stem}_path3d.png", "xyz": out / f"{stem}_xyz.png"}


def write_flight(result, out, scenario, controller, force=False):
    """Write CSV and figures of ``result`` into directory ``out``.

    Parameters
    ----------
    result : SimulationResult
        The flight: times, states, references, commands, modes.
    out : str or os.PathLike
        Directory (created if missing).
    scenario, controller : str
        Used in file names and titles.
    force : bool
        Overwrite existing files of the same names. Without it an existing
        file raises :class:`OutputExistsError` and nothing is written.

    Returns
    -------
    dict
        name -> path written.

    Raises
    ------
    OutputExistsError
        If a file exists and ``force`` is false, or ``out`` cannot be created.
    """
    from quadsym.outputs.plots import flight_plots

    files = flight_files(out, scenario, controller)
    existing = [str(p) for p in files.values() if p.exists()]
    if existing and not force:
        raise OutputExistsError(f"--out: {existing[0]} exists (use --force to overwrite)")
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputExistsError(f"--out: cannot create {str(out)!r}: {exc.strerror}") from None
    data = np.hstack([result.t[:, None], result.state, result.reference, result.command])
    lines = [",".join(CSV_COLUMNS)]
    for row, mode in zip(data, result.mode):
        lines.append(",".join(f"{v:.9g}" for v in row) + f",{mode}")
    files["csv"].write_text("\n".join(lines) + "\n")
    flight_plots(result, f"{scenario}, {controller}", files["path_3d"], files["xyz"])
    return {k: str(v) for k, v in files.items()}
