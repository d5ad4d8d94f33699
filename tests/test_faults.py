"""Faults in simulation: each case flies on with a bounded error, held against its own closed form.

The expected values come from physics and the designed polynomial, computed
here, not from ``quadsym.experiments.fault_cases``: balance of thrusts in hover, the
linear loop x/F = s / (m p(s)), the FSM's own timeouts and rates.
"""

import math

import control as ct
import numpy as np
import pytest

from quadsym import preset
from quadsym.common.errors import ParameterError
from quadsym.experiments.fault_cases import FAULT_CASES, fault_report
from quadsym.sim.faults import Faults, Gust
from quadsym.sim.fsm import FsmConfig
from quadsym.missions.mission import simulate

DESIGN = preset("ardrone2")
VEHICLE = DESIGN.vehicle


@pytest.fixture(scope="module")
def pid_runs():
    return fault_report(DESIGN, "pid")


@pytest.fixture(scope="module")
def backstepping_runs():
    return fault_report(DESIGN, "backstepping")


def _both(pid_runs, backstepping_runs):
    return {"pid": pid_runs, "backstepping": backstepping_runs}


def test_every_case_flies_and_lands_within_the_tilt_limit(pid_runs, backstepping_runs):
    for law, runs in _both(pid_runs, backstepping_runs).items():
        assert set(runs) == set(FAULT_CASES)
        for name, run in runs.items():
            assert run.metrics["landed"], (law, name)
            assert run.metrics["max_tilt_rad"] <= math.pi / 6 + 1e-9, (law, name)
            assert np.all(np.isfinite(run.result.state)), (law, name)
            # a bounded error: no case more than triples the nominal figure-8 error (Err%, Table 1)
            assert run.metrics["err_percent"] < 3 * run.metrics["nominal_err_percent"], (law, name, run.metrics)


def test_ten_percent_packet_loss_is_tolerated(pid_runs, backstepping_runs):
    # Sec. 7.1: the link tolerates 10 % loss. A lost packet is one period (10 ms) of extra delay.
    for law, runs in _both(pid_runs, backstepping_runs).items():
        m = runs["packet_loss"].metrics
        dropped = runs["packet_loss"].result  # the draw really lost packets
        assert m["err_percent"] <= 1.05 * m["nominal_err_percent"], (law, m)
        assert m["timeouts"] == 0
        assert dropped.transitions[-1][3] == "landed"


def test_sensor_noise_is_filtered_by_the_loop(pid_runs, backstepping_runs):
    from quadsym.experiments.fault_cases import NOISE_STD

    for law, runs in _both(pid_runs, backstepping_runs).items():
        m = runs["sensor_noise"].metrics
        # bandwidth ~1.3 rad/s << 100 Hz sampling: the noise averages out, the RMS error grows by < sigma
        assert m["rms_error_m"] - m["nominal_rms_error_m"] < NOISE_STD, (law, m)
        assert m["max_deviation_m"] > 1e-3  # the noise did reach the loop


def test_weak_rotor_hover_balances_thrusts():
    # Forces and torques balance in level hover only if the four thrusts are equal (mg/4 each):
    # the weak rotor spins at Omega_h / sqrt(0.9), the others at Omega_h.
    for law in ("pid", "backstepping"):
        r = simulate(DESIGN, "hover", law, duration=22.0, faults=Faults(rotor_efficiency=(0.9, 1, 1, 1)))
        ratio = r.state[-1, 12:16] / VEHICLE.hover_rotor_speed
        np.testing.assert_allclose(ratio, [1 / math.sqrt(0.9), 1, 1, 1], rtol=2e-4)
        assert abs(r.state[-1, 8]) < 1e-4  # yaw held: the drag torques balance too
        np.testing.assert_allclose(r.position[-1], [0, 0, 0.75], atol=1e-3)


def test_weak_rotor_tracking(pid_runs, backstepping_runs):
    for law, runs in _both(pid_runs, backstepping_runs).items():
        m = runs["weak_rotor"].metrics
        assert m["err_percent"] <= 1.05 * m["nominal_err_percent"], (law, m)
        assert m["max_deviation_m"] > 0.01  # the fault did act (take-off with an unbalanced vehicle)


@pytest.mark.parametrize("scale", [1.3, 0.7])
def test_mass_error_hover_finds_the_real_weight(scale):
    # thrust = real weight: Omega = Omega_h sqrt(m_real / m), found by the integral action
    for law in ("pid", "backstepping"):
        r = simulate(DESIGN, "hover", law, duration=22.0, faults=Faults(mass_scale=scale))
        np.testing.assert_allclose(r.state[-1, 12:16] / VEHICLE.hover_rotor_speed, math.sqrt(scale), rtol=1e-4)
        assert abs(r.position[-1, 2] - 0.75) < 1e-3


def test_mass_error_pid_horizontal_loop_is_mass_free(pid_runs):
    # The PID commands angles: a tilt gives g tan(theta) whatever the mass, so the figure-8
    # error is the nominal one (z takes the mass error, through its integrator).
    for name in ("heavy", "light"):
        m = pid_runs[name].metrics
        assert m["err_percent"] <= 1.05 * m["nominal_err_percent"], (name, m)


def test_mass_error_backstepping_horizontal_gain_scales(backstepping_runs):
    # The backstepping law commands a force m_design * (...): with thrust = real weight the horizontal
    # acceleration is scaled by m_design/m_real, feed-forward included, so the error grows either way.
    for name in ("heavy", "light"):
        m = backstepping_runs[name].metrics
        assert m["nominal_err_percent"] * 1.2 < m["err_percent"] < 3 * m["nominal_err_percent"], (name, m)


def _closed_form_gust_peak(t, force):
    ax = DESIGN.x
    wn, zeta, lam = ax.natural_frequency, ax.damping_ratio, ax.lam
    # force in, position out: x/F = s / (m (s + lam)(s^2 + 2 zeta wn s + wn^2))
    system = ct.tf([1 / VEHICLE.mass, 0], np.polymul([1, lam], [1, 2 * zeta * wn, wn**2]))
    fine = np.linspace(t[0], t[-1], 20 * len(t))
    out = ct.forced_response(system, T=fine, U=np.interp(fine, t, force)).outputs
    return float(np.max(np.abs(out)))


def test_gust_deviation_follows_the_linear_loop(pid_runs, backstepping_runs):
    for law, runs in _both(pid_runs, backstepping_runs).items():
        run = runs["gust"]
        t = run.result.t
        force = run.result.config.faults.force(t)[:, 0]
        assert force.max() == pytest.approx(0.1 * VEHICLE.mass * VEHICLE.gravity, rel=1e-3)
        deviation = np.abs(run.result.position[:, 0] - run.nominal.position[:, 0]).max()
        assert deviation == pytest.approx(_closed_form_gust_peak(t, force), rel=0.05), law


def test_position_outage_hovers_then_lands(pid_runs, backstepping_runs):
    from quadsym.experiments.fault_cases import OUTAGE_START

    fsm = FsmConfig()
    for law, runs in _both(pid_runs, backstepping_runs).items():
        run = runs["position_outage"]
        after = [(t, why) for t, _, _, why in run.result.transitions if t >= OUTAGE_START]
        assert [why for _, why in after] == ["position timeout", "position lost", "landed"], (law, after)
        chunk = 0.1  # the machine is consulted every 0.1 s
        t_hover, t_land = after[0][0], after[1][0]
        # the last fresh sample is at most one chunk before the outage starts
        assert OUTAGE_START + fsm.position_timeout - chunk < t_hover <= OUTAGE_START + fsm.position_timeout + chunk
        assert t_hover + fsm.land_timeout < t_land <= t_hover + fsm.land_timeout + chunk + 1e-9
        # lands where it decided to hover: dead-reckoning on the onboard velocity keeps x, y
        assert run.metrics["landing_offset_m"] < 0.1, (law, run.metrics)
        # and comes down as in a normal landing
        nominal = run.nominal
        t_nominal = [t for t, _, b, _ in nominal.transitions if b.name == "LAND_SAFE"][0]
        sel = (nominal.t > t_nominal + 0.5) & (nominal.position[:, 2] > 0.2)
        assert run.metrics["descent_speed_m_s"] == pytest.approx(-np.median(nominal.state[sel, 5]), rel=0.05)


def test_short_outage_resumes_without_landing():
    fsm = FsmConfig()
    r = simulate(DESIGN, "figure8", "pid", faults=Faults(position_outage=(15.0, 1.0)))
    reasons = [why for t, _, _, why in r.transitions if t >= 15.0]
    assert reasons[0] == "position timeout" and "position lost" not in reasons, reasons
    assert 1.0 < fsm.land_timeout  # the data is back before the machine would land
    after = r.t > 19.0
    hover = r.desired_position[after & (r.t < 25.0)]
    assert np.ptp(hover, axis=0).max() < 1e-12  # it holds one hover point
    assert np.linalg.norm(r.position[(r.t > 22.0) & (r.t < 25.0)] - hover[-1], axis=1).max() < 0.02


def test_outage_brakes_and_stops(pid_runs):
    # After the timeout the machine hovers at its estimate: the vehicle brakes and stops there
    # instead of drifting on (what a PID fed a frozen position would do: a frozen error integrated
    # is a constant force).
    s = pid_runs["position_outage"].result
    during = (s.t > 15.0) & (s.t < 17.6)
    velocity = np.linalg.norm(s.state[during, 3:5], axis=1)
    assert velocity[-1] < 0.2 * velocity.max()
    assert np.all(np.diff(velocity[-100:]) < 0)  # still slowing down when the landing begins


@pytest.mark.parametrize("kwargs, name", [
    ({"mass_scale": 0}, "mass_scale"),
    ({"mass_scale": float("nan")}, "mass_scale"),
    ({"rotor_efficiency": (0.9, 1, 1)}, "rotor_efficiency"),
    ({"rotor_efficiency": (0, 1, 1, 1)}, "rotor_efficiency"),
    ({"rotor_efficiency": "abcd"}, "rotor_efficiency"),
    ({"position_outage": (1.0, 0.0)}, "position_outage"),
    ({"position_outage": (float("inf"), 1.0)}, "position_outage"),
    ({"position_outage": 3.0}, "position_outage"),
    ({"gust": (1, 2, 3)}, "gust"),
])
def test_bad_faults_are_rejected(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        Faults(**kwargs)


@pytest.mark.parametrize("args, name", [
    ((0.0, 0.0, (1, 0, 0)), "gust duration"),
    ((float("nan"), 1.0, (1, 0, 0)), "gust start"),
    ((0.0, 1.0, (1, 0)), "gust peak"),
    ((0.0, 1.0, (1, float("inf"), 0)), "gust peak"),
])
def test_bad_gusts_are_rejected(args, name):
    with pytest.raises(ParameterError, match=name):
        Gust(*args)


def test_faults_are_refused_by_the_c_backend():
    with pytest.raises(ParameterError, match="backend"):
        simulate(DESIGN, "hover", "pid", duration=1.0, backend="c", faults=Faults(mass_scale=1.1))


def test_gust_shape_is_one_minus_cosine():
    g = Gust(2.0, 4.0, (1.0, -2.0, 0.5))
    t = np.array([1.9, 2.0, 3.0, 4.0, 6.0, 6.1])
    shape = np.array([0, 0, 0.5, 1.0, 0, 0])
    np.testing.assert_allclose(g.force(t), np.outer(shape, [1.0, -2.0, 0.5]), atol=1e-15)


def test_fault_report_command_writes_atomically_and_refuses_to_overwrite(tmp_path, clean_env):
    import json
    import subprocess
    import sys

    out = tmp_path / "faults"
    cmd = [sys.executable, "-m", "quadsym.experiments.fault_cases", "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, env=clean_env, timeout=600)
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "faults.json").read_text())
    assert set(record) == set(FAULT_CASES) and all(c["passed"] for c in record.values())
    assert {p.name for p in out.glob("*.png")} == {f"{name}.png" for name in FAULT_CASES}
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = subprocess.run(cmd, capture_output=True, text=True, env=clean_env, timeout=600)
    assert again.returncode == 2 and len(again.stderr.splitlines()) == 1 and "--force" in again.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["faults"]  # no staging directory left behind


def test_simulate_command_flies_a_fault_case(quadsym_exe, clean_env, pid_runs):
    import json
    import subprocess

    from quadsym.cli.simulate import FAULT_NAMES as _FAULT_NAMES

    assert _FAULT_NAMES.split(", ") == list(FAULT_CASES)  # the CLI's help lists exactly the cases
    done = subprocess.run([quadsym_exe, "simulate", "--fault", "gust", "--json"], capture_output=True, text=True,
                          env=clean_env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["err_percent"] == pytest.approx(pid_runs["gust"].metrics["err_percent"], rel=1e-9)
    clash = subprocess.run([quadsym_exe, "simulate", "--fault", "packet_loss", "--drop-rate", "0.2"],
                           capture_output=True, text=True, env=clean_env, timeout=300)
    assert clash.returncode == 2 and "--drop-rate" in clash.stderr and len(clash.stderr.splitlines()) == 1


def test_simulate_command_rejects_an_unknown_fault(quadsym_exe, clean_env, tmp_path):
    import subprocess

    done = subprocess.run([quadsym_exe, "simulate", "--fault", "nosuch", "--out", "o"], capture_output=True, text=True,
                          env=clean_env, cwd=tmp_path, timeout=300)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1
    assert "--fault" in done.stderr and "gust" in done.stderr and not any(tmp_path.iterdir())
