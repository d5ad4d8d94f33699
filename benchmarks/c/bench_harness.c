/*
 * ns per outer controller step: the generated quadsym_outer (backstepping, double) against the hand-written
 * C of the same law (handwritten_backstepping.c), same inputs, same binary, same run.
 *
 * usage: bench_harness PASSES REPEATS prm0 ... prm24
 *   prm: the outer parameter vector (quadsym.codegen_functions.outer_vector), OUTER_LAYOUT order.
 * Build: cc -O2 -std=c99 -Wall -Wextra -Wpedantic -Werror -I EXPORT bench_harness.c handwritten_backstepping.c
 *        EXPORT/quadsym_generated.c -lm
 *
 * N varied inputs are made once (deterministic LCG). First every implementation is checked against the
 * generated code on every input (each output within 1e-12 relative to max(|a|, |b|, 1); exit 1 if not).
 * Then REPEATS times, alternating the order, each implementation runs PASSES passes over the N inputs;
 * the median ns/step is printed, and a last line "RESULT key=value ..." for benchmarks/bench_c_step.py.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "quadsym_generated.h"

#define N_INPUTS 4096
#define N_PRM 25
#define MAX_REPEATS 101
#define TOLERANCE 1e-12

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], double armed,
                      double psi_d, const double prm[25], double cmd[5], double integ_next[3], double *status);
void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3], double armed,
                                 const double prm[25], double cmd[5], double integ_next[3], double *status);

static double meas[N_INPUTS][6], ref[N_INPUTS][9], integ[N_INPUTS][3], prev_ref[N_INPUTS][3], armed[N_INPUTS];
static double prm[N_PRM];
static volatile double psi_input = 0.0; /* psi_d = 0, read at run time: the hand-written code computes its cos/sin */
static volatile double sink;

static unsigned long long lcg_state = 0x2545F4914F6CDD1DULL;

static double uniform(double half_width) { /* in [-half_width, half_width) */
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return half_width * (2.0 * (double)(lcg_state >> 11) / 9007199254740992.0 - 1.0);
}

static void make_inputs(void) {
    int i, k;
    for (i = 0; i < N_INPUTS; ++i) {
        for (k = 0; k < 3; ++k) {
            ref[i][k] = uniform(1.0) + (k == 2 ? 1.0 : 0.0);
            ref[i][3 + k] = uniform(1.0);
            ref[i][6 + k] = uniform(3.0);
            meas[i][k] = ref[i][k] + uniform(2.0);
            meas[i][3 + k] = uniform(1.0);
            integ[i][k] = uniform(0.5);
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
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = status;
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
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = &status;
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
static int check(void) {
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
    printf("check: %d inputs, generated vs hand-written within %g relative: %s "
           "(largest difference %.2e straightforward, %.2e identities)\n",
           N_INPUTS, TOLERANCE, bad ? "FAILED" : "ok", worst[0], worst[1]);
    printf("check: branches: tilt x clipped %d, tilt y clipped %d, thrust clipped %d, f_z floored %d, disarmed %d\n",
           bits[0], bits[1], bits[2], bits[3], N_INPUTS / 8);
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
    if (argc != 3 + N_PRM) {
        fprintf(stderr, "usage: %s PASSES REPEATS prm0 ... prm%d\n", argv[0], N_PRM - 1);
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
    make_inputs();
    if (check() != 0) return 1;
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
