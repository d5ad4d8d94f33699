/* Seeded random fuzz harness for an exported quadsym controller (issue 7.2), built and run by
 * tests/test_fuzz_c.py under AddressSanitizer/UndefinedBehaviorSanitizer.
 *
 * usage: fuzz_step iterations=N seed=S tilt=R thrust_min=N thrust_max=N omega_max=R omega_h=R
 *                  mass=KG gravity=G att_limit=R max_speed=M/S max_accel=M/S2 max_distance=M
 *
 * Compile with -DFUZZ_I_TILT, -DFUZZ_I_THRUST_MIN, -DFUZZ_I_THRUST_MAX (indices into params.outer) and
 * -DFUZZ_I_OMEGA_MAX, -DFUZZ_I_ATT_LIMIT (into params.inner), from quadsym.export.functions' layouts.
 * The limits are arguments, taken by the caller from the Python design (LoopConfig), not from the
 * controller under test; the controller's own defaults are read only to be compared with them
 * (param_mismatch). Each of the N iterations is one quadsym_outer_step() followed by
 * QUADSYM_INNER_STEPS quadsym_inner_step() calls, on inputs drawn from a mixture of ordinary flight
 * values and hostile ones: NaN (either sign, random payloads), +-Inf, subnormals (down to the
 * smallest), +-0, large values (1e3 up to 1e300 / FLT_MAX), the largest finite value, exact limits,
 * raw random bit patterns. Now and then the controller is reset (also from hostile inputs or NULL),
 * re-initialised with parameters the header says are refused, driven uninitialised, or called with
 * NULL pointers.
 *
 * After every call it checks the contract (a "violation" on failure):
 *   - only known status bits; the command's status equals the returned one;
 *   - a non-finite state/setpoint/command input is flagged with its own bit, a finite one is not;
 *   - initialised: every command field finite, yaw 0, |roll|, |pitch| <= tilt, thrust in
 *     [thrust_min, thrust_max]; a tilt/thrust flag means the value sits on its limit; a bad state or
 *     output gives the level hover command (thrust m g); a bad state leaves the memory unchanged;
 *   - rotor speeds finite and in [0, omega_max]; disarmed all 0; flagged, hover speed (armed) or 0;
 *   - a step never makes the controller memory (integrators, last reference, attitude integrators)
 *     non-finite; the attitude integrators stay within +-att_limit;
 *   - init refuses non-finite / non-positive parameters, then every step says NOT_INITIALIZED.
 * Non-finite memory left by quadsym_reset() is counted apart (reset_nonfinite_integrator,
 * reset_nonfinite_reference; the first inputs are printed as RESET-NONFINITE-*), as are the
 * BAD_OUTPUT steps that follow it (outer_bad_output_latched): the header promises nothing for
 * reset from non-finite inputs, and tests/test_fuzz_c.py tracks it as a known bug.
 * It prints a summary (one "key value" per line, violation[<what>] per kind) and exits 1 on any
 * violation or on limits that differ from the controller's defaults, 2 on bad usage.
 *
 * Built with -DQUADSYM_LIBFUZZER (clang -fsanitize=fuzzer,address,undefined), the same checks run from
 * LLVMFuzzerTestOneInput on inputs decoded from the fuzzer's bytes, and there is no main().
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "quadsym_controller.h"

#ifdef QUADSYM_PRECISION_FLOAT
#define REAL_EPS FLT_EPSILON
#define REAL_MAX FLT_MAX
#define REAL_MIN_NORMAL FLT_MIN
#define REAL_TRUE_MIN (FLT_MIN * FLT_EPSILON) /* 2^-149; FLT_TRUE_MIN is C11 */
#define LARGE_EXP 38.0
#define HUGE_EXACT 1e38
#else
#define REAL_EPS DBL_EPSILON
#define REAL_MAX DBL_MAX
#define REAL_MIN_NORMAL DBL_MIN
#define REAL_TRUE_MIN (DBL_MIN * DBL_EPSILON) /* 2^-1074 = 4.9e-324 */
#define LARGE_EXP 300.0
#define HUGE_EXACT 1e300
#endif

#define TOL (8 * (double)REAL_EPS) /* relative: the limits are rounded to quadsym_real once */
#define PI 3.14159265358979323846
#define KNOWN_BITS                                                                                          \
    (QUADSYM_STATUS_TILT_X_LIMITED | QUADSYM_STATUS_TILT_Y_LIMITED | QUADSYM_STATUS_THRUST_LIMITED |        \
     QUADSYM_STATUS_FZ_FLOOR | QUADSYM_STATUS_BAD_STATE | QUADSYM_STATUS_BAD_SETPOINT |                     \
     QUADSYM_STATUS_BAD_COMMAND | QUADSYM_STATUS_NOT_INITIALIZED | QUADSYM_STATUS_BAD_OUTPUT |                 \
     QUADSYM_STATUS_BAD_DT | QUADSYM_STATUS_COMMAND_LIMITED)
#define N_BITS 15

/* ------------------------------------------------------------------------------------------------ */
/* limits from the caller (the Python design) */
static struct {
    double tilt, thrust_min, thrust_max, omega_max, omega_h, mass, gravity, att_limit;
    double max_speed, max_accel, max_distance; /* the setpoint envelope */
} lim;

/* counters */
static unsigned long long n_outer, n_inner, outer_bits[N_BITS], inner_bits[N_BITS], n_outer_ok, n_inner_ok;
static unsigned long long nonfinite_state, nonfinite_attitude, nonfinite_setpoint, nonfinite_command, subnormal_inputs,
    large_inputs, zero_inputs, n_resets, n_bad_init, n_uninit, n_null_calls, n_disarmed, n_fuzzed_cmd,
    n_held_cmd, violations, param_mismatch, reset_nonfinite_integ, reset_nonfinite_ref, bad_output_latched;
static unsigned long long iteration;
static unsigned long long seed_value;

/* distinct kinds of violation (message literals), counted for the summary */
#define MAX_KINDS 64
static const char *kind_what[MAX_KINDS];
static unsigned long long kind_count[MAX_KINDS];
static int n_kinds;

static void violation(const char *what, double value) {
    int k;
    ++violations;
    for (k = 0; k < n_kinds && kind_what[k] != what; ++k) continue;
    if (k == n_kinds && n_kinds < MAX_KINDS) kind_what[n_kinds++] = what;
    if (k < MAX_KINDS) ++kind_count[k];
    if (violations <= 25) {
        fprintf(stderr, "VIOLATION seed=%llu iteration=%llu: %s (value %.17g = %a)\n", seed_value, iteration,
                what, value, value);
    }
}

static void count_bits(unsigned long long *table, uint32_t st) {
    int b;
    for (b = 0; b < N_BITS; ++b) {
        if (st & (1u << b)) ++table[b];
    }
}

static int is_subnormal(quadsym_real v) { return v != 0 && fabs((double)v) < (double)REAL_MIN_NORMAL; }

/* what kinds of value went in (for the summary) */
static void tally_input(quadsym_real v) {
    if (is_subnormal(v)) ++subnormal_inputs;
    if (isfinite(v) && fabs((double)v) >= 1e3) ++large_inputs;
    if (v == 0) ++zero_inputs;
}

/* field access without treating a struct as an array */
static quadsym_real *state_field(quadsym_state_t *s, int k) {
    return k < 3 ? &s->position[k] : k < 6 ? &s->velocity[k - 3] : k < 9 ? &s->euler[k - 6] : &s->body_rates[k - 9];
}
static quadsym_real *setpoint_field(quadsym_setpoint_t *s, int k) {
    return k < 3 ? &s->position[k] : k < 6 ? &s->velocity[k - 3] : &s->acceleration[k - 6];
}
static quadsym_real *command_field(quadsym_attitude_command_t *c, int k) {
    return k == 0 ? &c->roll : k == 1 ? &c->pitch : k == 2 ? &c->yaw : k == 3 ? &c->thrust : &c->vertical_accel;
}

static int finite3(const quadsym_real *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static int state_outer_finite(const quadsym_state_t *s) { return finite3(s->position) && finite3(s->velocity); }
static int state_inner_finite(const quadsym_state_t *s) { return finite3(s->euler) && finite3(s->body_rates); }
static int setpoint_finite(const quadsym_setpoint_t *s) {
    return finite3(s->position) && finite3(s->velocity) && finite3(s->acceleration) && isfinite(s->yaw);
}
static double norm3(const quadsym_real *v) {
    return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
}
/* the setpoint envelope, from the design: 1 clearly outside (must be BAD_SETPOINT), 0 clearly inside (must not),
 * -1 within rounding of a bound (either; the C works in quadsym_real) */
static int setpoint_outside(const quadsym_setpoint_t *sp, const quadsym_state_t *state) {
    quadsym_real away[3];
    double ratio[3];
    int k, close = 0;
    for (k = 0; k < 3; ++k) away[k] = sp->position[k] - state->position[k];
    ratio[0] = norm3(sp->velocity) / lim.max_speed;
    ratio[1] = norm3(sp->acceleration) / lim.max_accel;
    ratio[2] = norm3(away) / lim.max_distance;
    for (k = 0; k < 3; ++k) {
        if (!(ratio[k] <= 1 + 1e3 * TOL)) return 1;
        if (ratio[k] > 1 - 1e3 * TOL) close = 1;
    }
    return close ? -1 : 0;
}
static int command_finite(const quadsym_attitude_command_t *c) {
    return isfinite(c->roll) && isfinite(c->pitch) && isfinite(c->yaw) && isfinite(c->thrust) &&
           isfinite(c->vertical_accel);
}

static int near(double a, double b) { return fabs(a - b) <= TOL * fabs(b) + 1e-300; }

/* ------------------------------------------------------------------------------------------------ */
/* contract checks */

static quadsym_controller_t ctrl;   /* the controller under test */
static quadsym_controller_t blank;  /* never initialised (static: all zero) */

static int memory_finite(const quadsym_controller_t *c) {
    return finite3(c->integ) && finite3(c->prev_ref) && finite3(c->att_int);
}

/* After a step: the attitude integrators within +-att_limit, and a step never makes finite memory
 * non-finite. (Non-finite memory left by quadsym_reset is counted by do_reset, reset_nonfinite_memory.) */
static void check_memory(const quadsym_controller_t *before) {
    int k;
    for (k = 0; k < 3; ++k) {
        if (!(fabs((double)ctrl.att_int[k]) <= lim.att_limit * (1 + TOL)))
            violation("attitude integrator beyond +-att_limit", (double)ctrl.att_int[k]);
    }
    if (memory_finite(before) && !memory_finite(&ctrl))
        violation("a step made the controller memory non-finite", (double)ctrl.integ[0]);
}

/* checks of an outer step on the initialised controller */
static void check_outer(uint32_t st, const quadsym_attitude_command_t *cmd, const quadsym_state_t *state,
                        const quadsym_setpoint_t *sp, int armed, const quadsym_controller_t *before) {
    int state_bad = !state || !state_outer_finite(state);
    ++n_outer;
    count_bits(outer_bits, st);
    if (st == 0) ++n_outer_ok;
    if (st & ~KNOWN_BITS) violation("outer: unknown status bits", (double)st);
    if (cmd->status != st) violation("outer: command.status differs from the returned status", (double)cmd->status);
    if (st & QUADSYM_STATUS_NOT_INITIALIZED) violation("outer: NOT_INITIALIZED on an initialised controller", st);
    if (state_bad != !!(st & QUADSYM_STATUS_BAD_STATE)) violation("outer: BAD_STATE flag wrong", (double)st);
    if (!state_bad) {
        int sp_bad = !sp || !setpoint_finite(sp) ? 1 : setpoint_outside(sp, state);
        /* a BAD_OUTPUT step reports only what the wrapper saw (non-finite setpoints), not the law's envelope */
        if ((st & QUADSYM_STATUS_BAD_OUTPUT) && sp_bad == 1 && sp && setpoint_finite(sp)) sp_bad = -1;
        if ((st & QUADSYM_STATUS_BAD_OUTPUT) && sp_bad == 0) sp_bad = -1;
        if (sp_bad >= 0 && sp_bad != !!(st & QUADSYM_STATUS_BAD_SETPOINT))
            violation("outer: BAD_SETPOINT flag wrong", (double)st);
    }
    if (!command_finite(cmd)) violation("outer: command not finite", (double)cmd->thrust);
    if (!state_bad && sp && setpoint_finite(sp) && !(st & QUADSYM_STATUS_BAD_OUTPUT) && cmd->yaw != sp->yaw)
        violation("outer: yaw command not the setpoint's", (double)cmd->yaw);
    if (!(fabs((double)cmd->roll) <= lim.tilt * (1 + TOL))) violation("outer: |roll| beyond the tilt limit", cmd->roll);
    if (!(fabs((double)cmd->pitch) <= lim.tilt * (1 + TOL)))
        violation("outer: |pitch| beyond the tilt limit", (double)cmd->pitch);
    if (!(cmd->thrust >= lim.thrust_min * (1 - TOL)))
        violation("outer: thrust below thrust_min", (double)cmd->thrust);
    if (!(cmd->thrust <= lim.thrust_max * (1 + TOL)))
        violation("outer: thrust above thrust_max", (double)cmd->thrust);
    if (st & (QUADSYM_STATUS_BAD_STATE | QUADSYM_STATUS_BAD_OUTPUT)) {
        if (cmd->roll != 0 || cmd->pitch != 0 || !near((double)cmd->thrust, lim.mass * lim.gravity) ||
            cmd->vertical_accel != 0)
            violation("outer: bad state/output without the level hover command", (double)cmd->thrust);
    } else {
        /* at yaw 0 pitch holds x and roll y; at another yaw either clipped command holds both */
        const int either = near(fabs((double)cmd->pitch), lim.tilt) || near(fabs((double)cmd->roll), lim.tilt);
        if ((st & QUADSYM_STATUS_TILT_X_LIMITED) && !(cmd->yaw == 0 ? near(fabs((double)cmd->pitch), lim.tilt) : either))
            violation("outer: TILT_X_LIMITED but |pitch| not at the limit", (double)cmd->pitch);
        if ((st & QUADSYM_STATUS_TILT_Y_LIMITED) && !(cmd->yaw == 0 ? near(fabs((double)cmd->roll), lim.tilt) : either))
            violation("outer: TILT_Y_LIMITED but |roll| not at the limit", (double)cmd->roll);
        if ((st & QUADSYM_STATUS_THRUST_LIMITED) && !near((double)cmd->thrust, lim.thrust_min) &&
            !near((double)cmd->thrust, lim.thrust_max))
            violation("outer: THRUST_LIMITED but the thrust not on a limit", (double)cmd->thrust);
    }
    if (st & (QUADSYM_STATUS_BAD_STATE | QUADSYM_STATUS_BAD_OUTPUT)) {
        if (memcmp(before->integ, ctrl.integ, sizeof ctrl.integ) || memcmp(before->prev_ref, ctrl.prev_ref,
                                                                            sizeof ctrl.prev_ref) ||
            memcmp(before->att_int, ctrl.att_int, sizeof ctrl.att_int))
            violation("outer: memory changed on a bad state/output", (double)st);
    }
    if ((st & QUADSYM_STATUS_BAD_SETPOINT) && memcmp(before->prev_ref, ctrl.prev_ref, sizeof ctrl.prev_ref))
        violation("outer: bad setpoint changed the held reference", (double)st);
#ifdef QUADSYM_LAW_BACKSTEPPING
    if (!armed && memcmp(before->integ, ctrl.integ, sizeof ctrl.integ))
        violation("outer: disarmed backstepping integrator moved", (double)ctrl.integ[0]);
#else
    (void)armed; /* the PID's jump compensation moves the integrator even disarmed, by design */
#endif
    if (ctrl.held.roll != cmd->roll || ctrl.held.pitch != cmd->pitch || ctrl.held.yaw != cmd->yaw ||
        ctrl.held.thrust != cmd->thrust || ctrl.held.vertical_accel != cmd->vertical_accel ||
        ctrl.held.status != cmd->status)
        violation("outer: held command is not the returned one", 0);
    if ((st & QUADSYM_STATUS_BAD_OUTPUT) && !memory_finite(before)) ++bad_output_latched;
    check_memory(before);
}

static void check_rotors(uint32_t st, const quadsym_real omega[4], int armed) {
    int k;
    for (k = 0; k < 4; ++k) {
        if (!isfinite(omega[k])) violation("inner: rotor speed not finite", (double)omega[k]);
        if (!(omega[k] >= 0 && omega[k] <= lim.omega_max * (1 + TOL)))
            violation("inner: rotor speed outside [0, omega_max]", (double)omega[k]);
        if (!armed && omega[k] != 0) violation("inner: disarmed but a rotor turns", (double)omega[k]);
        if (armed && (st & (QUADSYM_STATUS_BAD_STATE | QUADSYM_STATUS_BAD_COMMAND | QUADSYM_STATUS_BAD_OUTPUT)) &&
            !near((double)omega[k], lim.omega_h))
            violation("inner: flagged but not at hover speed", (double)omega[k]);
    }
}

static void check_inner(uint32_t st, const quadsym_real omega[4], const quadsym_state_t *state,
                        const quadsym_attitude_command_t *cmd_used, int armed, const quadsym_controller_t *before) {
    int state_bad = !state || !state_inner_finite(state);
    ++n_inner;
    count_bits(inner_bits, st);
    if (st == 0) ++n_inner_ok;
    if (st & ~KNOWN_BITS) violation("inner: unknown status bits", (double)st);
    if (st & QUADSYM_STATUS_NOT_INITIALIZED) violation("inner: NOT_INITIALIZED on an initialised controller", st);
    if (state_bad != !!(st & QUADSYM_STATUS_BAD_STATE)) violation("inner: BAD_STATE flag wrong", (double)st);
    if (!state_bad && (!cmd_used || !command_finite(cmd_used)) != !!(st & QUADSYM_STATUS_BAD_COMMAND))
        violation("inner: BAD_COMMAND flag wrong", (double)st);
    check_rotors(st, omega, armed);
    if ((st & ~QUADSYM_STATUS_COMMAND_LIMITED) != QUADSYM_STATUS_OK &&
        memcmp(before->att_int, ctrl.att_int, sizeof ctrl.att_int))
        violation("inner: attitude integrators changed on a flagged step", (double)st);
    if (memcmp(before->integ, ctrl.integ, sizeof ctrl.integ) || memcmp(before->prev_ref, ctrl.prev_ref,
                                                                        sizeof ctrl.prev_ref) ||
        before->held.roll != ctrl.held.roll || before->held.thrust != ctrl.held.thrust)
        violation("inner: changed the outer loop's memory", 0);
    check_memory(before);
}

/* ------------------------------------------------------------------------------------------------ */
/* the fuzzed calls */

static quadsym_params_t defaults;

static void compare_defaults(void) {
    quadsym_params_t p;
    quadsym_params_default(&p);
    if (!near((double)p.outer[FUZZ_I_TILT], lim.tilt)) ++param_mismatch;
    if (!near((double)p.outer[FUZZ_I_THRUST_MIN], lim.thrust_min)) ++param_mismatch;
    if (!near((double)p.outer[FUZZ_I_THRUST_MAX], lim.thrust_max)) ++param_mismatch;
    if (!near((double)p.inner[FUZZ_I_OMEGA_MAX], lim.omega_max)) ++param_mismatch;
    if (!near((double)p.inner[FUZZ_I_ATT_LIMIT], lim.att_limit)) ++param_mismatch;
    if (!near((double)(p.outer[0] * p.outer[1]), lim.mass * lim.gravity)) ++param_mismatch;
}

/* init must refuse parameters the header calls invalid; the steps then report NOT_INITIALIZED */
static void bad_init(quadsym_real bad_value, int slot) {
    quadsym_params_t p = defaults;
    quadsym_state_t s;
    quadsym_setpoint_t sp;
    quadsym_attitude_command_t cmd;
    quadsym_real omega[4] = {1, 1, 1, 1};
    uint32_t st;
    int k;
    ++n_bad_init;
    {
        static const int zero_ok[] = FUZZ_ZERO_OK; /* slots where 0 is valid (integral and D gains) */
        unsigned j;
        for (j = 0; j < sizeof zero_ok / sizeof zero_ok[0]; ++j) {
            if (zero_ok[j] == slot && bad_value == 0) bad_value = -1;
        }
    }
    if (slot < QUADSYM_N_OUTER_PARAMS) {
        p.outer[slot] = bad_value;
    } else {
        p.inner[slot - QUADSYM_N_OUTER_PARAMS] = bad_value;
    }
    if (quadsym_init(&ctrl, &p) != -1) violation("init accepted an invalid parameter", (double)bad_value);
    memset(&s, 0, sizeof s);
    memset(&sp, 0, sizeof sp);
    memset(&cmd, 0x55, sizeof cmd);
    quadsym_reset(&ctrl, &s, &sp); /* a no-op, must not crash */
    st = quadsym_outer_step(&ctrl, &s, &sp, 1, &cmd);
    if (st != QUADSYM_STATUS_NOT_INITIALIZED || cmd.status != st) violation("failed init: outer status", (double)st);
    for (k = 0; k < 5; ++k) {
        if (*command_field(&cmd, k) != 0) violation("failed init: outer command not zero", *command_field(&cmd, k));
    }
    st = quadsym_inner_step(&ctrl, &s, &cmd, 1, omega);
    if (st != QUADSYM_STATUS_NOT_INITIALIZED) violation("failed init: inner status", (double)st);
    for (k = 0; k < 4; ++k) {
        if (omega[k] != 0) violation("failed init: rotors not stopped", (double)omega[k]);
    }
}

static void uninitialised_calls(const quadsym_state_t *s, const quadsym_setpoint_t *sp) {
    quadsym_attitude_command_t cmd;
    quadsym_real omega[4] = {1, 1, 1, 1};
    uint32_t st;
    int k;
    ++n_uninit;
    memset(&cmd, 0x55, sizeof cmd);
    st = quadsym_outer_step(&blank, s, sp, 1, &cmd);
    if (st != QUADSYM_STATUS_NOT_INITIALIZED || cmd.status != st || cmd.thrust != 0 || cmd.roll != 0)
        violation("uninitialised: outer", (double)st);
    st = quadsym_inner_step(&blank, s, NULL, 1, omega);
    for (k = 0; k < 4; ++k) {
        if (omega[k] != 0) violation("uninitialised: rotors not stopped", (double)omega[k]);
    }
    if (st != QUADSYM_STATUS_NOT_INITIALIZED) violation("uninitialised: inner", (double)st);
    quadsym_reset(&blank, s, sp);
    if (quadsym_initialized(&blank)) violation("uninitialised: reset initialised it", 0);
}

/* NULL pointers: the implementation tolerates them; nothing may crash and nothing unsafe come out */
static void null_calls(const quadsym_state_t *s, const quadsym_setpoint_t *sp) {
    quadsym_attitude_command_t cmd;
    quadsym_real omega[4];
    quadsym_controller_t before;
    uint32_t st;
    ++n_null_calls;
    if (quadsym_init(NULL, NULL) != -1) violation("init(NULL) did not fail", 0);
    quadsym_params_default(NULL);
    quadsym_reset(NULL, s, sp);
    st = quadsym_outer_step(NULL, s, sp, 1, &cmd);
    if (st != QUADSYM_STATUS_NOT_INITIALIZED || cmd.status != st) violation("outer(NULL ctrl)", (double)st);
    if (quadsym_outer_step(&ctrl, s, sp, 1, NULL) == 0) violation("outer(NULL command) not flagged", 0);
    before = ctrl;
    st = quadsym_outer_step(&ctrl, NULL, sp, 1, &cmd);
    check_outer(st, &cmd, NULL, sp, 1, &before);
    before = ctrl;
    st = quadsym_outer_step(&ctrl, s, NULL, 1, &cmd);
    check_outer(st, &cmd, s, NULL, 1, &before);
    if (quadsym_inner_step(&ctrl, s, &cmd, 1, NULL) == 0) violation("inner(NULL rotor_speed) not flagged", 0);
    st = quadsym_inner_step(NULL, s, &cmd, 1, omega);
    if (st != QUADSYM_STATUS_NOT_INITIALIZED || omega[0] != 0) violation("inner(NULL ctrl)", (double)st);
    before = ctrl;
    st = quadsym_inner_step(&ctrl, NULL, &cmd, 1, omega);
    check_inner(st, omega, NULL, &cmd, 1, &before);
}

static void print_inputs(const char *tag, const quadsym_state_t *s, const quadsym_setpoint_t *sp) {
    int k;
    fprintf(stderr, "%s seed=%llu iteration=%llu state", tag, seed_value, iteration);
    if (!s) fprintf(stderr, " NULL");
    for (k = 0; s && k < 6; ++k) fprintf(stderr, " %a", (double)*state_field((quadsym_state_t *)s, k));
    fprintf(stderr, " setpoint");
    if (!sp) fprintf(stderr, " NULL");
    for (k = 0; sp && k < 3; ++k) fprintf(stderr, " %a", (double)sp->position[k]);
    fprintf(stderr, "\n");
}

static void do_reset(const quadsym_state_t *s, const quadsym_setpoint_t *sp) {
    int k;
    ++n_resets;
    quadsym_reset(&ctrl, s, sp);
    for (k = 0; k < 3; ++k) {
        if (ctrl.att_int[k] != 0) violation("reset: attitude integrator not 0", (double)ctrl.att_int[k]);
    }
    if (ctrl.held.roll != 0 || ctrl.held.pitch != 0 || !near((double)ctrl.held.thrust, lim.mass * lim.gravity))
        violation("reset: held command not level hover", (double)ctrl.held.thrust);
    if (!finite3(ctrl.integ)) {
        ++reset_nonfinite_integ;
        if (reset_nonfinite_integ <= 3) print_inputs("RESET-NONFINITE-INTEGRATOR", s, sp);
    }
    if (!finite3(ctrl.prev_ref)) {
        ++reset_nonfinite_ref;
        if (reset_nonfinite_ref <= 3) print_inputs("RESET-NONFINITE-REFERENCE", s, sp);
    }
}

/* one outer step and its inner steps; cmd_fuzz[n] (if use_fuzz[n]) replaces the outer command */
static void run_period(const quadsym_state_t *state, const quadsym_setpoint_t *sp, int armed,
                       const quadsym_state_t inner_states[QUADSYM_INNER_STEPS],
                       const quadsym_attitude_command_t cmd_fuzz[QUADSYM_INNER_STEPS],
                       const int use_fuzz[QUADSYM_INNER_STEPS]) {
    quadsym_attitude_command_t cmd;
    quadsym_controller_t before;
    quadsym_real omega[4];
    uint32_t st;
    int n;
    if (!state_outer_finite(state)) ++nonfinite_state;
    if (!setpoint_finite(sp)) ++nonfinite_setpoint;
    if (!armed) ++n_disarmed;
    before = ctrl;
    memset(&cmd, 0x55, sizeof cmd); /* garbage: every field must be written */
    st = quadsym_outer_step(&ctrl, state, sp, armed, &cmd);
    check_outer(st, &cmd, state, sp, armed, &before);
    for (n = 0; n < QUADSYM_INNER_STEPS; ++n) {
        const quadsym_attitude_command_t *given = &cmd, *used;
        if (use_fuzz[n] == 1) {
            given = &cmd_fuzz[n];
            ++n_fuzzed_cmd;
        } else if (use_fuzz[n] == 2) {
            given = NULL; /* refused: BAD_COMMAND (it once meant the held command) */
            ++n_held_cmd;
        }
        used = given;
        if (state_inner_finite(&inner_states[n]) && (!used || !command_finite(used))) ++nonfinite_command;
        if (!state_inner_finite(&inner_states[n])) ++nonfinite_attitude;
        before = ctrl;
        omega[0] = omega[1] = omega[2] = omega[3] = (quadsym_real)NAN;
        st = quadsym_inner_step(&ctrl, &inner_states[n], given, armed, omega);
        check_inner(st, omega, &inner_states[n], used, armed, &before);
    }
}

#ifndef QUADSYM_LIBFUZZER
/* ------------------------------------------------------------------------------------------------ */
/* the seeded random driver */

/* ------------------------------------------------------------------------------------------------ */
/* random numbers: splitmix64 */
static uint64_t rng_state;

static uint64_t next_u64(void) {
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform(double a, double b) { return a + (b - a) * (double)(next_u64() >> 11) * 0x1.0p-53; }
static int chance(double p) { return (double)(next_u64() >> 11) * 0x1.0p-53 < p; }
static unsigned below(unsigned n) { return (unsigned)(next_u64() % n); }
static double sign(void) { return (next_u64() & 1) ? 1.0 : -1.0; }

/* a raw bit pattern of quadsym_real: any NaN payload, subnormal, huge value */
static quadsym_real raw_bits(void) {
    quadsym_real r;
    uint64_t bits = next_u64();
    memcpy(&r, &bits, sizeof r);
    return r;
}


/* one hostile value */
static quadsym_real hostile(void) {
    switch (below(17)) {
    case 0: return (quadsym_real)NAN;
    case 1: return -(quadsym_real)NAN;
    case 2: return (quadsym_real)INFINITY;
    case 3: return -(quadsym_real)INFINITY;
    case 4: return (quadsym_real)(sign() * (double)REAL_TRUE_MIN);
    case 5: return (quadsym_real)(sign() * (double)REAL_TRUE_MIN * (double)(1 + below(1u << 20))); /* subnormal */
    case 6: return (quadsym_real)(sign() * (double)REAL_MIN_NORMAL);
    case 7: return (quadsym_real)0.0;
    case 8: return -(quadsym_real)0.0;
    case 9: return (quadsym_real)(sign() * pow(10.0, uniform(3.0, LARGE_EXP))); /* large, 1e3..1e300 */
    case 10: return (quadsym_real)(sign() * HUGE_EXACT);
    case 11: return (quadsym_real)(sign() * (double)REAL_MAX);
    case 12: {
        const double exact[] = {lim.tilt, PI / 2, PI, lim.thrust_min, lim.thrust_max, lim.omega_max,
                                lim.mass * lim.gravity, lim.gravity, lim.thrust_max / lim.mass - lim.gravity,
                                lim.thrust_min / lim.mass - lim.gravity, lim.att_limit};
        return (quadsym_real)(sign() * exact[below((unsigned)(sizeof exact / sizeof exact[0]))]);
    }
    case 13: return (quadsym_real)(sign() * uniform(10.0, 1000.0));
    case 14: {
        quadsym_real r = raw_bits();
        return r;
    }
    case 15: return (quadsym_real)(sign() * uniform(0.0, 1e-3));
    default: return (quadsym_real)uniform(-1.0, 1.0);
    }
}


static quadsym_state_t flight;   /* ordinary flight state: a random walk */
static quadsym_setpoint_t target; /* ordinary setpoint: mostly near the state, sometimes far */

static void new_episode(void) {
    int k;
    for (k = 0; k < 3; ++k) {
        flight.position[k] = (quadsym_real)(k == 2 ? uniform(0, 3) : uniform(-5, 5));
        flight.velocity[k] = (quadsym_real)(chance(0.7) ? uniform(-0.5, 0.5) : uniform(-3, 3));
        flight.euler[k] = (quadsym_real)(chance(0.1) ? uniform(-PI, PI) : uniform(-0.6, 0.6));
        flight.body_rates[k] = (quadsym_real)uniform(-5, 5);
        target.position[k] = (quadsym_real)((double)flight.position[k] +
                                            (chance(0.7) ? uniform(-0.3, 0.3) : uniform(-20, 20)));
        target.velocity[k] = (quadsym_real)(chance(0.7) ? 0.0 : uniform(-3, 3));
        target.acceleration[k] = (quadsym_real)(chance(0.7) ? 0.0 : uniform(-20, 20));
    }
}

/* the flight state drifts towards the setpoint, roughly as a closed loop would */
static void walk(void) {
    int k;
    for (k = 0; k < 3; ++k) {
        const double error = (double)target.position[k] - (double)flight.position[k];
        flight.position[k] = (quadsym_real)((double)flight.position[k] + 0.01 * (double)flight.velocity[k]);
        flight.velocity[k] = (quadsym_real)(0.98 * (double)flight.velocity[k] + 0.01 * error + uniform(-0.05, 0.05));
        flight.euler[k] = (quadsym_real)((double)flight.euler[k] + uniform(-0.02, 0.02));
        flight.body_rates[k] = (quadsym_real)((double)flight.body_rates[k] + uniform(-0.2, 0.2));
    }
}

/* a copy of the flight values with some fields replaced by hostile ones */
static void corrupt_state(quadsym_state_t *s, int first, int last, double p) {
    int k;
    for (k = first; k < last; ++k) {
        if (chance(p)) *state_field(s, k) = hostile();
        tally_input(*state_field(s, k));
    }
}

static int fuzz_armed(void) {
    static const int odd[] = {-1, 2, 0x7fffffff, -0x7fffffff - 1, 255};
    if (chance(0.9)) return 1;
    if (chance(0.8)) return 0;
    return odd[below(5)];
}

static const char *bit_name(int b) {
    static const char *names[N_BITS] = {"TILT_X_LIMITED", "TILT_Y_LIMITED", "THRUST_LIMITED", "FZ_FLOOR", "BIT4",
                                        "BIT5", "BIT6", "BIT7", "BAD_STATE", "BAD_SETPOINT", "BAD_COMMAND",
                                        "NOT_INITIALIZED", "BAD_OUTPUT", "BAD_DT", "COMMAND_LIMITED"};
    return names[b];
}

static int parse(int argc, char **argv, unsigned long long *iterations) {
    int k, got = 0;
    struct {
        const char *key;
        double *value;
    } keys[] = {{"tilt=", &lim.tilt},           {"thrust_min=", &lim.thrust_min}, {"thrust_max=", &lim.thrust_max},
                {"omega_max=", &lim.omega_max}, {"omega_h=", &lim.omega_h},       {"mass=", &lim.mass},
                {"gravity=", &lim.gravity},     {"att_limit=", &lim.att_limit},
                {"max_speed=", &lim.max_speed}, {"max_accel=", &lim.max_accel},
                {"max_distance=", &lim.max_distance}};
    const int n_keys = (int)(sizeof keys / sizeof keys[0]);
    *iterations = 1000000ULL;
    seed_value = 1;
    for (k = 1; k < argc; ++k) {
        int j, found = 0;
        if (!strncmp(argv[k], "iterations=", 11)) {
            *iterations = strtoull(argv[k] + 11, NULL, 10);
            continue;
        }
        if (!strncmp(argv[k], "seed=", 5)) {
            seed_value = strtoull(argv[k] + 5, NULL, 10);
            continue;
        }
        for (j = 0; j < n_keys; ++j) {
            size_t len = strlen(keys[j].key);
            if (!strncmp(argv[k], keys[j].key, len)) {
                *keys[j].value = strtod(argv[k] + len, NULL);
                found = 1;
                got |= 1 << j;
            }
        }
        if (!found) {
            fprintf(stderr, "fuzz_step: unknown argument %s\n", argv[k]);
            return -1;
        }
    }
    if (got != (1 << n_keys) - 1) {
        fprintf(stderr, "usage: %s iterations=N seed=S tilt= thrust_min= thrust_max= omega_max= omega_h= mass= "
                        "gravity= att_limit= max_speed= max_accel= max_distance= (every limit required, from "
                        "the design)\n", argv[0]);
        return -1;
    }
    for (k = 0; k < n_keys; ++k) {
        if (!(*keys[k].value > 0) || !isfinite(*keys[k].value)) {
            fprintf(stderr, "fuzz_step: %s must be positive\n", keys[k].key);
            return -1;
        }
    }
    return 0;
}

int main(int argc, char **argv) {
    unsigned long long iterations;
    quadsym_state_t state, inner_states[QUADSYM_INNER_STEPS];
    quadsym_setpoint_t sp;
    quadsym_attitude_command_t cmd_fuzz[QUADSYM_INNER_STEPS];
    int use_fuzz[QUADSYM_INNER_STEPS];
    int b, n, k;
    if (parse(argc, argv, &iterations) != 0) return 2;
    rng_state = seed_value;
    quadsym_params_default(&defaults);
    compare_defaults();
    if (quadsym_init(&ctrl, NULL) != 0) {
        fprintf(stderr, "fuzz_step: the default parameters are refused\n");
        return 1;
    }
    new_episode();
    do_reset(&flight, &target);
    for (iteration = 0; iteration < iterations; ++iteration) {
        static double hostile_rate = 0;
        double p;
        int armed;
        if (chance(0.005)) {
            static const double rates[] = {0.0, 0.02, 0.3, 0.6};
            new_episode(); /* a new flight: a reset from ordinary values, and how hostile it is */
            do_reset(&flight, &target);
            hostile_rate = rates[below(4)];
        } else {
            walk();
        }
        p = chance(hostile_rate) ? (chance(0.5) ? 0.1 : 0.5) : 0.0; /* chance of each field being hostile */
        /* rare events: refused init, uninitialised controller, NULL pointers, reset */
        if (chance(2e-4)) {
            static const quadsym_real refused[] = {0, -1, -REAL_TRUE_MIN, -REAL_MAX, (quadsym_real)NAN,
                                                   (quadsym_real)INFINITY, -(quadsym_real)INFINITY, -(quadsym_real)0.0};
            bad_init(refused[below(8)],
                     (int)below(QUADSYM_N_OUTER_PARAMS + QUADSYM_N_INNER_PARAMS));
            if (quadsym_init(&ctrl, chance(0.5) ? NULL : &defaults) != 0) violation("re-init with defaults", 0);
            do_reset(&flight, &target);
        }
        state = flight;
        sp = target;
        corrupt_state(&state, 0, 6, p);
        for (k = 0; k < 9; ++k) {
            if (chance(p)) *setpoint_field(&sp, k) = hostile();
            tally_input(*setpoint_field(&sp, k));
        }
        if (chance(1e-4)) uninitialised_calls(&state, &sp);
        if (chance(1e-4)) null_calls(&state, &sp);
        if (chance(0.002)) {
            const int which = (int)below(4);
            do_reset(which == 1 ? NULL : &state, which == 2 ? NULL : &sp);
        }
        armed = fuzz_armed();
        for (n = 0; n < QUADSYM_INNER_STEPS; ++n) {
            inner_states[n] = state;
            inner_states[n].euler[0] = flight.euler[0];
            inner_states[n].euler[1] = flight.euler[1];
            inner_states[n].euler[2] = flight.euler[2];
            for (k = 0; k < 3; ++k) inner_states[n].body_rates[k] = flight.body_rates[k];
            corrupt_state(&inner_states[n], 6, 12, p);
            use_fuzz[n] = chance(0.9) ? 0 : chance(0.5) ? 1 : 2;
            for (k = 0; k < 5; ++k) {
                double ordinary = k == 3 ? uniform(0, 2 * lim.thrust_max) : k == 4 ? uniform(-20, 20)
                                                                                   : uniform(-1, 1);
                *command_field(&cmd_fuzz[n], k) = chance(0.3) ? hostile() : (quadsym_real)ordinary;
                if (use_fuzz[n] == 1) tally_input(*command_field(&cmd_fuzz[n], k));
            }
            cmd_fuzz[n].status = (uint32_t)next_u64();
        }
        run_period(&state, &sp, armed, inner_states, cmd_fuzz, use_fuzz);
    }
    printf("fuzz_step seed %llu\n", seed_value);
    printf("outer_steps %llu\n", n_outer);
    printf("inner_steps %llu\n", n_inner);
    printf("outer_ok %llu\n", n_outer_ok);
    printf("inner_ok %llu\n", n_inner_ok);
    for (b = 0; b < N_BITS; ++b) {
        if ((1u << b) & KNOWN_BITS) {
            printf("outer.%s %llu\n", bit_name(b), outer_bits[b]);
            printf("inner.%s %llu\n", bit_name(b), inner_bits[b]);
        }
    }
    printf("nonfinite_state_inputs %llu\n", nonfinite_state);
    printf("nonfinite_attitude_inputs %llu\n", nonfinite_attitude);
    printf("nonfinite_setpoint_inputs %llu\n", nonfinite_setpoint);
    printf("nonfinite_command_inputs %llu\n", nonfinite_command);
    printf("subnormal_inputs %llu\n", subnormal_inputs);
    printf("large_inputs %llu\n", large_inputs);
    printf("zero_inputs %llu\n", zero_inputs);
    printf("fuzzed_commands %llu\n", n_fuzzed_cmd);
    printf("held_commands %llu\n", n_held_cmd);
    printf("disarmed_steps %llu\n", n_disarmed);
    printf("resets %llu\n", n_resets);
    printf("refused_inits %llu\n", n_bad_init);
    printf("uninitialised_calls %llu\n", n_uninit);
    printf("null_pointer_calls %llu\n", n_null_calls);
    printf("param_mismatch %llu\n", param_mismatch);
    printf("reset_nonfinite_integrator %llu\n", reset_nonfinite_integ);
    printf("reset_nonfinite_reference %llu\n", reset_nonfinite_ref);
    printf("outer_bad_output_latched %llu\n", bad_output_latched);
    for (k = 0; k < n_kinds; ++k) printf("violation[%s] %llu\n", kind_what[k], kind_count[k]);
    printf("violations %llu\n", violations);
    return violations == 0 && param_mismatch == 0 ? 0 : 1;
}

#else
/* ------------------------------------------------------------------------------------------------ */
/* libFuzzer entry point: clang -fsanitize=fuzzer,address,undefined -DQUADSYM_LIBFUZZER -DFUZZ_LIMITS=...
 * The limits come in as macros (FUZZ_TILT, FUZZ_THRUST_MIN, ... from the Python design). Per period the
 * bytes are one mode byte (bits: 0x80 reset first, 0x40 disarmed, 0x30 refused init, 0x20 NULL pointers,
 * 0x10 uninitialised controller, 0x0f fuzzed commands for inner steps), then quadsym_real values: 21
 * (state, setpoint), then 6 + 5 per inner step (attitude, command); missing bytes read as 0. */
static quadsym_real take(const uint8_t **data, size_t *size) {
    quadsym_real r = 0;
    if (*size >= sizeof r) {
        memcpy(&r, *data, sizeof r);
        *data += sizeof r;
        *size -= sizeof r;
    }
    return r;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    quadsym_state_t state, inner_states[QUADSYM_INNER_STEPS];
    quadsym_setpoint_t sp;
    quadsym_attitude_command_t cmd_fuzz[QUADSYM_INNER_STEPS];
    int use_fuzz[QUADSYM_INNER_STEPS];
    int n, k;
    lim.tilt = FUZZ_TILT;
    lim.thrust_min = FUZZ_THRUST_MIN;
    lim.thrust_max = FUZZ_THRUST_MAX;
    lim.omega_max = FUZZ_OMEGA_MAX;
    lim.omega_h = FUZZ_OMEGA_H;
    lim.mass = FUZZ_MASS;
    lim.gravity = FUZZ_GRAVITY;
    lim.att_limit = FUZZ_ATT_LIMIT;
    lim.max_speed = FUZZ_MAX_SPEED;
    lim.max_accel = FUZZ_MAX_ACCEL;
    lim.max_distance = FUZZ_MAX_DISTANCE;
    quadsym_params_default(&defaults);
    compare_defaults();
    if (quadsym_init(&ctrl, NULL) != 0) abort();
    memset(&state, 0, sizeof state);
    memset(&sp, 0, sizeof sp);
    quadsym_reset(&ctrl, &state, &sp);
    while (size > 0) {
        const uint8_t mode = *data;
        ++data;
        --size;
        for (k = 0; k < 12; ++k) tally_input(*state_field(&state, k) = take(&data, &size));
        for (k = 0; k < 9; ++k) tally_input(*setpoint_field(&sp, k) = take(&data, &size));
        for (n = 0; n < QUADSYM_INNER_STEPS; ++n) {
            inner_states[n] = state;
            for (k = 6; k < 12; ++k) tally_input(*state_field(&inner_states[n], k) = take(&data, &size));
            for (k = 0; k < 5; ++k) tally_input(*command_field(&cmd_fuzz[n], k) = take(&data, &size));
            use_fuzz[n] = (mode >> (n % 4)) & 1 ? 1 : 0;
        }
        if (mode & 0x80) do_reset(&state, &sp);
        if ((mode & 0x30) == 0x30) {
            const quadsym_real value = take(&data, &size);
            if (!(value > 0) || !isfinite(value)) { /* only values init must refuse */
                bad_init(value, (int)(size % (QUADSYM_N_OUTER_PARAMS + QUADSYM_N_INNER_PARAMS)));
                if (quadsym_init(&ctrl, NULL) != 0) abort();
                quadsym_reset(&ctrl, &state, &sp);
            }
        } else if (mode & 0x20) {
            null_calls(&state, &sp);
        } else if (mode & 0x10) {
            uninitialised_calls(&state, &sp);
        }
        run_period(&state, &sp, (mode & 0x40) ? 0 : 1, inner_states, cmd_fuzz, use_fuzz);
    }
    if (violations || param_mismatch) abort();
    return 0;
}
#endif
