"""`quadsym verify`: claims that hold for good designs, and rejections verify must make."""

import dataclasses
import json
import math
import subprocess

import numpy as np
import pytest

from quadsym import design_gains, preset
from quadsym.verify import margins as mg
from quadsym.verify.certificate import certify
from quadsym.verify.lyapunov import check_error_dynamics

G = 9.80665


def test_attitude_lag_margin_is_the_hurwitz_bound():
    """tau s^4 + s^3 + gD s^2 + gP s + gI is stable iff tau < (gD gP - gI) / (gP)^2 (Routh-Hurwitz)."""
    for name in ("ardrone2", "crazyflie"):
        for g in design_gains(preset(name)).axes.values():
            hurwitz = (G * g.d * G * g.p - G * g.i) / (G * g.p) ** 2
            assert mg.attitude_lag_margin(G, g.p, g.i, g.d) == pytest.approx(hurwitz, rel=1e-9)


def test_sampled_poles_approach_the_design_as_the_rate_grows():
    g = design_gains(preset("ardrone2")).x
    designed = [complex(-g.lam), complex(-0.756, 1.008), complex(-0.756, -1.008)]
    deviations = [mg.pole_deviation(mg.sampled_axis_poles(G, g.p, g.i, g.d, rate), designed, rate)
                  for rate in (20, 40, 80, 160)]
    assert all(a > b for a, b in zip(deviations, deviations[1:]))
    # forward-Euler integration and the hold are first order in T: doubling the rate halves the deviation
    assert deviations[-2] / deviations[-1] == pytest.approx(2.0, rel=0.15)


def test_mass_only_changes_the_gain_of_z():
    """A heavier vehicle lowers the z loop gain by m/m': its poles are those of s^3 + k (gD s^2 + gP s + gI)."""
    g = design_gains(preset("ardrone2")).z
    k = 1 / 1.2
    want = np.roots([1, k * G * g.d, k * G * g.p, k * G * g.i])
    got = mg.outer_axis_poles(G, g.p, g.i, g.d, gain=k)
    assert np.allclose(sorted(got, key=lambda z: (z.real, z.imag)), sorted(want, key=lambda z: (z.real, z.imag)))
    low, high = mg.mass_margin(G, g.p, g.i, g.d, g.damping_ratio)
    assert -1 < low < 0 < high


def test_error_dynamics_lyapunov_batched():
    result = check_error_dynamics(samples=500, steps=100, seed=7)
    assert result["max_increase"] <= 1e-12
    assert result["max_rate_error"] <= 1e-10


@pytest.fixture(scope="module")
def default_certificate():
    return certify(preset("ardrone2"))


def test_default_design_is_certified(default_certificate):
    cert = default_certificate
    assert cert.passed, [c for c in cert.claims if not c.passed]
    assert cert.margins["attitude_lag_s"] > 0.1 and cert.margins["min_rate_hz"] < 100
    assert 0 < cert.margins["mass_error_pct"] < 100
    flight = cert.details["lyapunov_along_flight"]
    assert 0 < flight["positive_fraction"] < 0.5  # L rises only where the inner loop lags
    assert flight["force_error_where_positive"] > flight["force_error_elsewhere"]


def test_lag_past_the_margin_is_rejected():
    lag = certify(preset("ardrone2"), fly=False).margins["attitude_lag_s"]
    cert = certify(preset("ardrone2"), attitude_lag=1.1 * lag, fly=False)
    failed = [c.name for c in cert.claims if not c.passed]
    assert any("attitude lag" in name for name in failed)
    ok = certify(preset("ardrone2"), attitude_lag=0.5 * lag, fly=False)
    assert not any("attitude lag" in c.name and not c.passed for c in ok.claims)


def test_rate_below_the_minimum_is_rejected():
    cert = certify(preset("ardrone2"), rate=10.0, fly=False)
    failed = [c.name for c in cert.claims if not c.passed]
    assert any("at least the minimum" in name for name in failed)
    assert any("within 5 %" in name for name in failed)


def test_corrupted_gain_is_rejected():
    gains = design_gains(preset("ardrone2"))
    bad = dataclasses.replace(gains, y=dataclasses.replace(gains.y, p=gains.y.p * 1.05))
    cert = certify(preset("ardrone2"), gains=bad, fly=False)
    assert not cert.passed
    assert any(c.name.startswith("y: roots") and not c.passed for c in cert.claims)


def test_cli_exit_codes_and_certificate(quadsym_exe, tmp_path):
    out = subprocess.run([quadsym_exe, "verify", "--no-flights", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["passed"] is True
    assert set(data["margins"]) >= {"attitude_lag_s", "min_rate_hz", "mass_error_pct"}
    assert all(set(c) >= {"name", "passed", "value", "bound"} for c in data["claims"])
    written = json.loads((tmp_path / "certificate.json").read_text())
    assert written["passed"] is True and "**Overall: PASS**" in (tmp_path / "certificate.md").read_text()
    for png in ("poles.png", "lyapunov.png", "step.png"):
        assert (tmp_path / png).read_bytes().startswith(b"\x89PNG")
    again = subprocess.run([quadsym_exe, "verify", "--no-flights", "--out", str(tmp_path)],
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 2 and "exists" in again.stderr
    lagged = subprocess.run([quadsym_exe, "verify", "--no-flights", "--attitude-lag", "1.0", "--json"],
                            capture_output=True, text=True, timeout=600)
    assert lagged.returncode == 1 and json.loads(lagged.stdout)["passed"] is False


@pytest.mark.parametrize("argv, names", [
    (["--rate", "7"], "rate"), (["--rate", "x"], "--rate"), (["--attitude-lag", "-1"], "--attitude-lag"),
    (["--attitude-lag", "inf"], "--attitude-lag"), (["--zeta", "0"], "zeta"), (["--bogus"], "unrecognized"),
])
def test_cli_bad_input(quadsym_exe, argv, names):
    out = subprocess.run([quadsym_exe, "verify", "--no-flights", *argv], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1 and names in out.stderr


def test_margins_are_finite_numbers(default_certificate):
    for key in ("attitude_lag_s", "min_rate_hz", "mass_error_pct"):
        assert math.isfinite(default_certificate.margins[key])
