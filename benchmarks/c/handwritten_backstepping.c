/*
 * Hand-written C99 of one outer step of the exact backstepping law, for benchmarks/bench_c_step.py.
 *
 * The same step as the generated quadsym_outer (quadsym.export.functions.export_functions: the law of
 * quadsym.laws.backstepping inside quadsym.sim.closed_loop.outer_update), every output of it.
 * Inputs: meas[6] (position m, velocity m/s), ref[9] (position, velocity, acceleration), integ[3]
 * (rho = int r dt, m), prev_ref[3] (the reference position flown the step before, m), armed (1 flying,
 * 0 disarmed), prm[28] in quadsym.export.functions.OUTER_LAYOUT order (m, g, lam[3], kr[3], ki[3], p[3],
 * i[3], d[3], fz_min, tilt, thrust_min, thrust_max, period, max_speed, max_accel, max_distance; the PID's
 * p, i, d are not used, nor the nominal period: dt replaces it), dt (s since the previous step) and, for
 * handwritten_step, psi_d (desired yaw, rad).
 * Outputs: cmd[5] (phi_d, theta_d, psi_d, mu_d, w_d_dot), integ_next[3], status (a double, like the
 * generated code's: 1 tilt x, 2 tilt y, 4 thrust, 8 f_z floor, 0x200 bad setpoint) and prev_ref_next[3]
 * (the reference position flown).
 *
 * The step:
 *  1. setpoint envelope: |xi_dot_d| <= max_speed, |xi_ddot_d| <= max_accel and |xi_d - xi| <= max_distance
 *     (compared squared, no sqrt); otherwise, or if any is not a number, prev_ref is flown at rest
 *     (status 0x200);
 *  2. (8), (9), (11): e = xi_d - xi, r = e_dot + lam e, F_d; f_z floored at fz_min (status 8);
 *  3. (17)-(20): theta_d, phi_d, mu_d, w_d_dot;
 *  4. tilt clip of phi_d and theta_d to +-tilt; an Earth axis an angle of which is clipped holds its
 *     integrator and sets its status bit (at psi_d = 0 theta_d takes x and phi_d y; yawed, each angle takes
 *     both axes, but none whose weight |cos psi_d| or |sin psi_d| is below 1e-9). After a clip the thrust
 *     keeps the vertical force: mu = f_z / (cos phi_d cos theta_d) at the clipped angles (altitude first);
 *  5. thrust clip to [thrust_min, thrust_max] (status 4); w_d_dot of (20) shifted by (mu clipped - mu_d) / m;
 *  6. integrator (rho_dot = r): z one-sided, not while the thrust is above thrust_max with r_z > 0 nor
 *     below thrust_min (or f_z floored) with r_z < 0; grounded (z <= 0.01 m, thrust <= m g) x and y hold
 *     and z only integrates up; rho += armed dt r;
 *  7. armed and not grounded: rho clamped so that K_i rho stays within +-m g tan(tilt) on x and y and
 *     within [thrust_min - m g, thrust_max - m g] on z.
 *
 * handwritten_step is the straightforward transcription of the paper: (11), then (17)-(20) with their
 * trigonometric calls as printed (cos psi_d, sin psi_d, two atan2, cos theta_d, cos phi_d, and cos of the
 * clipped angles after a clip), psi_d a run-time input (the benchmark passes 0).
 * handwritten_step_identities is the same law written with psi_d = 0 and cos(atan x) = 1/sqrt(1 + x^2),
 * i.e. without any sin or cos (the clipped angle's cos(tilt) is 1/sqrt(1 + tan^2 tilt)), for reference.
 * The shared pieces are static inline (both steps compile to one function each, no helper calls);
 * the clips and the envelope are plain comparisons, as one writes them by hand.
 */
#include <math.h>

#include "handwritten_backstepping.h"

enum { P_M = 0, P_G = 1, P_LAM = 2, P_KR = 5, P_KI = 8, P_FZ_MIN = 20, P_TILT = 21, P_THRUST_MIN = 22,
       P_THRUST_MAX = 23, P_MAX_SPEED = 25, P_MAX_ACCEL = 26, P_MAX_DISTANCE = 27 };

#define GROUND_HEIGHT 0.01 /* m, quadsym.sim.closed_loop.GROUND_HEIGHT */
#define YAW_WEIGHT_NONE 1e-9 /* a |cos psi_d| or |sin psi_d| below this counts as no weight */

static const double at_rest[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

/* 1: the reference flown; returns 1 (bad setpoint) if ref is outside the envelope */
static inline int flown_reference(const double meas[6], const double ref[9], const double prev_ref[3],
                                  const double prm[28], const double **xi_d, const double **rates_d) {
    const double v_max = prm[P_MAX_SPEED], a_max = prm[P_MAX_ACCEL], d_max = prm[P_MAX_DISTANCE];
    const double dx = ref[0] - meas[0], dy = ref[1] - meas[1], dz = ref[2] - meas[2];
    const double v2 = ref[3] * ref[3] + ref[4] * ref[4] + ref[5] * ref[5];
    const double a2 = ref[6] * ref[6] + ref[7] * ref[7] + ref[8] * ref[8];
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (v2 <= v_max * v_max && a2 <= a_max * a_max && d2 <= d_max * d_max) { /* false for a NaN */
        *xi_d = ref;
        *rates_d = ref + 3;
        return 0;
    }
    *xi_d = prev_ref;
    *rates_d = at_rest;
    return 1;
}

/* 2: (8), (9), (11): sliding variable r = e_dot + lam e and desired force F_d; rates_d = (xi_dot_d, xi_ddot_d) */
static inline void desired_force(const double meas[6], const double xi_d[3], const double rates_d[6],
                                 const double integ[3], const double prm[28], double r[3], double f[3]) {
    const double m = prm[P_M], g = prm[P_G];
    int k;
    for (k = 0; k < 3; ++k) {
        const double lam = prm[P_LAM + k], kr = prm[P_KR + k], ki = prm[P_KI + k];
        const double e = xi_d[k] - meas[k];
        const double e_dot = rates_d[k] - meas[3 + k];
        r[k] = e_dot + lam * e;
        f[k] = m * rates_d[3 + k] + (k == 2 ? m * g : 0.0) + m * lam * r[k] - m * lam * lam * e + kr * r[k]
               + ki * integ[k];
    }
}

static inline double clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* 5: the command, with the thrust clip; mu is the thrust after the tilt clip, mu_d and w_d_dot those of
 * (19)-(20); returns the clipped thrust */
static inline double command(double phi_d, double theta_d, double psi_d, double mu_d, double mu, double w_d_dot,
                             const double prm[28], double cmd[5]) {
    const double mu_c = clip(mu, prm[P_THRUST_MIN], prm[P_THRUST_MAX]);
    cmd[0] = phi_d;
    cmd[1] = theta_d;
    cmd[2] = psi_d;
    cmd[3] = mu_c;
    cmd[4] = w_d_dot + (mu_c - mu_d) / prm[P_M];
    return mu_c;
}

/* 6-7: the integrator after the step and its bounds; hold_x/hold_y 0 where a tilt is clipped */
static inline void integrator(const double meas[6], const double integ[3], double armed, const double prm[28],
                              double dt, double mu, double mu_c, int fz_floor, int hold_x, int hold_y,
                              const double r[3], double integ_next[3]) {
    const double mg = prm[P_M] * prm[P_G], t_min = prm[P_THRUST_MIN], t_max = prm[P_THRUST_MAX];
    const int grounded = meas[2] <= GROUND_HEIGHT && mu_c <= mg;
    const double step = armed * dt;
    int allow_z = !((mu > t_max && r[2] > 0.0) || ((mu < t_min || fz_floor) && r[2] < 0.0));
    if (grounded && !(r[2] > 0.0)) allow_z = 0; /* on the ground only towards lift-off */
    integ_next[0] = hold_x && !grounded ? integ[0] + step * r[0] : integ[0];
    integ_next[1] = hold_y && !grounded ? integ[1] + step * r[1] : integ[1];
    integ_next[2] = allow_z ? integ[2] + step * r[2] : integ[2];
    if (armed > 0.0 && !grounded) { /* K_i rho within what the limits let the vehicle use */
        const double horizontal = mg * tan(prm[P_TILT]);
        const double *ki = prm + P_KI;
        integ_next[0] = clip(integ_next[0], -horizontal / ki[0], horizontal / ki[0]);
        integ_next[1] = clip(integ_next[1], -horizontal / ki[1], horizontal / ki[1]);
        integ_next[2] = clip(integ_next[2], (t_min - mg) / ki[2], (t_max - mg) / ki[2]);
    }
}

/* the status bits and the reference position flown */
static inline void status_and_flown(int hold_x, int hold_y, int thrust_clipped, int fz_floor, int bad,
                                    const double xi_d[3], double *status, double prev_ref_next[3]) {
    *status = (hold_x ? 0.0 : 1.0) + (hold_y ? 0.0 : 2.0) + (thrust_clipped ? 4.0 : 0.0) + (fz_floor ? 8.0 : 0.0)
              + (bad ? 512.0 : 0.0);
    prev_ref_next[0] = xi_d[0];
    prev_ref_next[1] = xi_d[1];
    prev_ref_next[2] = xi_d[2];
}

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], const double prev_ref[3],
                      double armed, const double prm[28], double dt, double psi_d, double cmd[5],
                      double integ_next[3], double *status, double prev_ref_next[3]) {
    const double m = prm[P_M], g = prm[P_G], fz_min = prm[P_FZ_MIN], tilt = prm[P_TILT];
    const double *xi_d, *rates_d;
    double r[3], f[3], fz, c_psi, s_psi, theta_d, phi_d, c_theta, c_phi, mu_d, w_d_dot, mu, mu_c;
    int bad, fz_floor, theta_ok, phi_ok, cos_weight, sin_weight, hold_x, hold_y;
    bad = flown_reference(meas, ref, prev_ref, prm, &xi_d, &rates_d);
    desired_force(meas, xi_d, rates_d, integ, prm, r, f);
    fz_floor = f[2] < fz_min;
    fz = fz_floor ? fz_min : f[2]; /* the f_z floor: the vehicle cannot pull down */
    c_psi = cos(psi_d);
    s_psi = sin(psi_d);
    theta_d = atan2(f[0] * c_psi + f[1] * s_psi, fz);           /* (17) */
    c_theta = cos(theta_d);
    phi_d = atan2(c_theta * (f[0] * s_psi - f[1] * c_psi), fz); /* (18) */
    c_phi = cos(phi_d);
    mu_d = fz / (c_phi * c_theta);                              /* (19) */
    w_d_dot = mu_d / m - g * c_phi * c_theta;                   /* (20) */
    theta_ok = fabs(theta_d) <= tilt;
    phi_ok = fabs(phi_d) <= tilt;
    mu = mu_d;
    if (!(theta_ok && phi_ok)) { /* tilt clip; the thrust keeps f_z at the clipped attitude */
        theta_d = clip(theta_d, -tilt, tilt);
        phi_d = clip(phi_d, -tilt, tilt);
        mu = fz / (cos(phi_d) * cos(theta_d));
    }
    /* theta_d takes x with cos psi_d and y with sin psi_d, phi_d x with sin psi_d and y with cos psi_d:
     * an axis holds if an angle that takes it is clipped */
    cos_weight = !(fabs(c_psi) < YAW_WEIGHT_NONE);
    sin_weight = !(fabs(s_psi) < YAW_WEIGHT_NONE);
    hold_x = (theta_ok || !cos_weight) && (phi_ok || !sin_weight);
    hold_y = (theta_ok || !sin_weight) && (phi_ok || !cos_weight);
    mu_c = command(phi_d, theta_d, psi_d, mu_d, mu, w_d_dot, prm, cmd);
    integrator(meas, integ, armed, prm, dt, mu, mu_c, fz_floor, hold_x, hold_y, r, integ_next);
    status_and_flown(hold_x, hold_y, mu_c != mu, fz_floor, bad, xi_d, status, prev_ref_next);
}

void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3],
                                 const double prev_ref[3], double armed, const double prm[28], double dt,
                                 double cmd[5], double integ_next[3], double *status, double prev_ref_next[3]) {
    const double m = prm[P_M], g = prm[P_G], fz_min = prm[P_FZ_MIN], tilt = prm[P_TILT];
    const double *xi_d, *rates_d;
    double r[3], f[3], fz, theta_d, phi_d, c_theta, side, mu_d, w_d_dot, mu, mu_c;
    int bad, fz_floor, theta_ok, phi_ok;
    bad = flown_reference(meas, ref, prev_ref, prm, &xi_d, &rates_d);
    desired_force(meas, xi_d, rates_d, integ, prm, r, f);
    fz_floor = f[2] < fz_min;
    fz = fz_floor ? fz_min : f[2];
    theta_d = atan2(f[0], fz);                        /* (17), psi_d = 0 */
    c_theta = fz / sqrt(f[0] * f[0] + fz * fz);       /* cos(atan x) = 1/sqrt(1 + x^2), fz > 0 */
    side = -c_theta * f[1];
    phi_d = atan2(side, fz);                          /* (18), psi_d = 0 */
    mu_d = sqrt(f[0] * f[0] + f[1] * f[1] + fz * fz); /* (19): |F_d| */
    w_d_dot = mu_d / m - g * fz / mu_d;               /* (20): cos phi cos theta = f_z / mu_d */
    theta_ok = fabs(theta_d) <= tilt;
    phi_ok = fabs(phi_d) <= tilt;
    mu = mu_d;
    if (!(theta_ok && phi_ok)) { /* tilt clip; the thrust keeps f_z at the clipped attitude */
        const double t = tan(tilt), c_tilt = 1.0 / sqrt(1.0 + t * t);
        const double c_th = theta_ok ? c_theta : c_tilt;
        const double c_ph = phi_ok ? fz / sqrt(side * side + fz * fz) : c_tilt;
        theta_d = clip(theta_d, -tilt, tilt);
        phi_d = clip(phi_d, -tilt, tilt);
        mu = fz / (c_ph * c_th);
    }
    mu_c = command(phi_d, theta_d, 0.0, mu_d, mu, w_d_dot, prm, cmd);
    integrator(meas, integ, armed, prm, dt, mu, mu_c, fz_floor, theta_ok, phi_ok, r, integ_next);
    status_and_flown(theta_ok, phi_ok, mu_c != mu, fz_floor, bad, xi_d, status, prev_ref_next);
}
