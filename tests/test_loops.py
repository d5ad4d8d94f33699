"""Loop transfer functions and margins (issue 13): checked against closed forms, python-control's own
margins, the Routh bound, hand-computed closed-loop poles, the 6-DOF linearisation and a simulation."""

import json
import math
import subprocess

import control as ct
import numpy as np
import pytest

from quadsym import design_gains, preset
from quadsym.design.inner import InnerAxis, InnerModel, first_order_inner
from quadsym.linear.loops import (PADE_ORDER, axis_plant_state_space, loop_margins, loop_transfer,
                                  outer_controller)
from quadsym.verify import margins as mg

DESIGN = preset("ardrone2")
G = DESIGN.vehicle.gravity


def _second_order(wn=25.0, zeta=0.7, delay=0.0, gain=1.0, lag=0.0, thrust=None):
    axis = {c: InnerAxis("second-order", natural_frequency=wn, damping_ratio=zeta, delay=delay, gain=gain, lag=lag,
                         name=f"inner.{c}") for c in ("roll", "pitch")}
    return InnerModel("second-order", thrust=thrust, **axis)


# --- margins against closed forms and python-control -----------------------------------------

@pytest.mark.parametrize("kp, kd", [(1.0, 1.0), (4.0, 0.5), (0.3, 2.0)])
def test_pd_on_a_double_integrator_has_the_analytic_margins(kp, kd):
    """L = (kd s + kp)/s^2: |L| = 1 at w^2 = (kd^2 + sqrt(kd^4 + 4 kp^2))/2, PM = atan(kd w / kp), no GM."""
    margins = loop_margins(lambda w: (kd * 1j * w + kp) / (1j * w) ** 2)
    wc = math.sqrt((kd**2 + math.sqrt(kd**4 + 4 * kp**2)) / 2)
    pm = math.atan(kd * wc / kp)
    assert margins.crossover_rad_s == pytest.approx(wc, rel=1e-9)
    assert margins.phase_margin_deg == pytest.approx(math.degrees(pm), rel=1e-9)
    assert margins.delay_margin_s == pytest.approx(pm / wc, rel=1e-9)
    assert margins.gain_margin_db == math.inf


def test_pure_delay_loop_gain_margin_is_analytic():
    """L = k e^{-s tau}/s: crossover k, PM 90 - k tau (deg in rad), GM at w = pi/(2 tau): 1/|L| = pi/(2 k tau)."""
    k, tau = 2.0, 0.1
    margins = loop_margins(lambda w: k * np.exp(-1j * w * tau) / (1j * w))
    assert margins.crossover_rad_s == pytest.approx(k, rel=1e-9)
    assert margins.phase_margin_deg == pytest.approx(math.degrees(math.pi / 2 - k * tau), rel=1e-9)
    assert margins.delay_margin_s == pytest.approx((math.pi / 2 - k * tau) / k, rel=1e-9)
    assert margins.phase_crossover_rad_s == pytest.approx(math.pi / (2 * tau), rel=1e-9)
    assert margins.gain_margin_db == pytest.approx(20 * math.log10(math.pi / (2 * k * tau)), rel=1e-9)


@pytest.mark.parametrize("tau", [0.05, 0.2, 0.5])
def test_margins_equal_python_controls_on_a_hand_built_loop(tau):
    """PID x first-order lag x double integrator, built by hand from the gains: every crossing agrees."""
    g = design_gains(DESIGN).axes["x"]
    hand = ct.tf([G * g.d, G * g.p, G * g.i], [1, 0]) * ct.tf([1], [tau, 1, 0, 0])
    gm, pm, _, w180, wc, _ = ct.stability_margins(hand, returnall=True)
    ours = loop_transfer(DESIGN.with_inner(first_order_inner(tau)), "x").margins()
    assert ours.crossover_rad_s == pytest.approx(wc[0], rel=1e-8) and len(wc) == 1
    assert ours.phase_margin_deg == pytest.approx(pm[0], rel=1e-8)
    assert ours.delay_margin_s == pytest.approx(math.radians(pm[0]) / wc[0], rel=1e-8)
    upper = [k for k in gm if k > 1]
    lower = [k for k in gm if k < 1]
    assert lower  # the integrator and the double integrator: conditionally stable at low frequency
    assert ours.gain_reduction_margin_db == pytest.approx(20 * math.log10(max(lower)), rel=1e-8)
    if upper:
        assert ours.gain_margin_db == pytest.approx(20 * math.log10(min(upper)), rel=1e-8)
    else:  # phase tends to -180 from above (relative degree 2): no crossing, an infinite gain margin
        assert ours.gain_margin_db == math.inf
    # python-control's single-number answer is one of ours (the crossing nearest to 0 dB)
    gm1, pm1, *_ = ct.stability_margins(hand)
    assert 20 * math.log10(gm1) in (pytest.approx(ours.gain_margin_db), pytest.approx(ours.gain_reduction_margin_db))
    assert pm1 == pytest.approx(ours.phase_margin_deg)


def test_delay_margin_is_where_the_loop_loses_its_phase_margin():
    """Adding the delay margin as a pure delay brings the phase margin to 0 and the Pade poles to the axis."""
    model = _second_order(wn=20.0, zeta=0.6)
    margins = loop_transfer(DESIGN.with_inner(model), "x").margins()
    delayed = DESIGN.with_inner(_second_order(wn=20.0, zeta=0.6, delay=margins.delay_margin_s))
    loop = loop_transfer(delayed, "x")
    assert abs(loop.margins().phase_margin_deg) < 1e-6
    poles = loop.closed_loop_poles()
    assert abs(np.max(poles.real)) < 1e-3
    assert np.min(np.abs(poles - 1j * margins.crossover_rad_s)) < 1e-3 * margins.crossover_rad_s


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_routh_bound_equals_the_frequency_domain_lag_margin(axis):
    """verify/margins.py's first-order-lag (Hurwitz) bound = the lag at which the loop's phase margin hits 0."""
    g = design_gains(DESIGN).axes[axis]
    routh = mg.attitude_lag_margin(G, g.p, g.i, g.d)
    assert mg.frequency_lag_margin(DESIGN, axis) == pytest.approx(routh, rel=1e-9)


def test_frequency_response_is_exact_and_pade_close():
    loop = loop_transfer(DESIGN.with_inner(_second_order(delay=0.05)), "y")
    w = np.array([0.3, 3.0, 30.0])
    s = 1j * w
    g = design_gains(DESIGN).axes["y"]
    exact = G * (g.d * s**2 + g.p * s + g.i) / s * 625.0 / (s**2 + 35.0 * s + 625.0) / s**2 * np.exp(-0.05 * s)
    assert np.allclose(loop.response(w), exact, rtol=1e-12)
    assert np.allclose(loop.pade()(s), exact, rtol=1e-6)
    assert isinstance(loop.rational, ct.TransferFunction) and loop.delay == 0.05


def test_rate_adds_half_a_period():
    assert loop_transfer(DESIGN, "x", rate=50.0).delay == pytest.approx(0.01)
    with pytest.raises(ValueError, match="axis"):
        loop_transfer(DESIGN, "w")
    with pytest.raises(ValueError, match="rate"):
        loop_transfer(DESIGN, "x", rate=0)


# --- complete-loop poles -------------------------------------------------------------------------

def test_inner_model_poles_are_the_hand_computed_ones():
    """First-order k/(tau s + 1): tau s^4 + s^3 + k g (D s^2 + P s + I); second-order
    k wn^2/(s^2 + 2 zeta wn s + wn^2): (s^2 + 2 zeta wn s + wn^2) s^3 + k wn^2 g (D s^2 + P s + I)."""
    g = design_gains(DESIGN).axes["x"]
    tau, k = 0.12, 0.9
    first = InnerAxis("first-order", tau=tau, gain=k)
    expected = np.roots([tau, 1, k * G * g.d, k * G * g.p, k * G * g.i])
    assert np.allclose(np.sort_complex(mg.inner_axis_poles(G, g.p, g.i, g.d, first)), np.sort_complex(expected))
    wn, zeta = 15.0, 0.5
    second = InnerAxis("second-order", natural_frequency=wn, damping_ratio=zeta, gain=k)
    poly = np.polyadd(np.polymul([1, 2 * zeta * wn, wn**2], [1, 0, 0, 0]), k * wn**2 * G * np.array([g.d, g.p, g.i]))
    assert np.allclose(np.sort_complex(mg.inner_axis_poles(G, g.p, g.i, g.d, second)), np.sort_complex(np.roots(poly)))


def test_first_order_inner_model_equals_the_attitude_lag_path():
    """The lag path of verify (sampled_axis_poles, outer_axis_poles with tau) = a first-order inner model."""
    g = design_gains(DESIGN).axes["z"]
    channel = first_order_inner(0.08).channel("z")
    assert np.allclose(np.sort_complex(mg.sampled_axis_poles(G, g.p, g.i, g.d, 50.0, 0.08)),
                       np.sort_complex(mg.sampled_inner_axis_poles(G, g.p, g.i, g.d, 50.0, channel)))
    assert np.allclose(np.sort_complex(mg.outer_axis_poles(G, g.p, g.i, g.d, 0.08)),
                       np.sort_complex(mg.inner_axis_poles(G, g.p, g.i, g.d, channel)))


def test_builtin_loop_closes_on_the_complete_linearised_loop():
    """The builtin x and z loops, closed, have their poles among the 6-DOF complete loop's (verify.full_loop)."""
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.verify.full_loop import full_loop_poles

    everything = full_loop_poles(LoopConfig(DESIGN, "pid", rate=100.0)).poles
    for axis in ("x", "z"):
        loop = loop_transfer(DESIGN, axis)
        assert "builtin" in loop.source
        for p in loop.closed_loop_poles():
            assert np.min(np.abs(everything - p)) < 1e-5 * max(abs(p), 1.0), (axis, p)
        w = np.logspace(-1, 2, 5)
        assert np.allclose(loop.rational(1j * w), loop.response(w), rtol=1e-8)


def test_axis_plant_state_space_is_channel_times_double_integrator():
    channel = InnerAxis("second-order", natural_frequency=10.0, damping_ratio=0.4, lag=0.03, delay=0.02)
    plant = axis_plant_state_space(channel)
    w = np.array([0.5, 5.0])
    position = np.array([np.asarray(plant(1j * x))[0, 0] for x in w])
    exact = channel.response(w) / (1j * w) ** 2
    assert np.allclose(position, exact, rtol=1e-6)
    assert plant.nstates == 2 + 3 + PADE_ORDER


# --- verify --------------------------------------------------------------------------------------

def test_attitude_lag_option_equals_a_first_order_inner_model():
    from quadsym.verify.certificate import certify

    tau = 0.1
    lagged = certify(DESIGN, attitude_lag=tau, fly=False)
    modelled = certify(DESIGN.with_inner(first_order_inner(tau)), fly=False)
    shared = ("sampled outer loop", "controller rate")
    for start in shared:
        a = next(c for c in lagged.claims if c.name.startswith(start))
        b = next(c for c in modelled.claims if c.name.startswith(start))
        assert (a.value, a.bound, a.passed) == pytest.approx((b.value, b.bound, b.passed), rel=1e-9), start
    lag_claim = next(c for c in lagged.claims if "attitude lag" in c.name)
    stable = next(c for c in modelled.claims if "inner model" in c.name and "stable" in c.name)
    assert lag_claim.passed == stable.passed
    assert lagged.margins["attitude_lag_s"] == modelled.margins["attitude_lag_s"]
    with pytest.raises(ValueError, match="attitude_lag"):
        certify(DESIGN.with_inner(first_order_inner(tau)), attitude_lag=0.1, fly=False)


def _write(tmp_path, delay):
    path = tmp_path / "identified.toml"
    path.write_text(f"""preset = "ardrone2"
[inner]
model = "second-order"
[inner.pitch]
wn = 25.0
zeta = 0.7
delay_s = {delay}
[inner.roll]
wn = 25.0
zeta = 0.7
delay_s = {delay}
""")
    return path


def test_verify_design_file_json_has_the_margins(quadsym_exe, tmp_path):
    out = subprocess.run([quadsym_exe, "verify", "--design", str(_write(tmp_path, 0.02)), "--no-flights", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    data = json.loads(out.stdout)
    assert data["passed"] and data["inner"].startswith("x <- pitch: second-order wn 25")
    for axis in ("x", "y", "z"):
        m = data["margins"]["axes"][axis]
        for key in ("gain_margin_db", "phase_margin_deg", "delay_margin_s", "crossover_rad_s"):
            assert key in m
        assert m["phase_margin_deg"] > 30 and m["delay_margin_s"] > 0.1
    assert data["margins"]["axes"]["z"]["gain_margin_db"] is None  # ideal thrust: no -180 crossing (inf -> null)
    names = [c["name"] for c in data["claims"]]
    assert any("inner model" in n for n in names) and not any("attitude lag" in n for n in names)


def test_verify_refuses_a_large_delay_naming_the_claim(quadsym_exe, tmp_path):
    out = subprocess.run([quadsym_exe, "verify", "--design", str(_write(tmp_path, 0.5)), "--no-flights"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 1, out.stdout + out.stderr
    failed = [line for line in out.stdout.splitlines() if line.startswith("FAIL")]
    assert any("complete loop (outer law + inner model" in line and "stable" in line for line in failed)
    assert out.stdout.rstrip().endswith("certificate: FAIL")
    both = subprocess.run([quadsym_exe, "verify", "--design", str(_write(tmp_path, 0.0)), "--attitude-lag", "0.1",
                           "--no-flights"], capture_output=True, text=True, timeout=120)
    assert both.returncode == 2 and "--attitude-lag" in both.stderr and len(both.stderr.splitlines()) == 1


def test_gains_outer_from_inner(quadsym_exe, tmp_path):
    path = tmp_path / "paper.toml"
    path.write_text('preset = "ardrone2"\n[design]\nwn = 3.0\n[inner]\nmodel = "second-order"\n'
                    '[inner.pitch]\nwn = 1.26\nzeta = 0.60\n[inner.roll]\nwn = 1.22\nzeta = 0.59\n')
    out = subprocess.run([quadsym_exe, "gains", "--design", str(path), "--outer-from-inner", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    axes = json.loads(out.stdout)["axes"]
    assert (axes["x"]["wn"], axes["x"]["zeta"], axes["y"]["wn"], axes["y"]["zeta"]) == (1.26, 0.60, 1.22, 0.59)
    assert axes["z"]["wn"] == 3.0
    plain = subprocess.run([quadsym_exe, "gains", "--design", str(path), "--json"], capture_output=True, text=True,
                           timeout=120)
    assert json.loads(plain.stdout)["axes"]["x"]["wn"] == 3.0  # never implicit
    refused = subprocess.run([quadsym_exe, "gains", "--outer-from-inner"], capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and "--outer-from-inner" in refused.stderr


# --- simulation through the inner model ----------------------------------------------------------

def test_simulation_through_the_inner_model_matches_the_linear_prediction():
    """run_inner_loop vs an independent sampled linear loop: c2d(channel x 1/s^2, ZOH) with the discrete PID."""
    from quadsym.missions.inner_mission import run_inner_loop

    thrust = InnerAxis("first-order", tau=0.05, name="inner.thrust")
    design = DESIGN.with_inner(_second_order(wn=20.0, zeta=0.6, delay=0.02, lag=0.03, thrust=thrust))
    rate, periods, step = 100.0, 600, np.array([0.05, -0.04, 0.03])
    start = np.array([0.0, 0.0, 0.75])
    refs = np.zeros((periods, 9))
    refs[:, 0:3] = start + step
    flown = run_inner_loop(design, refs, rate=rate)
    period = 1.0 / rate
    gains = design_gains(design).axes
    for k, axis in enumerate("xyz"):
        g = gains[axis]
        plant = ct.c2d(axis_plant_state_space(design.inner.channel(axis)), period, "zoh")
        a, b = np.asarray(plant.A), np.asarray(plant.B)[:, 0]
        x = np.zeros(a.shape[0])
        sigma = -step[k] / g.lam  # the PID's start where it equals the backstepping law
        predicted = []
        for _ in range(periods):
            e = step[k] - x[0]
            u = G * (g.p * e - g.d * x[1] + g.i * sigma)
            sigma += period * e
            x = a @ x + b * u
            predicted.append(x[0])
        error = np.max(np.abs(flown[:, k] - start[k] - np.array(predicted)))
        assert error < 0.01 * abs(step[k]), (axis, error)


def test_simulate_inner_flies_a_mission_and_the_cli_uses_it(quadsym_exe, tmp_path):
    from quadsym.missions.inner_mission import simulate_inner
    from quadsym.sim.scenario_metrics import scenario_metrics

    design = DESIGN.with_inner(_second_order(wn=20.0, zeta=0.7, delay=0.01))
    result = simulate_inner(design, "circle")
    metrics = scenario_metrics(result, "circle")
    assert metrics["rms_error_m"] < 0.05 and metrics["max_tilt_rad"] < math.pi / 6
    assert result.mode[-1] in ("LANDED", "IDLE", "LAND") or result.position[-1, 2] < 0.05
    with pytest.raises(ValueError, match="inner"):
        simulate_inner(DESIGN, "circle")
    path = _write(tmp_path, 0.01)
    out = subprocess.run([quadsym_exe, "simulate", "--design", str(path), "--scenario", "hover", "--json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["max_error_m"] < 0.05
    refused = subprocess.run([quadsym_exe, "simulate", "--design", str(path), "--fault", "gust"],
                             capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and "--fault" in refused.stderr


def test_outer_controller_is_the_pid_of_the_gains():
    g = design_gains(DESIGN).axes["y"]
    c = outer_controller(DESIGN, "y")
    assert complex(np.squeeze(c(2j))) == pytest.approx(G * (g.d * (2j) ** 2 + g.p * 2j + g.i) / 2j)


@pytest.mark.parametrize("rate", [100.0, 20.0])
@pytest.mark.parametrize("builtin", [True, False])
def test_half_period_hold_is_close_to_the_exact_sampled_loop(rate, builtin):
    """loop_transfer(rate=...)'s T/2 delay vs the exact sampled-data loop (c2d, forward-Euler integrator)."""
    from quadsym.linear.loops import sampled_loop_margins

    design = DESIGN if builtin else DESIGN.with_inner(_second_order(wn=25.0, zeta=0.7, lag=0.03))
    approx = loop_transfer(design, "x", rate=rate).margins()
    exact = sampled_loop_margins(design, "x", rate)
    assert exact.phase_margin_deg == pytest.approx(approx.phase_margin_deg, abs=0.5)
    assert exact.gain_margin_db == pytest.approx(approx.gain_margin_db, abs=0.2)
    assert exact.crossover_rad_s == pytest.approx(approx.crossover_rad_s, rel=0.01)
    assert exact.delay_margin_s == pytest.approx(approx.delay_margin_s, rel=0.02)


# --- issue 20: an unstable loop has no margins ------------------------------------------------------------------

def _closed_loop_rhp(design, axis, order=PADE_ORDER):
    """Right-half-plane roots of den_L + num_L (1 + L = 0), L = g (D s^2 + P s + I)/s x G(s)/s^2 x Pade,
    assembled here with numpy from the gains and the channel's coefficients (not through LoopTransfer)."""
    g = design_gains(design).axes[axis]
    channel = design.inner.channel(axis)
    num, den = channel.lag_coefficients
    pade_num, pade_den = ct.pade(channel.delay, order) if channel.delay > 0 else ([1.0], [1.0])
    num_l = np.polymul(np.polymul([G * g.d, G * g.p, G * g.i], num), pade_num)
    den_l = np.polymul(np.polymul([1.0, 0.0, 0.0, 0.0], den), pade_den)
    roots = np.roots(np.polyadd(den_l, num_l))
    return int(np.count_nonzero(roots.real > 0))


@pytest.mark.parametrize("wn, delay", [(6.0, 0.0), (1.26, 0.4), (1.26, 0.25), (0.6, 0.0)])
def test_an_unstable_loop_has_no_margin_and_the_certificate_says_so(wn, delay):
    design = DESIGN.with_inner(_second_order(wn=25.0, zeta=0.7, delay=delay, lag=0.072)).with_overrides(
        wn=wn, zeta=0.6)
    rhp = _closed_loop_rhp(design, "x")
    margins = loop_transfer(design, "x").margins()
    assert margins.unstable_poles == rhp
    row = margins.to_dict()
    if rhp:
        assert not margins.stable and row["reason"] == f"unstable ({rhp} right-half-plane pole{'s' * (rhp > 1)})"
        for key in ("gain_margin_db", "gain_reduction_margin_db", "phase_margin_deg", "delay_margin_s"):
            assert row[key] is None, key
        assert "no gain, phase or delay margin" in margins.describe() and "dB" not in margins.describe()
    else:
        assert margins.stable and row["reason"] is None and row["phase_margin_deg"] > 0
    # the unstable cases are unstable indeed: the wn 6 loop through a 0.072 s lag, the 0.4 s delay (PM -10 deg)
    assert (rhp > 0) == (wn == 6.0 or delay == 0.4)


def test_the_certificate_prints_no_margin_for_an_unstable_loop(tmp_path):
    from quadsym.verify.certificate import _markdown, certify

    design = DESIGN.with_inner(_second_order(wn=25.0, zeta=0.7, lag=0.072)).with_overrides(wn=6.0, zeta=0.6)
    assert _closed_loop_rhp(design, "x") > 0
    cert = certify(design, fly=False)
    data = json.loads(json.dumps(cert.to_dict()))
    for axis in ("x", "y"):
        a = data["margins"]["axes"][axis]
        assert a["stable"] is False and a["reason"].startswith("unstable (")
        assert a["gain_margin_db"] is None and a["phase_margin_deg"] is None and a["delay_margin_s"] is None
    hold = next(c for c in data["claims"] if "zero-order hold" in c["name"])
    assert hold["passed"] is False and hold["value"] is None
    text = _markdown(cert)
    row = next(line for line in text.splitlines() if line.startswith("| x |"))
    assert "none" in row and "unstable" in row
    assert row.count("none") == 4  # gain, gain reduction, phase and delay margin: none printed as a number


def test_a_short_delay_keeps_the_sampled_loop_finite_and_near_the_undelayed_one():
    """A 0.3 ms delay (an interval's sample near 0): pade(delay, 6)'s coefficients span delay^6 and its
    realisation overflowed the zero-order hold; the scaled realisation gives the undelayed loop's poles
    to within the delay's effect, and the 0.01 s delay's sampled outer loop stays a small deviation."""
    g = design_gains(DESIGN).x
    base = mg.sampled_inner_axis_poles(G, g.p, g.i, g.d, 100.0, _second_order(lag=0.072).channel("x"))
    short = mg.sampled_inner_axis_poles(G, g.p, g.i, g.d, 100.0, _second_order(lag=0.072, delay=3e-4).channel("x"))
    assert np.all(np.isfinite(short))
    slow = lambda z: np.sort_complex(z[np.abs(z) > 0.5])  # noqa: E731 - the loop's poles, not the Pade ones
    assert np.allclose(slow(short)[:base.size], slow(base)[:base.size], atol=2e-3)
    # the same Pade approximation, unscaled, is what python-control's tf gives: equal frequency response
    plant = axis_plant_state_space(_second_order(lag=0.072, delay=0.01).channel("x"))
    s = 1j * np.array([0.5, 5.0, 50.0])
    num, den = ct.pade(0.01, PADE_ORDER)
    channel = _second_order(lag=0.072).channel("x")
    expected = np.polyval(num, s) / np.polyval(den, s) * channel.response(s.imag) / s**2
    got = np.array([complex(plant(x)[0, 0]) for x in s])
    assert np.allclose(got, expected, rtol=1e-9)
