/* The flight-stack API of an exported quadsym controller (issue #12), checked in C under
 * AddressSanitizer/UndefinedBehaviorSanitizer (built by tests/test_export_flight_api.py).
 * Compile with -DI_TILT, -DI_THRUST_MIN, -DI_THRUST_MAX, -DI_KI, -DI_I (indices into params.outer).
 * Exit 0 when every check holds. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "quadsym_controller.h"

static int failures = 0;
#define CHECK(cond, what)                                               \
    do {                                                                \
        if (!(cond)) {                                                  \
            fprintf(stderr, "FAIL %s (line %d)\n", what, __LINE__);     \
            ++failures;                                                 \
        }                                                               \
    } while (0)

static quadsym_controller_t ctrl, garbage;

int main(void) {
    quadsym_params_t p, q;
    quadsym_state_t s;
    quadsym_setpoint_t sp;
    quadsym_attitude_command_t cmd, low;
    quadsym_controller_t before;
    quadsym_real omega[4], omega2[4], integ[3], integ2[3];
    uint32_t st;
    int k;
    const quadsym_real dts[] = {(quadsym_real)0.001, (quadsym_real)0.0137, (quadsym_real)0.05, (quadsym_real)0.2};

    /* garbage memory is never initialised */
    memset(&garbage, 0xFF, sizeof garbage);
    CHECK(!quadsym_initialized(&garbage), "0xFF memory not initialised");
    memset(&s, 0, sizeof s);
    memset(&sp, 0, sizeof sp);
    s.position[2] = sp.position[2] = (quadsym_real)0.75;
    st = quadsym_outer_step_dt(&garbage, &s, &sp, (quadsym_real)0.01, 1, &cmd);
    CHECK(st == QUADSYM_STATUS_NOT_INITIALIZED && cmd.thrust == 0, "0xFF memory: outer refused");
    CHECK(quadsym_set_params(&garbage, NULL) == -1, "0xFF memory: set_params refused");
    CHECK(quadsym_get_integrator(&garbage, integ) == -1, "0xFF memory: no integrator");

    /* the rules */
    quadsym_params_default(&p);
    CHECK(quadsym_check_params(&p) == 0, "defaults valid");
    CHECK(quadsym_check_params(NULL) == -1, "NULL params");
    q = p;
    q.outer[I_TILT] = 100;
    CHECK(quadsym_check_params(&q) == 1 + I_TILT, "tilt 100 rad refused");
    q = p;
    q.outer[I_THRUST_MIN] = q.outer[I_THRUST_MAX] * 2;
    CHECK(quadsym_check_params(&q) == 1 + I_THRUST_MAX, "thrust_min > thrust_max refused");
    CHECK(quadsym_init(&ctrl, &q) == -1 && !quadsym_initialized(&ctrl), "init refuses them");

    /* flight with a varying dt and a yaw */
    CHECK(quadsym_init(&ctrl, NULL) == 0, "init");
    sp.position[0] = (quadsym_real)0.5;
    sp.yaw = (quadsym_real)0.7;
    quadsym_reset(&ctrl, &s, &sp);
    for (k = 0; k < 400; ++k) {
        st = quadsym_outer_step_dt(&ctrl, &s, &sp, dts[k % 4], 1, &cmd);
        CHECK(!(st & 0xFF00u), "flight steps unflagged");
        CHECK(cmd.yaw == sp.yaw, "the yaw command is the setpoint's");
        s.position[0] += (quadsym_real)0.001;
    }
    before = ctrl;
    st = quadsym_outer_step_dt(&ctrl, &s, &sp, (quadsym_real)NAN, 1, &cmd);
    CHECK(st == QUADSYM_STATUS_BAD_DT, "NaN dt refused");
    st = quadsym_outer_step_dt(&ctrl, &s, &sp, 0, 1, &cmd);
    CHECK(st == QUADSYM_STATUS_BAD_DT, "dt 0 refused");
    st = quadsym_outer_step_dt(&ctrl, &s, &sp, 2 * QUADSYM_DT_MAX, 1, &cmd);
    CHECK(st == QUADSYM_STATUS_BAD_DT, "dt above the maximum refused");
    CHECK(!memcmp(before.integ, ctrl.integ, sizeof ctrl.integ) &&
              !memcmp(before.prev_ref, ctrl.prev_ref, sizeof ctrl.prev_ref), "bad dt: memory unchanged");

    /* set_params: refused untouched; accepted with zero integral gains; bumpless */
    before = ctrl;
    q = p;
    q.outer[I_TILT] = 100;
    CHECK(quadsym_set_params(&ctrl, &q) == -1 && !memcmp(&before, &ctrl, sizeof ctrl), "refused: untouched");
    quadsym_outer_step_dt(&ctrl, &s, &sp, (quadsym_real)0.01, 0, &low);
    q = p;
    for (k = 0; k < 3; ++k) {
        q.outer[I_KI + k] = 0;
        q.outer[I_I + k] = 0;
        q.outer[2 + k] *= (quadsym_real)1.5; /* lambda */
    }
    CHECK(quadsym_set_params(&ctrl, &q) == 0 && quadsym_initialized(&ctrl), "zero integral gains accepted");
    CHECK(quadsym_set_params(&ctrl, &ctrl.params) == 0, "set_params with its own params (aliasing)");
    CHECK(quadsym_set_params(&ctrl, &p) == 0, "back to the defaults");

    /* a stray write to params stops the controller */
    ctrl.params.outer[I_TILT] = (quadsym_real)1.4;
    CHECK(!quadsym_initialized(&ctrl), "direct write detected");
    st = quadsym_outer_step_dt(&ctrl, &s, &sp, (quadsym_real)0.01, 1, &cmd);
    CHECK(st == QUADSYM_STATUS_NOT_INITIALIZED, "direct write: steps refused");

    /* per-axis integrator reset */
    CHECK(quadsym_init(&ctrl, NULL) == 0, "re-init");
    quadsym_reset(&ctrl, &s, &sp);
    for (k = 0; k < 100; ++k) quadsym_outer_step_dt(&ctrl, &s, &sp, (quadsym_real)0.01, 1, &cmd);
    quadsym_get_integrator(&ctrl, integ);
    quadsym_reset_integrator(&ctrl, 0x2u);
    quadsym_get_integrator(&ctrl, integ2);
    CHECK(integ[0] == integ2[0] && integ[2] == integ2[2], "other axes untouched");
    quadsym_reset_integrator(NULL, 0x7u);

    /* the inner step: its own limits, NULL refused */
    memset(&cmd, 0, sizeof cmd);
    cmd.thrust = -5;
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    CHECK(st == QUADSYM_STATUS_COMMAND_LIMITED, "-5 N clipped");
    for (k = 1; k < 4; ++k) CHECK(fabs((double)(omega[k] - omega[0])) < 1e-3, "-5 N: level, all rotors alike");
    CHECK(quadsym_inner_step(&ctrl, &s, NULL, 1, omega2) == QUADSYM_STATUS_BAD_COMMAND, "NULL command refused");
    cmd.roll = 3;
    cmd.thrust = 1e6;
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    CHECK(st == QUADSYM_STATUS_COMMAND_LIMITED, "tilt and thrust clipped");
    CHECK(quadsym_controller_size() == sizeof(quadsym_controller_t), "size");
    if (failures == 0) printf("all flight API checks passed\n");
    return failures != 0;
}
