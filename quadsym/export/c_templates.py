"""Hand-written C around the generated code: the controller API, the SIL runner, build files.

``string.Template`` texts; ``quadsym.export.c_export`` fills in ``$``-placeholders.
"""

from string import Template

__all__ = ["CONFIG_H", "CONTROLLER_H", "CONTROLLER_C", "SIL_C", "SIL_MAIN_C", "MAKEFILE", "CMAKELISTS", "README"]

CONFIG_H = Template("""\
/* quadsym export configuration (generated; do not edit). Design: $design, law: $law, precision: $precision. */
#ifndef QUADSYM_CONFIG_H
#define QUADSYM_CONFIG_H

typedef $real quadsym_real;
#define casadi_real quadsym_real
#define casadi_int long long int
#define QUADSYM_LAW_$LAW 1
#define QUADSYM_PRECISION_$PRECISION 1

/* work memory of the generated functions (largest over them) */
#define QUADSYM_SZ_ARG $sz_arg
#define QUADSYM_SZ_RES $sz_res
#define QUADSYM_SZ_IW $sz_iw
#define QUADSYM_SZ_W $sz_w

#define QUADSYM_N_OUTER_PARAMS $n_outer
#define QUADSYM_N_INNER_PARAMS $n_inner
#define QUADSYM_INNER_STEPS $inner_steps   /* inner steps per outer step */
#define QUADSYM_STATE_SIZE 16

#endif
""")

CONTROLLER_H = Template("""\
/*
 * quadsym controller: the backstepping-designed position controller of Kartal et al. (2020),
 * exported by quadsym for design "$design" (law: $law, precision: $precision).
 *
 * Two loops, as in a flight stack:
 *   quadsym_outer_step() at $rate Hz: position/velocity -> attitude and thrust setpoint (held between calls)
 *   quadsym_inner_step() at $inner_rate Hz: attitude -> four rotor speeds
 * Static memory only (no malloc), re-entrant: every quadsym_controller_t owns all its memory,
 * so several controllers can run in parallel threads. Frames: Earth z up; body z along the thrust;
 * Euler angles roll-pitch-yaw (3-2-1). Units in every field's comment.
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
#define QUADSYM_STATUS_TILT_X_LIMITED  0x001u /* pitch command clipped to the tilt limit; x integrator held */
#define QUADSYM_STATUS_TILT_Y_LIMITED  0x002u /* roll command clipped; y integrator held */
#define QUADSYM_STATUS_THRUST_LIMITED  0x004u /* thrust clipped to [thrust_min, thrust_max]; z integrator held */
#define QUADSYM_STATUS_FZ_FLOOR        0x008u /* backstepping: f_z below its floor, raised (never NaN) */
#define QUADSYM_STATUS_BAD_STATE       0x100u /* NaN/Inf in the state: safe output, memory unchanged */
#define QUADSYM_STATUS_BAD_SETPOINT    0x200u /* NaN/Inf in the setpoint, or outside the envelope (speed,
                                                     acceleration, distance from the vehicle): the last valid
                                                     position is held */
#define QUADSYM_STATUS_BAD_COMMAND     0x400u /* NaN/Inf attitude command given to the inner loop */
#define QUADSYM_STATUS_NOT_INITIALIZED 0x800u /* quadsym_init() not called or failed */
#define QUADSYM_STATUS_BAD_OUTPUT      0x1000u /* the law produced a non-finite value: safe output */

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
} quadsym_setpoint_t;

typedef struct {
    quadsym_real roll;           /* rad, phi_d */
    quadsym_real pitch;          /* rad, theta_d */
    quadsym_real yaw;            /* rad, psi_d (0: the paper's choice) */
    quadsym_real thrust;         /* N, mu_d */
    quadsym_real vertical_accel; /* m/s^2, w_d_dot of (20)/(25) */
    uint32_t status;             /* QUADSYM_STATUS_* of the outer step that made it */
} quadsym_attitude_command_t;

/* Gains and limits, passed at run time (so firmware can retune without regenerating);
 * quadsym_params_default() fills in the exported design's values (also baked into the library). */
typedef struct {
    quadsym_real outer[QUADSYM_N_OUTER_PARAMS]; /* $outer_layout */
    quadsym_real inner[QUADSYM_N_INNER_PARAMS]; /* $inner_layout */
} quadsym_params_t;

typedef struct {
    quadsym_params_t params;
    quadsym_real integ[3];    /* outer integrator: $integ_doc */
    quadsym_real prev_ref[3]; /* m, last valid reference position (for jump compensation and fallback) */
    quadsym_real att_int[3];  /* rad s, attitude integrators */
    quadsym_attitude_command_t held; /* the command held between outer steps */
    int initialized;
    /* work memory of the generated code (sizes from the generated *_work functions) */
    const casadi_real *arg[QUADSYM_SZ_ARG];
    casadi_real *res[QUADSYM_SZ_RES];
    casadi_int iw[QUADSYM_SZ_IW > 0 ? QUADSYM_SZ_IW : 1];
    casadi_real w[QUADSYM_SZ_W > 0 ? QUADSYM_SZ_W : 1];
} quadsym_controller_t;

/* The exported design's gains and limits. */
void quadsym_params_default(quadsym_params_t *params);

/* Initialise with params (NULL: the defaults). Returns 0, or -1 if a parameter is not finite or a
 * gain/limit is not positive (the controller is then unusable and its steps report NOT_INITIALIZED). */
int quadsym_init(quadsym_controller_t *ctrl, const quadsym_params_t *params);

/* Start (or restart) from a state and setpoint: integrators set so that the PID equals the
 * backstepping law (sigma = -e(0)/lambda), attitude integrators 0, the held command level at hover. */
void quadsym_reset(quadsym_controller_t *ctrl, const quadsym_state_t *state, const quadsym_setpoint_t *setpoint);

/* Outer position step, at the controller rate. armed = 0 holds the integrators. */
uint32_t quadsym_outer_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_setpoint_t *setpoint, int armed, quadsym_attitude_command_t *command);

/* Inner attitude step and mixer, at the inner rate: rotor speeds in rad/s, within [0, max]. */
uint32_t quadsym_inner_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_attitude_command_t *command, int armed, quadsym_real rotor_speed[4]);

/* Software in the loop: fly `periods` outer periods of the exported vehicle model from plant state x[16]
 * (position, velocity, euler, body rates, rotor speeds), reading refs[9*k..] (position, velocity,
 * acceleration) and armed[k]; writes the plant state after each period to states[16*k..]. */
uint32_t quadsym_sil_run(quadsym_controller_t *ctrl, quadsym_real x[QUADSYM_STATE_SIZE], const quadsym_real *refs,
                         const quadsym_real *armed, int periods, quadsym_real *states);

/* sizeof(quadsym_controller_t), for bindings that allocate it themselves */
unsigned long quadsym_controller_size(void);

#ifdef __cplusplus
}
#endif
#endif
""")

CONTROLLER_C = Template("""\
/* quadsym controller API around the generated code (design "$design", law $law). */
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
#define P_PERIOD $period_index
#define I_OMEGA_H $omega_h_index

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

static void safe_command(const quadsym_controller_t *ctrl, quadsym_attitude_command_t *command) {
    command->roll = 0;
    command->pitch = 0;
    command->yaw = 0;
    command->thrust = ctrl->params.outer[P_M] * ctrl->params.outer[P_G]; /* hover thrust, level */
    command->vertical_accel = 0;
}

int quadsym_init(quadsym_controller_t *ctrl, const quadsym_params_t *params) {
    int k;
    if (!ctrl) return -1;
    memset(ctrl, 0, sizeof *ctrl);
    if (params) {
        ctrl->params = *params;
    } else {
        quadsym_params_default(&ctrl->params);
    }
    if (!all_finite(ctrl->params.outer, QUADSYM_N_OUTER_PARAMS) ||
        !all_finite(ctrl->params.inner, QUADSYM_N_INNER_PARAMS)) {
        return -1;
    }
    for (k = 0; k < QUADSYM_N_OUTER_PARAMS; ++k) {
        if (!(ctrl->params.outer[k] > 0)) return -1; /* every gain and limit is positive */
    }
    for (k = 0; k < QUADSYM_N_INNER_PARAMS; ++k) {
        if (!(ctrl->params.inner[k] > 0)) return -1;
    }
    ctrl->initialized = 1;
    safe_command(ctrl, &ctrl->held);
    return 0;
}

void quadsym_reset(quadsym_controller_t *ctrl, const quadsym_state_t *state, const quadsym_setpoint_t *setpoint) {
    int k;
    if (!ctrl || !ctrl->initialized) return;
    for (k = 0; k < 3; ++k) {
        const int setpoint_ok = setpoint && isfinite(setpoint->position[k]);
        const int state_ok = state && isfinite(state->position[k]);
        quadsym_real e0 = 0;
        if (setpoint_ok && state_ok) {
            e0 = setpoint->position[k] - state->position[k];
        }
#ifdef QUADSYM_LAW_PID
        ctrl->integ[k] = -e0 / ctrl->params.outer[P_LAM + k]; /* sigma(0) = -e(0)/lambda */
        if (!isfinite(ctrl->integ[k])) ctrl->integ[k] = 0;    /* e0 finite but huge: overflow */
#else
        (void)e0;
        ctrl->integ[k] = 0; /* rho(0) = 0 */
#endif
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
    }
    safe_command(ctrl, &ctrl->held);
}

uint32_t quadsym_outer_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_setpoint_t *setpoint, int armed, quadsym_attitude_command_t *command) {
    quadsym_real meas[6], ref[9], cmd[5], integ_next[3], prev_next[3], status = 0, armed_r = armed ? 1 : 0;
    uint32_t flags = 0;
    int k;
    if (!ctrl || !ctrl->initialized || !command) {
        if (command) {
            memset(command, 0, sizeof *command);
            command->status = QUADSYM_STATUS_NOT_INITIALIZED;
        }
        return QUADSYM_STATUS_NOT_INITIALIZED;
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
        !all_finite(setpoint->acceleration, 3)) {
        flags |= QUADSYM_STATUS_BAD_SETPOINT; /* hold the last valid position, at rest */
        for (k = 0; k < 3; ++k) {
            ref[k] = ctrl->prev_ref[k];
            ref[3 + k] = 0;
            ref[6 + k] = 0;
        }
    } else {
        for (k = 0; k < 3; ++k) {
            ref[k] = setpoint->position[k];
            ref[3 + k] = setpoint->velocity[k];
            ref[6 + k] = setpoint->acceleration[k];
        }
    }
    ctrl->arg[0] = meas;
    ctrl->arg[1] = ref;
    ctrl->arg[2] = ctrl->integ;
    ctrl->arg[3] = ctrl->prev_ref;
    ctrl->arg[4] = &armed_r;
    ctrl->arg[5] = ctrl->params.outer;
    ctrl->res[0] = cmd;
    ctrl->res[1] = integ_next;
    ctrl->res[2] = &status;
    ctrl->res[3] = prev_next;
    quadsym_outer(ctrl->arg, ctrl->res, ctrl->iw, ctrl->w, 0);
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
    command->roll = cmd[0];
    command->pitch = cmd[1];
    command->yaw = cmd[2];
    command->thrust = cmd[3];
    command->vertical_accel = cmd[4];
    command->status = flags;
    ctrl->held = *command;
    return flags;
}

uint32_t quadsym_inner_step(quadsym_controller_t *ctrl, const quadsym_state_t *state,
                            const quadsym_attitude_command_t *command, int armed, quadsym_real rotor_speed[4]) {
    quadsym_real cmd[5], att_next[3], armed_r = armed ? 1 : 0;
    int k;
    if (!rotor_speed) return QUADSYM_STATUS_NOT_INITIALIZED;
    if (!ctrl || !ctrl->initialized) {
        for (k = 0; k < 4; ++k) rotor_speed[k] = 0;
        return QUADSYM_STATUS_NOT_INITIALIZED;
    }
    if (!state || !all_finite(state->euler, 3) || !all_finite(state->body_rates, 3)) {
        for (k = 0; k < 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0; /* hover speed */
        return QUADSYM_STATUS_BAD_STATE;
    }
    if (!command) command = &ctrl->held;
    cmd[0] = command->roll;
    cmd[1] = command->pitch;
    cmd[2] = command->yaw;
    cmd[3] = command->thrust;
    cmd[4] = command->vertical_accel;
    if (!all_finite(cmd, 5)) {
        for (k = 0; k < 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0;
        return QUADSYM_STATUS_BAD_COMMAND;
    }
    ctrl->arg[0] = state->euler;
    ctrl->arg[1] = state->body_rates;
    ctrl->arg[2] = ctrl->att_int;
    ctrl->arg[3] = cmd;
    ctrl->arg[4] = &armed_r;
    ctrl->arg[5] = ctrl->params.inner;
    ctrl->res[0] = rotor_speed;
    ctrl->res[1] = att_next;
    quadsym_inner(ctrl->arg, ctrl->res, ctrl->iw, ctrl->w, 0);
    if (!all_finite(rotor_speed, 4) || !all_finite(att_next, 3)) {
        for (k = 0; k < 4; ++k) rotor_speed[k] = armed ? ctrl->params.inner[I_OMEGA_H] : 0;
        return QUADSYM_STATUS_BAD_OUTPUT;
    }
    for (k = 0; k < 3; ++k) ctrl->att_int[k] = att_next[k];
    return QUADSYM_STATUS_OK;
}
""")

SIL_C = Template("""\
/* Software in the loop: the exported controller flying the exported vehicle model (quadsym_plant). */
#include <string.h>
#include "quadsym_controller.h"
#include "quadsym_generated.h"

static void plant_step(quadsym_controller_t *ctrl, quadsym_real x[QUADSYM_STATE_SIZE], const quadsym_real omega[4]) {
    quadsym_real next[QUADSYM_STATE_SIZE];
    ctrl->arg[0] = x;
    ctrl->arg[1] = omega;
    ctrl->res[0] = next;
    quadsym_plant(ctrl->arg, ctrl->res, ctrl->iw, ctrl->w, 0);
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
            setpoint.position[j] = refs[9 * k + j];
            setpoint.velocity[j] = refs[9 * k + 3 + j];
            setpoint.acceleration[j] = refs[9 * k + 6 + j];
        }
        flags |= quadsym_outer_step(ctrl, &state, &setpoint, on, &command);
        for (n = 0; n < QUADSYM_INNER_STEPS; ++n) {
            for (j = 0; j < 3; ++j) {
                state.euler[j] = x[6 + j];
                state.body_rates[j] = x[9 + j];
            }
            flags |= quadsym_inner_step(ctrl, &state, &command, on, omega);
            plant_step(ctrl, x, omega);
        }
        if (states) memcpy(states + QUADSYM_STATE_SIZE * k, x, QUADSYM_STATE_SIZE * sizeof(quadsym_real));
    }
    return flags;
}
""")

SIL_MAIN_C = Template("""\
/* quadsym_sil: fly a reference from a CSV file with the exported controller and vehicle model.
 * usage: quadsym_sil reference.csv out.csv
 * reference.csv: one row per outer period (the first row may be a header): x,y,z,vx,vy,vz,ax,ay,az (SI).
 * out.csv: t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,omega1..omega4 after each period.
 * The vehicle starts hovering at the first reference point. Static buffers: at most QUADSYM_SIL_MAX rows. */
#include <stdio.h>
#include <string.h>
#include "quadsym_controller.h"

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
# Builds the quadsym controller as a static library and the SIL executable. No dependency but libm.
CC ?= cc
CFLAGS ?= -O2 -std=c99 -Wall -Wextra -Wpedantic -Werror
SOURCES = quadsym_generated.c quadsym_controller.c quadsym_sil.c

.PHONY: all clean
all: libquadsym.a quadsym_sil

libquadsym.a: $$(SOURCES:.c=.o)
\t$$(AR) rcs $$@ $$^

%.o: %.c quadsym_config.h quadsym_controller.h quadsym_generated.h
\t$$(CC) $$(CFLAGS) -c $$< -o $$@

quadsym_sil: sil_main.c libquadsym.a
\t$$(CC) $$(CFLAGS) sil_main.c libquadsym.a -lm -o $$@

clean:
\trm -f *.o libquadsym.a quadsym_sil
""")

CMAKELISTS = Template("""\
cmake_minimum_required(VERSION 3.10)
project(quadsym_controller C)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
add_library(quadsym STATIC quadsym_generated.c quadsym_controller.c quadsym_sil.c)
target_include_directories(quadsym PUBLIC $${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(quadsym PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(quadsym PUBLIC m)
add_executable(quadsym_sil sil_main.c)
target_compile_options(quadsym_sil PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(quadsym_sil quadsym)
""")

README = Template("""\
# quadsym controller export: design `$design`, law `$law`, $precision precision

Generated by `quadsym export-c` (quadsym $version) from Kartal et al., "Backstepping approach for design
of PID controller with guaranteed performance for micro-air UAV", Control Theory and Technology
18(1):4-18, 2020, with the corrections recorded in quadsym's ERRATA.md.

## Files

| file | what |
|---|---|
| `quadsym_controller.h` | the API: structs (state, setpoint, command, params, controller memory), `init`, `reset`, steps |
| `quadsym_controller.c` | the API's implementation: input checks, safe outputs, memory |
| `quadsym_generated.c/.h` | CasADi-generated laws: `quadsym_outer`, `quadsym_inner`, `quadsym_plant` |
| `quadsym_config.h` | precision, law, work-memory sizes |
| `quadsym_sil.c`, `sil_main.c` | software in the loop: the controller flying the vehicle model, CSV in and out |
| `Makefile`, `CMakeLists.txt` | build `libquadsym.a` and `quadsym_sil` |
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

void position_loop_${rate_int}_hz(const quadsym_state_t *s, const quadsym_setpoint_t *sp, quadsym_attitude_command_t *cmd) {
    uint32_t status = quadsym_outer_step(&ctrl, s, sp, 1, cmd);  /* check status bits */
    (void)status;
}

void attitude_loop_${inner_rate_int}_hz(const quadsym_state_t *s, const quadsym_attitude_command_t *cmd, quadsym_real omega[4]) {
    quadsym_inner_step(&ctrl, s, cmd, 1, omega);  /* rotor speeds in rad/s */
}
```

A flight stack with its own attitude controller (Crazyflie, PX4) uses only `quadsym_outer_step` and
sends roll, pitch, yaw and thrust to its attitude loop, as the paper did with the AR.Drone.

## Conventions and units

Earth frame with z up; body z along the thrust; Euler angles roll phi, pitch theta, yaw psi in the 3-2-1
sequence; rotors in a + layout: 1 front (+x), 2 right (-y), 3 back (-x), 4 left (+y), 1 and 3 turning
clockwise seen from above. SI units throughout (m, m/s, rad, rad/s, N). Yaw is commanded to 0.

## Gains: baked in and at run time

The library carries this design's values (`quadsym_params_default`) and takes a `quadsym_params_t` at
`quadsym_init`, so a vehicle can be retuned without regenerating code (run `quadsym gains --json` for
new values). Outer parameter vector: $outer_layout. Inner: $inner_layout.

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
