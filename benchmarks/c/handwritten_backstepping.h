/*
 * The hand-written outer steps of handwritten_backstepping.c (see that file), for the benchmark harness.
 */
#ifndef HANDWRITTEN_BACKSTEPPING_H
#define HANDWRITTEN_BACKSTEPPING_H

void handwritten_step(const double meas[6], const double ref[9], const double integ[3], const double prev_ref[3],
                      double armed, const double prm[28], double dt, double psi_d, double cmd[5],
                      double integ_next[3], double *status, double prev_ref_next[3]);
void handwritten_step_identities(const double meas[6], const double ref[9], const double integ[3],
                                 const double prev_ref[3], double armed, const double prm[28], double dt,
                                 double cmd[5], double integ_next[3], double *status, double prev_ref_next[3]);

#endif
