"""Monte Carlo campaigns (issue 15), held against answers found without the campaign code.

- a mass spread inside the bound Routh-Hurwitz gives for the altitude loop flies 100 %, and the
  confidence bounds are the binomial closed forms for n out of n;
- a gust spread around a threshold found by bisection over single flights fails exactly the flights
  whose gust is above it;
- the same seed gives the same records on this process, on two processes and on a Dask cluster;
- a flight re-flown from a campaign's directory equals its record;
- the plant with run-time constants flies what the baked plant of ``quadsym.sim.faults`` flies.
"""

import json
import math
import subprocess
from types import SimpleNamespace

import numpy as np
import pytest

from quadsym import preset
from quadsym.campaign.failures import ERROR_BOUND, TILT_MARGIN, classify_flight
from quadsym.campaign.flights import CampaignSpec, fly_flight, same_record
from quadsym.campaign.run import run_campaign
from quadsym.campaign.stats import binomial_interval, flights_needed, lower_bound
from quadsym.campaign.uncertainty import DEFAULT_UNCERTAINTY, QUANTITIES, draw_flight, uncertainty_from_mapping
from quadsym.common.errors import ParameterError
from quadsym.design.gains import design_gains
from quadsym.sim.faults import Faults, Gust

DESIGN = preset("ardrone2")
Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def _fixed(**values):
    """Only the quantities named vary: every other is at its nominal value."""
    return uncertainty_from_mapping({"default": False, **values})


def _same(records_a, records_b):
    return len(records_a) == len(records_b) and all(same_record(a, b) for a, b in zip(records_a, records_b))


# --- the plant with run-time constants ------------------------------------------------------------

def test_campaign_loop_flies_what_the_baked_plant_flies():
    from quadsym.campaign.loop import CampaignLoop
    from quadsym.missions.mission import simulate

    faults = Faults(mass_scale=1.1, inertia_scale=(1.1, 0.9, 1.0), thrust_scale=0.95, drag_scale=1.2, arm_scale=1.02,
                    motor_lag_scale=1.5, rotor_efficiency=(0.95, 1, 1, 1), gust=Gust(11.0, 2.0, (0.3, 0.1, 0)))
    options = dict(duration=13.0, faults=faults, noise_std=0.003, drop_rate=0.05, seed=3, start=(0.1, -0.05, 0.1))
    baked = simulate(DESIGN, "hover", **options)
    run_time = simulate(DESIGN, "hover", loop=CampaignLoop(), **options)
    np.testing.assert_allclose(run_time.state, baked.state, rtol=0, atol=1e-9)
    assert baked.state[0, 0] == 0.1 and baked.state[0, 8] == 0.1  # it stood where it was put
    # a steady wind is a constant force: the hover integrator holds it, the vehicle leans into it
    windy = simulate(DESIGN, "hover", duration=13.0, loop=CampaignLoop((0.05 * 0.42 * 9.80665, 0, 0)))
    assert windy.state[-1, 7] == pytest.approx(-math.atan(0.05), abs=2e-3)  # pitched to push back along -x


def test_faults_scale_the_plant_and_refuse_an_impossible_body():
    v = DESIGN.vehicle
    plant = Faults(inertia_scale=(1.1, 1.0, 0.9), thrust_scale=0.9, drag_scale=1.3, arm_scale=1.05,
                   motor_lag_scale=2.0).plant_vehicle(v)
    assert plant.inertia == pytest.approx((1.1 * v.inertia[0], v.inertia[1], 0.9 * v.inertia[2]))
    assert (plant.thrust_factor, plant.drag_factor) == pytest.approx((0.9 * v.thrust_factor, 1.3 * v.drag_factor))
    assert plant.arm_length == pytest.approx(1.05 * v.arm_length)
    assert plant.motor_time_constant == pytest.approx(0.06)
    assert plant.mass == v.mass and plant.max_rotor_speed == v.max_rotor_speed
    assert Faults().plant_vehicle(v) is v
    with pytest.raises(ParameterError, match="inertia_scale"):
        Faults(inertia_scale=(1.0, 1.0, 1.5)).plant_vehicle(v)  # Izz > Ixx + Iyy
    for bad in (dict(thrust_scale=0), dict(arm_scale=-1), dict(inertia_scale=(1, 1)), dict(motor_lag_scale=math.nan)):
        with pytest.raises(ParameterError, match=next(iter(bad))):
            Faults(**bad)


# --- draws ----------------------------------------------------------------------------------------

def test_flight_k_draws_from_the_kth_child_of_the_seed_sequence():
    k = 5
    child = np.random.SeedSequence(7).spawn(9)[k]
    rng = np.random.default_rng(child)
    first = DEFAULT_UNCERTAINTY["mass"]
    expected_mass = first["mean"] + first["std"] * np.clip(rng.standard_normal(1), -4, 4)[0]
    drawn = draw_flight(DEFAULT_UNCERTAINTY, 7, k)
    assert drawn["mass"] == expected_mass
    assert draw_flight(DEFAULT_UNCERTAINTY, 7, k) == drawn and draw_flight(DEFAULT_UNCERTAINTY, 8, k) != drawn
    assert set(drawn) >= {"inertia_x", "rotor_efficiency_4", "offset_y", "gust_direction", "seed"}
    fixed = draw_flight(_fixed(), 7, k)
    assert fixed["mass"] == 1.0 and fixed["gust"] == 0.0 and fixed["noise"] == 0.0


@pytest.mark.parametrize("table, key", [
    ({"mass": {"dist": "normal", "rel_std": 0.3}}, "[mass]"),           # reaches a mass <= 0
    ({"mass": {"dist": "gaussian"}}, "[mass] dist"),
    ({"mass": {"dist": "normal", "sd": 0.1}}, "[mass] sd"),
    ({"drop_rate": {"dist": "uniform", "low": 0.0, "high": 1.0}}, "[drop_rate]"),
    ({"noise": {"dist": "fixed", "value": "a"}}, "[noise] value"),
    ({"gust": {"dist": "uniform", "low": 0.2, "high": 0.1}}, "[gust] high"),
    ({"masss": {"dist": "fixed", "value": 1.0}}, "[masss]"),
])
def test_bad_uncertainty_names_the_key(table, key):
    with pytest.raises(ParameterError, match=re_escape(key)):
        uncertainty_from_mapping(table)


def re_escape(text):
    import re

    return re.escape(text)


def test_binomial_bounds_are_the_closed_forms():
    n = 40
    assert lower_bound(n, n) == pytest.approx(0.05 ** (1 / n), rel=1e-12)
    assert binomial_interval(n, n)[0] == pytest.approx(0.025 ** (1 / n), rel=1e-12)
    assert binomial_interval(n, n, method="wilson")[0] == pytest.approx(n / (n + Z95**2), rel=1e-9)
    # Clopper-Pearson is the Beta quantile: P(X >= k | p_low) = alpha / 2 at the lower bound
    from scipy.stats import binom

    low, high = binomial_interval(31, n)
    assert binom.sf(30, n, low) == pytest.approx(0.025, rel=1e-6)
    assert binom.cdf(31, n, high) == pytest.approx(0.025, rel=1e-6)
    assert flights_needed(0.99) == 299 and 0.05 ** (1 / 299) >= 0.99 > 0.05 ** (1 / 298)


# --- failures -------------------------------------------------------------------------------------

def _fake(z=0.75, phi=0.0, error=0.0, mode="HOVER", n=5):
    state = np.zeros((n, 16))
    state[:, 2] = z
    state[-1, 6] = phi
    reference = np.zeros((n, 9))
    reference[:, 2] = state[:, 2]
    reference[-1, 0] = error
    return SimpleNamespace(state=state, reference=reference, mode=[mode] * n, t=np.arange(n) * 0.01,
                           track_window=(10.0, 22.0), transitions=[],
                           config=SimpleNamespace(tilt_limit=math.pi / 6))


def test_classify_flight_kinds():
    """The campaign judges by the one catalogue (quadsym.sim.failures): its bounds, not a second set."""
    from quadsym.sim import failures as catalogue

    assert classify_flight(_fake()) == (False, None)
    assert classify_flight(_fake(phi=2.0)) == (True, "flip")  # cos(2) < 0: turned over
    assert classify_flight(_fake(phi=math.pi / 6 + catalogue.TILT_MARGIN + 0.02)) == (True, "tilt")
    assert classify_flight(_fake(phi=math.pi / 6 + catalogue.TILT_MARGIN - 0.02)) == (False, None)  # within it
    for excess, failed in ((0.5, True), (-0.5, False)):  # the vehicle drifts from a still reference
        away = _fake()
        away.state[-1, 0] = catalogue.FLY_AWAY_MARGIN + excess
        assert classify_flight(away) == ((True, "fly_away") if failed else (False, None))
    # a reference jump (a goal-point step) is a legitimate error: the bound follows it
    assert classify_flight(_fake(error=catalogue.FLY_AWAY_MARGIN + 0.5)) == (False, None)
    drop = _fake()  # meets the ground at 2 m/s, twice the catalogue's strike speed
    drop.state[-1, 2], drop.state[-2:, 5] = -0.01, -2.0
    assert classify_flight(drop) == (True, "ground_strike")
    drop.mode[-2:] = ["LAND_EMERGENCY"] * 2  # the drop the operator asked for
    assert classify_flight(drop) == (False, None)
    assert classify_flight(_fake(z=-0.02, mode="IDLE")) == (False, None)  # resting on the ground
    assert TILT_MARGIN == catalogue.TILT_MARGIN and ERROR_BOUND == catalogue.FLY_AWAY_MARGIN
    nan = _fake()
    nan.state[2, 3] = math.nan
    assert classify_flight(nan) == (True, "diverged")
    late = _fake(mode="TAKEOFF")
    late.t = late.t + 11.5  # past the track start and never tracking
    assert classify_flight(late) == (True, "incomplete")
    lost = _fake()
    lost.transitions = [(3.0, "HOVER", "HOVER", "position timeout")]
    assert classify_flight(lost) == (True, "incomplete")


def test_a_vehicle_too_heavy_to_fly_and_one_that_blows_up_are_failures():
    # 2.5 times the design mass: the rotors give at most 2 m g (sqrt(2) Omega_h), it never leaves the ground
    heavy = CampaignSpec(DESIGN, 1, "hover", duration=12.0, uncertainty=_fixed(mass={"dist": "fixed", "value": 2.5}))
    record = fly_flight(heavy, 0)
    assert record["failure"] == "incomplete" and record["max_tilt_rad"] < 0.01
    # a motor lag of 0.3 ms is stiff beyond what RK4 at 500 Hz integrates: the state blows up
    stiff = CampaignSpec(DESIGN, 1, "hover", duration=12.0,
                         uncertainty=_fixed(motor_time_constant={"dist": "fixed", "value": 0.01}))
    record, flight = fly_flight(stiff, 0, keep=True)
    assert record["failure"] == "diverged" and flight is None and math.isnan(record["max_error_m"])


# --- known answers --------------------------------------------------------------------------------

def test_mass_spread_inside_the_routh_bound_always_succeeds():
    # z loop with a real mass m_r: s^3 + k g (D s^2 + P s + I), k = m / m_r (x, y do not see the mass).
    # Routh-Hurwitz: stable iff k g D P > I, i.e. m_r / m < g D P / I.
    z = design_gains(DESIGN).axes["z"]
    g = DESIGN.vehicle.gravity
    bound = g * z.d * z.p / z.i
    low, high = 0.8, 1.25
    assert high < bound
    for ratio in (low, high, 0.99 * bound):
        assert np.all(np.roots([1, g * z.d / ratio, g * z.p / ratio, g * z.i / ratio]).real < 0)
    assert np.any(np.roots([1, g * z.d / (1.01 * bound), g * z.p / (1.01 * bound), g * z.i / (1.01 * bound)]).real > 0)
    n = 12
    spec = CampaignSpec(DESIGN, n, "hover", seed=3, duration=14.0,
                        uncertainty=_fixed(mass={"dist": "uniform", "low": low, "high": high}))
    result = run_campaign(spec, keep_worst=1)
    s = result.summary
    masses = [r["mass"] for r in result.records]
    assert min(masses) >= low and max(masses) <= high and np.ptp(masses) > 0.2
    assert s["successes"] == n and s["failures"] == {}
    assert s["lower_bound"] == pytest.approx(0.05 ** (1 / n), rel=1e-12)
    assert s["clopper_pearson"][0] == pytest.approx(0.025 ** (1 / n), rel=1e-12)
    assert s["wilson"][0] == pytest.approx(n / (n + Z95**2), rel=1e-9)
    assert all(not isinstance(v, (list, np.ndarray)) for r in result.records for v in r.values())  # scalars only


def _gust_spec(flights, gust, seed=0):
    return CampaignSpec(DESIGN, flights, "hover", seed=seed, duration=16.0, error_bound=0.5,
                        uncertainty=_fixed(gust=gust, gust_direction={"dist": "fixed", "value": 0.0},
                                           gust_start={"dist": "fixed", "value": 11.0}))


def test_gust_spread_fails_the_flights_above_the_bisected_threshold():
    def fails(fraction):
        return fly_flight(_gust_spec(1, {"dist": "fixed", "value": fraction}), 0)["failed"]

    lo, hi = 0.1, 0.4
    assert not fails(lo) and fails(hi)
    for _ in range(7):  # threshold to (0.3 / 2^7) = 0.0023 of m g
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fails(mid) else (mid, hi)
    low, high = 0.1, 0.4
    predicted = (high - 0.5 * (lo + hi)) / (high - low)
    n = 16
    result = run_campaign(_gust_spec(n, {"dist": "uniform", "low": low, "high": high}, seed=11), keep_worst=0)
    for r in result.records:
        if r["gust"] > hi:
            assert r["failed"] and r["failure"] == "fly_away", r
        elif r["gust"] < lo:
            assert not r["failed"], r
    s = result.summary
    drawn_above = sum(r["gust"] > 0.5 * (lo + hi) for r in result.records)
    assert n - s["successes"] == drawn_above
    ci = binomial_interval(n - s["successes"], n, confidence=0.99)
    assert ci[0] <= predicted <= ci[1]


# --- same seed, same results, whoever flies ---------------------------------------------------------

def test_same_records_on_one_process_two_processes_and_dask():
    spec = CampaignSpec(DESIGN, 8, "hover", seed=5, duration=12.0)
    one = run_campaign(spec, workers=1, keep_worst=0)
    two = run_campaign(spec, workers=2, keep_worst=0)
    assert two.workers == 2 and _same(one.records, two.records)
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        dask = run_campaign(spec, scheduler=cluster.scheduler_address, keep_worst=0)
    assert _same(one.records, dask.records)
    assert one.summary == two.summary


# --- the command ----------------------------------------------------------------------------------

def _cli(*args):
    from quadsym.cli.main import main

    return main(list(args))


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign") / "c"
    assert _cli("campaign", "--flights", "6", "--scenario", "hover", "--duration", "12", "--seed", "2",
                "--workers", "1", "--worst", "2", "--out", str(out), "--json") == 0
    return out


def test_campaign_writes_its_table_summary_and_figures(campaign_dir):
    from quadsym.campaign.files import read_campaign

    names = {p.name for p in campaign_dir.iterdir()}
    assert {"campaign.json", "worst_flights.csv", "histograms.png", "parameters.png", "worst_paths.png"} <= names
    assert "flights.parquet" in names  # pandas and pyarrow are test dependencies
    doc = json.loads((campaign_dir / "campaign.json").read_text())
    assert doc["summary"]["flights"] == 6 and doc["spec"]["seed"] == 2
    spec, records = read_campaign(campaign_dir)
    assert spec.design == DESIGN and len(records) == 6
    worst = doc["summary"]["worst"][0]["flight"]
    assert same_record(fly_flight(spec, worst), records[worst])  # the worst flight, re-flown, is its record


def test_replay_reflies_a_flight_equal_to_its_record(campaign_dir, capsys, tmp_path):
    capsys.readouterr()
    assert _cli("campaign", "--replay", str(campaign_dir), "--flight", "4", "--json", "--out", str(tmp_path / "f")) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["matches_record"] is True and out["record"]["flight"] == 4
    assert (tmp_path / "f" / "hover_pid.csv").exists()  # the flight's own files, as quadsym simulate writes them
    assert _cli("campaign", "--replay", str(campaign_dir), "--flight", "6") == 2  # there are flights 0 to 5


def test_out_without_force_refuses_to_overwrite(campaign_dir, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in campaign_dir.iterdir()}
    assert _cli("campaign", "--flights", "2", "--scenario", "hover", "--duration", "11", "--workers", "1",
                "--out", str(campaign_dir)) == 2
    assert "exists (use --force" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in campaign_dir.iterdir()} == before


def test_bad_uncertainty_file_exits_2_naming_the_key(quadsym_exe, tmp_path, clean_env):
    path = tmp_path / "u.toml"
    path.write_text('[mass]\ndist = "normal"\nrel_std = 0.05\nmean = 1.0\n[gust]\ndist = "uniform"\nlow = 0.1\n')
    out = subprocess.run([quadsym_exe, "campaign", "--flights", "3", "--uncertainty", str(path)], capture_output=True,
                         text=True, env=clean_env, timeout=120)
    assert out.returncode == 2 and out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1
    assert "--uncertainty u.toml: [gust] high" in out.stderr


@pytest.mark.parametrize("args, words", [
    (("--flights", "0"), "--flights"),
    (("--replay", "nowhere", "--flight", "0"), "--replay"),
    (("--flights", "2", "--flight", "1"), "--flight"),
    (("--flights", "2", "--scheduler", "localhost"), "--scheduler"),
    (("--flights", "2", "--error-bound", "-1"), "--error-bound"),
])
def test_bad_options_exit_2(args, words, capsys):
    assert _cli("campaign", *args) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1


def test_every_quantity_is_documented():
    for name, (count, what, unit, *_rest) in QUANTITIES.items():
        assert count >= 1 and what and f"({unit})" in what, name


# --- the certificate's campaign claim ---------------------------------------------------------------

def test_certificate_campaign_claim_is_the_one_sided_bound(tmp_path):
    from quadsym.verify.certificate import certify, write_certificate

    plain = certify(DESIGN, fly=False)
    assert "campaign" not in plain.details and not any("flights under" in c.name for c in plain.claims)
    n = 6
    cert = certify(DESIGN, fly=False, campaign=n)
    assert len(cert.claims) == len(plain.claims) + 1
    claim = cert.claims[-1]
    c = cert.details["campaign"]
    assert claim.relation == ">=" and claim.bound == 0.99
    assert claim.value == pytest.approx(lower_bound(c["successes"], n), rel=1e-12)
    # 6 flights cannot show 99 % at 95 % confidence (it takes 299 without a failure): the claim fails honestly
    assert not claim.passed and c["successes"] <= n
    write_certificate(cert, tmp_path)
    assert f"Of {n} figure-8 flights" in (tmp_path / "certificate.md").read_text()


def test_progress_bar_only_on_a_terminal_and_not_with_json(monkeypatch, capsys):
    import io
    import sys

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    for extra, shown in (((), True), (("--json",), False)):
        terminal = Terminal()
        monkeypatch.setattr(sys, "stderr", terminal)
        assert _cli("campaign", "--flights", "2", "--scenario", "hover", "--duration", "10.5", "--workers", "1",
                    "--worst", "0", *extra) == 0
        assert ("2/2" in terminal.getvalue()) is shown, terminal.getvalue()
    monkeypatch.undo()
    capsys.readouterr()


@pytest.mark.parametrize("args, words", [(("--campaign", "-1"), "--campaign"), (("--workers", "0"), "--workers")])
def test_verify_campaign_bad_input_exits_2(args, words, capsys):
    assert _cli("verify", "--no-flights", *args) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1


def test_csv_table_without_pyarrow_reads_back_exactly(tmp_path, monkeypatch):
    import quadsym.campaign.files as files

    spec = CampaignSpec(DESIGN, 3, "hover", seed=9, duration=10.5)
    result = run_campaign(spec, keep_worst=1)
    monkeypatch.setattr(files, "table_backend", lambda: "csv")
    paths = files.write_campaign(result, tmp_path / "c")
    assert paths["table"].endswith("flights.csv") and not (tmp_path / "c" / "flights.parquet").exists()
    read_spec, records = files.read_campaign(tmp_path / "c")
    assert read_spec == spec or read_spec.to_dict() == spec.to_dict()
    assert _same(records, result.records)  # floats written with repr: bit for bit, NaN included
