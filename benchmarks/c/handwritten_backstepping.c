/*
 * Hand-written C99 of one outer step of the exact backstepping law, for benchmarks/bench_c_step.py.
 *
 * The same step as the generated quadsym_outer (quadsym.sim.closed_loop.outer_update with the law of
 * quadsym.laws.backstepping): inputs meas[6] (position, velocity), ref[9] (position, velocity, acceleration),
 * integ[3] (rho = int r dt), armed, prm[25] in quadsym.export.functions.OUTER_LAYOUT order
 * (m, g, lam[3], kr[3], ki[3], p[3], i[3], d[3], fz_min, tilt, thrust_min, thrust_max, period);
 * outputs cmd[5] (phi_d, theta_d, psi_d, mu_d, w_d_dot), integ_next[3] and status
 * (1 tilt x, 2 tilt y, 4 thrust, 8 f_z floor, as a double like the generated code's).
 *
 * handwritten_step is the straightforward transcription of the paper: (11), then (17)-(20) with their
 * trigonometric calls as printed (cos psi_d, sin psi_d, two atan2, cos theta_d, cos phi_d), psi_d a
 * run-time input (the benchmark passes 0). handwritten_step_identities is the same law written with
 * psi_d = 0 and cos(atan x) = 1/sqrt(1 + x^2), i.e. without any sin/cos, for reference.
 * The shared pieces are static inline (both steps compile to one function each, no helper calls);
 * the clips are plain comparisons, as one writes them by hand.
 */
#include <math.h>

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], double armed,
                      double psi_d, const double prm[25], double cmd[5], double integ_next[3], double *status);
void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3], double armed,
                                 const double prm[25], double cmd[5], double integ_next[3], double *status);

enum { P_M = 0, P_G = 1, P_LAM = 2, P_KR = 5, P_KI = 8, P_FZ_MIN = 20, P_TILT = 21, P_THRUST_MIN = 22,
       P_THRUST_MAX = 23, P_PERIOD = 24 };

/* (8), (9), (11): sliding variable r = e_dot + lam e and desired force F_d */
static inline void desired_force(const double meas[6], const double ref[9], const double integ[3],
                                 const double prm[25], double r[3], double f[3]) {
    const double m = prm[P_M], g = prm[P_G];
    int k;
    for (k = 0; k < 3; ++k) {
        const double lam = prm[P_LAM + k], kr = prm[P_KR + k], ki = prm[P_KI + k];
        const double e = ref[k] - meas[k];
        const double e_dot = ref[3 + k] - meas[3 + k];
        r[k] = e_dot + lam * e;
        f[k] = m * ref[6 + k] + m * lam * r[k] - m * lam * lam * e + kr * r[k] + ki * integ[k];
    }
    f[2] += m * g; /* + F_g */
}

/* tilt clip with per-axis integrator hold, thrust clip with z hold and the w_d_dot shift, integrator update */
static inline void limits_and_integrator(double phi_d, double theta_d, double psi_d, double mu_d, double w_d_dot,
                                         int fz_floor, const double r[3], const double integ[3], double armed,
                                         const double prm[25], double cmd[5], double integ_next[3],
                                         double *status) {
    const double tilt = prm[P_TILT], m = prm[P_M];
    const double hold_x = fabs(theta_d) <= tilt ? 1.0 : 0.0; /* psi_d = 0: theta_d drives x */
    const double hold_y = fabs(phi_d) <= tilt ? 1.0 : 0.0;   /* phi_d drives y */
    double mu_c, hold_z, dt;
    phi_d = phi_d > tilt ? tilt : (phi_d < -tilt ? -tilt : phi_d);
    theta_d = theta_d > tilt ? tilt : (theta_d < -tilt ? -tilt : theta_d);
    mu_c = mu_d < prm[P_THRUST_MIN] ? prm[P_THRUST_MIN] : mu_d;
    mu_c = mu_c > prm[P_THRUST_MAX] ? prm[P_THRUST_MAX] : mu_c;
    hold_z = mu_c == mu_d ? 1.0 : 0.0;
    w_d_dot += (mu_c - mu_d) / m;
    cmd[0] = phi_d;
    cmd[1] = theta_d;
    cmd[2] = psi_d;
    cmd[3] = mu_c;
    cmd[4] = w_d_dot;
    dt = armed * prm[P_PERIOD];
    integ_next[0] = integ[0] + dt * hold_x * r[0];
    integ_next[1] = integ[1] + dt * hold_y * r[1];
    integ_next[2] = integ[2] + dt * hold_z * r[2];
    *status = (1.0 - hold_x) * 1.0 + (1.0 - hold_y) * 2.0 + (1.0 - hold_z) * 4.0 + (fz_floor ? 8.0 : 0.0);
}

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], double armed,
                      double psi_d, const double prm[25], double cmd[5], double integ_next[3], double *status) {
    const double m = prm[P_M], g = prm[P_G], fz_min = prm[P_FZ_MIN];
    double r[3], f[3], fz, c_psi, s_psi, theta_d, phi_d, c_theta, c_phi, mu_d, w_d_dot;
    int fz_floor;
    desired_force(meas, ref, integ, prm, r, f);
    fz_floor = f[2] < fz_min;
    fz = fz_floor ? fz_min : f[2]; /* the f_z floor: the vehicle cannot pull down */
    c_psi = cos(psi_d);
    s_psi = sin(psi_d);
    theta_d = atan2(f[0] * c_psi + f[1] * s_psi, fz);          /* (17) */
    c_theta = cos(theta_d);
    phi_d = atan2(c_theta * (f[0] * s_psi - f[1] * c_psi), fz); /* (18) */
    c_phi = cos(phi_d);
    mu_d = fz / (c_phi * c_theta);                              /* (19) */
    w_d_dot = mu_d / m - g * c_phi * c_theta;                   /* (20) */
    limits_and_integrator(phi_d, theta_d, psi_d, mu_d, w_d_dot, fz_floor, r, integ, armed, prm, cmd, integ_next,
                          status);
}

void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3], double armed,
                                 const double prm[25], double cmd[5], double integ_next[3], double *status) {
    const double m = prm[P_M], g = prm[P_G], fz_min = prm[P_FZ_MIN];
    double r[3], f[3], fz, theta_d, phi_d, c_theta, mu_d, w_d_dot;
    int fz_floor;
    desired_force(meas, ref, integ, prm, r, f);
    fz_floor = f[2] < fz_min;
    fz = fz_floor ? fz_min : f[2];
    theta_d = atan2(f[0], fz);                      /* (17), psi_d = 0 */
    c_theta = fz / sqrt(f[0] * f[0] + fz * fz);     /* cos(atan x) = 1/sqrt(1 + x^2), fz > 0 */
    phi_d = atan2(-c_theta * f[1], fz);             /* (18), psi_d = 0 */
    mu_d = sqrt(f[0] * f[0] + f[1] * f[1] + fz * fz); /* (19): |F_d| */
    w_d_dot = mu_d / m - g * fz / mu_d;             /* (20): cos phi cos theta = f_z / mu_d */
    limits_and_integrator(phi_d, theta_d, 0.0, mu_d, w_d_dot, fz_floor, r, integ, armed, prm, cmd, integ_next,
                          status);
}
