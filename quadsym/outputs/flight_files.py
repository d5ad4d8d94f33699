"""Write a simulated flight to disk: CSV time series and figures, never over a user's files without force."""

from pathlib import Path

import numpy as np

from quadsym.common.errors import OutputExistsError

__all__ = ["OutputExistsError", "CSV_COLUMNS", "CSV_UNITS", "flight_files", "write_flight", "flight_provenance"]

CSV_COLUMNS = (
    ["t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r", "omega1", "omega2", "omega3",
     "omega4", "x_d", "y_d", "z_d", "vx_d", "vy_d", "vz_d", "ax_d", "ay_d", "az_d", "phi_d", "theta_d", "psi_d",
     "mu_d", "w_d_dot", "mode"]
)

#: Unit of each CSV column (the metadata file lists them).
CSV_UNITS = dict(zip(CSV_COLUMNS, ["s", "m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad", "rad/s", "rad/s",
                                   "rad/s", "rad/s", "rad/s", "rad/s", "rad/s", "m", "m", "m", "m/s", "m/s", "m/s",
                                   "m/s^2", "m/s^2", "m/s^2", "rad", "rad", "rad", "N", "m/s^2", "-"]))


def flight_provenance(design, config, **inputs):
    """Everything a flight depends on, as plain JSON: version, design and gains, loop, inputs.

    Parameters
    ----------
    design : Design
        The design flown.
    config : LoopConfig
        The loop flown (rates, mixer, motor lag, tilt limit, jumps, faults).
    **inputs
        The rest of what was asked for: scenario, controller, backend, noise, seed, fault ...

    Returns
    -------
    dict
        ``quadsym_version``, ``design`` (name, vehicle, per-axis wn/zeta/lam and gains, attitude
        design), ``loop`` and ``inputs``.
    """
    from quadsym.common.version import __version__
    from quadsym.design.gains import design_gains

    gains = design_gains(design).to_dict()
    gains["name"] = design.name
    gains["attitude"] = [{"axis": ax.axis, "wn": ax.natural_frequency, "zeta": ax.damping_ratio, "lam": ax.lam}
                         for ax in design.attitude]
    loop = {"rate_hz": config.rate, "inner_rate_hz": config.inner_rate, "mixer": config.mixer,
            "motor_lag": config.motor_lag, "tilt_limit_rad": config.tilt_limit,
            "reference_jumps": config.reference_jumps, "faults": repr(config.faults)}
    return {"quadsym_version": __version__, "design": gains, "loop": loop, "inputs": dict(inputs)}


def flight_files(out, scenario, controller):
    """The files a flight writes into ``out``: csv, its metadata, 3-D, x/y/z, attitude and rotor figures.

    Parameters
    ----------
    out : str or os.PathLike
        Output directory (not touched here).
    scenario, controller : str
        Scenario and controller names; the file stem is ``{scenario}_{controller}``.

    Returns
    -------
    dict
        ``csv``, ``meta`` (JSON: where the flight comes from), ``path_3d``, ``xyz``,
        ``attitude``, ``rotors`` -> :class:`pathlib.Path`.
    """
    out = Path(out)
    stem = f"{scenario}_{controller}"
    return {"csv": out / f"{stem}.csv", "meta": out / f"{stem}.meta.json", "path_3d": out / f"{stem}_path3d.png",
            "xyz": out / f"{stem}_xyz.png", "attitude": out / f"{stem}_attitude.png",
            "rotors": out / f"{stem}_rotors.png"}


def write_flight(result, out, scenario, controller, force=False, provenance=None):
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
    provenance : dict, optional
        Where the flight comes from (:func:`flight_provenance`); written to the
        ``.meta.json`` beside the CSV, which names the CSV's columns and units too.

    Returns
    -------
    dict
        name -> path written.

    Raises
    ------
    OutputExistsError
        If a file exists and ``force`` is false, or ``out`` cannot be created.
    """
    from quadsym.outputs.plots import attitude_plot, flight_plots, rotor_plot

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
    import json

    meta = {"csv": files["csv"].name, "columns": list(CSV_COLUMNS), "units": CSV_UNITS,
            "provenance": provenance or {}}
    files["meta"].write_text(json.dumps(meta, indent=2, default=str) + "\n")
    title = f"{scenario}, {controller}"
    flight_plots(result, title, files["path_3d"], files["xyz"])
    attitude_plot(result, title, files["attitude"])
    rotor_plot(result, title, files["rotors"], result.config.design.vehicle.max_rotor_speed)
    return {k: str(v) for k, v in files.items()}
