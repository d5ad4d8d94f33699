"""`quadsym tune` (issue #14): the best certified design, checked against the certificate, a grid and flights."""

import json
import math

import numpy as np
import pytest

from quadsym import design_gains, preset
from quadsym.cli.main import main
from quadsym.common.errors import ParameterError
from quadsym.design.inner import first_order_inner
from quadsym.design.design_file import load_design
from quadsym.design.gains import designed_roots
from quadsym.sim.closed_loop import LoopConfig
from quadsym.tune import claim_values, parse_constraints, tune
from quadsym.tune.claims import lag_margin
from quadsym.tune.constraints import CONSTRAINTS, check_values, constraint_limits
from quadsym.tune.inner import builtin_inner, lag_inner
from quadsym.tune.loops import loop_poles, phase_margin, pole_deviation
from quadsym.tune.nlp import AxisProblem, solve_group
from quadsym.tune.outputs import TUNE_FILES, design_toml, write_tune
from quadsym.tune.search import NoFeasibleDesign
from quadsym.verify.certificate import certify
from quadsym.verify.full_loop import full_loop_poles, sampled_loop_poles
from quadsym.verify.margins import attitude_lag_margin, pole_deviation as verify_deviation, sampled_axis_poles

G = 9.80665


# --- the pieces ---------------------------------------------------------------------------------------------
def test_constraint_names_and_values_are_checked():
    assert parse_constraints(["tilt=0.4", "phase_margin = 45"]) == {"tilt": 0.4, "phase_margin": 45.0}
    with pytest.raises(ParameterError, match="one of decay_margin, loop_tolerance"):
        parse_constraints(["bogus=1"])
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_constraints(["tilt"])
    with pytest.raises(ParameterError, match="--constraint tilt"):
        parse_constraints(["tilt=2"])
    with pytest.raises(ParameterError, match="--constraint loop_tolerance"):
        parse_constraints(["loop_tolerance=-0.1"])
    assert set(constraint_limits()) == set(CONSTRAINTS)


def test_bad_cli_input_exits_2_on_one_line(capsys):
    assert main(["tune", "--constraint", "bogus=1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bogus" in err[0] and "phase_margin" in err[0] and "tilt" in err[0]
    assert main(["tune", "--rate", "300"]) == 2
    assert "--rate" in capsys.readouterr().err
    assert main(["tune", "--missions", "moon"]) == 2
    assert "moon" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["crazyflie", "ardrone2"])
def test_builtin_inner_model_is_the_complete_loop(name):
    """Each axis closed around the reduced builtin model has the complete loop's designed poles (the axes decouple)."""
    design = preset(name)
    model = builtin_inner(design)
    gains = design_gains(design)
    cont, samp = [], []
    for axis, g in gains.axes.items():
        designed = designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
        cont.append(pole_deviation(loop_poles(model.axes[axis], g.p, g.i, g.d), designed))
        samp.append(pole_deviation(loop_poles(model.axes[axis], g.p, g.i, g.d, 100.0), designed, 100.0))
    cfg = LoopConfig(design, "pid", rate=100.0)
    assert max(cont) == pytest.approx(full_loop_poles(cfg).max_deviation, rel=1e-6)
    # the simulated inner loop runs at 500 Hz, the model is continuous: equal to about 0.1 %
    assert max(samp) == pytest.approx(sampled_loop_poles(cfg).max_deviation, rel=5e-3)
    # the ideal model's sampled loop is verify's sampled outer loop
    ideal = lag_inner(G, 0.0)
    g = gains.x
    designed = designed_roots(g.natural_frequency, g.damping_ratio, g.lam)
    assert pole_deviation(loop_poles(ideal.axes["x"], g.p, g.i, g.d, 100.0), designed, 100.0) == pytest.approx(
        verify_deviation(sampled_axis_poles(G, g.p, g.i, g.d, 100.0), designed, 100.0), rel=1e-9)
    # the lag margin's closed form is verify's bisection; the z axis' inner lag is the motors'
    assert lag_margin(G, g.p, g.i, g.d) == pytest.approx(attitude_lag_margin(G, g.p, g.i, g.d), rel=1e-9)
    assert model.axes["z"].lag == pytest.approx(design.vehicle.motor_time_constant, rel=1e-3)


def test_phase_margin_of_the_ideal_loop_is_the_outer_loop_formula():
    """With H = g/s^2 the loop is g (D s^2 + P s + I)/s^3: its phase at crossover gives the margin."""
    g = design_gains(preset("ardrone2")).x
    pm, wc = phase_margin(lag_inner(G, 0.0).axes["x"], g.p, g.i, g.d)
    s = 1j * wc
    loop = G * (g.d * s**2 + g.p * s + g.i) / s**3
    assert abs(loop) == pytest.approx(1.0, rel=1e-6)
    assert pm == pytest.approx(180.0 + math.degrees(np.angle(loop)), abs=1e-6)


def test_nlp_optimum_matches_a_brute_force_grid():
    """One axis (z of the crazyflie), lambda = zeta wn, decay objective: IPOPT's optimum against a wn x zeta grid.

    The grid checks the same constraints numerically (eigenvalues, not the NLP's Newton steps); the NLP's
    decay must be within 1.5 % of the grid's best and the NLP's design must pass the numeric checks.
    """
    design = preset("crazyflie")
    model = builtin_inner(design)
    ideal = lag_inner(G, 0.0)
    limits = {k: constraint_limits()[k] for k in ("decay_margin", "loop_tolerance", "sampled_loop_tolerance",
                                                   "sampled_tolerance", "lag_ratio", "phase_margin")}
    lag = model.axes["z"].lag
    v = design.vehicle
    problem = [AxisProblem("z", model.axes["z"], ideal.axes["z"], lag)]
    result = solve_group(problem, v.mass, v.gravity, 100.0, limits, "decay", (2.0, 0.7, 1.4), fix={"lam": "default"})
    assert result.success and result.lam == pytest.approx(result.zeta * result.wn, rel=1e-6)

    def numeric(wn, zeta):
        d = design.with_overrides(wn=[2.0, 2.0, wn], zeta=[0.7, 0.7, zeta])
        g = design_gains(d).z
        designed = designed_roots(wn, zeta, g.lam)
        cont = loop_poles(model.axes["z"], g.p, g.i, g.d)
        samp = loop_poles(model.axes["z"], g.p, g.i, g.d, 100.0)
        decay = -cont.real.max()
        ok = (min(decay, -np.log(np.abs(samp)).max() * 100.0) >= limits["decay_margin"]
              and pole_deviation(cont, designed) <= limits["loop_tolerance"]
              and pole_deviation(samp, designed, 100.0) <= limits["sampled_loop_tolerance"]
              and pole_deviation(loop_poles(ideal.axes["z"], g.p, g.i, g.d, 100.0), designed, 100.0)
              <= limits["sampled_tolerance"]
              and lag_margin(G, g.p, g.i, g.d) >= limits["lag_ratio"] * lag)
        if ok:
            ok = phase_margin(model.axes["z"], g.p, g.i, g.d)[0] >= limits["phase_margin"]
        return ok, decay

    best = 0.0
    for wn in np.linspace(1.0, 6.0, 51):
        for zeta in np.linspace(0.3, 0.97, 68):
            ok, decay = numeric(wn, zeta)
            if ok:
                best = max(best, decay)
    ok, decay = numeric(result.wn, result.zeta)
    assert ok, "the NLP's optimum fails the numeric checks"
    assert decay == pytest.approx(result.objective, rel=1e-3)
    assert decay >= best * (1 - 1e-3), "a grid point beats the NLP"
    assert decay <= best * 1.015, "the grid's best is more than 1.5 % below the NLP (grid too coarse?)"


# --- the search, validated ------------------------------------------------------------------------------------
def earlier_crazyflie():
    """The crazyflie preset before it took the tuned axes: wn 2 rad/s, zeta 0.7, lam = zeta wn on every axis."""
    return preset("crazyflie").with_overrides(wn=2.0, zeta=0.7)


@pytest.fixture(scope="module")
def crazyflie_tuned():
    return tune(earlier_crazyflie(), rate=100.0, objective="decay", sweep_points=3)


def test_crazyflie_preset_is_the_tuned_design(crazyflie_tuned):
    """quadsym.design.presets says the crazyflie's axes are what the tuner finds from the earlier preset. With the
    CLI's 7 sweep points they are, to the preset's three decimals (the README's tune block, a test of its
    own, prints them); with the 3 points here each value within 10 % and the decay within 5 %."""
    shipped = preset("crazyflie")
    for axis in ("x", "y", "z"):
        got, want = crazyflie_tuned.tuned.axes[axis], shipped.axes[axis]
        for field in ("natural_frequency", "damping_ratio", "lam"):
            assert getattr(got, field) == pytest.approx(getattr(want, field), rel=0.1), (axis, field)
    shipped_decay = claim_values(shipped, 100.0, fly=False)["values"]["decay"]
    start_decay = crazyflie_tuned.objective_value("start")
    assert shipped_decay >= start_decay * 1.2  # 1.37 -> 1.73 1/s with the CLI's sweep
    assert shipped_decay == pytest.approx(crazyflie_tuned.objective_value("tuned"), rel=0.05)


def test_tuned_crazyflie_is_certified_and_better(crazyflie_tuned, tmp_path):
    result = crazyflie_tuned
    assert result.certificate.passed and result.improved
    assert all(row["passed"] for row in result.tuned_checks)
    assert result.objective_value("tuned") >= result.objective_value("start")
    # the certificate is certify's own, and quadsym verify agrees on the written design file
    assert certify(result.tuned, rate=100.0, fly=False).passed
    paths = write_tune(result, tmp_path / "out")
    for name in TUNE_FILES:
        assert (tmp_path / "out" / name).stat().st_size > 0
    back = load_design(paths["design.toml"])
    assert back.axes == result.tuned.axes and back.attitude == result.tuned.attitude
    assert main(["verify", "--design", paths["design.toml"], "--no-flights"]) == 0
    data = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert data["tuned"]["certificate_passed"] and data["binding"]
    assert data["iterations"] and data["tradeoff"]
    assert all(row["active"] for row in data["tradeoff"])


def test_tuned_crazyflie_tracks_a_quarter_better(crazyflie_tuned):
    """The issue's measure in quadsym's simulation: circle and figure-8 RMS <= 0.75 x the design it started from
    (the crazyflie preset of the time, earlier_crazyflie)."""
    start, tuned = crazyflie_tuned.start_claims["missions"], crazyflie_tuned.tuned_claims["missions"]
    for mission in ("circle", "figure8"):
        assert tuned[mission]["rms_error_m"] <= 0.75 * start[mission]["rms_error_m"], mission


def test_impossible_constraint_exits_1_naming_it(capsys):
    assert main(["tune", "--vehicle", "ardrone2", "--constraint", "phase_margin=89", "--no-flights"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "phase_margin" in err[0]


def test_impossible_flight_constraint_names_it():
    with pytest.raises(NoFeasibleDesign) as info:
        tune(preset("ardrone2"), rate=100.0, constraints={"tilt": 0.01}, missions=("circle",), sweep_points=0)
    assert info.value.constraint == "tilt"


@pytest.mark.parametrize("name, rate, objective", [("ardrone2", 50.0, "decay"), ("crazyflie", 250.0, "tracking")])
def test_other_presets_rates_and_the_tracking_objective(name, rate, objective):
    result = tune(preset(name), rate=rate, objective=objective, missions=("circle",), sweep_points=0)
    assert result.certificate.passed
    if objective == "decay":
        assert result.objective_value("tuned") >= result.objective_value("start")
    else:  # the missions' RMS error, minimised
        assert result.objective_value("tuned") <= result.objective_value("start")
    assert design_toml(result.tuned)


def test_claim_values_are_the_certificates_with_an_attitude_lag():
    """inner = a lag: the outer-loop values are the certificate's with that attitude_lag; an InnerModel is used as is."""
    design = preset("ardrone2")
    values = claim_values(design, 100.0, inner=0.05, fly=False)["values"]
    cert = certify(design, rate=100.0, attitude_lag=0.05, fly=False)
    sampled = next(c.value for c in cert.claims if c.name.startswith("sampled outer loop"))
    full = next(c.value for c in cert.claims if c.name.startswith("complete loop, continuous: designed"))
    assert values["sampled_tolerance"] == pytest.approx(sampled, rel=1e-9)
    assert values["loop_tolerance"] == pytest.approx(full, rel=1e-6)
    assert values["lag_ratio"] == pytest.approx(cert.margins["attitude_lag_s"] / 0.05, rel=1e-6)
    # an inner model in place of the design's is the one model of every value: those of verify on that design
    lagged = design.with_inner(first_order_inner(0.05))
    identified = claim_values(design, 100.0, inner=first_order_inner(0.05), fly=False)["values"]
    assert identified == claim_values(lagged, 100.0, fly=False)["values"]
    cert = certify(lagged, rate=100.0, fly=False)
    sampled = next(c.value for c in cert.claims if c.name.startswith("sampled outer loop"))
    full = next(c.value for c in cert.claims if c.name.startswith("complete loop, continuous: designed"))
    assert identified["sampled_tolerance"] == pytest.approx(sampled, rel=1e-9)
    assert identified["loop_tolerance"] == pytest.approx(full, rel=1e-6)
    # its sampled complete loop is verify's sampled outer loop with that lag, measured from the designed poles
    from quadsym.verify import margins as mg

    by_hand = max(mg.pole_deviation(mg.sampled_axis_poles(G, g.p, g.i, g.d, 100.0, 0.05),
                                    designed_roots(g.natural_frequency, g.damping_ratio, g.lam), 100.0)
                  for g in design_gains(design).axes.values())
    assert identified["sampled_loop_tolerance"] == pytest.approx(by_hand, rel=1e-6)
    with pytest.raises(ParameterError, match="inner"):
        claim_values(lagged, 100.0, inner=0.05, fly=False)  # a lag and an [inner] model: which one?


def test_a_parametric_inner_model_is_viewed_as_verify_sees_it():
    """A first-order G = 1/(tau s + 1) as a design's [inner] has the lag model's poles; a dead time adds lag."""
    from quadsym.tune.inner import linear_inner

    tau = 0.05
    design = preset("ardrone2")
    model = linear_inner(design, first_order_inner(tau))
    assert model.model == first_order_inner(tau)
    g = design_gains(design).x
    want = np.sort_complex(loop_poles(lag_inner(G, tau).axes["x"], g.p, g.i, g.d))
    got = np.sort_complex(loop_poles(model.axes["x"], g.p, g.i, g.d))
    assert np.allclose(got, want, rtol=1e-8)
    assert model.axes["x"].lag == pytest.approx(tau, rel=1e-3)
    delayed = linear_inner(design, first_order_inner(tau, delay=0.02))
    assert delayed.axes["x"].lag > model.axes["x"].lag
    # x closed around it has verify's poles of the same loop (closed form of margins.inner_axis_poles)
    from quadsym.verify import margins as mg

    ours = np.sort_complex(loop_poles(delayed.axes["x"], g.p, g.i, g.d))
    theirs = np.sort_complex(mg.inner_axis_poles(G, g.p, g.i, g.d, first_order_inner(tau, delay=0.02).channel("x")))
    assert np.allclose(ours, theirs, rtol=1e-6)


def test_a_design_file_with_an_identified_inner_model_is_tuned_on_it():
    """examples/identified_crazyflie.toml: the tuner's complete loop is the design's [inner] model, as verify's
    (the same complete-loop deviation), and what it returns is certified on that inner loop."""
    from pathlib import Path

    design = load_design(Path(__file__).resolve().parents[1] / "examples" / "identified_crazyflie.toml")
    assert not design.inner.builtin
    values = claim_values(design, 100.0, fly=False)["values"]
    cert = certify(design, rate=100.0, fly=False)
    full = next(c.value for c in cert.claims if c.name.startswith("complete loop, continuous: designed"))
    assert values["loop_tolerance"] == pytest.approx(full, rel=1e-6)
    result = tune(design, rate=100.0, objective="decay", missions=("circle",), sweep_points=0)
    assert result.certificate.passed and not result.tuned.inner.builtin
    assert result.objective_value("tuned") >= result.objective_value("start")
