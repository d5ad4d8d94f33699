"""quadsym's Crazyflie app inside the firmware's own Python bindings (cffirmware, SWIG), flown in a closed loop
beside the firmware's controllerPid, controllerMellinger, controllerLee and controllerBrescianini.

The bindings are built once per test session from a copy of ../shared/crazyflie-firmware (or
QUADSYM_CRAZYFLIE_FIRMWARE) with the generated app placed in its examples/ folder and linked in, as the
firmware's ABOUT.md describes (about 20 s). The vehicle is an independent rigid-body Crazyflie at 1 kHz (the
firmware's constants: CF_MASS 0.029 kg, ARM_LENGTH 0.046 m, THRUST2TORQUE, Foerster's inertia), driven
through the firmware's power distribution (powerDistribution, powerDistributionCap), thrust per motor linear
in the PWM value up to THRUST_MAX = 0.12 N, with a 15 ms first-order motor lag. Noise-free.
"""

import importlib
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
# the vehicle (src/platform/interface/platform_defaults_cf2.h, stock CF2.x with 2.1+ propellers)
MASS, ARM, THRUST_MAX, THRUST2TORQUE = 0.029, 0.046, 0.12, 0.0069928948992470565
INERTIA = np.array([1.395e-5, 1.436e-5, 2.173e-5])  # kg m^2, Foerster (ETH 2015)
GRAVITY = 9.81  # m/s^2, GRAVITY_MAGNITUDE of the firmware's math3d.h
MOTOR_LAG = 0.015  # s
DT = 0.001  # s: the stabilizer's 1 kHz tick
STOCK = ("--vehicle", "crazyflie", "--mass", "0.029", "--max-rotor-speed", "2040.6")  # as test_crazyflie_export
CONTROLLERS = ("quadsym", "pid", "mellinger", "lee", "brescianini")


def _firmware():
    env = os.environ.get("QUADSYM_CRAZYFLIE_FIRMWARE")
    folder = Path(env) if env else REPO.parent / "shared" / "crazyflie-firmware"
    if not (folder / "bindings" / "cffirmware.i").exists():
        pytest.skip(f"the Crazyflie firmware subset is not there (set QUADSYM_CRAZYFLIE_FIRMWARE); looked in {folder}")
    return folder


@pytest.fixture(scope="session")
def cffirmware(tmp_path_factory, quadsym_exe):
    """The firmware's bindings with quadsym's app linked in (built once per session)."""
    folder = _firmware()
    swig = Path(sys.executable).with_name("swig")
    swig = str(swig) if swig.exists() else shutil.which("swig")
    if not swig:
        pytest.skip("swig is not installed (pip install swig)")
    return build_bindings(folder, tmp_path_factory.mktemp("firmware") / "crazyflie-firmware", quadsym_exe, swig)


def build_bindings(folder, root, quadsym_exe, swig, options=()):
    """Copy the firmware to ``root``, export the app (export-c ``options``) into its examples/, build the bindings
    with it; import them."""
    shutil.copytree(folder, root)
    for path in root.rglob("*"):  # the subset is read-only; the copy is built in
        path.chmod(path.stat().st_mode | 0o200)
    app = root / "examples" / "quadsym_app"
    done = subprocess.run([quadsym_exe, "export-c", *STOCK, "--target", "crazyflie", "--out", str(app), *options],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    setup = (root / "bindings" / "setup.py").read_text()
    units = [f"examples/quadsym_app/src/{p.name}" for p in sorted((app / "src").glob("quadsym_*.c"))
             if p.name != "quadsym_app.c"]  # appMain needs FreeRTOS: the bindings build the controller units
    setup = setup.replace("fw_sources = [", "fw_sources = [\n" + "".join(f"    {u!r},\n" for u in units), 1)
    setup = setup.replace('    "src/platform/interface",', '    "src/platform/interface",\n    "examples/quadsym_app/src",', 1)
    setup = setup.replace('"-DUNIT_TEST_MODE",', '"-DUNIT_TEST_MODE",\n        "-DCONFIG_CONTROLLER_OOT=1",', 1)
    (root / "bindings" / "setup.py").write_text(setup)
    interface = (root / "bindings" / "cffirmware.i").read_text()
    interface = interface.replace('#include "controller_pid.h"', '#include "controller_pid.h"\n#include "controller.h"\n'
                                  '#include "quadsym_oot_controller.h"', 1)
    interface += ("\nvoid controllerOutOfTreeInit(void);\nbool controllerOutOfTreeTest(void);\n"
                  "void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors, "
                  "const state_t *state, const stabilizerStep_t stabilizerStep);\n"
                  '%include "quadsym_oot_controller.h"\n')
    (root / "bindings" / "cffirmware.i").write_text(interface)
    m = "src/modules/interface"
    includes = [f"-I{d}" for d in (m, "src/hal/interface", "src/utils/interface", f"{m}/controller",
                                   "src/platform/interface", f"{m}/outlierfilter", f"{m}/kalman_core",
                                   "examples/quadsym_app/src")]
    for argv in ([swig, "-python", "-DCONFIG_CONTROLLER_OOT=1", *includes, "-o", "build/cffirmware_wrap.c",
                  "bindings/cffirmware.i"],
                 [sys.executable, "bindings/setup.py", "build_ext", "--inplace"]):
        done = subprocess.run(argv, cwd=root, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr[-4000:]
        # the firmware's bindings build with their own flags; quadsym's units add no warning to them
        assert "quadsym" not in done.stderr, done.stderr[-4000:]
    sys.path.insert(0, str(root / "build"))
    try:
        return importlib.import_module("cffirmware")
    finally:
        sys.path.remove(str(root / "build"))


# ---- the vehicle: plain floats (a step of small NumPy arrays costs ten times more) ----

def _rotation(q):
    """Body to world rotation of the unit quaternion q = (w, x, y, z), as three rows."""
    w, x, y, z = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def _derivative(s, force_cmd):
    """The rigid body with motor lag: s = position, velocity (world, z up), quaternion, body rates, 4 thrusts."""
    vx, vy, vz, w, x, y, z, p, q, r, f1, f2, f3, f4 = s[3:]
    a = ARM / math.sqrt(2)
    # motors M1 front right, M2 back right, M3 back left, M4 front left (power_distribution_quadrotor.c's signs)
    tx, ty, tz = a * (-f1 - f2 + f3 + f4), a * (-f1 + f2 + f3 - f4), THRUST2TORQUE * (-f1 + f2 - f3 + f4)
    thrust = (f1 + f2 + f3 + f4) / MASS
    ix, iy, iz = INERTIA
    return (vx, vy, vz,
            2 * (x * z + w * y) * thrust, 2 * (y * z - w * x) * thrust, (1 - 2 * (x * x + y * y)) * thrust - GRAVITY,
            0.5 * (-x * p - y * q - z * r), 0.5 * (w * p + y * r - z * q), 0.5 * (w * q - x * r + z * p),
            0.5 * (w * r + x * q - y * p),
            (tx - (q * iz * r - r * iy * q)) / ix, (ty - (r * ix * p - p * iz * r)) / iy,
            (tz - (p * iy * q - q * ix * p)) / iz,
            *((c - f) / MOTOR_LAG for c, f in zip(force_cmd, (f1, f2, f3, f4))))


def _step(s, force_cmd):
    """One RK4 step of DT with the thrust commands held."""
    k1 = _derivative(s, force_cmd)
    k2 = _derivative([a + DT / 2 * b for a, b in zip(s, k1)], force_cmd)
    k3 = _derivative([a + DT / 2 * b for a, b in zip(s, k2)], force_cmd)
    k4 = _derivative([a + DT * b for a, b in zip(s, k3)], force_cmd)
    s = [a + DT / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(s, k1, k2, k3, k4)]
    norm = math.sqrt(sum(v * v for v in s[6:10]))
    s[6:10] = [v / norm for v in s[6:10]]
    return s


def _euler(q):
    w, x, y, z = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - x * z))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


# ---- the scenarios: (reference(t) -> position, velocity, acceleration, yaw (rad)), duration (s) ----

def _scenarios():
    """name -> (reference(t) -> position, velocity, acceleration (lists), yaw (rad); duration (s); start (m))."""
    from quadsym.sim.trajectories import Circle, FigureEight

    def lap(path):
        times = np.arange(int(round(path.duration / DT)) + 2) * DT
        p, v, a = (np.asarray(x, dtype=float).reshape(-1, 3).tolist() for x in path.evaluate(times))

        def ref(t):
            k = min(int(round(t / DT)), len(times) - 1)
            return p[k], v[k], a[k], 0.0
        return ref, path.duration, None

    def step(t):  # a 0.5 m step in x with a 45 deg yaw, from hover at 1 m
        return ([0.5, 0.0, 1.0] if t >= 1.0 else [0.0, 0.0, 1.0]), [0.0] * 3, [0.0] * 3, \
            (math.radians(45.0) if t >= 1.0 else 0.0)

    def hover(t):  # hover at 1 m, from a start 0.2 m off in x, y and z
        return [0.0, 0.0, 1.0], [0.0] * 3, [0.0] * 3, 0.0

    return {"figure-8": lap(FigureEight()), "circle": lap(Circle()), "step 0.5 m, yaw 45 deg": (step, 6.0, None),
            "hover offset": (hover, 5.0, (0.2, -0.2, 0.8))}


def fly(cf, name, reference, duration, start=None):
    """Fly ``reference`` with controller ``name``; RMS and largest position error (m), and whether it failed."""
    if name in ("mellinger", "lee"):  # their state structs, initialised with the firmware's defaults
        memory = cf.controllerMellinger_t() if name == "mellinger" else cf.controllerLee_t()
        init_struct, step = ((cf.controllerMellingerInit, cf.controllerMellinger) if name == "mellinger"
                             else (cf.controllerLeeInit, cf.controllerLee))
        init, run = (lambda: init_struct(memory)), (lambda *args: step(memory, *args))
    else:
        init, run = {"quadsym": (cf.controllerOutOfTreeInit, cf.controllerOutOfTree),
                     "pid": (cf.controllerPidInit, cf.controllerPid),
                     "brescianini": (cf.controllerBrescianiniInit, cf.controllerBrescianini)}[name]
    init()
    p0, v0, _, yaw0 = reference(0.0)
    p0 = start or p0
    # 1 mm off: Brescianini returns NaN torques from an exactly centred state
    s = [p0[0] + 0.001, p0[1] + 0.001, p0[2], *v0, math.cos(yaw0 / 2), 0.0, 0.0, math.sin(yaw0 / 2), 0.0, 0.0, 0.0,
         *([MASS * GRAVITY / 4] * 4)]
    control, setpoint, sensors, state = cf.control_t(), cf.setpoint_t(), cf.sensorData_t(), cf.state_t()
    uncapped, pwm = cf.motors_thrust_uncapped_t(), cf.motors_thrust_pwm_t()
    setpoint.mode.x = setpoint.mode.y = setpoint.mode.z = cf.modeAbs
    setpoint.mode.yaw = cf.modeAbs
    setpoint.mode.roll = setpoint.mode.pitch = setpoint.mode.quat = cf.modeDisable
    sp_pos, sp_vel, sp_acc = setpoint.position, setpoint.velocity, setpoint.acceleration
    st_pos, st_vel, st_att, st_q, st_acc = state.position, state.velocity, state.attitude, state.attitudeQuaternion, \
        state.acc
    gyro, accel, motors = sensors.gyro, sensors.acc, pwm.motors
    squares, largest, failed, acc = 0.0, 0.0, False, (0.0, 0.0, 0.0)
    steps = int(round(duration / DT))
    for tick in range(1, steps + 1):
        t = (tick - 1) * DT
        p, v, a, yaw = reference(t)
        sp_pos.x, sp_pos.y, sp_pos.z = p
        sp_vel.x, sp_vel.y, sp_vel.z = v
        sp_acc.x, sp_acc.y, sp_acc.z = a
        setpoint.attitude.yaw = math.degrees(yaw)
        q = s[6:10]
        roll, pitch, yaw_now = _euler(q)
        st_pos.x, st_pos.y, st_pos.z = s[0:3]
        st_vel.x, st_vel.y, st_vel.z = s[3:6]
        st_att.roll, st_att.pitch, st_att.yaw = math.degrees(roll), -math.degrees(pitch), math.degrees(yaw_now)
        st_q.w, st_q.x, st_q.y, st_q.z = q  # legacy pitch inverted above; the quaternion is body to world
        st_acc.x, st_acc.y, st_acc.z = (c / GRAVITY for c in acc)
        rot = _rotation(q)
        specific = (acc[0], acc[1], acc[2] + GRAVITY)
        accel.x, accel.y, accel.z = (sum(rot[i][j] * specific[i] for i in range(3)) / GRAVITY for j in range(3))
        gyro.x, gyro.y, gyro.z = (math.degrees(c) for c in s[10:13])
        run(control, setpoint, sensors, state, tick)
        cf.powerDistribution(control, uncapped)
        cf.powerDistributionCap(uncapped, pwm)
        force_cmd = [THRUST_MAX * m / 65535.0 for m in (motors.m1, motors.m2, motors.m3, motors.m4)]
        before = s[3:6]
        s = _step(s, force_cmd)
        acc = tuple((after - b) / DT for after, b in zip(s[3:6], before))
        error = math.dist(s[0:3], reference(t + DT)[0])
        squares += error * error
        largest = max(largest, error)
        if not all(math.isfinite(c) for c in s) or s[2] < 0.0 or error > 2.0 or abs(_euler(s[6:10])[0]) > 1.5:
            failed = True  # a flip, a ground strike or a fly-away
            break
    return {"rms": math.sqrt(squares / tick), "max": largest, "failed": failed}


@pytest.fixture(scope="session")
def table(cffirmware):
    out = {}
    for scenario, (reference, duration, start) in _scenarios().items():
        for name in CONTROLLERS:
            out[scenario, name] = fly(cffirmware, name, reference, duration, start)
    lines = ["RMS position error (mm) [largest]; the firmware's attitude loop and power distribution, 1 kHz:",
             f"{'scenario':<24}" + "".join(f"{n:>18}" for n in CONTROLLERS)]
    for scenario in _scenarios():
        cells = []
        for name in CONTROLLERS:
            r = out[scenario, name]
            cells.append("failed" if r["failed"] else f"{1e3 * r['rms']:.1f} [{1e3 * r['max']:.0f}]")
        lines.append(f"{scenario:<24}" + "".join(f"{c:>18}" for c in cells))
    print("\n" + "\n".join(lines))
    return out


def test_app_builds_into_the_bindings_and_passes_its_self_test(cffirmware):
    cffirmware.controllerOutOfTreeInit()
    assert cffirmware.controllerOutOfTreeTest()
    assert cffirmware.quadsym_cf_handover_count() == 0


def test_quadsym_flies_every_scenario_beside_the_firmware_controllers(table, cffirmware):
    for scenario in _scenarios():
        assert not table[scenario, "quadsym"]["failed"], scenario
    assert cffirmware.quadsym_cf_handover_count() == 0  # position setpoints throughout: quadsym flew them all
    for scenario in ("figure-8", "circle"):  # below the stock PID, Mellinger and Brescianini
        for other in ("pid", "mellinger", "brescianini"):
            assert table[scenario, "quadsym"]["rms"] < table[scenario, other]["rms"], (scenario, other)


@pytest.mark.xfail(strict=True, reason="not yet: measured figure-8 / circle RMS 3.4 / 1.6 mm for quadsym against "
                                       "2.0 / 1.1 mm for controllerLee (outer step at 100 Hz; 3.3 / 1.6 mm at 500 Hz)")
def test_quadsym_at_or_below_the_best_firmware_controller(table):
    """Issue #22's target: quadsym's figure-8 and circle RMS at or below the best of the four firmware controllers."""
    for scenario in ("figure-8", "circle"):
        best = min(table[scenario, name]["rms"] for name in CONTROLLERS[1:] if not table[scenario, name]["failed"])
        assert table[scenario, "quadsym"]["rms"] <= best, scenario
