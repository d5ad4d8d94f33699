"""Flights flown side by side (quadsym.campaign.batch) against the same flights flown alone by simulate().

The one-flight path is the reference: each batched record must equal the record of ``fly_flight`` (which
calls ``quadsym.missions.mission.simulate`` with the same plan) to 1e-12, over every scenario, both laws,
drawn plants, noise, packet loss, gusts and wind, and over the flights that fail (a data-loss time-out,
a vehicle too heavy to fly, a state that blows up).
"""

import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.campaign.flights import CampaignSpec, fly_batch, fly_flight
from quadsym.campaign.uncertainty import uncertainty_from_mapping
from quadsym.sim.fsm import _ramp
from quadsym.sim.fsm_batch import ramp
from quadsym.sim.trajectories import SCENARIOS

DESIGN = preset("ardrone2")


def _assert_same(batched, alone):
    assert len(batched) == len(alone)
    for a, b in zip(batched, alone):
        assert set(a) == set(b)
        for key, x in a.items():
            y = b[key]
            if isinstance(x, float) and isinstance(y, float):
                assert (math.isnan(x) and math.isnan(y)) or x == pytest.approx(y, rel=1e-12, abs=1e-12), (a["flight"], key)
            else:
                assert x == y, (a["flight"], key)


# heavier disturbances than the defaults: every flight has noise and loses packets
_DISTURBED = uncertainty_from_mapping({"noise": {"dist": "uniform", "low": 0.002, "high": 0.01},
                                       "drop_rate": {"dist": "uniform", "low": 0.05, "high": 0.3},
                                       "gust": {"dist": "uniform", "low": 0.05, "high": 0.15},
                                       "gust_start": {"dist": "uniform", "low": 10.0, "high": 11.0}})


@pytest.mark.parametrize("controller", ["pid", "backstepping"])
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_batched_flights_equal_flights_flown_alone(scenario, controller):
    spec = CampaignSpec(DESIGN, 3, scenario, controller, seed=5, uncertainty=_DISTURBED, duration=12.0, batch_size=3)
    batched = fly_batch(spec, range(3))
    _assert_same(batched, [fly_flight(spec, k) for k in range(3)])
    assert all(r["noise"] > 0 and r["drop_rate"] > 0 for r in batched)
    assert all(math.isfinite(r["err_percent"]) for r in batched)  # they reached PATH_TRACK


@pytest.mark.parametrize("controller", ["pid", "backstepping"])
def test_whole_missions_with_landing_equal_flights_flown_alone(controller):
    # the whole square: take-off, the goal points, the path finished, hover, the landing, IDLE
    spec = CampaignSpec(DESIGN, 2, "square", controller, seed=1, batch_size=2)
    batched = fly_batch(spec, [0, 1])
    _assert_same(batched, [fly_flight(spec, k) for k in (0, 1)])
    assert all(r["landed"] and math.isfinite(r["landing_error_m"]) for r in batched)


def test_failing_flights_in_one_batch_equal_flights_flown_alone():
    # the packet loss reaches the position time-out in some flights (a 0.5 s gap), the mass range holds
    # vehicles too heavy to leave the ground, and motor lags of a few per cent of the design's blow up RK4
    spec = CampaignSpec(DESIGN, 10, "hover", seed=4, duration=14.0, batch_size=4, uncertainty=uncertainty_from_mapping(
        {"default": False, "drop_rate": {"dist": "uniform", "low": 0.3, "high": 0.95},
         "mass": {"dist": "uniform", "low": 0.9, "high": 2.6},
         "motor_time_constant": {"dist": "uniform", "low": 0.01, "high": 0.05}}))
    batched = fly_batch(spec, range(10))
    alone = [fly_flight(spec, k, keep=True) for k in range(10)]
    _assert_same(batched, [record for record, _ in alone])
    assert {"diverged", "incomplete", "none"} <= {r["failure"] for r in batched}  # what this batch was drawn to have
    reasons = {reason for _, flight in alone if flight is not None for *_, reason in flight.transitions}
    assert "position timeout" in reasons


def test_records_do_not_depend_on_the_batch_size_or_the_order():
    spec = CampaignSpec(DESIGN, 7, "figure8", seed=2, duration=11.0, batch_size=7)
    whole = fly_batch(spec, range(7))
    for size in (1, 3):
        again = fly_batch(CampaignSpec(DESIGN, 7, "figure8", seed=2, duration=11.0, batch_size=size), range(7))
        _assert_same(again, whole)
    _assert_same(fly_batch(spec, [6, 2, 4]), [whole[6], whole[2], whole[4]])


def test_ramp_on_arrays_is_the_machines_ramp():
    elapsed = np.linspace(0.0, 4.0, 401)
    for distance in (0.05, 0.3, 0.75, 2.0):
        for stop in (True, False):
            for accel in (1.0, 0.4, math.inf):
                got = ramp(elapsed, distance, 0.5, accel, stop)
                want = np.array([_ramp(e, distance, 0.5, accel, stop) for e in elapsed]).T
                assert np.array_equal(np.array(got), want), (distance, stop, accel)


@pytest.mark.parametrize("size", [0, -3, 2.5, True, 10**9])
def test_bad_batch_size_is_refused_naming_it(size):
    with pytest.raises(ValueError, match="batch_size"):
        CampaignSpec(DESIGN, 4, "figure8", batch_size=size)


def test_campaign_records_are_the_same_for_any_workers_batch_size_and_dask():
    from distributed import LocalCluster

    from quadsym.campaign.flights import same_record
    from quadsym.campaign.run import run_campaign

    def spec(size):
        return CampaignSpec(DESIGN, 9, "circle", seed=3, duration=11.0, uncertainty=_DISTURBED, batch_size=size)

    alone = [fly_flight(spec(1), k) for k in range(9)]
    runs = [run_campaign(spec(size), workers=workers, keep_worst=0) for workers, size in ((1, 9), (1, 2), (2, 4))]
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        runs.append(run_campaign(spec(3), scheduler=cluster.scheduler_address, keep_worst=0))
    for run in runs:
        _assert_same(run.records, alone)
        assert all(same_record(a, b) for a, b in zip(run.records, runs[0].records))  # bit for bit across runs
    assert runs[2].workers == 2


@pytest.mark.parametrize("value", ["0", "-2", "2.5", "many", "1000000000"])
def test_cli_refuses_a_bad_batch_size_with_one_line(value, capsys):
    from quadsym.cli.main import main

    assert main(["campaign", "--flights", "2", "--scenario", "hover", "--duration", "11", "--batch-size", value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--batch-size" in err[0], err
