/*
 * ns per outer controller step: the generated quadsym_outer (backstepping, double) against the hand-written
 * C of the same law (handwritten_backstepping.c), same inputs, same binary, same run.
 *
 * usage: bench_harness PASSES REPEATS prm0 ... prm24
 *   prm: the outer parameter vector (quadsym.export.functions.outer_vector), OUTER_LAYOUT order.
 *        bench_harness sil REFERENCE.csv REPEATS
 *   the export's quadsym_sil_run over the whole reference, in process (no CSV I/O, no process start-up):
 *   median wall time and real-time factor.
 * Build: cc -O2 -std=c99 -Wall -Wextra -Wpedantic -Werror -I EXPORT bench_harness.c handwritten_backstepping.c
 *        EXPORT/quadsym_generated.c EXPORT/quadsym_controller.c EXPORT/quadsym_sil.c -lm
 *
 * N varied inputs are made once (deterministic LCG). First every implementation is checked against the
 * generated code on every input, and on a second set with 4x wider ranges that reaches the f_z floor and the
 * thrust clip (each output within 1e-12 relative to max(|a|, |b|, 1); exit 1 if not).
 * Then REPEATS times, alternating the order, each implementation runs PASSES passes over the N inputs;
 * the median ns/step is printed, and a last line "RESULT key=value ..." for benchmarks/bench_c_step.py.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "quadsym_controller.h"
#include "quadsym_generated.h"
#include "quadsym_sil.h"

#define N_INPUTS 4096
#define N_PRM 28
#define SIL_PERIOD_INDEX 24  /* period in OUTER_LAYOUT */
#define MAX_REPEATS 101
#define TOLERANCE 1e-12

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], double armed,
                      double psi_d, const double prm[28], double cmd[5], double integ_next[3], double *status);
void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3], double armed,
                                 const double prm[28], double cmd[5], double integ_next[3], double *status);

static double meas[N_INPUTS][6], ref[N_INPUTS][9], integ[N_INPUTS][3], prev_ref[N_INPUTS][3], armed[N_INPUTS];
static double prm[N_PRM];
static double zero_yaw = 0.0; /* psi_d input of quadsym_outer (the hand-written step is flown at yaw 0) */
static volatile double psi_input = 0.0; /* psi_d = 0, read at run time: the hand-written code computes its cos/sin */
static volatile double sink;

static unsigned long long lcg_state = 0x2545F4914F6CDD1DULL;

static double uniform(double half_width) { /* in [-half_width, half_width) */
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return half_width * (2.0 * (double)(lcg_state >> 11) / 9007199254740992.0 - 1.0);
}

/* the benchmark's inputs (spread 1): positions within +-2 m of the reference, velocities +-1 m/s,
 * accelerations +-3 m/s^2, integ +-0.5 m s; every 8th input disarmed. spread > 1 widens every range
 * (used only by the check, so that the f_z floor and the thrust clip are exercised too). */
static void make_inputs(double spread) {
    int i, k;
    lcg_state = 0x2545F4914F6CDD1DULL;
    for (i = 0; i < N_INPUTS; ++i) {
        for (k = 0; k < 3; ++k) {
            ref[i][k] = uniform(1.0) + (k == 2 ? 1.0 : 0.0);
            ref[i][3 + k] = uniform(spread * 1.0);
            ref[i][6 + k] = uniform(spread * 3.0);
            meas[i][k] = ref[i][k] + uniform(spread * 2.0);
            meas[i][3 + k] = uniform(spread * 1.0);
            integ[i][k] = uniform(spread * 0.5);
            prev_ref[i][k] = ref[i][k] - 0.01 * ref[i][3 + k];
        }
        armed[i] = (i % 8 == 7) ? 0.0 : 1.0;
    }
}

static double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void generated_one(int i, double cmd[5], double integ_next[3], double *status) {
    const casadi_real *arg[QUADSYM_SZ_ARG];
    casadi_real *res[QUADSYM_SZ_RES];
    casadi_int iw[QUADSYM_SZ_IW > 0 ? QUADSYM_SZ_IW : 1];
    casadi_real w[QUADSYM_SZ_W > 0 ? QUADSYM_SZ_W : 1];
    arg[0] = meas[i];
    arg[1] = ref[i];
    arg[2] = integ[i];
    arg[3] = prev_ref[i];
    arg[4] = &armed[i];
    arg[5] = prm;
    arg[6] = &prm[SIL_PERIOD_INDEX]; /* dt: the nominal period */
    arg[7] = &zero_yaw;
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = status;
    res[3] = 0; /* prev_ref_next: not needed here */
    quadsym_outer(arg, res, iw, w, 0);
}

/* one pass over the inputs; returns a checksum of the outputs */
static double pass_generated(void) {
    const casadi_real *arg[QUADSYM_SZ_ARG];
    casadi_real *res[QUADSYM_SZ_RES];
    casadi_int iw[QUADSYM_SZ_IW > 0 ? QUADSYM_SZ_IW : 1];
    casadi_real w[QUADSYM_SZ_W > 0 ? QUADSYM_SZ_W : 1];
    double cmd[5], integ_next[3], status, acc = 0.0;
    int i;
    arg[5] = prm;
    arg[6] = &prm[SIL_PERIOD_INDEX];
    arg[7] = &zero_yaw;
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = &status;
    res[3] = 0; /* prev_ref_next: not needed here */
    for (i = 0; i < N_INPUTS; ++i) {
        arg[0] = meas[i];
        arg[1] = ref[i];
        arg[2] = integ[i];
        arg[3] = prev_ref[i];
        arg[4] = &armed[i];
        quadsym_outer(arg, res, iw, w, 0);
        acc += cmd[0] + cmd[1] + cmd[3] + cmd[4] + integ_next[0] + integ_next[1] + integ_next[2] + status;
    }
    return acc;
}

static double pass_handwritten(void) {
    double cmd[5], integ_next[3], status, acc = 0.0;
    const double psi_d = psi_input;
    int i;
    for (i = 0; i < N_INPUTS; ++i) {
        handwritten_step(meas[i], ref[i], integ[i], armed[i], psi_d, prm, cmd, integ_next, &status);
        acc += cmd[0] + cmd[1] + cmd[3] + cmd[4] + integ_next[0] + integ_next[1] + integ_next[2] + status;
    }
    return acc;
}

static double pass_identities(void) {
    double cmd[5], integ_next[3], status, acc = 0.0;
    int i;
    for (i = 0; i < N_INPUTS; ++i) {
        handwritten_step_identities(meas[i], ref[i], integ[i], armed[i], prm, cmd, integ_next, &status);
        acc += cmd[0] + cmd[1] + cmd[3] + cmd[4] + integ_next[0] + integ_next[1] + integ_next[2] + status;
    }
    return acc;
}

static int differs(double a, double b) {
    double scale = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (scale < 1.0) scale = 1.0;
    return !(fabs(a - b) <= TOLERANCE * scale); /* NaN differs */
}

/* every output of every input against the generated code; counts of the limit branches taken */
static int check(const char *label) {
    static const char *names[9] = {"phi_d", "theta_d", "psi_d", "mu_d", "w_d_dot", "rho_x", "rho_y", "rho_z",
                                   "status"};
    int i, k, v, bad = 0, bits[4] = {0, 0, 0, 0};
    double worst[2] = {0.0, 0.0};
    for (i = 0; i < N_INPUTS; ++i) {
        double gen[9], hand[2][9];
        generated_one(i, gen, gen + 5, gen + 8);
        handwritten_step(meas[i], ref[i], integ[i], armed[i], psi_input, prm, hand[0], hand[0] + 5, hand[0] + 8);
        handwritten_step_identities(meas[i], ref[i], integ[i], armed[i], prm, hand[1], hand[1] + 5, hand[1] + 8);
        for (v = 0; v < 2; ++v) {
            for (k = 0; k < 9; ++k) {
                double scale = fabs(gen[k]) > 1.0 ? fabs(gen[k]) : 1.0;
                double d = fabs(gen[k] - hand[v][k]) / scale;
                if (d > worst[v]) worst[v] = d;
                if (differs(gen[k], hand[v][k])) {
                    if (bad < 10) {
                        fprintf(stderr, "mismatch (%s) at input %d, %s: generated %.17g, hand-written %.17g\n",
                                v ? "identities" : "straightforward", i, names[k], gen[k], hand[v][k]);
                    }
                    ++bad;
                }
            }
        }
        for (k = 0; k < 4; ++k) bits[k] += ((int)(gen[8] + 0.5) >> k) & 1;
    }
    printf("check (%s): %d inputs, hand-written vs generated within %g relative: %s "
           "(largest difference %.1e straightforward, %.1e identities)\n",
           label, N_INPUTS, TOLERANCE, bad ? "FAILED" : "ok", worst[0], worst[1]);
    printf("check (%s): tilt x clipped %d, tilt y clipped %d, thrust clipped %d, f_z floored %d, disarmed %d\n",
           label, bits[0], bits[1], bits[2], bits[3], N_INPUTS / 8);
    return bad;
}

static int compare_doubles(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, compare_doubles);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#define SIL_MAX_ROWS 20000
#define SIL_OMEGA_H_INDEX 13 /* omega_h in INNER_LAYOUT */

static double sil_refs[9 * SIL_MAX_ROWS], sil_states[QUADSYM_STATE_SIZE * SIL_MAX_ROWS];
static quadsym_controller_t sil_ctrl;

/* The export's SIL flight, in process: start as sil_main.c does (hovering at the first reference point),
 * then quadsym_sil_run over every row. */
static int sil_benchmark(const char *path, int repeats) {
    static double walls[MAX_REPEATS];
    char line[1024];
    int rows = 0, j, rep;
    FILE *in = fopen(path, "r");
    if (!in) {
        fprintf(stderr, "bench_harness: cannot open %s\n", path);
        return 2;
    }
    while (rows < SIL_MAX_ROWS && fgets(line, sizeof line, in)) {
        double v[9];
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6],
                   &v[7], &v[8]) != 9) {
            continue;
        }
        for (j = 0; j < 9; ++j) sil_refs[9 * rows + j] = v[j];
        ++rows;
    }
    fclose(in);
    if (rows == 0) {
        fprintf(stderr, "bench_harness: no reference rows in %s\n", path);
        return 2;
    }
    for (rep = 0; rep <= repeats; ++rep) { /* rep 0: warm-up */
        quadsym_state_t state;
        quadsym_setpoint_t setpoint;
        double x[QUADSYM_STATE_SIZE], start;
        uint32_t flags;
        if (quadsym_init(&sil_ctrl, NULL) != 0) {
            fprintf(stderr, "bench_harness: invalid default parameters\n");
            return 1;
        }
        memset(x, 0, sizeof x);
        memset(&state, 0, sizeof state);
        memset(&setpoint, 0, sizeof setpoint);
        for (j = 0; j < 3; ++j) state.position[j] = setpoint.position[j] = x[j] = sil_refs[j];
        for (j = 12; j < 16; ++j) x[j] = sil_ctrl.params.inner[SIL_OMEGA_H_INDEX];
        quadsym_reset(&sil_ctrl, &state, &setpoint);
        start = now_seconds();
        flags = quadsym_sil_run(&sil_ctrl, x, sil_refs, NULL, rows, sil_states);
        start = now_seconds() - start;
        if (flags & ~(uint32_t)0xFu) { /* anything but the limit bits */
            fprintf(stderr, "bench_harness: quadsym_sil_run status 0x%x\n", (unsigned)flags);
            return 1;
        }
        for (j = 0; j < QUADSYM_STATE_SIZE; ++j) {
            if (!isfinite(x[j])) {
                fprintf(stderr, "bench_harness: SIL state not finite\n");
                return 1;
            }
        }
        if (rep > 0) walls[rep - 1] = start;
    }
    sink = sil_states[QUADSYM_STATE_SIZE * rows - 1];
    {
        double wall = median(walls, repeats), sim = rows * sil_ctrl.params.outer[SIL_PERIOD_INDEX];
        printf("SIL in process: quadsym_sil_run, %d outer steps (%.2f s simulated): median %.3f ms over %d runs, "
               "real-time factor %.0f\n", rows, sim, 1e3 * wall, repeats, sim / wall);
        printf("RESULT sil_wall_s=%.6e sil_sim_s=%.6f sil_rtf=%.3f\n", wall, sim, sim / wall);
    }
    return 0;
}

typedef double (*pass_fn)(void);

static double time_passes(pass_fn fn, int passes) {
    double start, acc = 0.0;
    int p;
    start = now_seconds();
    for (p = 0; p < passes; ++p) acc += fn();
    start = now_seconds() - start;
    sink = acc;
    return 1e9 * start / ((double)passes * N_INPUTS);
}

int main(int argc, char **argv) {
    enum { N_IMPL = 3 };
    static const char *labels[N_IMPL] = {"generated quadsym_outer", "hand-written, straightforward (17)-(20)",
                                         "hand-written, cos(atan x) = 1/sqrt(1+x^2)"};
    static const pass_fn fns[N_IMPL] = {pass_generated, pass_handwritten, pass_identities};
    static double times[N_IMPL][MAX_REPEATS];
    double med[N_IMPL], lo[N_IMPL], hi[N_IMPL];
    int passes, repeats, k, j, rep;
    char *end;
    if (argc == 4 && strcmp(argv[1], "sil") == 0) {
        repeats = atoi(argv[3]);
        if (repeats < 1 || repeats > MAX_REPEATS) {
            fprintf(stderr, "bench_harness: 1 <= REPEATS <= %d\n", MAX_REPEATS);
            return 2;
        }
        return sil_benchmark(argv[2], repeats);
    }
    if (argc != 3 + N_PRM) {
        fprintf(stderr, "usage: %s PASSES REPEATS prm0 ... prm%d\n       %s sil REFERENCE.csv REPEATS\n", argv[0],
                N_PRM - 1, argv[0]);
        return 2;
    }
    passes = atoi(argv[1]);
    repeats = atoi(argv[2]);
    if (passes < 1 || repeats < 1 || repeats > MAX_REPEATS) {
        fprintf(stderr, "bench_harness: PASSES >= 1 and 1 <= REPEATS <= %d\n", MAX_REPEATS);
        return 2;
    }
    for (k = 0; k < N_PRM; ++k) {
        prm[k] = strtod(argv[3 + k], &end);
        if (*end != '\0' || end == argv[3 + k] || !isfinite(prm[k])) {
            fprintf(stderr, "bench_harness: parameter %d: not a number: %s\n", k, argv[3 + k]);
            return 2;
        }
    }
    make_inputs(4.0);
    if (check("4x wider ranges") != 0) return 1;
    make_inputs(1.0); /* the benchmark's inputs */
    if (check("benchmark inputs") != 0) return 1;
    for (k = 0; k < N_IMPL; ++k) sink = fns[k](); /* warm up */
    for (rep = 0; rep < repeats; ++rep) {
        for (j = 0; j < N_IMPL; ++j) {
            k = (rep % 2) ? N_IMPL - 1 - j : j; /* alternate the order */
            times[k][rep] = time_passes(fns[k], passes);
        }
    }
    for (k = 0; k < N_IMPL; ++k) {
        med[k] = median(times[k], repeats); /* sorts: [0] and [repeats-1] are then min and max */
        lo[k] = times[k][0];
        hi[k] = times[k][repeats - 1];
        printf("%-43s: median %7.2f ns/step  (min %6.2f, max %6.2f over %d repeats of %d x %d steps)\n", labels[k],
               med[k], lo[k], hi[k], repeats, passes, N_INPUTS);
    }
    printf("ratio generated / hand-written straightforward: %.3f\n", med[0] / med[1]);
    printf("ratio generated / hand-written identities     : %.3f\n", med[0] / med[2]);
    printf("RESULT generated_ns=%.4f handwritten_ns=%.4f identities_ns=%.4f ratio=%.5f ratio_identities=%.5f\n",
           med[0], med[1], med[2], med[0] / med[1], med[0] / med[2]);
    return 0;
}
