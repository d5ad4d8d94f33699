/* Safety properties of an exported quadsym controller, checked in C (built by tests/test_export_c.py,
 * also under AddressSanitizer/UndefinedBehaviorSanitizer). Exit 0 when every check holds. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "quadsym_controller.h"

static int failures = 0;
#define CHECK(cond, what)                                   \
    do {                                                    \
        if (!(cond)) {                                      \
            fprintf(stderr, "FAIL %s (line %d)\n", what, __LINE__); \
            ++failures;                                     \
        }                                                   \
    } while (0)

static quadsym_controller_t ctrl, other;

static void hover_state(quadsym_state_t *s) {
    memset(s, 0, sizeof *s);
    s->position[2] = (quadsym_real)0.75;
}

static void setpoint_at(quadsym_setpoint_t *sp, quadsym_real x, quadsym_real y, quadsym_real z) {
    memset(sp, 0, sizeof *sp);
    sp->position[0] = x;
    sp->position[1] = y;
    sp->position[2] = z;
}

static int finite_command(const quadsym_attitude_command_t *c) {
    return isfinite(c->roll) && isfinite(c->pitch) && isfinite(c->yaw) && isfinite(c->thrust) &&
           isfinite(c->vertical_accel);
}

int main(void) {
    quadsym_params_t params;
    quadsym_state_t s;
    quadsym_setpoint_t sp;
    quadsym_attitude_command_t cmd;
    quadsym_real omega[4], tilt, thrust_min, thrust_max, omega_max, integ_before[3];
    uint32_t st;
    int k, j;
    const quadsym_real nan_value = (quadsym_real)NAN, inf_value = (quadsym_real)INFINITY;

    /* not initialised: flagged, zero output */
    memset(&ctrl, 0, sizeof ctrl);
    hover_state(&s);
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(st & QUADSYM_STATUS_NOT_INITIALIZED, "uninitialised outer step is flagged");
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    CHECK((st & QUADSYM_STATUS_NOT_INITIALIZED) && omega[0] == 0, "uninitialised inner step gives 0");

    /* bad parameters are refused */
    quadsym_params_default(&params);
    params.outer[0] = nan_value;
    CHECK(quadsym_init(&ctrl, &params) == -1, "NaN parameter refused");
    quadsym_params_default(&params);
    params.inner[0] = -1;
    CHECK(quadsym_init(&ctrl, &params) == -1, "negative gain refused");
    CHECK(quadsym_init(&ctrl, NULL) == 0, "defaults accepted");
    quadsym_params_default(&params);
    /* the outer vector ends with tilt, thrust_min, thrust_max, period, max_speed, max_accel, max_distance */
    tilt = params.outer[QUADSYM_N_OUTER_PARAMS - 7];
    thrust_min = params.outer[QUADSYM_N_OUTER_PARAMS - 6];
    thrust_max = params.outer[QUADSYM_N_OUTER_PARAMS - 5];
    omega_max = params.inner[QUADSYM_N_INNER_PARAMS - 3];

    /* the setpoint envelope (defaults): one corrupted sample is flagged, the last valid position held, the
     * integrators untouched */
    hover_state(&s);
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    quadsym_reset(&ctrl, &s, &sp);
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(!(st & QUADSYM_STATUS_BAD_SETPOINT), "hover setpoint inside the envelope");
    for (j = 0; j < 3; ++j) {
        quadsym_real before[3];
        for (k = 0; k < 3; ++k) {
            integ_before[k] = ctrl.integ[k];
            before[k] = ctrl.prev_ref[k];
        }
        setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
        if (j == 0) sp.velocity[2] = -1000;
        if (j == 1) sp.position[2] = -1000;
        if (j == 2) sp.velocity[0] = 1000;
        st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
        CHECK((st & QUADSYM_STATUS_BAD_SETPOINT) && finite_command(&cmd), "corrupted setpoint flagged");
        CHECK(memcmp(before, ctrl.prev_ref, sizeof before) == 0, "corrupted setpoint: last valid position held");
        CHECK(memcmp(integ_before, ctrl.integ, sizeof integ_before) == 0, "corrupted setpoint: integrators held");
        CHECK(fabs((double)cmd.roll) < 1e-6 && fabs((double)cmd.pitch) < 1e-6 &&
              fabs((double)(cmd.thrust - params.outer[0] * params.outer[1])) < 1e-4 * (double)cmd.thrust,
              "corrupted setpoint: hover command");
    }
    /* the saturation checks below use setpoints far outside the default envelope: widen it to the largest
       the parameter ranges allow (1 km/s, 1e4 m/s^2, 1e7 m: quadsym.export.functions.RANGES) */
    params.outer[QUADSYM_N_OUTER_PARAMS - 3] = (quadsym_real)1e3;
    params.outer[QUADSYM_N_OUTER_PARAMS - 2] = (quadsym_real)1e4;
    params.outer[QUADSYM_N_OUTER_PARAMS - 1] = (quadsym_real)1e7;
    CHECK(quadsym_init(&ctrl, &params) == 0, "a wide envelope accepted");
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    quadsym_reset(&ctrl, &s, &sp);

    /* hover: level, hover thrust, no flag */
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(st == 0 && fabs((double)cmd.roll) < 1e-6 && fabs((double)cmd.pitch) < 1e-6, "hover is level");
    CHECK(fabs((double)(cmd.thrust - params.outer[0] * params.outer[1])) < 1e-4 * (double)cmd.thrust, "hover thrust is m g");

    /* a far setpoint: tilt clipped, flagged, x/y integrators held */
    setpoint_at(&sp, 50, -50, (quadsym_real)0.75);
    for (k = 0; k < 3; ++k) integ_before[k] = ctrl.integ[k];
    quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd); /* the first step re-initialises on the jump */
    for (k = 0; k < 3; ++k) integ_before[k] = ctrl.integ[k];
    for (j = 0; j < 100; ++j) st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK((st & QUADSYM_STATUS_TILT_X_LIMITED) && (st & QUADSYM_STATUS_TILT_Y_LIMITED), "tilt clip flagged");
    CHECK(fabs((double)cmd.roll) <= (double)tilt * (1 + 1e-6) && fabs((double)cmd.pitch) <= (double)tilt * (1 + 1e-6),
          "tilt within the limit");
    CHECK(ctrl.integ[0] == integ_before[0] && ctrl.integ[1] == integ_before[1], "anti-windup: integrators held");

    /* f_z <= 0 demanded (fall faster than gravity): minimum thrust, no NaN, flagged */
    quadsym_reset(&ctrl, &s, &sp);
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    sp.acceleration[2] = -30;
    for (j = 0; j < 10; ++j) st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(finite_command(&cmd) && (st & (QUADSYM_STATUS_THRUST_LIMITED | QUADSYM_STATUS_FZ_FLOOR)),
          "negative f_z: flagged, finite");
    CHECK(fabs((double)(cmd.thrust - thrust_min)) <= 1e-6 * (double)thrust_min, "negative f_z: minimum thrust");
    sp.acceleration[2] = 5e3;  /* inside the widened envelope, far beyond the thrust limit */
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(cmd.thrust <= thrust_max * (1 + 1e-6) && (st & QUADSYM_STATUS_THRUST_LIMITED), "thrust capped");

    /* NaN / Inf state: safe output, flagged, memory unchanged */
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    for (k = 0; k < 3; ++k) integ_before[k] = ctrl.integ[k];
    s.position[0] = nan_value;
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK((st & QUADSYM_STATUS_BAD_STATE) && finite_command(&cmd) && cmd.roll == 0 && cmd.pitch == 0,
          "NaN state: level safe command");
    CHECK(ctrl.integ[0] == integ_before[0], "NaN state: integrators unchanged");
    hover_state(&s);
    s.velocity[1] = -inf_value;
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK(st & QUADSYM_STATUS_BAD_STATE, "Inf velocity flagged");

    /* NaN setpoint: last valid position held */
    hover_state(&s);
    sp.position[1] = nan_value;
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    CHECK((st & QUADSYM_STATUS_BAD_SETPOINT) && finite_command(&cmd), "NaN setpoint: flagged, finite");

    /* inner loop: NaN attitude or command -> hover speed, flagged; limits always hold */
    hover_state(&s);
    s.euler[0] = nan_value;
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    CHECK((st & QUADSYM_STATUS_BAD_STATE) && omega[0] > 0 && omega[0] <= omega_max, "NaN attitude: hover speed");
    hover_state(&s);
    cmd.roll = inf_value;
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    CHECK(st & QUADSYM_STATUS_BAD_COMMAND, "Inf command flagged");
    setpoint_at(&sp, 0, 0, (quadsym_real)0.75);
    quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    s.body_rates[0] = (quadsym_real)1e30;
    s.euler[1] = (quadsym_real)1.4;
    quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    for (k = 0; k < 4; ++k) CHECK(omega[k] >= 0 && omega[k] <= omega_max, "rotor speed within [0, max]");
    quadsym_inner_step(&ctrl, &s, &cmd, 0, omega);
    CHECK(omega[0] == 0 && omega[3] == 0, "disarmed: rotors stop");

    /* re-entrant: two controllers do not share memory */
    CHECK(quadsym_init(&other, NULL) == 0, "second controller");
    hover_state(&s);
    setpoint_at(&sp, 1, 0, (quadsym_real)0.75);
    quadsym_reset(&other, &s, &sp);
    quadsym_outer_step(&other, &s, &sp, 1, &cmd);
    CHECK(ctrl.integ[0] != other.integ[0] || ctrl.prev_ref[0] != other.prev_ref[0], "independent memories");

    if (failures == 0) printf("all safety checks passed\n");
    return failures == 0 ? 0 : 1;
}
