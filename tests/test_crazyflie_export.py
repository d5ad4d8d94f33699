"""`quadsym export-c --target crazyflie`: an out-of-tree firmware app of the firmware example's shape, its
controller unit compiled against the firmware's own headers, and bad input refused before anything is written.

The firmware subset is found as ../shared/crazyflie-firmware beside the repository (or
QUADSYM_CRAZYFLIE_FIRMWARE); tests that need it skip, with the reason, when it is absent.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: the include folders of the firmware's bindings (bindings/setup.py), which an OOT controller compiles against
FIRMWARE_INCLUDES = ("src/modules/interface", "src/modules/interface/controller", "src/hal/interface",
                     "src/utils/interface", "src/utils/interface/lighthouse", "build/include/generated", "src/config",
                     "src/drivers/interface", "src/platform/interface")
#: the firmware's own warning flags for its sources (-Os -Werror, -Wall, -Wdouble-promotion, gnu11,
#: -fno-math-errno), with -Wextra added
FIRMWARE_FLAGS = ("-std=gnu11", "-Os", "-Wall", "-Wdouble-promotion", "-fno-math-errno", "-Werror", "-Wextra")


def firmware_folder():
    env = os.environ.get("QUADSYM_CRAZYFLIE_FIRMWARE")
    return Path(env) if env else REPO.parent / "shared" / "crazyflie-firmware"


def need_firmware():
    folder = firmware_folder()
    if not (folder / "src" / "modules" / "interface" / "stabilizer_types.h").exists():
        pytest.skip(f"the Crazyflie firmware subset is not there (set QUADSYM_CRAZYFLIE_FIRMWARE); looked in {folder}")
    return folder


#: the stock CF2.x of the firmware's platform defaults (platform_defaults_cf2.h: CF_MASS 0.029 kg, THRUST_MAX
#: 0.12 N per motor, so sqrt(0.12 N / kF) = 2040.69 rad/s with the preset's kF)
STOCK = ("--vehicle", "crazyflie", "--mass", "0.029", "--max-rotor-speed", "2040.6")


def _export(quadsym_exe, out, *extra, env=None):
    """export-c of the stock vehicle as a Crazyflie app; an option in ``extra`` replaces the base's (an option
    given twice is refused)."""
    base = [*STOCK, "--target", "crazyflie"]
    extra = list(extra)
    for k in range(0, len(extra) - 1):
        if extra[k].startswith("--") and extra[k] in base and not extra[k + 1].startswith("--"):
            base[base.index(extra[k]) + 1] = extra[k + 1]
            extra[k:k + 2] = [None, None]
    extra = [a for a in extra if a is not None]
    return subprocess.run([quadsym_exe, "export-c", *base, "--out", str(out), *extra],
                          capture_output=True, text=True, env=env)


@pytest.fixture(scope="module")
def app(quadsym_exe, tmp_path_factory):
    out = tmp_path_factory.mktemp("cf") / "quadsym_app"
    done = _export(quadsym_exe, out)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # float by default: no warning
    # the app flies the outer step over the firmware's attitude loop, not quadsym_inner_step
    assert done.stdout.splitlines()[-1].startswith("attitude loop: the firmware's attitude and rate PIDs")
    return out


def test_app_has_the_shape_of_the_firmware_example(app):
    files = {str(p.relative_to(app)) for p in app.rglob("*") if p.is_file()}
    assert {"Makefile", "Kbuild", "app-config", "README.md", "src/Kbuild", "src/quadsym_oot_controller.c",
            "src/quadsym_controller.c", "src/quadsym_generated.c"} <= files
    assert "obj-y += src/" in (app / "Kbuild").read_text().splitlines()
    kbuild = (app / "src" / "Kbuild").read_text()
    for unit in sorted(app.glob("src/*.c")):  # every unit is built by the firmware's Kbuild
        assert f"obj-y += {unit.stem}.o" in kbuild.splitlines(), unit.name
    assert "include $(CRAZYFLIE_BASE)/tools/make/oot.mk" in (app / "Makefile").read_text()
    assert "typedef float quadsym_real;" in (app / "src" / "quadsym_config.h").read_text()


def test_app_config_is_the_examples_with_the_oot_controller(app):
    config = set((app / "app-config").read_text().split())
    assert "CONFIG_CONTROLLER_OOT=y" in config and "CONFIG_APP_ENABLE=y" in config
    example = firmware_folder() / "examples" / "app_out_of_tree_controller" / "app-config"
    if example.exists():  # the firmware's own example enables the same options
        assert set(example.read_text().split()) <= config


def test_controller_unit_needs_no_freertos(app):
    for name in ("quadsym_oot_controller.c", "quadsym_oot_controller.h", "quadsym_controller.c", "quadsym_generated.c"):
        included = [line.split()[1] for line in (app / "src" / name).read_text().splitlines()
                    if line.startswith("#include")]
        assert included and not {'"FreeRTOS.h"', '"task.h"', '"app.h"'} & set(included), (name, included)


def _compile(folder, app, cc, *flags):
    includes = [f"-I{folder / d}" for d in FIRMWARE_INCLUDES]
    for unit in ("quadsym_oot_controller.c", "quadsym_controller.c", "quadsym_generated.c"):
        done = subprocess.run([cc, *FIRMWARE_FLAGS, *flags, "-DCONFIG_CONTROLLER_OOT=1", f"-I{app / 'src'}", *includes,
                               "-c", str(app / "src" / unit), "-o", os.devnull], capture_output=True, text=True)
        assert done.returncode == 0 and done.stderr == "", f"{unit}: {done.stderr}"


def test_app_compiles_against_the_firmware_headers(app):
    folder = need_firmware()
    _compile(folder, app, "gcc")


def test_app_compiles_for_the_cortex_m4(app):
    folder = need_firmware()
    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.skip("arm-none-eabi-gcc is not installed")
    _compile(folder, app, "arm-none-eabi-gcc", "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16")


@pytest.mark.parametrize("extra, names", [
    (("--target", "px4"), "--target"),
    (("--rate", "20"), "--rate"),
    (("--prefix", "other"), "--prefix"),
    (("--max-rotor-speed", "2500"), "0.48 N"),  # 4 x 0.18 N: the thrust-upgrade kit's motors, not the stock vehicle's
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(quadsym_exe, tmp_path, extra, names):
    out = tmp_path / "app"
    done = _export(quadsym_exe, out, *extra)
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.splitlines()) == 1 and names in done.stderr and "Traceback" not in done.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_double_warns_on_the_single_precision_fpu(quadsym_exe, tmp_path):
    done = _export(quadsym_exe, tmp_path / "app", "--precision", "double")
    assert done.returncode == 0, done.stderr
    line, = done.stderr.splitlines()
    assert "warning" in line and "single" in line and "bytes of stack" in line
    assert "typedef double quadsym_real;" in (tmp_path / "app" / "src" / "quadsym_config.h").read_text()


#: A host harness around the controller unit (included, to reach its statics) with the firmware's functions it
#: calls stubbed: the param group's limits, written as the param task writes them, reach the controller at the
#: next outer step through quadsym_set_params, and a value set_params refuses is put back and counted.
HARNESS = r"""
#include <stdio.h>
#include "quadsym_oot_controller.c"

void controllerPidInit(void) {}
bool controllerPidTest(void) { return true; }
void controllerPid(control_t *c, const setpoint_t *s, const sensorData_t *n, const state_t *t, const stabilizerStep_t k) {
    (void)c; (void)s; (void)n; (void)t; (void)k;
}
void attitudeControllerResetAllPID(float r, float p, float y) { (void)r; (void)p; (void)y; }
void attitudeControllerCorrectAttitudePID(float a, float b, float c, float d, float e, float f, float *r, float *p,
                                          float *y) {
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f; *r = 0.0f; *p = 0.0f; *y = 0.0f;
}
void attitudeControllerCorrectRatePID(float a, float b, float c, float d, float e, float f) {
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f;
}
void attitudeControllerGetActuatorOutput(int16_t *r, int16_t *p, int16_t *y) { *r = 0; *p = 0; *y = 0; }
float powerDistributionGetMaxThrust(void) { return 0.48f; }

static void tick(stabilizerStep_t k) {
    static control_t control;
    static setpoint_t setpoint;
    static sensorData_t sensors;
    static state_t state;
    setpoint.mode.x = setpoint.mode.y = setpoint.mode.z = modeAbs;
    setpoint.position.z = 1.0f;
    state.position.z = 1.0f;
    controllerOutOfTree(&control, &setpoint, &sensors, &state, k);
}

int main(void) {
    float before;
    controllerOutOfTreeInit();
    tick(10);
    before = (float)quadsym_cf_ctrl.params.outer[QUADSYM_OUTER_THRUST_MAX];
    quadsym_cf_limit[2] = 0.25f;                      /* thrustMax, as the param task writes it */
    tick(15);                                         /* not an outer step (100 Hz): not applied yet */
    printf("%g %g ", (double)before, (double)quadsym_cf_ctrl.params.outer[QUADSYM_OUTER_THRUST_MAX]);
    tick(20);
    printf("%g %u ", (double)quadsym_cf_ctrl.params.outer[QUADSYM_OUTER_THRUST_MAX], (unsigned)quadsym_cf_rejected);
    quadsym_cf_limit[0] = -1.0f;                      /* a tilt set_params refuses */
    tick(30);
    printf("%g %g %u %d\n", (double)quadsym_cf_limit[0], (double)quadsym_cf_ctrl.params.outer[QUADSYM_OUTER_TILT],
           (unsigned)quadsym_cf_rejected, quadsym_initialized(&quadsym_cf_ctrl));
    return 0;
}
"""


def test_param_group_retunes_at_a_step_boundary_and_refuses_bad_values(app, tmp_path):
    folder = need_firmware()
    includes = [f"-I{folder / d}" for d in FIRMWARE_INCLUDES]
    (tmp_path / "harness.c").write_text(HARNESS)
    src = app / "src"
    built = subprocess.run(["gcc", *FIRMWARE_FLAGS, "-DCONFIG_CONTROLLER_OOT=1", "-DUNIT_TEST_MODE", f"-I{src}",
                            *includes, "harness.c", str(src / "quadsym_controller.c"), str(src / "quadsym_generated.c"),
                            "-lm", "-o", "harness"], cwd=tmp_path, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    before, pending, applied, rejected, tilt_param, tilt, rejected_after, initialized = subprocess.run(
        ["./harness"], cwd=tmp_path, capture_output=True, text=True, check=True).stdout.split()
    assert float(before) == pytest.approx(0.48, rel=1e-4)  # 4 x 0.12 N: the design's limit, the stock vehicle's
    assert float(pending) == float(before)  # written between outer steps: not flown yet
    assert float(applied) == 0.25 and rejected == "0"
    assert float(tilt_param) == float(tilt) == pytest.approx(0.5235988, rel=1e-6)  # pi/6 put back, still flying
    assert rejected_after == "1" and initialized == "1"


def test_param_and_log_groups_are_in_the_firmware_object(app, tmp_path):
    folder = need_firmware()
    if shutil.which("readelf") is None:
        pytest.skip("readelf is not installed")
    includes = [f"-I{folder / d}" for d in FIRMWARE_INCLUDES]
    obj = tmp_path / "oot.o"
    subprocess.run(["gcc", *FIRMWARE_FLAGS, "-DCONFIG_CONTROLLER_OOT=1", f"-I{app / 'src'}", *includes, "-c",
                    str(app / "src" / "quadsym_oot_controller.c"), "-o", str(obj)], check=True)
    sections = subprocess.run(["readelf", "-S", "-W", str(obj)], capture_output=True, text=True, check=True).stdout
    assert ".param.quadsym" in sections and ".log.quadsym" in sections
    strings = subprocess.run(["strings", str(obj)], capture_output=True, text=True, check=True).stdout.split()
    for name in ("tilt", "thrustMin", "thrustMax", "maxSpeed", "maxAccel", "maxDistance", "status", "handovers",
                 "rejected", "integX", "integZ"):
        assert name in strings, name
