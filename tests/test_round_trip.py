"""The round trip of issue 20 (the tune/verify half): a vehicle whose attitude loop is known (second order with
a dead time, not the builtin), its design file with an identified interval, tuned on it, verified, and flown
on the TRUE vehicle, against the design tuned on the builtin loop (the crazyflie preset, which
tests/test_tune.py shows is what `tune` finds there)."""

import pytest

from quadsym import preset
from quadsym.design.inner import InnerAxis, InnerModel
from quadsym.missions.inner_mission import simulate_inner
from quadsym.sim.scenario_metrics import scenario_metrics
from quadsym.tune import tune
from quadsym.verify.certificate import certify
from quadsym.verify.interval import certify_design

#: The true attitude loop: slower than the builtin one and behind a 50 ms dead time; thrust lag 50 ms.
WN, ZETA, DELAY = 10.0, 0.5, 0.05
THRUST = InnerAxis("first-order", tau=0.05, name="inner.thrust")


def _inner(interval):
    axis = {c: InnerAxis("second-order", natural_frequency=WN, damping_ratio=ZETA, delay=DELAY, interval=interval,
                         name=f"inner.{c}") for c in ("roll", "pitch")}
    return InnerModel("second-order", thrust=THRUST, **axis)


TRUE = _inner({})
IDENTIFIED = _inner({"wn": (9.0, 11.0)})  # an identification's interval around the truth


@pytest.fixture(scope="module")
def tuned():
    start = preset("crazyflie").with_inner(IDENTIFIED)
    return tune(start, rate=100.0, missions=("circle", "figure8"), sweep_points=0, interval_samples=0)


def test_tuned_on_the_identified_loop_is_verified_and_keeps_its_inner_model(tuned):
    assert tuned.tuned.inner == IDENTIFIED and tuned.tuned.inner.pitch.interval == {"wn": (9.0, 11.0)}
    assert tuned.certificate.passed and not tuned.certificate.point_estimate
    again = certify_design(tuned.tuned, rate=100.0, fly=False, samples=0)  # verify, as `verify --design`
    assert again.passed and [c.name for c in again.claims] == [c.name for c in tuned.certificate.claims]


def test_flown_on_the_true_vehicle_no_flight_fails_and_the_builtin_tuned_design_is_not_certified_there(tuned):
    """On the true vehicle the design tuned on the builtin loop moves its designed poles by far more than the
    certificate's 10 % (its loop is nearly unstable there): verify refuses it; the one tuned on the identified
    loop passes and flies the figure-8 and the circle without a failure."""
    builtin_tuned = preset("crazyflie")
    assert not certify(builtin_tuned.with_inner(TRUE), fly=False).passed
    assert certify(tuned.tuned.with_inner(TRUE), fly=False).passed
    for scenario in ("figure8", "circle"):
        flight = simulate_inner(tuned.tuned.with_inner(TRUE), scenario, "pid")
        assert flight.failures == [], (scenario, flight.failures)
        assert scenario_metrics(flight, scenario)["max_tilt_rad"] < 0.5236
