"""What ``quadsym tune`` writes: the tuned design file, its gains, the certificate, the comparison.

Text (``tune.md``), JSON (``tune.json``) and figures (``tradeoff.png``,
``comparison.png``, matplotlib Figure API) of a :class:`~quadsym.tune.search.TuneResult`;
``design.toml`` is read back by :func:`quadsym.design.design_file.load_design`.
"""

import json
import math

from quadsym.common.errors import QuadsymError
from quadsym.common.escape import markdown_code

__all__ = ["TUNE_FILES", "design_toml", "result_dict", "summary_lines", "markdown", "tradeoff_plot",
           "comparison_plot", "write_tune"]

#: Files :func:`write_tune` writes (with the certificate's, ``quadsym.verify.certificate.CERTIFICATE_FILES``).
TUNE_FILES = ("design.toml", "gains.json", "tune.md", "tune.json", "tradeoff.png", "comparison.png")


def design_toml(design, name=None):
    """The design file (TOML) of ``design``, checked by reading it back equal.

    :func:`quadsym.design.design_file.design_to_toml` under a header: the vehicle whole, the
    outer design, the attitude loop when it is not the default, and the ``[inner]`` model (with its
    interval) unchanged, so that ``quadsym verify --design`` of the file certifies what ``tune`` did.

    Parameters
    ----------
    design : Design
        The design.
    name : str, optional
        Design name written (default the design's).

    Returns
    -------
    str
        The TOML text.

    Raises
    ------
    QuadsymError
        If the design does not read back equal from its file.
    """
    from dataclasses import replace

    from quadsym.design.design_file import design_from_mapping, design_to_toml

    import tomllib

    design = replace(design, name=name or design.name)
    text = "# quadsym design file written by `quadsym tune`\n" + design_to_toml(design)
    back = design_from_mapping(tomllib.loads(text), source="tuned design")
    if back != replace(design, vehicle=replace(design.vehicle, name=back.vehicle.name)):  # the file names the vehicle
        raise QuadsymError("the tuned design does not read back from its design file")
    return text


def _axis_rows(design):
    from quadsym.design.gains import design_gains

    gains = design_gains(design)
    return {a: {"wn": g.natural_frequency, "zeta": g.damping_ratio, "lam": g.lam, "P": g.p, "I": g.i, "D": g.d}
            for a, g in gains.axes.items()}


def result_dict(result):
    """The JSON object of a tuning (``quadsym tune --json``; ``tune.json``).

    Parameters
    ----------
    result : TuneResult
        From :func:`quadsym.tune.search.tune`.

    Returns
    -------
    dict
        ``objective``, ``rate_hz`` (Hz), ``attitude_lag_s`` (s), ``inner``,
        ``limits``, ``start``/``tuned`` (axes with wn rad/s, zeta, lam 1/s and
        P, I, D; ``objective``; ``values``; ``checks``; ``missions``;
        ``certificate_passed``; ``margins``), ``binding``, ``iterations``,
        ``nlp``, ``tradeoff``, ``improved``, ``note``; non-finite floats None.
    """
    from quadsym.verify.certificate import _finite

    def side(which):
        design = result.start if which == "start" else result.tuned
        claims = result.start_claims if which == "start" else result.tuned_claims
        cert = result.start_certificate if which == "start" else result.certificate
        return {"design": design.name, "axes": _axis_rows(design), "objective": result.objective_value(which),
                "values": claims["values"], "axis_values": claims["axes"],
                "checks": result.start_checks if which == "start" else result.tuned_checks,
                "missions": claims["missions"], "certificate_passed": cert.passed, "margins": cert.margins,
                "full_loop_max_deviation": cert.details["full_loop"]["max_deviation"],
                "sampled_loop_max_deviation": cert.details["sampled_loop"]["max_deviation"]}

    return _finite({
        "objective": result.objective,
        "objective_unit": "1/s" if result.objective == "decay" else "m",
        "rate_hz": result.rate,
        "attitude_lag_s": result.attitude_lag,
        "inner": result.inner,
        "point_estimate": result.certificate.point_estimate,
        "interval": result.certificate.to_dict()["interval"],
        "limits": result.limits,
        "start": side("start"),
        "tuned": side("tuned"),
        "binding": result.binding,
        "iterations": [it.to_dict() for it in result.iterations],
        "nlp": {g: {"wn": r.wn, "zeta": r.zeta, "lam": r.lam, "objective": r.objective, "status": r.status,
                    "active": r.active, "slacks": r.slacks, "iterations": r.iterations} for g, r in result.nlp.items()},
        "tradeoff": result.tradeoff,
        "improved": result.improved,
        "note": result.note,
    })


def _fmt(value, digits=4):
    if value is None:
        return "-"
    if isinstance(value, float) and not math.isfinite(value):
        return "inf"
    return f"{value:.{digits}g}"


def summary_lines(result):
    """The lines ``quadsym tune`` prints.

    Parameters
    ----------
    result : TuneResult
        The tuning.

    Returns
    -------
    list of str
        Design per axis before and after, objective, binding constraints, the
        missions' RMS errors and the certificate's verdict.
    """
    unit = "1/s" if result.objective == "decay" else "m"
    start, tuned = _axis_rows(result.start), _axis_rows(result.tuned)
    lines = [f"objective {result.objective}: {_fmt(result.objective_value('start'))} -> "
             f"{_fmt(result.objective_value('tuned'))} {unit} (rate {result.rate:g} Hz, inner {result.inner}"
             f"{', attitude lag ' + format(result.attitude_lag, 'g') + ' s' if result.attitude_lag else ''})"]
    for axis in start:
        a, b = start[axis], tuned[axis]
        lines.append(f"{axis}: wn {a['wn']:.4g} -> {b['wn']:.4g} rad/s, zeta {a['zeta']:.4g} -> {b['zeta']:.4g}, "
                     f"lam {a['lam']:.4g} -> {b['lam']:.4g} 1/s")
    lines.append("binding: " + ", ".join(f"{g} {c}" for g, c in result.binding.items()))
    for mission, m in result.tuned_claims["missions"].items():
        s = result.start_claims["missions"][mission]
        lines.append(f"{mission}: RMS {s['rms_error_m']:.4g} -> {m['rms_error_m']:.4g} m "
                     f"({m['rms_error_m'] / s['rms_error_m']:.3f} x), Err% {s['err_percent']:.3g} -> "
                     f"{m['err_percent']:.3g}, max tilt {m['max_tilt_rad']:.3g} rad")
    lines.append(result.note)
    from quadsym.verify.certificate import interval_line

    if not result.tuned.inner.builtin:  # over which models of the identified inner loop it is certified
        lines.append(interval_line(result.certificate))
    lines.append("certificate: start " + ("PASS" if result.start_certificate.passed else "FAIL") + ", tuned "
                 + ("PASS" if result.certificate.passed else "FAIL"))
    return lines


def markdown(result):
    """``tune.md``: the comparison of the start and the tuned design.

    Parameters
    ----------
    result : TuneResult
        The tuning to write up (start, tuned, trade-off, iterations).

    Returns
    -------
    str
        Markdown text.
    """
    from quadsym.common.markdown import table

    from .constraints import CONSTRAINTS

    start, tuned = _axis_rows(result.start), _axis_rows(result.tuned)
    unit = "1/s" if result.objective == "decay" else "m"
    lines = [f"# Tuned design {markdown_code(result.tuned.name)} (from {markdown_code(result.start.name)})", "",
             f"Objective **{result.objective}** ({'decay rate of the slowest pole of the complete loop, maximised' if result.objective == 'decay' else 'mean RMS error over the missions, minimised'}): "
             f"{_fmt(result.objective_value('start'))} -> **{_fmt(result.objective_value('tuned'))} {unit}**. "
             f"Controller rate {result.rate:g} Hz; inner model {result.inner}"
             f"{'; certificate with an attitude lag of ' + format(result.attitude_lag, 'g') + ' s' if result.attitude_lag else ''}.",
             "", f"{result.note}.", "", "## Design and gains", ""]
    lines += table(["axis", "wn (rad/s)", "zeta", "lam (1/s)", "P (rad/m)", "I (rad/(m s))", "D (rad s/m)"],
                   [(f"{axis} {which}", *(_fmt(row[k]) for k in ("wn", "zeta", "lam", "P", "I", "D")))
                    for axis in start for which, row in (("start", start[axis]), ("tuned", tuned[axis]))])
    lines += ["", "Binding constraint per axis group: " + ", ".join(f"{g}: `{c}`" for g, c in result.binding.items()),
              "", "## Constraints", ""]
    by_name = {r["name"]: r for r in result.start_checks}
    lines += table(["constraint", "bound", "start", "tuned", "tuned passes", "meaning"],
                   [(r["name"], f"{r['relation']} {_fmt(r['bound'])} {CONSTRAINTS[r['name']].unit}".strip(),
                     _fmt(by_name.get(r["name"], {}).get("value")), _fmt(r["value"]),
                     "yes" if r["passed"] else "**no**", CONSTRAINTS[r["name"]].meaning)
                    for r in result.tuned_checks])
    lines += ["", "## Certificate", ""]
    sm, tm = result.start_certificate.margins, result.certificate.margins
    lines += table(["", "start", "tuned"], [
        ("certificate", "PASS" if result.start_certificate.passed else "FAIL",
         "PASS" if result.certificate.passed else "FAIL"),
        ("attitude-lag margin (s)", _fmt(sm["attitude_lag_s"]), _fmt(tm["attitude_lag_s"])),
        ("minimum controller rate (Hz)", _fmt(sm["min_rate_hz"]), _fmt(tm["min_rate_hz"])),
        ("mass error tolerated (%)", _fmt(sm["mass_error_pct"]), _fmt(tm["mass_error_pct"])),
        ("complete loop: designed poles moved (continuous)",
         _fmt(result.start_certificate.details["full_loop"]["max_deviation"]),
         _fmt(result.certificate.details["full_loop"]["max_deviation"])),
        ("complete loop: designed poles moved (sampled)",
         _fmt(result.start_certificate.details["sampled_loop"]["max_deviation"]),
         _fmt(result.certificate.details["sampled_loop"]["max_deviation"])),
    ])
    lines += ["", "## Missions (quadsym's simulation)", ""]
    rows = []
    for mission, m in result.tuned_claims["missions"].items():
        s = result.start_claims["missions"][mission]
        rows.append((mission, _fmt(s["rms_error_m"]), _fmt(m["rms_error_m"]), f"{m['rms_error_m'] / s['rms_error_m']:.3f}",
                     _fmt(s["err_percent"]), _fmt(m["err_percent"]), _fmt(s["max_tilt_rad"]), _fmt(m["max_tilt_rad"])))
    lines += table(["mission", "RMS start (m)", "RMS tuned (m)", "ratio", "Err% start", "Err% tuned",
                    "max tilt start (rad)", "max tilt tuned (rad)"], rows)
    lines += ["", "## Poles of the complete loop (per axis, continuous)", ""]
    lines += table(["axis", "start: slowest poles", "tuned: slowest poles"],
                   [(axis, ", ".join(f"{p[0]:.3f}{p[1]:+.3f}j" for p in result.start_claims["axes"][axis]["poles"][-3:]),
                     ", ".join(f"{p[0]:.3f}{p[1]:+.3f}j" for p in result.tuned_claims["axes"][axis]["poles"][-3:]))
                    for axis in start])
    lines += ["", "## Iterations (every validated design)", ""]
    lines += table(["#", "action", "alpha", "design (wn, zeta, lam)", "objective", "failed"],
                   [(str(it.number), it.action, ", ".join(f"{g} {a:.3g}" for g, a in it.alpha.items()),
                     "; ".join(f"{g} {v[0]:.3g}, {v[1]:.3g}, {v[2]:.3g}" for g, v in it.design.items()),
                     _fmt(it.objective), ", ".join(it.failed) or "none") for it in result.iterations])
    if result.tradeoff:
        lines += ["", "## Trade-off: objective vs wn (zeta, lambda optimised at each wn)", "",
                  "Each group's wn fixed, zeta and lambda from the NLP, the other group at the tuned design; "
                  "the objective is the group's own decay rate (decay) or the missions' mean RMS (tracking); "
                  "the active constraint is the NLP's, or the first the validation found violated.", ""]
        lines += table(["group", "wn (rad/s)", "zeta", "lam (1/s)", f"objective ({unit})", "active constraint"],
                       [(r["group"], _fmt(r["wn"]), _fmt(r["zeta"]) if r["nlp_feasible"] else "-",
                         _fmt(r["lam"]) if r["nlp_feasible"] else "-", _fmt(r["objective"]), r["active"])
                        for r in result.tradeoff])
        lines += ["", "![trade-off](tradeoff.png)"]
    lines += ["", "![comparison](comparison.png)", "", "The certificate of the tuned design: [certificate.md](certificate.md).", ""]
    return "\n".join(lines)


def tradeoff_plot(result, path):
    """Objective vs wn per axis group, each point labelled with its active constraint.

    Parameters
    ----------
    result : TuneResult
        The tuning (its ``tradeoff``).
    path : str or os.PathLike
        PNG file to write.
    """
    from matplotlib.figure import Figure

    groups = list(dict.fromkeys(r["group"] for r in result.tradeoff)) or ["-"]
    fig = Figure(figsize=(6.5 * len(groups), 4.2), layout="constrained")
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    unit = "1/s" if result.objective == "decay" else "m"
    for ax, group in zip(axes, groups):
        rows = [r for r in result.tradeoff if r["group"] == group and r["objective"] is not None]
        ok = [r for r in rows if not r["failed"]]
        bad = [r for r in rows if r["failed"]]
        ax.plot([r["wn"] for r in ok], [r["objective"] for r in ok], "o-", label="all constraints met")
        ax.plot([r["wn"] for r in bad], [r["objective"] for r in bad], "x", color="tab:red", label="a constraint violated")
        for r in rows:
            ax.annotate(r["active"], (r["wn"], r["objective"]), fontsize=7, rotation=20, xytext=(3, 4),
                        textcoords="offset points")
        for which, marker in (("start", "s"), ("tuned", "*")):
            design = result.start if which == "start" else result.tuned
            claims = result.start_claims if which == "start" else result.tuned_claims
            value = (min(claims["axes"][a]["decay"] for a in group) if result.objective == "decay"
                     else result.objective_value(which))
            ax.plot([design.axes[group[0]].natural_frequency], [value], marker, ms=11, label=which)
        ax.set_xlabel(f"wn of {group} (rad/s)")
        ax.set_ylabel(f"{'decay rate of the group' if result.objective == 'decay' else 'mean RMS error'} ({unit})")
        ax.set_title(f"axes {group}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def comparison_plot(result, path):
    """Complete-loop poles and the missions' RMS error, start against tuned.

    Parameters
    ----------
    result : TuneResult
        The tuning.
    path : str or os.PathLike
        PNG file to write.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    for which, marker in (("start", "o"), ("tuned", "x")):
        claims = result.start_claims if which == "start" else result.tuned_claims
        for axis, values in claims["axes"].items():
            poles = [p for p in values["poles"] if p[0] > -15]
            left.plot([p[0] for p in poles], [p[1] for p in poles], marker, label=f"{which} {axis}", alpha=0.8)
    left.axvline(0.0, color="k", lw=0.8)
    left.set_xlabel("Re (1/s)")
    left.set_ylabel("Im (1/s)")
    left.set_title("slow poles of the complete loop (per axis)")
    left.grid(True, alpha=0.3)
    left.legend(fontsize=7, ncol=2)
    missions = list(result.tuned_claims["missions"])
    x = range(len(missions))
    left_bars = [result.start_claims["missions"][m]["rms_error_m"] for m in missions]
    right_bars = [result.tuned_claims["missions"][m]["rms_error_m"] for m in missions]
    right.bar([k - 0.2 for k in x], left_bars, width=0.4, label="start")
    right.bar([k + 0.2 for k in x], right_bars, width=0.4, label="tuned")
    right.set_xticks(list(x), missions, rotation=20)
    right.set_ylabel("RMS position error (m)")
    right.set_title("missions flown in quadsym's simulation")
    right.legend()
    fig.savefig(path, dpi=110)


def write_tune(result, out, force=False):
    """Write :data:`TUNE_FILES` and the tuned design's certificate into ``out``.

    Parameters
    ----------
    result : TuneResult
        The tuning.
    out : str or os.PathLike
        Directory (created if missing).
    force : bool, optional
        Overwrite existing files. Default False.

    Returns
    -------
    dict
        File name -> path written.

    Raises
    ------
    OutputExistsError
        If a file exists and ``force`` is False.
    """
    from pathlib import Path

    from quadsym.common.errors import OutputExistsError
    from quadsym.design.gains import design_gains
    from quadsym.verify.certificate import write_certificate

    out = Path(out)
    files = {name: out / name for name in TUNE_FILES}
    existing = [str(p) for p in files.values() if p.exists()]
    if existing and not force:
        raise OutputExistsError(f"--out: {existing[0]} exists (use --force to overwrite)")
    out.mkdir(parents=True, exist_ok=True)
    files["design.toml"].write_text(design_toml(result.tuned))
    files["gains.json"].write_text(json.dumps(design_gains(result.tuned).to_dict(), indent=2, default=str) + "\n")
    files["tune.json"].write_text(json.dumps(result_dict(result), indent=2) + "\n")
    files["tune.md"].write_text(markdown(result))
    tradeoff_plot(result, files["tradeoff.png"])
    comparison_plot(result, files["comparison.png"])
    paths = {k: str(v) for k, v in files.items()}
    paths.update(write_certificate(result.certificate, out, force=force))
    return paths
