"""A straightforward NumPy implementation of the same closed loop, written independently.

Plant (6-DOF rigid body, rotor thrust t Omega^2, drag torque d Omega^2, motor
lag), inner attitude PID (41) with the exact mixer, outer PID (29)-(30) with
the z channel (thrust tilt-compensated), tilt limit, reference-jump
compensation, setpoint envelope and anti-windup (one-sided, bounded): the same
mathematics as ``quadsym.sim.closed_loop``, coded by hand here with no quadsym
equation, as a Python loop over RK4 steps. It is the baseline of
``bench_simulation.py`` and, because it is independent, a test compares the
two trajectories. It has no ground model (the paths it is used on fly at
0.75 m).
"""

import math

import numpy as np


def _rotation_earth_to_body(phi, theta, psi):
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([
        [ct * cp, ct * sp, -st],
        [-cf * sp + sf * st * cp, cf * cp + sf * st * sp, sf * ct],
        [sf * sp + cf * st * cp, -sf * cp + cf * st * sp, cf * ct],
    ])


class NumpyLoop:
    """The PID closed loop of a design, in NumPy (exact mixer, motor lag, 500 Hz inner, 100 Hz outer)."""

    def __init__(self, design, rate=100.0, inner_rate=500.0, tilt_limit=math.pi / 6):
        from quadsym.design.gains import design_gains
        from quadsym.laws.attitude import attitude_gains

        v = design.vehicle
        self.m, self.g = v.mass, v.gravity
        self.l, self.t, self.d = v.arm_length, v.thrust_factor, v.drag_factor
        self.inertia = np.array(v.inertia)
        self.omega_max, self.tau_m = v.max_rotor_speed, v.motor_time_constant
        self.omega_h = math.sqrt(self.m * self.g / (4 * self.t))
        gains = design_gains(design)
        self.p, self.i, self.dg = (np.array(gains.vector(k)) for k in ("p", "i", "d"))
        self.lam = np.array(gains.vector("lam"))
        att = attitude_gains(design)
        self.ap, self.ai, self.ad = np.array(att["p"]), np.array(att["i"]), np.array(att["d"])
        self.torque_gain = np.array([4 * self.l * self.t * self.omega_h, 4 * self.l * self.t * self.omega_h,
                                     8 * self.d * self.omega_h])
        self.rate, self.inner_rate, self.tilt = rate, inner_rate, tilt_limit
        self.steps = int(round(inner_rate / rate))

    def derivative(self, x, target):
        xi_dot, eta, w, omega = x[3:6], x[6:9], x[9:12], x[12:16]
        sq = omega**2
        mu = self.t * sq.sum()
        tau = np.array([self.l * self.t * (sq[3] - sq[1]), self.l * self.t * (sq[2] - sq[0]),
                        self.d * (sq[0] + sq[2] - sq[1] - sq[3])])
        rot = _rotation_earth_to_body(*eta)
        acc = rot.T @ np.array([0.0, 0.0, mu]) / self.m - np.array([0.0, 0.0, self.g])
        phi, theta = eta[0], eta[1]
        w_to_eta = np.array([
            [1, math.sin(phi) * math.tan(theta), math.cos(phi) * math.tan(theta)],
            [0, math.cos(phi), -math.sin(phi)],
            [0, math.sin(phi) / math.cos(theta), math.cos(phi) / math.cos(theta)],
        ])
        w_dot = (tau - np.cross(w, self.inertia * w)) / self.inertia
        omega_dot = (target - omega) / self.tau_m
        return np.concatenate([xi_dot, acc, w_to_eta @ w, w_dot, omega_dot])

    def rk4(self, x, target, dt):
        k1 = self.derivative(x, target)
        k2 = self.derivative(x + dt / 2 * k1, target)
        k3 = self.derivative(x + dt / 2 * k2, target)
        k4 = self.derivative(x + dt * k3, target)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def inner(self, x, att, cmd):
        eta, w = x[6:9], x[9:12]
        error = np.array([cmd[0] - eta[0], cmd[1] - eta[1], cmd[2] - eta[2]])
        error[2] = math.atan2(math.sin(error[2]), math.cos(error[2]))
        increments = self.ap * error + self.ad * (0.0 - w) + self.ai * att
        tau = self.torque_gain * increments
        total, roll, pitch, yaw = cmd[3] / self.t, tau[0] / (self.l * self.t), tau[1] / (self.l * self.t), tau[2] / self.d
        fb, lr = (total + yaw) / 2, (total - yaw) / 2
        squares = np.array([(fb - pitch) / 2, (lr - roll) / 2, (fb + pitch) / 2, (lr + roll) / 2])
        omega_cmd = np.sqrt(np.maximum(squares, 0.0))
        att = np.clip(att + error / self.inner_rate, -0.5, 0.5)
        return omega_cmd, att

    def outer(self, x, sigma, ref, previous_ref):
        """Commands, sigma after the period, and the reference position flown."""
        period = 1.0 / self.rate
        # setpoint envelope (LoopConfig's defaults): 10 m/s, 20 m/s^2, 5 m from the vehicle; else hold, at rest
        if not (np.linalg.norm(ref[3:6]) <= 10.0 and np.linalg.norm(ref[6:9]) <= 20.0
                and np.linalg.norm(ref[0:3] - x[0:3]) <= 5.0):
            ref = np.concatenate([previous_ref, np.zeros(6)])
        e = ref[0:3] - x[0:3]
        e_dot = ref[3:6] - x[3:6]
        acc = ref[6:9] + self.g * (self.p * e + self.dg * e_dot + self.i * sigma)
        # psi = 0: the attitude that gives the horizontal acceleration a_x, a_y under the vertical force
        # m (g + the reference's vertical acceleration), that kept at least thrust_min / m = a tenth of g
        vertical = max(self.g + ref[8], 0.1 * self.g)
        theta_raw = math.atan2(acc[0], vertical)
        phi_raw = math.atan2(-acc[1] * math.cos(theta_raw), vertical)
        theta_d = min(max(theta_raw, -self.tilt), self.tilt)
        phi_d = min(max(phi_raw, -self.tilt), self.tilt)
        # the vertical force m (g + a_z) kept at the clipped attitude
        thrust = self.m * (self.g + acc[2]) / (math.cos(phi_d) * math.cos(theta_d))
        low, high = 0.1 * self.m * self.g, 4 * self.t * self.omega_max**2
        clipped = min(max(thrust, low), high)
        # integrate only off a limit: theta grows with rho_x = e_x + lam sigma_x, phi falls with rho_y, the thrust
        # grows with rho_z, and rho moves at r = e_dot + lam e; on a limit rho is held (sigma_dot = -e_dot / lam)
        r = e_dot + self.lam * e
        allowed = np.array([
            not ((theta_raw > self.tilt and r[0] > 0) or (theta_raw < -self.tilt and r[0] < 0)),
            not ((phi_raw > self.tilt and r[1] < 0) or (phi_raw < -self.tilt and r[1] > 0)),
            not ((thrust > high and r[2] > 0) or (thrust < low and r[2] < 0)),
        ], dtype=float)
        active = not (x[2] <= 0.01 and clipped <= self.m * self.g)  # on the ground: frozen (z may still go up)
        ground = np.array([active, active, active or e[2] > 0], dtype=float)
        sigma = sigma + period * ground * (allowed * e - (1.0 - allowed) * e_dot / self.lam)
        sigma = sigma - (ref[0:3] - previous_ref - period * ref[3:6] + period**2 / 2 * ref[6:9]) / self.lam
        if active:
            # the integral force K_i (e + lambda sigma), K_i = i m g / lambda, within what the limits allow
            ki = self.i * self.m * self.g / self.lam
            side = self.m * self.g * math.tan(self.tilt)
            hi = np.array([side, side, high - self.m * self.g]) / ki
            lo = np.array([-side, -side, low - self.m * self.g]) / ki
            sigma = np.minimum(np.maximum(sigma, (lo - e) / self.lam), (hi - e) / self.lam)
        return np.array([phi_d, theta_d, 0.0, clipped, 0.0]), sigma, ref[0:3].copy()

    def run(self, x0, sigma0, references):
        """Fly the reference rows (K, 9); return the plant state at the end of each period (K, 16)."""
        x, sigma, att = np.array(x0, dtype=float), np.array(sigma0, dtype=float), np.zeros(3)
        previous = references[0, 0:3].copy()
        dt = 1.0 / self.inner_rate
        out = np.empty((len(references), 16))
        for k, ref in enumerate(references):
            cmd, sigma, previous = self.outer(x, sigma, ref, previous)
            for _ in range(self.steps):
                target, att = self.inner(x, att, cmd)
                target = np.clip(target, 0.0, self.omega_max)
                x = self.rk4(x, target, dt)
            out[k] = x
        return out
