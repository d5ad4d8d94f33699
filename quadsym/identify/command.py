"""Core of ``quadsym identify PATH... [--axis roll,pitch] [--model ...] [--window S] [--json] [--out DIR] [--force]``.

:func:`identify` reads the logs, selects their flight segments and fits each axis over all of
them (the estimate), then again on every segment and on overlapping windows within long ones
(the interval, :mod:`quadsym.identify.interval`); :func:`write_outputs` writes the design file
(its ``[inner.<axis>.interval]`` tables carry the interval), the JSON, the figures and a report.
"""

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import IdentificationError, OutputExistsError
from .fit import BOUNDS, MODELS, fit_axis, frequency_response
from .interval import DISAGREE_SIGMA, disagreement, hull, informs
from .logs import read_logs
from .segments import select_segments, windows
from quadsym.common.progress import status

__all__ = ["AXES", "IdentificationResult", "identify", "summary", "write_outputs", "VehicleChoice", "choose_vehicle",
           "zoom_window"]

#: The axes that can be identified.
AXES = ("roll", "pitch")
#: Fit (%) below which the result carries a warning.
LOW_FIT_PERCENT = 50.0
_UNITS = {"wn": "rad/s", "zeta": "", "tau_s": "s", "delay_s": "s", "gain": "rad/rad"}


@dataclass
class IdentificationResult:
    """What :func:`identify` found.

    Parameters
    ----------
    model : str
        ``"second-order"`` or ``"first-order"``.
    source : list of str
        The paths read, as given.
    dt : float
        Grid step (s).
    axes : dict
        ``{axis: AxisFit}`` per identified axis.
    details : dict
        ``{axis: {"segments": [...], "windows": [...], "interval": {...}, "disagreement": {...},
        "warnings": [...], "samples": int}}`` and the ``"excluded"`` stretches; see :meth:`to_json`.
    """

    model: str
    source: list
    dt: float
    axes: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    def to_json(self):
        """The result as a JSON-ready dict.

        Returns
        -------
        dict
            ``{"model", "source", "dt_s", "axes": {axis: {parameters..., "fit_percent",
            "window_s", "samples", "std", "estimate", "interval", "windows", "disagreement",
            "disagree", "segments", "warnings"}}, "excluded"}``; times in s on the log clock,
            angles in rad. The parameters (also under ``estimate``) and ``std`` are the fit over
            all segments; ``interval`` is ``{name: [lo, hi]}`` over the windows; ``windows`` lists
            each window's ``window_s``, ``samples``, ``fit_percent``, ``params`` and ``std``;
            ``disagreement`` is, per parameter, the largest distance of two windows without shared
            data in their combined standard errors, and ``disagree`` the parameters where it
            exceeds :data:`~quadsym.identify.interval.DISAGREE_SIGMA`. ``window_s`` spans the
            first to the last segment used; with several logs (several clocks) ``segments`` gives
            each segment with its source.
        """
        axes = {}
        for axis, fitted in self.axes.items():
            info = self.details[axis]
            windows = [s["window_s"] for s in info["segments"]]
            axes[axis] = {**{k: _round(v) for k, v in fitted.params.items()},
                          "fit_percent": round(float(fitted.fit_percent), 2),
                          "window_s": [windows[0][0], windows[-1][1]], "samples": info["samples"],
                          "std": {k: _round(v) for k, v in fitted.std.items()},
                          "estimate": {k: _round(v) for k, v in fitted.params.items()},
                          "interval": {k: list(_interval(fitted.params[k], *v)) for k, v in info["interval"].items()},
                          "windows": info["windows"],
                          "disagreement": {k: _round(v) for k, v in info["disagreement"].items()},
                          "disagree": [k for k, v in info["disagreement"].items() if v > DISAGREE_SIGMA],
                          "segments": info["segments"], "warnings": list(info["warnings"])}
        return {"model": self.model, "source": list(self.source), "dt_s": _round(self.dt), "axes": axes,
                "excluded": self.details.get("excluded", [])}


def _round(value):
    return float(f"{value:.6g}")


def _interval(value, lo, hi):
    """``(lo, hi)`` rounded as the values are written, still holding the rounded value."""
    v = _round(value)
    return min(_round(lo), v), max(_round(hi), v)


#: The preset identified.toml falls back to when no vehicle is given.
FALLBACK_PRESET = "ardrone2"


@dataclass(frozen=True)
class VehicleChoice:
    """The vehicle and outer design identified.toml is written for.

    Parameters
    ----------
    design : Design
        The vehicle (mass, inertia, rotors) and the outer design.
    preset : str or None
        The preset it is, or starts from (None: a design file).
    path : str or None
        The design file it was read from.
    mass : float or None
        The mass given over it (kg).
    fallback : bool
        True when nothing was given and the preset stands in for the user's vehicle.
    """

    design: object
    preset: str = None
    path: str = None
    mass: float = None
    fallback: bool = False

    def warning(self):
        """The loud warning of a fallback.

        Returns
        -------
        str or None
            One line naming the preset and how to give one's own vehicle; None when the vehicle is the user's.
        """
        if not self.fallback:
            return None
        kept = "inertia, rotors" if self.mass is not None else "mass, inertia, rotors"
        return (f"identify: no --vehicle given: identified.toml describes the preset {self.preset!r} "
                f"({self.design.vehicle.mass:g} kg; its {kept} and outer design), not your vehicle; give "
                "--vehicle FILE (a design file with your [vehicle], docs/design-file.md) or --vehicle NAME")


def choose_vehicle(vehicle=None, mass=None):
    """The vehicle identify writes for: a design file, a preset, or the fallback preset (with a warning).

    Parameters
    ----------
    vehicle : str or path, optional
        A design file (a path that exists, or ends in ``.toml``) or a preset name; default
        :data:`FALLBACK_PRESET`, flagged as a fallback.
    mass : float, optional
        The vehicle's mass (kg), over the file's or preset's.

    Returns
    -------
    VehicleChoice
        The design and where it comes from.

    Raises
    ------
    QuadsymError
        An unknown preset, a bad design file or a bad mass (the parameter named).
    """
    from quadsym.common.checks import positive
    from quadsym.design.design_file import load_design
    from quadsym.design.presets import preset

    text = None if vehicle is None else str(vehicle)
    if mass is not None:
        mass = positive("mass (--mass)", mass, "kg")
    if text is not None and (Path(text).exists() or text.endswith(".toml") or "/" in text):
        design, choice = load_design(text), {"path": text}
    else:
        name = FALLBACK_PRESET if text is None else text
        design, choice = preset(name), {"preset": name, "fallback": text is None}
    if mass is not None:
        design = design.with_overrides(mass=mass)
    return VehicleChoice(design, mass=mass, **choice)


def _parse_axes(axes):
    items = axes.split(",") if isinstance(axes, str) else list(axes)
    names = [str(a).strip().lower() for a in items]
    bad = [a for a in names if a not in AXES]
    if not names or bad:
        raise IdentificationError(f"axis must be roll, pitch or roll,pitch, got {axes!r}")
    return list(dict.fromkeys(names))


def identify(paths, axes=("roll", "pitch"), model="second-order", dt=None, idle_thrust=0.1, max_angle=1.0,
             min_excitation=0.02, window_s=30.0, overlap=0.5):
    """Identify the closed-loop attitude response setpoint -> angle from flight logs.

    Parameters
    ----------
    paths : sequence of str or path
        ``.ulg`` files, ulog2csv CSVs, plain CSVs (``t, roll_sp, roll, pitch_sp, pitch``, s and
        rad), or directories of them.
    axes : str or sequence of str
        Axes to identify, among "roll" and "pitch" (a string may list them comma-separated).
    model : {"second-order", "first-order"}
        Model structure, see :mod:`quadsym.identify.fit`.
    dt : float, optional
        Grid step (s); default the median attitude sample interval of the first log.
    idle_thrust : float
        Normalised thrust setpoint (0..1) at or below which the vehicle is on the ground.
    max_angle : float
        Largest angle (rad) of a used instant; beyond is a flip.
    min_excitation : float
        Smallest setpoint standard deviation (rad) of a segment used for an axis; when no
        segment reaches it, all are used and the result carries a warning. A window below it
        is not fitted for the interval.
    window_s : float
        Length (s) of the windows fitted for the interval; a segment shorter than 1.5 windows
        is fitted as one window.
    overlap : float
        Share of a window the next one repeats (0 <= overlap < 1).

    Returns
    -------
    IdentificationResult
        Parameters, standard errors, fit, interval, windows and warnings per axis.

    Raises
    ------
    IdentificationError
        Unreadable logs, unknown axis or model, or no flight segment to fit.
    """
    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    axes = _parse_axes(axes)
    if model not in MODELS:
        raise IdentificationError(f"model must be one of {sorted(MODELS)}, got {model!r}")
    if not (isinstance(window_s, (int, float)) and np.isfinite(window_s) and window_s >= 1.0):
        raise IdentificationError(f"window (--window) must be a length in s of at least 1, got {window_s!r}")
    if not (isinstance(overlap, (int, float)) and 0 <= overlap < 1):
        raise IdentificationError(f"overlap must be in [0, 1), got {overlap!r}")
    logs = read_logs(paths)
    selections = []
    for log in logs:
        missing = [a for a in axes if a not in log.angles]
        if missing:
            raise IdentificationError(f"axis {missing[0]!r} has no setpoint and angle columns in {log.source}")
        selections.append(select_segments(log, dt=dt, idle_thrust=idle_thrust, max_angle=max_angle))
        dt = selections[0].dt
    segments = [s for sel in selections for s in sel.segments]
    excluded = [{"source": log.source, **e} for log, sel in zip(logs, selections) for e in sel.excluded]
    if not segments:
        left = "; ".join(f"{e['reason']} {e['window_s'][0]:.1f}..{e['window_s'][1]:.1f} s" for e in excluded[:4])
        raise IdentificationError(f"paths: no flight segment found in {', '.join(log.source for log in logs)} (a "
                                  f"segment is armed, thrust above {idle_thrust}, angles within {max_angle} rad, no "
                                  f"dropout, at least 3 s); left out: {left or 'nothing'}")
    result = IdentificationResult(model, [str(p) for p in paths], dt)
    result.details["excluded"] = excluded
    for axis in axes:
        spread = [float(np.std(s.setpoints[axis])) for s in segments]
        used = [s for s, sd in zip(segments, spread) if sd >= min_excitation]
        warnings = [w for sel in selections for w in sel.warnings]
        excited = bool(used)
        if not used:
            used = segments
            warnings.append(f"{axis} not excited: setpoint std {max(spread):.4g} rad below {min_excitation} rad in "
                            "every segment; the parameters are not to be trusted")
        status(f"fitting a {model} model to {axis} over {sum(len(s.t) for s in used)} samples")
        fitted = fit_axis([(s.setpoints[axis], s.angles[axis]) for s in used], dt, model)
        warnings += [f"{name} ended on its search bound {BOUNDS[name]}" + (
            ": the response is first-order like, try model first-order" if name == "zeta" else "")
            for name in fitted.at_bounds]
        if fitted.fit_percent < LOW_FIT_PERCENT:
            warnings.append(f"{axis}: fit {fitted.fit_percent:.1f} % is low (below {LOW_FIT_PERCENT} %): the model "
                            "explains little of the response; fly with more attitude excitation")
        fits, spans, rows = _window_fits(used, axis, dt, model, min_excitation if excited else None, fitted,
                                         (window_s, overlap))
        interval = hull(fitted.params, fitted.std, fits, BOUNDS, dt)
        apart = disagreement(fits, spans, dt)
        far = [k for k, v in apart.items() if v > DISAGREE_SIGMA]
        if far:
            spread = {k: [p[k] for p, s, b in fits if informs(k, p, s, b, dt)] for k in far}
            warnings.append(f"{axis}: windows disagree beyond their standard errors on " + ", ".join(
                f"{k} ({min(spread[k]):.4g} .. {max(spread[k]):.4g}, {apart[k]:.1f} sigma apart)" for k in far) +
                f" over {len(fits)} windows: the vehicle changes within the log (or the model misses something); "
                "the interval spans the windows, the estimate alone does not describe it")
        result.axes[axis] = fitted
        result.details[axis] = {
            "interval": interval, "disagreement": apart, "windows": rows,
            "samples": int(sum(s.t.size for s in used)), "warnings": warnings, "used": used,
            "segments": [{"source": s.source, "window_s": [round(w, 4) for w in s.window], "samples": int(s.t.size),
                          "fit_percent": round(float(f), 2)} for s, f in zip(used, fitted.segment_fits)]}
    return result


def _window_fits(segments, axis, dt, model, min_excitation, pooled, window):
    """Fit each window of each segment: ``[(params, std)], [(source, t0, t1)], [JSON rows]``.

    A window whose setpoint varies less than ``min_excitation`` (None: no floor) is left out;
    when every window is, each segment is one window.
    """
    chosen = [(s, i0, i1) for s in segments for i0, i1 in windows(s, *window)
              if min_excitation is None or float(np.std(s.setpoints[axis][i0:i1])) >= min_excitation]
    chosen = chosen or [(s, 0, s.t.size) for s in segments]
    if len(chosen) == 1 and chosen[0][1:] == (0, chosen[0][0].t.size) and len(segments) == 1:
        found = [pooled]  # one window that is the whole data: the pooled fit itself
    else:
        status(f"fitting {axis} on {len(chosen)} windows for its interval")
        found = [fit_axis([(s.setpoints[axis][i0:i1], s.angles[axis][i0:i1])], dt, model) for s, i0, i1 in chosen]
    fits = [(f.params, f.std, f.at_bounds) for f in found]
    spans = [(s.source, float(s.t[i0]), float(s.t[i1 - 1])) for s, i0, i1 in chosen]
    rows = [{"source": src, "window_s": [round(t0, 4), round(t1, 4)], "samples": int(i1 - i0),
             "fit_percent": round(float(f.fit_percent), 2), "params": {k: _round(v) for k, v in f.params.items()},
             "std": {k: _round(v) for k, v in f.std.items()},
             "informs": [k for k in f.params if informs(k, f.params, f.std, f.at_bounds, dt)]}
            for (src, t0, t1), (_, i0, i1), f in zip(spans, chosen, found)]
    return fits, spans, rows


def summary(result):
    """A few lines for a terminal: per axis the parameters with their interval, the fit and the data used.

    Parameters
    ----------
    result : IdentificationResult
        What :func:`identify` returned.

    Returns
    -------
    str
        One line per axis, then one per warning.
    """
    lines = []
    for axis, info in result.to_json()["axes"].items():
        values = ", ".join(f"{k} {info[k]:.4g} [{info['interval'][k][0]:.4g}, {info['interval'][k][1]:.4g}]" +
                           (f" {_UNITS[k]}" if _UNITS[k] else "") for k in MODELS[result.model])
        lines.append(f"{axis}: {values}; fit {info['fit_percent']:.1f} % over {info['samples']} samples "
                     f"({len(info['segments'])} segments, {info['window_s'][0]:.1f}..{info['window_s'][1]:.1f} s; "
                     f"interval over {len(info['windows'])} windows)")
        lines += [f"  warning: {w}" for w in info["warnings"]]
    return "\n".join(lines)


def _vehicle_lines(choice):
    """The vehicle part of identified.toml: a preset line (and the mass over it), or the file's tables."""
    from quadsym.design.airframe import derived_notes
    from quadsym.design.design_file import design_to_toml
    from quadsym.design.inner import BUILTIN

    if choice.path is None:
        lines = [f"preset = {json.dumps(choice.preset)}  # the vehicle (mass, inertia, rotors) and outer design"]
        if choice.fallback:
            lines += ["# WARNING: replace with yours (--vehicle FILE), or give a [vehicle] and a [design] table "
                      "(docs/design-file.md)"]
        if choice.mass is not None:
            lines += ["", "[vehicle]", f"mass = {choice.mass!r}  # kg, --mass"]
        return lines
    design = choice.design.with_inner(BUILTIN)
    text = design_to_toml(design).splitlines()[1:]  # without its name line
    notes = derived_notes(design.vehicle)
    lines = [f"# the vehicle and outer design of {json.dumps(choice.path)}" +
             (f", mass {choice.mass!r} kg (--mass)" if choice.mass is not None else "")]
    for line in text:
        key = line.split(" = ")[0]
        lines.append(line + (f"  # {notes[key].splitlines()[0]}" if key in notes and " = " in line else ""))
    return lines


def _toml(result, vehicle=None):
    choice = vehicle if isinstance(vehicle, VehicleChoice) else choose_vehicle(vehicle)
    fits = ", ".join(f"{a} {f.fit_percent:.1f} %" for a, f in result.axes.items())
    warning = choice.warning()
    lines = [f"# WARNING: {warning.removeprefix('identify: ')}"] if warning else []
    lines += ["# Closed-loop attitude response (setpoint -> angle) identified by quadsym identify",
             f"# source: {', '.join(json.dumps(s) for s in result.source)}",  # quoted: a path is data
             f"# fit (NRMSE, as MATLAB compare): {fits}",
             "# PX4 frames (NED world, FRD body); in a z-up FLU frame pitch changes sign, the parameters do not",
             "# A whole design file: `quadsym verify --design identified.toml` certifies the outer law on this",
             "# inner loop; `--outer-from-inner` takes the identified wn, zeta as the outer design (the paper's way).",
             "# [inner.<axis>.interval]: what the log pins down, the hull of the fits on its windows (identify.json).",
             'name = "identified"', *_vehicle_lines(choice),
             "", "[inner]", f'model = "{result.model}"']
    for axis, fitted in result.axes.items():
        lines += ["", f"[inner.{axis}]"]
        lines += [f"{k} = {_round(v)!r}" + (f"  # {_UNITS[k]}" if _UNITS[k] else "") for k, v in fitted.params.items()]
        windows_used = len(result.details[axis]["windows"])
        lines += ["", f"[inner.{axis}.interval]  # hull of {windows_used} window fits widened by their standard errors"]
        lines += [f"{k} = [{lo!r}, {hi!r}]" for k, (lo, hi) in
                  ((k, _interval(fitted.params[k], *v)) for k, v in result.details[axis]["interval"].items())]
    return "\n".join(lines) + "\n"


#: Length of the zoomed window of a fit figure (s): a few steps of the setpoint, so the fit can be judged by eye.
ZOOM_S = 8.0


def zoom_window(result, axis, length=ZOOM_S):
    """The stretch a fit figure zooms on: ``length`` s of the used segments where the setpoint varies most.

    Parameters
    ----------
    result : IdentificationResult
        What :func:`identify` returned.
    axis : str
        The axis.
    length : float, optional
        The window's length (s); a shorter segment is shown whole.

    Returns
    -------
    tuple
        ``(segment index, t0, t1)``, times on the log clock (s).
    """
    best = None
    for k, s in enumerate(result.details[axis]["used"]):
        n = max(2, min(s.t.size, int(round(length / result.dt))))
        for i0 in range(0, s.t.size - n + 1, max(1, n // 4)):
            spread = float(np.std(s.setpoints[axis][i0:i0 + n]))
            if best is None or spread > best[0]:
                best = (spread, k, float(s.t[i0]), float(s.t[i0 + n - 1]))
    return best[1:]


def _fit_figure(result, axis, path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 5.5), layout="constrained")
    (top, zoom), (bottom, zoom_res) = fig.subplots(2, 2, height_ratios=(3, 1), width_ratios=(3, 2))
    top.sharex(bottom)
    zoom.sharex(zoom_res)
    segment, t0, t1 = zoom_window(result, axis)
    for i, (s, yhat) in enumerate(zip(result.details[axis]["used"], result.axes[axis].modelled)):
        for ax, res in ((top, bottom), (zoom, zoom_res)):
            if ax is zoom and i != segment:
                continue
            ax.plot(s.t, s.setpoints[axis], color="0.6", lw=0.8, label="setpoint" if i == segment else None)
            ax.plot(s.t, s.angles[axis], color="C0", lw=1.0, label="measured" if i == segment else None)
            ax.plot(s.t, yhat, color="C1", lw=1.0, ls="--", label="model" if i == segment else None)
            res.plot(s.t, s.angles[axis] - yhat, color="C3", lw=0.8)
    top.axvspan(t0, t1, color="C2", alpha=0.15, lw=0, label="zoomed")
    zoom.set_xlim(t0, t1)
    s, yhat = result.details[axis]["used"][segment], result.axes[axis].modelled[segment]
    inside = (s.t >= t0) & (s.t <= t1)
    shown = np.concatenate([s.setpoints[axis][inside], s.angles[axis][inside], yhat[inside]])
    pad = 0.1 * max(float(np.ptp(shown)), 1e-6)
    zoom.set_ylim(shown.min() - pad, shown.max() + pad)
    residual = (s.angles[axis] - yhat)[inside]
    zoom_res.set_ylim(residual.min() - pad / 4, residual.max() + pad / 4)
    top.set_ylabel(f"{axis} (rad)")
    top.set_title(f"{axis}: {result.model} model, fit {result.axes[axis].fit_percent:.1f} %, whole flight")
    zoom.set_title(f"zoom: {t1 - t0:.1f} s where the setpoint moves most")
    fig.legend(*top.get_legend_handles_labels(), loc="outside lower center", ncols=4)
    bottom.set_ylabel("residual (rad)")
    bottom.set_xlabel("time (s, log clock)")
    zoom_res.set_xlabel("time (s, log clock)")
    fig.savefig(path, dpi=110)


def _bode_figure(result, path):
    from matplotlib.figure import Figure

    w = np.logspace(-1, 3, 500)
    fig = Figure(figsize=(8, 6), layout="constrained")
    mag, phase = fig.subplots(2, 1, sharex=True)
    for (axis, fitted), style in zip(result.axes.items(), ("-", "--")):  # roll and pitch: often alike
        g = frequency_response(result.model, fitted.params, w)
        mag.semilogx(w, 20 * np.log10(np.abs(g)), ls=style, lw=1.4, label=axis)
        phase.semilogx(w, np.degrees(np.unwrap(np.angle(g))), ls=style, lw=1.4, label=axis)
    mag.set_ylabel("magnitude (dB)")
    phase.set_ylabel("phase (deg)")
    phase.set_ylim(-540, 10)
    phase.set_xlabel("angular frequency (rad/s)")
    mag.set_title("identified closed-loop response setpoint -> angle (dead time exact)")
    fig.legend(*mag.get_legend_handles_labels(), loc="outside right center")
    fig.savefig(path, dpi=110)


def _md(text):
    """A file name inside Markdown code: one line, no backtick to close the code span."""
    return " ".join(str(text).split()).replace("`", "'")


def _report(result, data):
    lines = ["# Identified closed-loop attitude response", "",
             f"Model: `{result.model}`; source: {', '.join(f'`{_md(s)}`' for s in result.source)}; "
             f"grid step {result.dt * 1e3:.3f} ms.", "",
             "| axis | " + " | ".join(MODELS[result.model]) + " | fit % | samples |",
             "|---" * (len(MODELS[result.model]) + 3) + "|"]
    for axis, info in data["axes"].items():
        cells = [f"{info[k]:.4g} ± {info['std'][k]:.2g} [{info['interval'][k][0]:.4g}, {info['interval'][k][1]:.4g}]"
                 for k in MODELS[result.model]]
        lines.append(f"| {axis} | " + " | ".join(cells) + f" | {info['fit_percent']:.1f} | {info['samples']} |")
    lines += ["", "Units: wn rad/s, tau_s and delay_s s, gain rad/rad. The ± are standard errors from the "
              "Jacobian of the fit over all segments; the residuals are correlated in time, so they are optimistic. "
              "The [lo, hi] are the interval: the hull of the fits on each window, each widened by its standard "
              "error (what `[inner.<axis>.interval]` of identified.toml carries).", "",
              "Fit % is the NRMSE fit of MATLAB's `compare`: 100 (1 - ||y - yhat|| / ||y - mean(y)||).", ""]
    for axis, info in data["axes"].items():
        lines.append(f"## {axis}\n\n![fit](fit_{axis}.png)\n")
        lines += [f"- `{_md(s['source'])}`: {s['window_s'][0]:.2f} .. {s['window_s'][1]:.2f} s, {s['samples']} samples, "
                  f"fit {s['fit_percent']:.1f} %" for s in info["segments"]]
        names = MODELS[result.model]
        lines += ["", "| window (s) | " + " | ".join(names) + " | fit % |", "|---" * (len(names) + 2) + "|"]
        lines += [f"| {w['window_s'][0]:.1f} .. {w['window_s'][1]:.1f} | " +
                  " | ".join(f"{w['params'][k]:.4g} ± {w['std'][k]:.2g}" for k in names) + f" | {w['fit_percent']:.1f} |"
                  for w in info["windows"]]
        lines.append("")
        lines += [f"- **warning**: {w}" for w in info["warnings"]] + [""]
    lines += ["## Left out", ""] + [f"- {e['reason']}: {e['window_s'][0]:.2f} .. {e['window_s'][1]:.2f} s "
                                    f"(`{_md(e['source'])}`)" for e in data["excluded"]]
    lines += ["", "## Bode", "", "![bode](bode.png)", ""]
    return "\n".join(lines)


def output_names(axes):
    """The files :func:`write_outputs` writes for the identified ``axes`` (names in the output directory).

    Parameters
    ----------
    axes : iterable of str
        The axes identified ("roll", "pitch").

    Returns
    -------
    list of str
        The file names.
    """
    return ["identified.toml", "identify.json", *(f"fit_{axis}.png" for axis in axes), "bode.png", "report.md"]


def write_outputs(result, out_dir, force=False, vehicle=None):
    """Write ``identified.toml``, ``identify.json``, ``fit_<axis>.png``, ``bode.png`` and ``report.md``.

    The files are written as one set (:func:`quadsym.common.files.write_staged`): staged, then
    renamed into place, so a failure or a kill leaves the old set or the new one. With ``force``
    only quadsym's own files are replaced (a previous identification's set, including its files
    this one does not write again); the user's files in ``out_dir`` are never touched.

    Parameters
    ----------
    result : IdentificationResult
        What :func:`identify` returned.
    out_dir : str or path
        Directory to write into (created if missing).
    force : bool
        Replace quadsym's own files of a previous run.
    vehicle : VehicleChoice or str, optional
        The vehicle and outer design ``identified.toml`` is written for (:func:`choose_vehicle`), or a
        preset name.

    Returns
    -------
    pathlib.Path
        The output directory.

    Raises
    ------
    OutputExistsError
        A file to write exists and ``force`` is false, or it is not quadsym's.
    """
    from quadsym.common.errors import OutputExistsError as _Exists
    from quadsym.common.files import check_out, write_staged

    out = Path(out_dir)
    try:
        check_out(out, output_names(result.axes), force)
    except _Exists as exc:  # as identify's own error (an IdentificationError too)
        raise OutputExistsError(str(exc)) from None

    def write(tmp):
        tmp.mkdir(parents=True, exist_ok=True)
        data = result.to_json()
        (tmp / "identified.toml").write_text(_toml(result, vehicle))
        (tmp / "identify.json").write_text(json.dumps(data, indent=2) + "\n")
        for axis in result.axes:
            _fit_figure(result, axis, tmp / f"fit_{axis}.png")
        _bode_figure(result, tmp / "bode.png")
        (tmp / "report.md").write_text(_report(result, data))
        return {name: tmp / name for name in output_names(result.axes)}

    try:
        write_staged(out, force, write, command="identify")
    except _Exists as exc:
        raise OutputExistsError(str(exc)) from None
    return out
