"""Hand-written C around the generated code: the controller API, the SIL runner, build files.

``string.Template`` texts; ``quadsym.export.c_export`` fills in ``$``-placeholders.
"""

from string import Template

__all__ = ["CONFIG_H", "CONTROLLER_H", "CONTROLLER_C", "SIL_C", "SIL_H", "SIL_MAIN_C", "MAKEFILE", "CMAKELISTS", "README"]

CONFIG_H = Template("""\
/* quadsym export configuration (generated; do not edit). Design: $design_c, law: $law, precision: $precision. */
#ifndef QUADSYM_CONFIG_H
#define QUADSYM_CONFIG_H

typedef $real quadsym_real;
#define QUADSYM_LAW_$LAW 1
#define QUADSYM_PRECISION_$PRECISION 1

#define QUADSYM_N_OUTER_PARAMS $n_outer
#define QUADSYM_N_INNER_PARAMS $n_inner
#define QUADSYM_INNER_STEPS $inner_steps   /* inner steps per outer step (SIL; the API takes dt per step) */
#define QUADSYM_DT_MAX ((quadsym_real)1)  /* s: the largest dt quadsym_outer_step_dt accepts */
#define QUADSYM_STATE_SIZE 16

#endif
""")

CONTROLLER_H = Template("""\
/*
 * quadsym controller: the backstepping-designed position controller of Kartal et al. (2020),
 * exported by quadsym for design "$design_c" (law: $law, precision: $precision).
 *
 * Two loops, as in a flight stack:
 *   quadsym_outer_step_dt() at any rate (nominally $rate Hz), dt given per call: position/velocity ->
 *     attitude and thrust setpoint (held between calls)
 *   quadsym_inner_step() at $inner_rate Hz: attitude -> four rotor speeds
 * The $attitude_loop.
 * Static memory only (no malloc), re-entrant: every quadsym_controller_t owns all its memory,
 * so several controllers can run in parallel threads. Frames: Earth z up; body z along the thrust;
 * Euler angles roll-pitch-yaw (3-2-1). Units in every field's comment. Conventions (PX4, Crazyflie,
 * RotorPy): docs/conventions.md of quadsym.
 */
#ifndef QUADSYM_CONTROLLER_H
#define QUADSYM_CONTROLLER_H

#include <stdint.h>
#include "quadsym_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* status bits (an OR of them is returned by the step functions) */
#define QUADSYM_STATUS_OK              0x000u
#define QUADSYM_STATUS_TILT_X_LIMITED  0x001u /* a tilt command clipped; the x integrator held */
#define QUADSYM_STATUS_TILT_Y_LIMITED  0x002u /* a tilt command clipped; the y integrator held */
#define QUADSYM_STATUS_THRUST_LIMITED  0x004u /* thrust clipped to [thrust_min, thrust_max]; z integrator held */
#define QUADSYM_STATUS_FZ_FLOOR        0x008u /* backstepping: f_z below its floor, raised (never NaN) */
#define QUADSYM_STATUS_BAD_STATE       0x100u /* NaN/Inf in the state: safe output, memory unchanged */
#define QUADSYM_STATUS_BAD_SETPOINT    0x200u /* NaN/Inf in the setpoint, or outside the envelope (speed,
                                                     acceleration, distance from the vehicle): the last valid
                                                     position is held */
#define QUADSYM_STATUS_BAD_COMMAND     0x400u /* NaN/Inf or NULL attitude command given to the inner loop */
#define QUADSYM_STATUS_NOT_INITIALIZED 0x800u /* quadsym_init() not called or failed, or params written directly */
#define QUADSYM_STATUS_BAD_OUTPUT      0x1000u /* the law produced a non-finite value: safe output */
#define QUADSYM_STATUS_BAD_DT          0x2000u /* dt not in (0, QUADSYM_DT_MAX]: safe output, memory unchanged */
#define QUADSYM_STATUS_COMMAND_LIMITED 0x4000u /* the inner step clipped a command to the outer limits */

typedef struct {
    quadsym_real position[3];   /* m, Earth frame */
    quadsym_real velocity[3];   /* m/s, Earth frame */
    quadsym_real euler[3];      /* rad: roll phi, pitch theta, yaw psi */
    quadsym_real body_rates[3]; /* rad/s: p, q, r */
} quadsym_state_t;

typedef struct {
    quadsym_real position[3];     /* m */
    quadsym_real velocity[3];     /* m/s */
    quadsym_real acceleration[3]; /* m/s^2, feed-forward */
    quadsym_real yaw;             /* rad, psi_d: the tilt is rotated by it, (17)-(18), (22)-(23) */
} quadsym_setpoint_t;

typedef struct {
    quadsym_real roll;           /* rad, phi_d */
    quadsym_real pitch;          /* rad, theta_d */
    quadsym_real yaw;            /* rad, psi_d (the setpoint's) */
    quadsym_real thrust;         /* N, mu_d (a magnitude, along body z) */
    quadsym_real vertical_accel; /* m/s^2, w_d_dot of (20)/(25) */
    uint32_t status;             /* QUADSYM_STATUS_* of the outer step that made it */
} quadsym_attitude_command_t;

/* Gains and limits, passed at run time (so firmware can retune without regenerating);
 * quadsym_params_default() fills in the exported design's values (also baked into the library). */
typedef struct {
    quadsym_real outer[QUADSYM_N_OUTER_PARAMS]; /* $outer_layout */
    quadsym_real inner[QUADSYM_N_INNER_PARAMS]; /* $inner_layout */
} quadsym_params_t;

/* The controller's memory. Read it freely; write it only through the functions below (a direct
 * write to params is detected by the checksum and stops the controller: NOT_INITIALIZED). */
typedef struct {
    uint32_t magic;           /* QUADSYM_MAGIC once initialised */
    uint32_t checksum;        /* of magic and params: garbage memory or a stray write never passes */
    quadsym_params_t params;
    quadsym_real integ[3];    /* outer integrator: $integ_doc */
    quadsym_real prev_ref[3]; /* m, last valid reference position (for jump compensation and fallback) */
    quadsym_real prev_yaw;    /* rad, last valid yaw setpoint */
    quadsym_real att_int[3];  /* rad s, attitude integrators */
    quadsym_real last_meas[6]; /* m, m/s: the last outer step's measurement (bumpless retuning) */
    quadsym_real last_ref[9];  /* m, m/s, m/s^2: the last outer step's reference */
    quadsym_attitude_command_t held; /* the command held between outer steps */
} quadsym_controller_t;

/* The exported design's gains and limits. */
void quadsym_params_default(quadsym_params_t *params);

/* 0 if every parameter is valid, else 1 + the index of the first invalid one (outer[k]: 1 + k,
 * inner[k]: 1 + QUADSYM_N_OUTER_PARAMS + k); -1 for NULL. Valid: finite; $rules_doc */
int quadsym_check_params(const quadsym_params_t *params);

/* Initialise with params (NULL: the defaults). Returns 0, or -1 if quadsym_check_params rejects them
 * (the controller is then unusable and its steps report NOT_INITIALIZED). */
int quadsym_init(quadsym_controller_t *ctrl, const quadsym_params_t *params);

/* 1 if ctrl is initialised and its parameters are intact (magic and checksum), else 0. */
int quadsym_initialized(const quadsym_controller_t *ctrl);

/* Retune a running controller: 0 on success, bumpless (the outer integrator is set so that the new
 * gains give the last command at the last inputs; the attitude integrators keep their integral
 * action); -1 if ctrl is not initialised or quadsym_check_params rejects params: ctrl is untouched. */
int quadsym_set_params(quadsym_controller_t *ctrl, const quadsym_params_t *params);

/* Start (or restart) from a state and setpoint: integrators set so that the PID equals the
 * backstepping law (sigma = -e(0)/lambda), attitude integrators 0, the held command level at hover. */
void quadsym_reset(quadsym_controller_t *ctrl, const quadsym_state_t *state, const quadsym_setpoint_t *setpoint);

/* Reset the outer integrator of some axes (bit 0: x, 1: y, 2: z) to its start value for the last
 * error (its integral action 0); the other axes are untouched. */
void quadsym_reset_integrator(quadsym_controller_t *ctrl, unsigned axes);

/* The outer integrator (3) into out; returns 0, or -1 if ctrl is not initialised (out untouched). */
int quadsym_get_integrator(const quadsym_controller_t *ctrl, quadsym_real out[3]);

/* Outer position step. dt (s) is the time since the previous step (the nominal period at the first
 * one): the integrator step and the reference-jump detector's interval. armed = 0 holds the
 * integrators. */
uint32_t quadsym_outer_step_dt(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                               const quadsym_setpoint_t *setpoint, quadsym_real dt, int armed,
                               quadsym_attitude_command_t *command);

/* quadsym_outer_step_dt at the nominal period (params.outer's period, $period s). */
uint32_t quadsym_outer_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_setpoint_t *setpoint, int armed, quadsym_attitude_command_t *command);

/* Inner attitude step and mixer, at the inner rate: rotor speeds in rad/s, within [0, max]. The
 * command's tilt and thrust are clipped to the outer limits again (COMMAND_LIMITED); a NULL or
 * non-finite command is refused (BAD_COMMAND, hover speed). */
uint32_t quadsym_inner_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_attitude_command_t *command, int armed, quadsym_real rotor_speed[4]);

/* sizeof(quadsym_controller_t), for bindings that allocate it themselves */
unsigned long quadsym_controller_size(void);

#ifdef __cplusplus
}
#endif
#endif
""")

CONTROLLER_C = Template("""\
/* quadsym controller API around the generated code (design "$design_c", law $law). */
#include <math.h>
#include <string.h>
#include "quadsym_controller.h"
#include "quadsym_generated.h"

static const quadsym_real quadsym_default_outer[QUADSYM_N_OUTER_PARAMS] = {$outer_values};
static const quadsym_real quadsym_default_inner[QUADSYM_N_INNER_PARAMS] = {$inner_values};

/* indices into the parameter vectors */
#define P_M 0
#define P_G 1
#define P_LAM 2
#define P_TILT $tilt_index
#define P_THRUST_MIN $thrust_min_index
#define P_THRUST_MAX $thrust_max_index
#define P_PERIOD $period_index
#define I_ATT_I $att_i_index
#define I_OMEGA_H $omega_h_index
#define I_ATT_LIMIT $att_limit_index
#define QUADSYM_MAGIC 0x51534D31u /* "QSM1" */

void quadsym_params_default(quadsym_params_t *params) {
    if (!params) return;
    memcpy(params->outer, quadsym_default_outer, sizeof params->outer);
    memcpy(params->inner, quadsym_default_inner, sizeof params->inner);
}

static int all_finite(const quadsym_real *v, int n) {
    int k;
    for (k = 0; k < n; ++k) {
        if (!isfinite(v[k])) return 0;
    }
    return 1;
}

unsigned long quadsym_controller_size(void) { return (unsigned long)sizeof(quadsym_controller_t); }

/* FNV-1a over the magic and the parameters' bytes */
static uint32_t params_checksum(uint32_t magic, const quadsym_params_t *params) {
    const unsigned char *b = (const unsigned char *)params;
    uint32_t h = 2166136261u ^ magic;
    unsigned long k;
    for (k = 0; k < sizeof *params; ++k) {
        h ^= b[k];
        h *= 16777619u;
    }
    return h;
}

int quadsym_initialized(const quadsym_controller_t *ctrl) {
    return ctrl && ctrl->magic == QUADSYM_MAGIC && ctrl->checksum == params_checksum(ctrl->magic, &ctrl->params);
}

int quadsym_check_params(const quadsym_params_t *params) {
    const quadsym_real *o, *i;
    int k;
    if (!params) return -1;
    o = params->outer;
    i = params->inner;
    for (k = 0; k < QUADSYM_N_OUTER_PARAMS; ++k) {
        if (!isfinite(o[k])) return 1 + k;
    }
    for (k = 0; k < QUADSYM_N_INNER_PARAMS; ++k) {
        if (!isfinite(i[k])) return 1 + QUADSYM_N_OUTER_PARAMS + k;
    }
$rules_c
    (void)i;
    return 0;
}

static void safe_command(const quadsym_controller_t *ctrl, quadsym_attitude_command_t *command) {
    command->roll = 0;
    command->pitch = 0;
    command->yaw = ctrl->prev_yaw;
    command->thrust = ctrl->params.outer[P_M] * ctrl->params.outer[P_G]; /* hover thrust, level */
    command->vertical_accel = 0;
}

int quadsym_init(quadsym_controller_t *ctrl, const quadsym_params_t *params) {
    if (!ctrl) return -1;
    memset(ctrl, 0, sizeof *ctrl);
    if (params) {
        ctrl->params = *params;
    } else {
        quadsym_params_default(&ctrl->params);
    }
    if (quadsym_check_params(&ctrl->params) != 0) return -1; /* magic 0: not initialised */
    ctrl->magic = QUADSYM_MAGIC;
    ctrl->checksum = params_checksum(ctrl->magic, &ctrl->params);
    safe_command(ctrl, &ctrl->held);
    return 0;
}

int quadsym_set_params(quadsym_controller_t *ctrl, const quadsym_params_t *params) {
    quadsym_params_t fresh;
    quadsym_real integ_new[3];
    const quadsym_real *arg[QUADSYM_BUMPLESS_SZ_ARG];
    quadsym_real *res[QUADSYM_BUMPLESS_SZ_RES];
    casadi_int iw[QUADSYM_BUMPLESS_SZ_IW];
    quadsym_real w[QUADSYM_BUMPLESS_SZ_W];
    int k;
    if (!quadsym_initialized(ctrl) || !params) return -1;
    fresh = *params; /* params may alias ctrl->params */
    if (quadsym_check_params(&fresh) != 0) return -1;
    arg[0] = ctrl->last_meas;
    arg[1] = ctrl->last_ref;
    arg[2] = ctrl->integ;
    arg[3] = ctrl->params.outer;
    arg[4] = fresh.outer;
    res[0] = integ_new;
    quadsym_bumpless(arg, res, iw, w, 0);
    if (all_finite(integ_new, 3)) {
        for (k = 0; k < 3; ++k) ctrl->integ[k] = integ_new[k];
    }
    for (k = 0; k < 3; ++k) { /* the attitude integral action att_i * att_int kept, within the new clamp */
        const quadsym_real gain = fresh.inner[I_ATT_I + k], limit = fresh.inner[I_ATT_LIMIT];
        quadsym_real a = gain > 0 ? ctrl->att_int[k] * (ctrl->params.inner[I_ATT_I + k] / gain) : ctrl->att_int[k];
        if (!isfinite(a)) a = 0;
        ctrl->att_int[k] = a > limit ? limit : a < -limit ? -limit : a;
    }
    ctrl->params = fresh;
    ctrl->checksum = params_checksum(ctrl->magic, &ctrl->params);
    return 0;
}

/* the start value of the outer integrator of axis k for error e (its integral action 0) */
static quadsym_real integrator_start(const quadsym_controller_t *ctrl, int k, quadsym_real e) {
#ifdef QUADSYM_LAW_PID
    quadsym_real v = -e / ctrl->params.outer[P_LAM + k]; /* sigma(0) = -e(0)/lambda */
    return isfinite(v) ? v : 0;                          /* e finite but huge: overflow */
#else
    (void)ctrl;
    (void)k;
    (void)e;
    return 0; /* rho(0) = 0 */
#endif
}

void quadsym_reset(quadsym_controller_t *ctrl, const quadsym_state_t *state, const quadsym_setpoint_t *setpoint) {
    int k;
    if (!quadsym_initialized(ctrl)) return;
    for (k = 0; k < 3; ++k) {
        const int setpoint_ok = setpoint && isfinite(setpoint->position[k]);
        const int state_ok = state && isfinite(state->position[k]);
        quadsym_real e0 = 0;
        if (setpoint_ok && state_ok) {
            e0 = setpoint->position[k] - state->position[k];
        }
        ctrl->integ[k] = integrator_start(ctrl, k, e0);
        /* memory must stay finite whatever reset is given: else every later step is a BAD_OUTPUT */
        ctrl->prev_ref[k] = setpoint_ok ? setpoint->position[k] : state_ok ? state->position[k] : 0;
        if (setpoint_ok && isfinite(setpoint->velocity[k]) && isfinite(setpoint->acceleration[k])) {
            /* where a smooth reference was one period before: no spurious jump of -T v on a moving one */
            const quadsym_real T = ctrl->params.outer[P_PERIOD];
            const quadsym_real before = setpoint->position[k] - T * setpoint->velocity[k]
                                        + T * T / 2 * setpoint->acceleration[k];
            if (isfinite(before)) ctrl->prev_ref[k] = before;
        }
        ctrl->att_int[k] = 0;
        ctrl->last_meas[k] = state_ok ? state->position[k] : ctrl->prev_ref[k];
        ctrl->last_meas[3 + k] = state && isfinite(state->velocity[k]) ? state->velocity[k] : 0;
        ctrl->last_ref[k] = ctrl->prev_ref[k];
        ctrl->last_ref[3 + k] = 0;
        ctrl->last_ref[6 + k] = 0;
    }
    ctrl->prev_yaw = setpoint && isfinite(setpoint->yaw) ? setpoint->yaw
                     : state && isfinite(state->euler[2]) ? state->euler[2] : 0;
    safe_command(ctrl, &ctrl->held);
}

void quadsym_reset_integrator(quadsym_controller_t *ctrl, unsigned axes) {
    int k;
    if (!quadsym_initialized(ctrl)) return;
    for (k = 0; k < 3; ++k) {
        if (axes & (1u << k)) ctrl->integ[k] = integrator_start(ctrl, k, ctrl->last_ref[k] - ctrl->last_meas[k]);
    }
}

int quadsym_get_integrator(const quadsym_controller_t *ctrl, quadsym_real out[3]) {
    if (!quadsym_initialized(ctrl) || !out) return -1;
    memcpy(out, ctrl->integ, sizeof ctrl->integ);
    return 0;
}

uint32_t quadsym_outer_step_dt(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                               const quadsym_setpoint_t *setpoint, quadsym_real dt, int armed,
                               quadsym_attitude_command_t *command) {
    quadsym_real meas[6], ref[9], cmd[5], integ_next[3], prev_next[3], status = 0, armed_r = armed ? 1 : 0, psi_d;
    const quadsym_real *arg[QUADSYM_OUTER_SZ_ARG];
    quadsym_real *res[QUADSYM_OUTER_SZ_RES];
    casadi_int iw[QUADSYM_OUTER_SZ_IW];
    quadsym_real w[QUADSYM_OUTER_SZ_W];
    uint32_t flags = 0;
    int k;
    if (!quadsym_initialized(ctrl) || !command) {
        if (command) {
            memset(command, 0, sizeof *command);
            command->status = QUADSYM_STATUS_NOT_INITIALIZED;
        }
        return QUADSYM_STATUS_NOT_INITIALIZED;
    }
    if (!(dt > 0 && dt <= QUADSYM_DT_MAX)) {
        safe_command(ctrl, command);
        command->status = QUADSYM_STATUS_BAD_DT;
        ctrl->held = *command;
        return command->status;
    }
    if (!state || !all_finite(state->position, 3) || !all_finite(state->velocity, 3)) {
        safe_command(ctrl, command);
        command->status = QUADSYM_STATUS_BAD_STATE;
        ctrl->held = *command;
        return command->status;
    }
    for (k = 0; k < 3; ++k) {
        meas[k] = state->position[k];
        meas[3 + k] = state->velocity[k];
    }
    if (!setpoint || !all_finite(setpoint->position, 3) || !all_finite(setpoint->velocity, 3) ||
        !all_finite(setpoint->acceleration, 3) || !isfinite(setpoint->yaw)) {
        flags |= QUADSYM_STATUS_BAD_SETPOINT; /* hold the last valid position and yaw, at rest */
        for (k = 0; k < 3; ++k) {
            ref[k] = ctrl->prev_ref[k];
            ref[3 + k] = 0;
            ref[6 + k] = 0;
        }
        psi_d = ctrl->prev_yaw;
    } else {
        for (k = 0; k < 3; ++k) {
            ref[k] = setpoint->position[k];
            ref[3 + k] = setpoint->velocity[k];
            ref[6 + k] = setpoint->acceleration[k];
        }
        psi_d = setpoint->yaw;
    }
    arg[0] = meas;
    arg[1] = ref;
    arg[2] = ctrl->integ;
    arg[3] = ctrl->prev_ref;
    arg[4] = &armed_r;
    arg[5] = ctrl->params.outer;
    arg[6] = &dt;
    arg[7] = &psi_d;
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = &status;
    res[3] = prev_next;
    quadsym_outer(arg, res, iw, w, 0);
    if (!all_finite(cmd, 5) || !all_finite(integ_next, 3)) {
        safe_command(ctrl, command);
        command->status = flags | QUADSYM_STATUS_BAD_OUTPUT;
        ctrl->held = *command;
        return command->status;
    }
    flags |= (uint32_t)(status + (quadsym_real)0.5);
    for (k = 0; k < 3; ++k) {
        ctrl->integ[k] = integ_next[k];
        /* the reference flown (prev_next): after a BAD_SETPOINT the held one, kept bit for bit */
        if (!(flags & QUADSYM_STATUS_BAD_SETPOINT)) ctrl->prev_ref[k] = ref[k];
    }
    memcpy(ctrl->last_meas, meas, sizeof meas);
    memcpy(ctrl->last_ref, ref, sizeof ref);
    ctrl->prev_yaw = psi_d;
    command->roll = cmd[0];
    command->pitch = cmd[1];
    command->yaw = cmd[2];
    command->thrust = cmd[3];
    command->vertical_accel = cmd[4];
    command->status = flags;
    ctrl->held = *command;
    return flags;
}

uint32_t quadsym_outer_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_setpoint_t *setpoint, int armed, quadsym_attitude_command_t *command) {
    const quadsym_real period = quadsym_initialized(ctrl) ? ctrl->params.outer[P_PERIOD] : 0;
    return quadsym_outer_step_dt(ctrl, state, setpoint, period, armed, command);
}

static quadsym_real clip(quadsym_real v, quadsym_real lo, quadsym_real hi) { return v < lo ? lo : v > hi ? hi : v; }

static void hover_rotors(const quadsym_controller_t *ctrl, int armed, quadsym_real rotor_speed[4]) {
    int k;
    for (k = 0; k < 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0; /* hover speed */
}

uint32_t quadsym_inner_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_attitude_command_t *command, int armed, quadsym_real rotor_speed[4]) {
    quadsym_real cmd[5], att_next[3], armed_r = armed ? 1 : 0, tilt, thrust;
    const quadsym_real *arg[QUADSYM_INNER_SZ_ARG];
    quadsym_real *res[QUADSYM_INNER_SZ_RES];
    casadi_int iw[QUADSYM_INNER_SZ_IW];
    quadsym_real w[QUADSYM_INNER_SZ_W];
    uint32_t flags = QUADSYM_STATUS_OK;
    int k;
    if (!rotor_speed) return QUADSYM_STATUS_NOT_INITIALIZED;
    if (!quadsym_initialized(ctrl)) {
        for (k = 0; k < 4; ++k) rotor_speed[k] = 0;
        return QUADSYM_STATUS_NOT_INITIALIZED;
    }
    if (!state || !all_finite(state->euler, 3) || !all_finite(state->body_rates, 3)) {
        hover_rotors(ctrl, armed, rotor_speed);
        return QUADSYM_STATUS_BAD_STATE;
    }
    if (command) {
        cmd[0] = command->roll;
        cmd[1] = command->pitch;
        cmd[2] = command->yaw;
        cmd[3] = command->thrust;
        cmd[4] = command->vertical_accel;
    }
    if (!command || !all_finite(cmd, 5)) { /* NULL: refused, never a command taken from memory */
        hover_rotors(ctrl, armed, rotor_speed);
        return QUADSYM_STATUS_BAD_COMMAND;
    }
    /* the outer limits again, whoever made the command: within them this changes nothing */
    tilt = ctrl->params.outer[P_TILT];
    for (k = 0; k < 2; ++k) {
        const quadsym_real clipped = clip(cmd[k], -tilt, tilt);
        if (clipped != cmd[k]) flags |= QUADSYM_STATUS_COMMAND_LIMITED;
        cmd[k] = clipped;
    }
    thrust = clip(cmd[3], ctrl->params.outer[P_THRUST_MIN], ctrl->params.outer[P_THRUST_MAX]);
    if (thrust != cmd[3]) {
        flags |= QUADSYM_STATUS_COMMAND_LIMITED;
        cmd[4] += (thrust - cmd[3]) / ctrl->params.outer[P_M];
        cmd[3] = thrust;
    }
    arg[0] = state->euler;
    arg[1] = state->body_rates;
    arg[2] = ctrl->att_int;
    arg[3] = cmd;
    arg[4] = &armed_r;
    arg[5] = ctrl->params.inner;
    res[0] = rotor_speed;
    res[1] = att_next;
    quadsym_inner(arg, res, iw, w, 0);
    if (!all_finite(rotor_speed, 4) || !all_finite(att_next, 3)) {
        hover_rotors(ctrl, armed, rotor_speed);
        return QUADSYM_STATUS_BAD_OUTPUT;
    }
    for (k = 0; k < 3; ++k) ctrl->att_int[k] = att_next[k];
    return flags;
}
""")

SIL_C = Template("""\
/* Software in the loop: the exported controller flying the exported vehicle model (quadsym_plant).
 * Its own translation unit with quadsym_plant.c: a firmware build links neither. */
#include <string.h>
#include "quadsym_sil.h"
#include "quadsym_plant.h"

static void plant_step(quadsym_real x[QUADSYM_STATE_SIZE], const quadsym_real omega[4]) {
    quadsym_real next[QUADSYM_STATE_SIZE];
    const quadsym_real *arg[QUADSYM_PLANT_SZ_ARG];
    quadsym_real *res[QUADSYM_PLANT_SZ_RES];
    casadi_int iw[QUADSYM_PLANT_SZ_IW];
    quadsym_real w[QUADSYM_PLANT_SZ_W];
    arg[0] = x;
    arg[1] = omega;
    res[0] = next;
    quadsym_plant(arg, res, iw, w, 0);
    memcpy(x, next, sizeof next);
}

uint32_t quadsym_sil_run(quadsym_controller_t *ctrl, quadsym_real x[QUADSYM_STATE_SIZE], const quadsym_real *refs,
                         const quadsym_real *armed, int periods, quadsym_real *states) {
    uint32_t flags = 0;
    int k, j, n;
    if (!ctrl || !x || !refs || periods < 0) return QUADSYM_STATUS_NOT_INITIALIZED;
    for (k = 0; k < periods; ++k) {
        quadsym_state_t state;
        quadsym_setpoint_t setpoint;
        quadsym_attitude_command_t command;
        quadsym_real omega[4];
        int on = armed ? armed[k] > (quadsym_real)0.5 : 1;
        for (j = 0; j < 3; ++j) {
            state.position[j] = x[j];
            state.velocity[j] = x[3 + j];
            state.euler[j] = x[6 + j];
            state.body_rates[j] = x[9 + j];
            setpoint.position[j] = refs[9 * k + j];
            setpoint.velocity[j] = refs[9 * k + 3 + j];
            setpoint.acceleration[j] = refs[9 * k + 6 + j];
        }
        setpoint.yaw = 0;
        flags |= quadsym_outer_step(ctrl, &state, &setpoint, on, &command);
        for (n = 0; n < QUADSYM_INNER_STEPS; ++n) {
            for (j = 0; j < 3; ++j) {
                state.euler[j] = x[6 + j];
                state.body_rates[j] = x[9 + j];
            }
            flags |= quadsym_inner_step(ctrl, &state, &command, on, omega);
            plant_step(x, omega);
        }
        if (states) memcpy(states + QUADSYM_STATE_SIZE * k, x, QUADSYM_STATE_SIZE * sizeof(quadsym_real));
    }
    return flags;
}
""")

SIL_H = Template("""\
/* Software in the loop (quadsym_sil.c, quadsym_plant.c): not part of a firmware build. */
#ifndef QUADSYM_SIL_H
#define QUADSYM_SIL_H

#include "quadsym_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Fly `periods` outer periods of the exported vehicle model from plant state x[16]
 * (position, velocity, euler, body rates, rotor speeds), reading refs[9*k..] (position, velocity,
 * acceleration; yaw 0) and armed[k]; writes the plant state after each period to states[16*k..]. */
uint32_t quadsym_sil_run(quadsym_controller_t *ctrl, quadsym_real x[QUADSYM_STATE_SIZE], const quadsym_real *refs,
                         const quadsym_real *armed, int periods, quadsym_real *states);

#ifdef __cplusplus
}
#endif
#endif
""")


SIL_MAIN_C = Template("""\
/* quadsym_sil: fly a reference from a CSV file with the exported controller and vehicle model.
 * usage: quadsym_sil reference.csv out.csv
 * reference.csv: one row per outer period (the first row may be a header): x,y,z,vx,vy,vz,ax,ay,az (SI).
 * out.csv: t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,omega1..omega4 after each period.
 * The vehicle starts hovering at the first reference point. Static buffers: at most QUADSYM_SIL_MAX rows. */
#include <stdio.h>
#include <string.h>
#include "quadsym_sil.h"

#ifndef QUADSYM_SIL_MAX
#define QUADSYM_SIL_MAX 200000
#endif

static quadsym_real refs[9 * QUADSYM_SIL_MAX];
static quadsym_controller_t ctrl;

int main(int argc, char **argv) {
    FILE *in, *out;
    char line[1024];
    int rows = 0, k, j;
    quadsym_real x[QUADSYM_STATE_SIZE];
    quadsym_state_t state;
    quadsym_setpoint_t setpoint;
    const quadsym_real period = (quadsym_real)$period;
    if (argc != 3) {
        fprintf(stderr, "usage: %s reference.csv out.csv\\n", argv[0]);
        return 2;
    }
    in = fopen(argv[1], "r");
    if (!in) {
        fprintf(stderr, "quadsym_sil: cannot open %s\\n", argv[1]);
        return 2;
    }
    while (rows < QUADSYM_SIL_MAX && fgets(line, sizeof line, in)) {
        double v[9];
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6],
                   &v[7], &v[8]) != 9) {
            continue; /* header or blank line */
        }
        for (j = 0; j < 9; ++j) refs[9 * rows + j] = (quadsym_real)v[j];
        ++rows;
    }
    fclose(in);
    if (rows == 0) {
        fprintf(stderr, "quadsym_sil: no reference rows in %s\\n", argv[1]);
        return 2;
    }
    if (quadsym_init(&ctrl, NULL) != 0) {
        fprintf(stderr, "quadsym_sil: invalid default parameters\\n");
        return 1;
    }
    memset(x, 0, sizeof x);
    for (j = 0; j < 3; ++j) x[j] = refs[j];
    for (j = 12; j < 16; ++j) x[j] = (quadsym_real)$omega_h;
    memset(&state, 0, sizeof state);
    memset(&setpoint, 0, sizeof setpoint);
    for (j = 0; j < 3; ++j) {
        state.position[j] = x[j];
        setpoint.position[j] = refs[j];
        setpoint.velocity[j] = refs[3 + j];     /* the whole first sample: no spurious first jump */
        setpoint.acceleration[j] = refs[6 + j];
    }
    quadsym_reset(&ctrl, &state, &setpoint);
    out = fopen(argv[2], "w");
    if (!out) {
        fprintf(stderr, "quadsym_sil: cannot write %s\\n", argv[2]);
        return 2;
    }
    fprintf(out, "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,omega1,omega2,omega3,omega4\\n");
    for (k = 0; k < rows; ++k) {
        quadsym_sil_run(&ctrl, x, refs + 9 * k, NULL, 1, NULL);
        fprintf(out, "%.17g", (double)(period * (quadsym_real)(k + 1)));
        for (j = 0; j < QUADSYM_STATE_SIZE; ++j) fprintf(out, ",%.17g", (double)x[j]);
        fprintf(out, "\\n");
    }
    fclose(out);
    return 0;
}
""")

MAKEFILE = Template("""\
# Builds the quadsym controller as a static library (firmware: the controller alone), the SIL
# library (the vehicle model) and the SIL executable. No dependency but libm.
CC ?= cc
CFLAGS ?= -O2 -std=c99 -Wall -Wextra -Wpedantic -Werror
SOURCES = quadsym_generated.c quadsym_controller.c
SIL_SOURCES = quadsym_plant.c quadsym_sil.c

.PHONY: all clean
all: libquadsym.a libquadsym_sil.a quadsym_sil

libquadsym.a: $$(SOURCES:.c=.o)
\t$$(AR) rcs $$@ $$^

libquadsym_sil.a: $$(SIL_SOURCES:.c=.o)
\t$$(AR) rcs $$@ $$^

%.o: %.c quadsym_config.h quadsym_controller.h quadsym_generated.h quadsym_plant.h quadsym_sil.h
\t$$(CC) $$(CFLAGS) -c $$< -o $$@

quadsym_sil: sil_main.c libquadsym_sil.a libquadsym.a
\t$$(CC) $$(CFLAGS) sil_main.c libquadsym_sil.a libquadsym.a -lm -o $$@

clean:
\trm -f *.o *.su libquadsym.a libquadsym_sil.a quadsym_sil
""")

CMAKELISTS = Template("""\
cmake_minimum_required(VERSION 3.10)
project(quadsym_controller C)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
add_library(quadsym STATIC quadsym_generated.c quadsym_controller.c)
target_include_directories(quadsym PUBLIC $${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(quadsym PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(quadsym PUBLIC m)
add_library(quadsym_sil_model STATIC quadsym_plant.c quadsym_sil.c)
target_compile_options(quadsym_sil_model PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(quadsym_sil_model PUBLIC quadsym)
add_executable(quadsym_sil sil_main.c)
target_compile_options(quadsym_sil PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(quadsym_sil quadsym_sil_model)
""")

README = Template("""\
# quadsym controller export: design $design_md, law `$law`, $precision precision

Generated by `quadsym export-c` (quadsym $version) from Kartal et al., "Backstepping approach for design
of PID controller with guaranteed performance for micro-air UAV", Control Theory and Technology
18(1):4-18, 2020, with the corrections recorded in quadsym's ERRATA.md.

The $attitude_loop.

## Files

| file | what |
|---|---|
| `quadsym_controller.h` | the API: structs (state, setpoint, command, params, controller memory), `init`, `set_params`, `reset`, steps |
| `quadsym_controller.c` | the API's implementation: input checks, safe outputs, memory |
| `quadsym_generated.c/.h` | CasADi-generated laws: `quadsym_outer`, `quadsym_inner`, `quadsym_bumpless` (private header) |
| `quadsym_config.h` | precision, law, parameter counts |
| `quadsym_plant.c/.h` | CasADi-generated vehicle model `quadsym_plant` (SIL only) |
| `quadsym_sil.c/.h`, `sil_main.c` | software in the loop: the controller flying the vehicle model, CSV in and out |
| `Makefile`, `CMakeLists.txt` | build `libquadsym.a` (firmware: the controller alone), `libquadsym_sil.a` and `quadsym_sil` |
| `reference_figure8.csv` | the paper's figure-8 (period 4 pi s, 0.75 m), sampled at $rate Hz |

Build: `make` (or `cmake -S . -B build && cmake --build build`). Run the SIL:
`./quadsym_sil reference_figure8.csv flight.csv`.

## Use

```c
#include "quadsym_controller.h"

static quadsym_controller_t ctrl;            /* static memory: no malloc anywhere */

void setup(const quadsym_state_t *s, const quadsym_setpoint_t *sp) {
    quadsym_init(&ctrl, NULL);               /* NULL: this design's gains; or pass your own params */
    quadsym_reset(&ctrl, s, sp);             /* integrators so that the PID equals the backstepping law */
}

void position_loop(const quadsym_state_t *s, const quadsym_setpoint_t *sp, quadsym_real dt, quadsym_attitude_command_t *cmd) {
    uint32_t status = quadsym_outer_step_dt(&ctrl, s, sp, dt, 1, cmd);  /* dt: s since the last call */
    (void)status;                                                       /* check status bits */
}

int retune(const quadsym_params_t *p) {
    return quadsym_set_params(&ctrl, p);     /* validated; -1 leaves ctrl untouched; bumpless */
}

void attitude_loop_${inner_rate_int}_hz(const quadsym_state_t *s, const quadsym_attitude_command_t *cmd, quadsym_real omega[4]) {
    quadsym_inner_step(&ctrl, s, cmd, 1, omega);  /* rotor speeds in rad/s */
}
```

A flight stack with its own attitude controller (Crazyflie, PX4) uses only `quadsym_outer_step_dt` and
sends roll, pitch, yaw and thrust to its attitude loop, as the paper did with the AR.Drone. It links
`libquadsym.a` alone: the vehicle model is in `libquadsym_sil.a`. `quadsym_outer_step` is the same
step at the nominal period ($period s); at any other rate pass the real dt.

Several exports link into one binary when each has its own prefix (`quadsym export-c --prefix NAME`
renames every symbol, macro and file from `quadsym_` to `NAME_`).

## Code size and stack (measured by the export's build)

$footprint

## Conventions and units

Earth frame with z up; body z along the thrust; Euler angles roll phi, pitch theta, yaw psi in the 3-2-1
sequence; rotors in a + layout: 1 front (+x), 2 right (-y), 3 back (-x), 4 left (+y), 1 and 3 turning
clockwise seen from above. SI units throughout (m, m/s, rad, rad/s, N). The yaw of the setpoint is
commanded as given, and the tilt is rotated by it. Mappings to PX4 (NED/FRD), Crazyflie (degrees,
PWM) and RotorPy/scipy quaternions: `docs/conventions.md` in the quadsym repository.

## Gains: baked in and at run time

The library carries this design's values (`quadsym_params_default`) and takes a `quadsym_params_t` at
`quadsym_init`, so a vehicle can be retuned without regenerating code (run `quadsym gains --json` for
new values). A running controller is retuned with `quadsym_set_params`: it checks every value first
(`quadsym_check_params` names the first bad index; $rules_doc) and leaves the controller untouched
if one is bad; on success the integrators are set so that the command does not jump. Write
`ctrl.params` directly and the checksum stops the controller (`NOT_INITIALIZED`). Outer parameter vector: $outer_layout. Inner: $inner_layout.

## Safety

- Tilt: roll and pitch commands are clipped to $tilt rad (the paper's Assumption 3); then the thrust is the
  one that keeps the vertical force the law asked for, f_z / (cos roll cos pitch) (altitude before horizontal
  demand). A clipped axis' integrator integrates only what moves its command off the limit (one-sided
  conditional integration: no wind-up, and it unwinds).
- Thrust: clipped to [$thrust_min, $thrust_max] N, the altitude integrator one-sided in the same way (and at
  the exact law's f_z floor). A demand of f_z <= 0 gives the minimum thrust, never NaN.
- The outer integrator's force is bounded by the limits (m g tan(tilt) horizontally, thrust_min - m g to
  thrust_max - m g vertically) and holds on the ground (z <= 1 cm, thrust not above the weight; z may still
  integrate up).
- Setpoint envelope (`max_speed`, `max_accel`, `max_distance` from the vehicle, run-time parameters): a setpoint
  outside it, or with NaN/Inf, is not flown: the last valid position is held, at rest
  (`QUADSYM_STATUS_BAD_SETPOINT`).
- Attitude integrators are clamped to +-$att_limit rad s; disarmed (`armed` = 0), all integrators hold and the
  rotors get 0.
- NaN or Inf in the state: the outer step returns a level hover command and `QUADSYM_STATUS_BAD_STATE`, the
  inner step hover speed on all rotors; nothing in memory changes.

## Precision

$precision_note
""")
