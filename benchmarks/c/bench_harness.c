/*
 * ns per outer controller step: the generated quadsym_outer (backstepping, double) against the hand-written
 * C of the same step (handwritten_backstepping.c), same inputs, same binary, same run.
 *
 * usage: bench_harness PASSES REPEATS prm0 ... prm27
 *   prm: the outer parameter vector (quadsym.export.functions.outer_vector), OUTER_LAYOUT order.
 *        bench_harness check prm0 ... prm27
 *   the correctness check alone (below), no timing; exit 1 on a mismatch.
 *        bench_harness sil REFERENCE.csv REPEATS
 *   the export's quadsym_sil_run over the whole reference, in process (no CSV I/O, no process start-up):
 *   median wall time and real-time factor.
 * Build: cc -O2 -std=c99 -Wall -Wextra -Wpedantic -Werror -I EXPORT bench_harness.c handwritten_backstepping.c
 *        EXPORT/quadsym_generated.c EXPORT/quadsym_controller.c EXPORT/quadsym_plant.c EXPORT/quadsym_sil.c -lm
 *
 * N varied inputs are made once (deterministic LCG). First every implementation is checked against the
 * generated code on every input, every output (cmd, integ_next, status, prev_ref_next), each within 1e-12
 * relative to max(|a|, |b|, 1); exit 1 if not. Two sets: the benchmark's inputs (flight: inside the setpoint
 * envelope, dt the nominal period), and a set with 4x wider ranges (positions 1.5x), dt varied per input, and
 * some inputs made to reach every branch: setpoints outside the envelope (too fast, accelerating too hard, too
 * far, not a number), the vehicle on the ground, wound-up integrators beyond their bounds. The wide set is
 * checked at psi_d = 0 (both hand-written steps) and at varied yaws (the straightforward step, psi_d its
 * input).
 * How many inputs took each branch is printed, counted from the generated outputs.
 * Then REPEATS times, alternating the order, each implementation runs PASSES passes over the N inputs
 * (psi_d = 0, dt = the nominal period prm[24]); the median ns/step is printed, and a last line
 * "RESULT key=value ..." for benchmarks/bench_c_step.py.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "handwritten_backstepping.h"
#include "quadsym_controller.h"
#include "quadsym_generated.h"
#include "quadsym_sil.h"

#define N_INPUTS 4096
#define N_PRM 28
#define SIL_PERIOD_INDEX 24  /* period in OUTER_LAYOUT */
#define MAX_REPEATS 101
#define TOLERANCE 1e-12
#define N_OUT 12 /* cmd[5], integ_next[3], status, prev_ref_next[3] */
#define GROUND_HEIGHT 0.01 /* m, quadsym.sim.closed_loop.GROUND_HEIGHT */
#define PI 3.14159265358979323846

static double meas[N_INPUTS][6], ref[N_INPUTS][9], integ[N_INPUTS][3], prev_ref[N_INPUTS][3], armed[N_INPUTS];
static double dt_check[N_INPUTS], yaw_check[N_INPUTS]; /* per input, for the check only */
static double prm[N_PRM];
static double zero_yaw = 0.0; /* psi_d input of quadsym_outer in the timing (the hand-written steps: yaw 0) */
static volatile double psi_input = 0.0; /* psi_d = 0, read at run time: the hand-written code computes its cos/sin */
static volatile double sink;

static unsigned long long lcg_state = 0x2545F4914F6CDD1DULL;

static double uniform(double half_width) { /* in [-half_width, half_width) */
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return half_width * (2.0 * (double)(lcg_state >> 11) / 9007199254740992.0 - 1.0);
}

/* the benchmark's inputs (spread 1): references within +-1 m (z 0 to 2 m), velocities +-1 m/s, accelerations
 * +-3 m/s^2 (inside the envelope: at most 1.7 m/s, 5.2 m/s^2); positions within +-2 m of the reference (at
 * most 3.5 m away), at or above the ground; integ +-0.5 m; the previous reference one nominal period back
 * along the velocity; every 8th input disarmed. spread > 1 (used only by the check, so that the tilt and
 * thrust clips and the f_z floor are exercised too) widens the ranges of the velocities, accelerations and
 * integ by spread, those of the positions by at most 1.5 (+-3 m: most stay within the 5 m envelope), varies
 * dt, and makes some inputs reach the other branches: of every 16 one on the ground near its reference, one
 * with its integrators wound up beyond their bounds, one too fast, one accelerating too hard, one too far;
 * of every 64 one with a component not a number. */
static void make_inputs(double spread) {
    const double period = prm[SIL_PERIOD_INDEX], reach = spread < 1.5 ? spread : 1.5;
    int i, k;
    lcg_state = 0x2545F4914F6CDD1DULL;
    for (i = 0; i < N_INPUTS; ++i) {
        const double sign = i % 2 ? 1.0 : -1.0;
        for (k = 0; k < 3; ++k) {
            ref[i][k] = uniform(1.0) + (k == 2 ? 1.0 : 0.0);
            ref[i][3 + k] = uniform(spread * 1.0);
            ref[i][6 + k] = uniform(spread * 3.0);
            meas[i][k] = ref[i][k] + uniform(reach * 2.0);
            meas[i][3 + k] = uniform(spread * 1.0);
            integ[i][k] = uniform(spread * 0.5);
            prev_ref[i][k] = ref[i][k] - period * ref[i][3 + k];
        }
        meas[i][2] = fabs(meas[i][2]); /* not below the ground */
        armed[i] = (i % 8 == 7) ? 0.0 : 1.0;
        dt_check[i] = period;
        yaw_check[i] = uniform(PI);
        if (i % 5 != 0) yaw_check[i] = (i % 5 - 2) * 0.5 * PI; /* or -pi/2, 0, pi/2, pi */
        if (spread <= 1.0) continue;
        dt_check[i] = period * (1.0 + uniform(0.5));
        switch (i % 16) {
        case 2: /* on the ground, its reference near: grounded where the thrust is not above m g */
            meas[i][2] = GROUND_HEIGHT * (0.5 + uniform(0.5));
            ref[i][2] = prev_ref[i][2] = meas[i][2] + uniform(0.1);
            ref[i][5] = uniform(0.2);
            meas[i][5] = 0.0;
            ref[i][8] = uniform(3.0);
            break;
        case 4: /* integrators wound up beyond their bounds (ardrone2: 3.6 m on x and y, -5.9 to 6.6 m on z) */
            for (k = 0; k < 3; ++k) integ[i][k] = uniform(spread * 4.0);
            break;
        case 6: /* too fast */
            ref[i][3 + i % 3] = sign * (prm[25] + fabs(uniform(2.0)));
            break;
        case 8: /* too far (above it, on z) */
            k = i % 3;
            meas[i][k] = ref[i][k] + (k == 2 ? 1.0 : sign) * (prm[27] + fabs(uniform(2.0)));
            break;
        case 10: /* accelerating too hard */
            ref[i][6 + i % 3] = sign * (prm[26] + fabs(uniform(5.0)));
            break;
        default:
            break;
        }
        if (i % 64 == 12) ref[i][i % 9] = NAN; /* a corrupted sample */
    }
}

static double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* out: cmd[5], integ_next[3], status, prev_ref_next[3] */
static void generated_one(int i, double dt, double psi_d, double out[N_OUT]) {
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
    arg[6] = &dt;
    arg[7] = &psi_d;
    res[0] = out;
    res[1] = out + 5;
    res[2] = out + 8;
    res[3] = out + 9;
    quadsym_outer(arg, res, iw, w, 0);
}

#define CHECKSUM(cmd, integ_next, status, flown) \
    ((cmd)[0] + (cmd)[1] + (cmd)[3] + (cmd)[4] + (integ_next)[0] + (integ_next)[1] + (integ_next)[2] + (status) \
     + (flown)[0] + (flown)[1] + (flown)[2])

/* one pass over the inputs; returns a checksum of the outputs */
static double pass_generated(void) {
    const casadi_real *arg[QUADSYM_SZ_ARG];
    casadi_real *res[QUADSYM_SZ_RES];
    casadi_int iw[QUADSYM_SZ_IW > 0 ? QUADSYM_SZ_IW : 1];
    casadi_real w[QUADSYM_SZ_W > 0 ? QUADSYM_SZ_W : 1];
    double cmd[5], integ_next[3], status, flown[3], acc = 0.0;
    int i;
    arg[5] = prm;
    arg[6] = &prm[SIL_PERIOD_INDEX]; /* dt: the nominal period */
    arg[7] = &zero_yaw;
    res[0] = cmd;
    res[1] = integ_next;
    res[2] = &status;
    res[3] = flown;
    for (i = 0; i < N_INPUTS; ++i) {
        arg[0] = meas[i];
        arg[1] = ref[i];
        arg[2] = integ[i];
        arg[3] = prev_ref[i];
        arg[4] = &armed[i];
        quadsym_outer(arg, res, iw, w, 0);
        acc += CHECKSUM(cmd, integ_next, status, flown);
    }
    return acc;
}

static double pass_handwritten(void) {
    double cmd[5], integ_next[3], status, flown[3], acc = 0.0;
    const double psi_d = psi_input, dt = prm[SIL_PERIOD_INDEX];
    int i;
    for (i = 0; i < N_INPUTS; ++i) {
        handwritten_step(meas[i], ref[i], integ[i], prev_ref[i], armed[i], prm, dt, psi_d, cmd, integ_next,
                         &status, flown);
        acc += CHECKSUM(cmd, integ_next, status, flown);
    }
    return acc;
}

static double pass_identities(void) {
    double cmd[5], integ_next[3], status, flown[3], acc = 0.0;
    const double dt = prm[SIL_PERIOD_INDEX];
    int i;
    for (i = 0; i < N_INPUTS; ++i) {
        handwritten_step_identities(meas[i], ref[i], integ[i], prev_ref[i], armed[i], prm, dt, cmd, integ_next,
                                    &status, flown);
        acc += CHECKSUM(cmd, integ_next, status, flown);
    }
    return acc;
}

static int differs(double a, double b) {
    double scale = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (scale < 1.0) scale = 1.0;
    return !(fabs(a - b) <= TOLERANCE * scale); /* NaN differs */
}

/* every output of every input against the generated code (yawed: at yaw_check, the straightforward step only,
 * else at psi_d = 0 both); counts of the branches taken, from the generated outputs */
static int check(const char *label, int yawed) {
    static const char *names[N_OUT] = {"phi_d", "theta_d", "psi_d", "mu_d", "w_d_dot", "rho_x", "rho_y", "rho_z",
                                       "status", "prev_ref_next_x", "prev_ref_next_y", "prev_ref_next_z"};
    const double m = prm[0], g = prm[1], mg = m * g, horizontal = mg * tan(prm[21]);
    const double upper[3] = {horizontal / prm[8], horizontal / prm[9], (prm[23] - mg) / prm[10]};
    const double lower[3] = {-horizontal / prm[8], -horizontal / prm[9], (prm[22] - mg) / prm[10]};
    const int n_impl = yawed ? 1 : 2;
    int i, k, v, bad = 0, bits[5] = {0, 0, 0, 0, 0}, grounded = 0, disarmed = 0, bounded[3] = {0, 0, 0};
    int fast = 0, hard = 0, far = 0, nan = 0, bounded_any = 0;
    double worst[2] = {0.0, 0.0};
    for (i = 0; i < N_INPUTS; ++i) {
        const double psi_d = yawed ? yaw_check[i] : psi_input, dt = dt_check[i];
        double gen[N_OUT], hand[2][N_OUT];
        int status, on_ground, on, any = 0;
        generated_one(i, dt, psi_d, gen);
        handwritten_step(meas[i], ref[i], integ[i], prev_ref[i], armed[i], prm, dt, psi_d, hand[0], hand[0] + 5,
                         hand[0] + 8, hand[0] + 9);
        if (!yawed) {
            handwritten_step_identities(meas[i], ref[i], integ[i], prev_ref[i], armed[i], prm, dt, hand[1],
                                        hand[1] + 5, hand[1] + 8, hand[1] + 9);
        }
        for (v = 0; v < n_impl; ++v) {
            for (k = 0; k < N_OUT; ++k) {
                double scale = fabs(gen[k]) > 1.0 ? fabs(gen[k]) : 1.0;
                double d = fabs(gen[k] - hand[v][k]) / scale;
                if (d > worst[v] || d != d) worst[v] = d;
                if (differs(gen[k], hand[v][k])) {
                    if (bad < 10) {
                        fprintf(stderr, "mismatch (%s, %s) at input %d, %s: generated %.17g, hand-written %.17g\n",
                                label, v ? "identities" : "straightforward", i, names[k], gen[k], hand[v][k]);
                    }
                    ++bad;
                }
            }
        }
        status = (int)(gen[8] + 0.5);
        for (k = 0; k < 4; ++k) bits[k] += (status >> k) & 1;
        if (status & 0x200) {
            double v2 = 0.0, a2 = 0.0, d2 = 0.0;
            ++bits[4];
            for (k = 0; k < 3; ++k) {
                v2 += ref[i][3 + k] * ref[i][3 + k];
                a2 += ref[i][6 + k] * ref[i][6 + k];
                d2 += (ref[i][k] - meas[i][k]) * (ref[i][k] - meas[i][k]);
            }
            if (v2 != v2 || a2 != a2 || d2 != d2) {
                ++nan;
            } else {
                fast += sqrt(v2) > prm[25];
                hard += sqrt(a2) > prm[26];
                far += sqrt(d2) > prm[27];
            }
        }
        disarmed += armed[i] == 0.0;
        on_ground = meas[i][2] <= GROUND_HEIGHT && gen[3] <= mg;
        grounded += on_ground;
        on = armed[i] > 0.0 && !on_ground;
        for (k = 0; k < 3 && on; ++k) {
            if (!differs(gen[5 + k], upper[k]) || !differs(gen[5 + k], lower[k])) {
                ++bounded[k];
                any = 1;
            }
        }
        bounded_any += any;
    }
    printf("check (%s): %d inputs, hand-written vs generated within %g relative, all 12 outputs: %s "
           "(largest difference %.1e straightforward",
           label, N_INPUTS, TOLERANCE, bad ? "FAILED" : "ok", worst[0]);
    if (yawed) {
        printf("; identities not compared: yaw 0 only)\n");
    } else {
        printf(", %.1e identities)\n", worst[1]);
    }
    printf("check (%s): tilt x clipped %d, tilt y clipped %d, thrust clipped %d, f_z floored %d, disarmed %d,\n"
           "    outside the envelope %d (too fast %d, accelerating too hard %d, too far %d, not a number %d),\n"
           "    grounded %d, integrator at a bound %d (x %d, y %d, z %d)\n",
           label, bits[0], bits[1], bits[2], bits[3], disarmed, bits[4], fast, hard, far, nan, grounded,
           bounded_any, bounded[0], bounded[1], bounded[2]);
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

static int read_parameters(char **argv) {
    char *end;
    int k;
    for (k = 0; k < N_PRM; ++k) {
        prm[k] = strtod(argv[k], &end);
        if (*end != '\0' || end == argv[k] || !isfinite(prm[k])) {
            fprintf(stderr, "bench_harness: parameter %d: not a number: %s\n", k, argv[k]);
            return 2;
        }
    }
    return 0;
}

/* both input sets; nonzero on a mismatch */
static int check_all(void) {
    int bad;
    make_inputs(4.0);
    bad = check("4x wider ranges, positions 1.5x", 0);
    bad += check("4x wider ranges, positions 1.5x, yawed", 1);
    make_inputs(1.0); /* the benchmark's inputs */
    bad += check("benchmark inputs", 0);
    return bad;
}

int main(int argc, char **argv) {
    enum { N_IMPL = 3 };
    static const char *labels[N_IMPL] = {"generated quadsym_outer", "hand-written, straightforward (17)-(20)",
                                         "hand-written, cos(atan x) = 1/sqrt(1+x^2)"};
    static const pass_fn fns[N_IMPL] = {pass_generated, pass_handwritten, pass_identities};
    static double times[N_IMPL][MAX_REPEATS];
    double med[N_IMPL], lo[N_IMPL], hi[N_IMPL];
    int passes, repeats, k, j, rep;
    if (argc == 4 && strcmp(argv[1], "sil") == 0) {
        repeats = atoi(argv[3]);
        if (repeats < 1 || repeats > MAX_REPEATS) {
            fprintf(stderr, "bench_harness: 1 <= REPEATS <= %d\n", MAX_REPEATS);
            return 2;
        }
        return sil_benchmark(argv[2], repeats);
    }
    if (argc == 2 + N_PRM && strcmp(argv[1], "check") == 0) {
        if (read_parameters(argv + 2) != 0) return 2;
        return check_all() != 0;
    }
    if (argc != 3 + N_PRM) {
        fprintf(stderr, "usage: %s PASSES REPEATS prm0 ... prm%d\n       %s check prm0 ... prm%d\n"
                "       %s sil REFERENCE.csv REPEATS\n", argv[0], N_PRM - 1, argv[0], N_PRM - 1, argv[0]);
        return 2;
    }
    passes = atoi(argv[1]);
    repeats = atoi(argv[2]);
    if (passes < 1 || repeats < 1 || repeats > MAX_REPEATS) {
        fprintf(stderr, "bench_harness: PASSES >= 1 and 1 <= REPEATS <= %d\n", MAX_REPEATS);
        return 2;
    }
    if (read_parameters(argv + 3) != 0) return 2;
    if (check_all() != 0) return 1; /* leaves the benchmark's inputs in place */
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
