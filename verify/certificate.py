"""The verification certificate of a design: every claim with its measured value, bound and verdict.

``quadsym verify`` builds it with :func:`certify` and writes it with
:func:`write_certificate` (Markdown, JSON and figures).
"""

import json
import math
from functools import lru_cache
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadsym.common.escape import markdown_code
from quadsym.design.gains import design_gains, designed_roots

from .claims import Claim
from .roots import check_roots

__all__ = ["Certificate", "certify", "write_certificate", "interval_line", "TILT_SCENARIOS", "CERTIFICATE_FILES"]

#: Files :func:`write_certificate` writes.
CERTIFICATE_FILES = ("certificate.md", "certificate.json", "poles.png", "lyapunov.png", "step.png", "bode.png",
                     "nyquist.png")

#: Scenarios flown to check Assumption 3 (|phi|, |theta| <= pi/6).
TILT_SCENARIOS = ("circle", "figure8", "waypoints", "square")


@dataclass
class Certificate:
    """Claims, margins and the data behind the figures.

    Parameters
    ----------
    design_name : str
        Name of the verified design.
    rate : float
        Controller rate (Hz) of the sampled-loop claims and the flights.
    attitude_lag : float
        Inner-loop lag the outer-loop claims assume (s); 0 is ideal.
    claims : list of Claim
        Every checked statement.
    margins : dict
        ``attitude_lag_s`` (s), ``min_rate_hz`` (Hz), ``mass_error_pct`` and
        ``mass_error_range_pct`` (percent of the design mass); ``axes``: per
        axis ``gain_margin_db`` (dB), ``gain_reduction_margin_db`` (dB),
        ``phase_margin_deg`` (deg), ``delay_margin_s`` (s), ``crossover_rad_s``
        and ``phase_crossover_rad_s`` (rad/s) of the continuous loop
        (``quadsym.linear.loops``), ``stable``, ``unstable_poles`` and ``reason`` (an unstable loop's
        margins are nan, null in JSON, with the reason ``"unstable (N right-half-plane poles)"``), and
        ``loop``, what its plant is.
    details : dict, optional
        Pole reports, the error-dynamics check, the flight's Lyapunov
        summary and tilts (plain JSON).
    figures : dict, optional
        Objects the figures are drawn from (pole reports, gains, flight, loops).
    inner : str, optional
        The inner model the claims use (:meth:`quadsym.design.inner.InnerModel.describe`).
    interval : dict, optional
        The certificate over the inner model's interval (``quadsym.verify.interval``): the models
        certified and the worst model per claim; or ``{"point_estimate": True, "reason": ...}`` for a
        design with an interval certified at its point estimate only. None: the design has no interval.
    """

    design_name: str
    rate: float
    attitude_lag: float
    claims: list
    margins: dict
    details: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict, repr=False)
    inner: str = "builtin"
    interval: dict = None

    @property
    def point_estimate(self):
        """True if the claims hold for the point estimate only (no interval, or ``--point-estimate``)."""
        return self.interval is None or bool(self.interval.get("point_estimate"))

    @property
    def passed(self):
        """True if every claim passed."""
        return all(c.passed for c in self.claims)

    def to_dict(self):
        """The JSON object ``quadsym verify --json`` prints (an infinite margin is null).

        Returns
        -------
        dict
            ``design``, ``passed``, ``rate_hz`` (Hz), ``attitude_lag_s`` (s),
            ``inner``, ``point_estimate`` (bool), ``interval`` (the models and the worst model per
            claim, or None), ``claims``, ``margins``, ``details``; non-finite floats are None.
        """
        return _finite({
            "design": self.design_name,
            "passed": self.passed,
            "rate_hz": self.rate,
            "attitude_lag_s": self.attitude_lag,
            "inner": self.inner,
            "point_estimate": self.point_estimate,
            "interval": self.interval,
            "claims": [c.to_dict() for c in self.claims],
            "margins": self.margins,
            "details": self.details,
        })


def _finite(value):
    """The value with every non-finite float replaced by None (strict JSON has no Infinity)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@lru_cache(maxsize=1)
def _error_dynamics():
    """The batched Lyapunov check of (12), once per process: it does not depend on the design, and
    ``quadsym tune`` certifies several designs in a row."""
    from .lyapunov import check_error_dynamics

    return check_error_dynamics()


def _claim(name, value, bound, relation="<="):
    passed = value <= bound if relation == "<=" else value >= bound
    return Claim(name, bool(passed and math.isfinite(value)), float(value), float(bound), relation)


#: Success probability a campaign claim certifies, and its confidence.
CAMPAIGN_TARGET, CAMPAIGN_CONFIDENCE = 0.99, 0.95


class _Reported(list):
    """A list of claims that tells ``on_claim`` of each one appended."""

    def __init__(self, on_claim):
        super().__init__()
        self.on_claim = on_claim

    def append(self, claim):
        super().append(claim)
        if self.on_claim is not None:
            self.on_claim(claim)

    def extend(self, claims):
        for claim in claims:
            self.append(claim)


def certify(design, rate=100.0, attitude_lag=0.0, gains=None, fly=True, on_claim=None, campaign=0, workers=1):
    """Verify a design.

    Parameters
    ----------
    design : Design
        The design to verify (its PID loop, :class:`~quadsym.sim.closed_loop.LoopConfig`).
    rate : float
        Controller rate (Hz) of the sampled-loop claims and the flights.
    attitude_lag : float
        First-order lag (s) the outer-loop claims assume for the inner loop; 0 is ideal.
        With the builtin inner model only: it equals a first-order inner model
        of that lag, gain 1 and no delay (``quadsym.design.inner.first_order_inner``).
    gains : DesignGains, optional
        Gains to verify instead of the design's own (to check that corrupted gains are caught).
    fly : bool
        Fly the scenarios (Assumption 3 and the Lyapunov function along a flight).
    on_claim : callable, optional
        Called with each :class:`Claim` as soon as it is decided (``quadsym verify``
        prints them so).
    campaign : int
        Also fly this many figure-8 missions under the default uncertainty
        (``quadsym.campaign``) and claim that the success probability is at
        least 99 % with 95 % confidence (one-sided Clopper-Pearson bound; it
        takes 299 flights without a failure to pass). Default 0: no campaign.
    workers : int
        Local processes of the campaign.

    Returns
    -------
    Certificate
        The claims (roots, error dynamics, margins, complete-loop poles and,
        with ``fly``, the flights), the margins and the data of the figures.
        With the design's builtin inner model the complete loop is quadsym's
        own (plant, motors, attitude PID, mixer, linearised); with a first-
        or second-order one it is the outer law x that model x the double
        integrator per axis (delays by Pade), and the flights fly the
        point-mass vehicle of ``quadsym.missions.inner_mission``.

    Raises
    ------
    ParameterError
        If ``rate`` is not > 0, ``attitude_lag`` is not a finite number >= 0,
        or ``attitude_lag`` is not 0 with a parametric inner model.
    """
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.common.checks import positive as _positive

    from . import margins as mg
    from .full_loop import full_loop_poles, inner_model_loop_poles, sampled_loop_poles
    from .lyapunov import along_flight

    from numbers import Real

    from quadsym.common.errors import ParameterError
    from quadsym.design.params import Design

    if not isinstance(design, Design):
        raise ParameterError("design", design, "a quadsym.Design (e.g. quadsym.preset('ardrone2'))")
    rate = _positive("rate", rate, "Hz")
    if isinstance(attitude_lag, bool) or not isinstance(attitude_lag, Real) or not (
            attitude_lag >= 0 and math.isfinite(attitude_lag)):
        raise ParameterError("attitude_lag", attitude_lag, "a finite number >= 0 (s)")
    builtin = design.inner.builtin
    if not builtin and attitude_lag != 0:
        raise ParameterError("attitude_lag", attitude_lag,
                             "0 with a design that has its own [inner] model (put the lag there)")
    cfg = LoopConfig(design, "pid", rate=rate)
    gains = gains or design_gains(design)
    grav = design.vehicle.gravity
    claims = _Reported(on_claim)
    claims.extend(check_roots(gains))

    lyap = dict(_error_dynamics())  # a copy: the details are the caller's
    claims.append(_claim("error dynamics (12): L of (46) never increases (largest relative step increase)",
                         lyap["max_increase"], 1e-12))
    claims.append(_claim("error dynamics (12): L_dot = -r^T (P1 K_r/m) r (largest relative error)",
                         lyap["max_rate_error"], 1e-10))

    lags, rates, lighter, heavier, deviations = [], [], [], [], []
    for axis, g in gains.axes.items():
        designed = designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
        channel = None if builtin else design.inner.channel(axis)
        lags.append(mg.attitude_lag_margin(grav, g.p, g.i, g.d))
        # what sampling must preserve: the continuous loop's counterparts of the designed poles (the designed
        # ones themselves with an ideal inner loop); how far the inner loop moves them is the complete-loop claim
        continuous = (mg.outer_axis_poles(grav, g.p, g.i, g.d, attitude_lag) if builtin
                      else mg.inner_axis_poles(grav, g.p, g.i, g.d, channel))
        targets = mg.counterparts(continuous, designed)
        rates.append(mg.min_rate(grav, g.p, g.i, g.d, targets, tau=attitude_lag, channel=channel))
        sampled_poles = (mg.sampled_axis_poles(grav, g.p, g.i, g.d, rate, attitude_lag) if builtin
                         else mg.sampled_inner_axis_poles(grav, g.p, g.i, g.d, rate, channel))
        deviations.append(mg.pole_deviation(sampled_poles, targets, rate))
        if axis == "z":
            low, high = mg.mass_margin(grav, g.p, g.i, g.d, g.damping_ratio)
            lighter.append(low)
            heavier.append(high)
    lag_margin, min_rate = min(lags), max(rates)
    if builtin:
        claims.append(_claim(f"outer loop stable with an attitude lag of {attitude_lag:g} s "
                             "(lag vs largest stable lag)", attitude_lag, lag_margin))
    outer = "sampled outer loop" if builtin else "sampled outer loop through the inner model"
    which = "designed poles" if builtin and attitude_lag == 0 else "the continuous loop's designed-pole counterparts"
    claims.append(_claim(f"{outer} at {rate:g} Hz: {which} within 5 % (largest deviation)",
                         max(deviations), 0.05))
    claims.append(_claim("controller rate at least the minimum for 5 % (Hz)", rate, min_rate, ">="))

    if builtin:
        full, sampled = full_loop_poles(cfg), sampled_loop_poles(cfg)
        loop = "complete loop (plant + inner + outer)"
    else:
        full, sampled = inner_model_loop_poles(design, rate)
        loop = "complete loop (outer law + inner model + double integrator, delays by Pade)"
    claims.append(_claim(f"{loop}, continuous: stable (largest real part, 1/s)",
                         float(np.max(full.poles.real)), 0.0 - 1e-12))
    claims.append(_claim("complete loop, continuous: designed poles within 10 % (largest deviation)",
                         full.max_deviation, 0.10))
    claims.append(_claim(f"complete loop sampled at {rate:g} Hz: stable (largest |z|)",
                         float(np.max(np.abs(sampled.poles))), 1.0 - 1e-12))

    from quadsym.linear.loops import loop_transfer

    loops = {axis: loop_transfer(design, axis) for axis in gains.axes}
    axis_margins = {axis: {**lt.margins().to_dict(), "loop": lt.source} for axis, lt in loops.items()}
    # an unstable loop has no delay margin: the claim needs every axis' loop stable first (value nan: fails)
    stable = all(m["stable"] for m in axis_margins.values())
    smallest = min(m["delay_margin_s"] for m in axis_margins.values()) if stable else math.nan
    claims.append(_claim(f"loops stable and their delay margin covers the zero-order hold at {rate:g} Hz, T/2 "
                         "(smallest over axes, s; none if a loop is unstable)", smallest, 0.5 / rate, ">="))

    details = {"full_loop": full.to_dict(), "sampled_loop": sampled.to_dict(), "error_dynamics_check": lyap}
    figures = {"full": full, "sampled": sampled, "gains": gains, "loops": loops}
    if fly:
        from quadsym.sim.scenario_metrics import scenario_metrics
        if builtin:
            from quadsym.missions.mission import simulate
        else:
            from quadsym.missions.inner_mission import simulate_inner as simulate

        tilts = {}
        for scenario in TILT_SCENARIOS:
            result = simulate(design, scenario, "pid", rate=rate)
            # the vehicle's attitude, not the command (a clipped command says nothing about the vehicle)
            tilts[scenario] = scenario_metrics(result, scenario)["max_tilt_rad"]
            claims.append(_claim(f"{scenario}: the vehicle's |phi|, |theta| within pi/6 (Assumption 3) (largest, rad)",
                                 tilts[scenario], math.pi / 6))
            claims.append(_claim(f"{scenario}: the flight does not fail (quadsym.sim.failures) (failures found)",
                                 len(result.failures), 0))
        flown = simulate(design, "figure8", "backstepping", rate=rate)
        claims.append(_claim("figure-8 with the exact law: the flight does not fail (failures found)",
                             len(flown.failures), 0))
        flight = along_flight(flown)
        claims.append(_claim("figure-8 flight: L_dot equals (50) with the measured F~_d (largest relative error)",
                             flight["decomposition_error"], 1e-6))
        details["lyapunov_along_flight"] = {k: v for k, v in flight.items() if not isinstance(v, np.ndarray)}
        details["max_tilt_rad"] = tilts
        figures["flight"] = flight
    if campaign:
        claims.append(_campaign_claim(design, rate, campaign, workers, details))
    margins = {
        "attitude_lag_s": lag_margin,
        "min_rate_hz": min_rate,
        "mass_error_pct": 100.0 * min(-min(lighter), min(heavier)),
        "mass_error_range_pct": [100.0 * min(lighter), 100.0 * min(heavier)],
        "axes": axis_margins,
    }
    return Certificate(design.name, rate, attitude_lag, list(claims), margins, details, figures, design.inner.describe())


def _campaign_claim(design, rate, flights, workers, details):
    """Fly ``flights`` uncertain figure-8 missions; the claim on their success probability's lower bound."""
    from numbers import Integral

    from quadsym.campaign.flights import CampaignSpec
    from quadsym.campaign.run import run_campaign
    from quadsym.common.errors import ParameterError

    if isinstance(flights, bool) or not isinstance(flights, Integral) or flights < 0:
        raise ParameterError("campaign", flights, "a number of flights >= 0")
    result = run_campaign(CampaignSpec(design, int(flights), "figure8", "pid", seed=0, rate=rate), workers=workers,
                          keep_worst=0)
    s = result.summary
    s = {k: s[k] for k in ("flights", "successes", "success_rate", "clopper_pearson", "wilson", "lower_bound",
                           "failures", "worst")}
    details["campaign"] = s
    return _claim(f"{flights} figure-8 flights under the default uncertainty (quadsym.campaign): success probability "
                  f">= {100 * CAMPAIGN_TARGET:g} % with {100 * CAMPAIGN_CONFIDENCE:g} % confidence "
                  f"({s['successes']}/{flights} succeeded; one-sided Clopper-Pearson lower bound)",
                  s["lower_bound"], CAMPAIGN_TARGET, ">=")


def _markdown(cert):
    from quadsym.common.markdown import table

    m = cert.margins
    lines = [
        f"# Verification certificate: design {markdown_code(cert.design_name)}",
        "",
        (f"Controller rate {cert.rate:g} Hz; inner loop "
         f"{'ideal' if cert.attitude_lag == 0 else f'a {cert.attitude_lag:g} s lag'} in the outer-loop claims."
         if cert.inner.startswith("builtin") else
         f"Controller rate {cert.rate:g} Hz; every loop claim uses the design's inner model."),
        "",
        f"Inner model of the complete loop: {cert.inner}.",
        "",
        f"**Overall: {'PASS' if cert.passed else 'FAIL'}**",
        "",
        interval_line(cert),
        "",
        *table(["claim", "value", "bound", "result"],
               [(c.name, f"{c.value:.4g}", f"{c.relation} {c.bound:.4g}", "pass" if c.passed else "**FAIL**")
                for c in cert.claims]),
    ]
    if cert.interval and not cert.point_estimate:
        worst = cert.interval["worst"]
        lines += ["", "## Over the identified interval: the worst model per claim", ""]
        lines += table(["claim", "worst model", "value", "fails at"],
                       [(w["claim"], w["model"], f"{w['value']:.4g}", ", ".join(w["failed_at"]) or "-")
                        for w in worst])
        lines += ["", "Models:", ""]
        lines += table(["model", "parameters (point estimate elsewhere)", "certificate"],
                       [(m["label"], "; ".join(f"{c}.{k} = {v:.4g}" for c, kv in m["values"].items()
                                              for k, v in kv.items()) or "point estimate",
                         "PASS" if m["passed"] else "FAIL") for m in cert.interval["models"]])
    lines += [
        "",
        "## How far the guarantee survives a real inner loop",
        "",
        "The paper's guarantee (Theorem 1) holds for the error dynamics with F~_d = 0, a perfect inner loop.",
        f"- The outer loop stays stable for a first-order attitude lag up to **{m['attitude_lag_s']:.3f} s**",
        "  (largest over axes of tau s^4 + s^3 + gD s^2 + gP s + gI having all roots in the left half-plane).",
        f"- The controller must run at **{m['min_rate_hz']:.1f} Hz** or faster for the designed poles (their",
        "  counterparts in the continuous loop with the modelled inner loop) to stay within 5 % of their",
        "  continuous-time values.",
        f"- The fixed gains tolerate a mass error of **{m['mass_error_pct']:.1f} %** (from {m['mass_error_range_pct'][0]:.1f} %",
        f"  to +{m['mass_error_range_pct'][1]:.1f} %) with the altitude loop stable and within 10 % of the designed zeta;",
        "  x and y do not depend on the mass once the thrust has settled at m g.",
    ]
    full = cert.details["full_loop"]
    inner = ("the simulated inner loop (plant, motors, attitude PID, mixer)" if cert.inner.startswith("builtin")
             else "the design's inner model")
    lines += [
        f"- With {inner} the designed poles move by up to",
        f"  {100 * full['max_deviation']:.1f} % (continuous) and "
        f"{100 * cert.details['sampled_loop']['max_deviation']:.1f} % (sampled at {cert.rate:g} Hz).",
    ]
    if "lyapunov_along_flight" in cert.details:
        f = cert.details["lyapunov_along_flight"]
        lines += [
            f"- Along a simulated figure-8 with the exact law, L_dot > 0 on {100 * f['positive_fraction']:.1f} % of the samples",
            f"  (largest {f['max_L_dot']:.3g}); there the median |F~_d| is {f['force_error_where_positive']:.3g} N, against "
            f"{f['force_error_elsewhere']:.3g} N elsewhere: the increase comes from the inner loop's force error.",
        ]
    if "campaign" in cert.details:
        c = cert.details["campaign"]
        low, high = c["clopper_pearson"]
        lines += [
            f"- Of {c['flights']} figure-8 flights over the default uncertain plant and disturbances, "
            f"{c['successes']} succeeded",
            f"  (95 % Clopper-Pearson interval {100 * low:.2f}-{100 * high:.2f} %; failures: "
            f"{', '.join(f'{k} {v}' for k, v in c['failures'].items()) or 'none'}).",
        ]
    lines += ["", "## Frequency domain: loop margins per axis", "",
              "Each axis' loop broken at the outer law's acceleration command: L(s) = g (D s^2 + P s + I)/s x P(s), "
              "P the inner model x double integrator (builtin: the linearised vehicle with its attitude loop, "
              "motors and mixer); continuous, delays exact (`quadsym.linear.loops.loop_transfer`). The gain "
              "reduction margin is how far the gain may fall before the low-frequency, conditionally stable "
              "crossing reaches -1.", ""]
    def margin(a, key, fmt):  # an unstable loop has none (the reason in the row)
        return fmt.format(a[key]) if a.get("stable", True) else "none"

    lines += table(["axis", "gain margin (dB)", "gain reduction margin (dB)", "phase margin (deg)",
                    "delay margin (s)", "crossover (rad/s)", "loop"],
                   [(axis, margin(a, "gain_margin_db", "{:.2f}"), margin(a, "gain_reduction_margin_db", "{:.2f}"),
                     margin(a, "phase_margin_deg", "{:.1f}"), margin(a, "delay_margin_s", "{:.4f}"),
                     f"{a['crossover_rad_s']:.3f}",
                     a["loop"] + ("" if a.get("stable", True) else f" ({a['reason']}: no margins)"))
                    for axis, a in m["axes"].items()])
    lines += ["", "![Bode plot](bode.png)", "", "![Nyquist plot](nyquist.png)", ""]
    lines += ["", "## Poles of the complete loop (continuous), designed ones identified", ""]
    lines += table(["axis", "designed", "found", "deviation"],
                   [(axis, f"{row['designed'][0]:.4f}{row['designed'][1]:+.4f}j",
                     f"{row['found'][0]:.4f}{row['found'][1]:+.4f}j", f"{100 * row['deviation']:.2f} %")
                    for axis, rows in full["designed"].items() for row in rows])
    others = "attitude, yaw, motors" if cert.inner.startswith("builtin") else "inner model, Pade approximations"
    lines += ["", f"Other poles ({others}): " + ", ".join(
        f"{o['pole'][0]:.2f}{o['pole'][1]:+.2f}j (zeta {o['zeta']:.2f})" for o in full["others"]), "",
        "![poles](poles.png)", "", "![Lyapunov function](lyapunov.png)", "", "![error step response](step.png)", ""]
    return "\n".join(lines)


def interval_line(cert):
    """One line: over which models the claims hold (the interval's, or the point estimate only).

    Parameters
    ----------
    cert : Certificate
        The certificate.

    Returns
    -------
    str
        E.g. ``"certified over the identified interval: 17 models (nominal, 8 corners, 8 Latin-hypercube
        samples); every claim at its worst model"`` or ``"point estimate only: ..."``.
    """
    iv = cert.interval
    if iv is None:
        return "point estimate only: the design's inner model has no interval"
    if iv.get("point_estimate"):
        return f"point estimate only: {iv['reason']}"
    return (f"certified over the identified interval: {len(iv['models'])} models (nominal, {iv['corners']} corners, "
            f"{iv['samples']} Latin-hypercube samples); every claim at its worst model")


def write_certificate(cert, out, force=False):
    """Write certificate.md, certificate.json and the figures into ``out``.

    Parameters
    ----------
    cert : Certificate
        From :func:`certify`.
    out : str or os.PathLike
        Directory (created if missing).
    force : bool, optional
        Overwrite existing files. Default False.

    Returns
    -------
    dict
        File name (:data:`CERTIFICATE_FILES`) -> path written.

    Raises
    ------
    quadsym.outputs.flight_files.OutputExistsError
        If a file exists and ``force`` is False.
    """
    from quadsym.common.errors import OutputExistsError

    from .certificate_plots import bode_plot, lyapunov_plot, nyquist_plot, pole_plot, step_plot

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"--out: {str(out)!r} exists and is not a directory")
    files = {name: out / name for name in CERTIFICATE_FILES}
    existing = [str(p) for p in files.values() if p.exists()]
    if existing and not force:
        raise OutputExistsError(f"--out: {existing[0]} exists (use --force to overwrite)")
    out.mkdir(parents=True, exist_ok=True)
    files["certificate.json"].write_text(json.dumps(cert.to_dict(), indent=2) + "\n")
    files["certificate.md"].write_text(_markdown(cert))
    pole_plot(cert, files["poles.png"])
    lyapunov_plot(cert, files["lyapunov.png"])
    step_plot(cert, files["step.png"])
    bode_plot(cert, files["bode.png"])
    nyquist_plot(cert, files["nyquist.png"])
    return {k: str(v) for k, v in files.items()}
