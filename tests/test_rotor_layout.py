"""The rotor layout and spin directions that the torques (39) imply, checked by r x f."""

import numpy as np
import pytest

from quadsym import preset
from quadsym.laws.rotors import rotor_wrench
from quadsym.laws.backend import casadi_ops

# documented layout (quadsym.laws.rotors): + frame, z up, x forward
POSITIONS = np.array([[1, 0, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0]], dtype=float)
# spin seen from above: -1 clockwise, +1 counter-clockwise; the reaction torque on the body is -spin d Omega^2 z
SPIN_FROM_39 = np.array([-1, 1, -1, 1])
SPIN_FROM_TEXT = np.array([1, -1, -1, 1])  # "first and fourth rotor turn anti-clockwise, the other two clockwise"


def _wrench(omega, spin):
    v = preset("ardrone2").vehicle
    forces = v.thrust_factor * omega**2
    torque = sum(np.cross(v.arm_length * POSITIONS[k], [0, 0, forces[k]]) for k in range(4))
    torque = torque + np.array([0.0, 0.0, -np.sum(spin * v.drag_factor * omega**2)])
    return forces.sum(), torque


def _model(omega):
    v = preset("ardrone2").vehicle
    mu, tau = rotor_wrench(casadi_ops(), list(omega), v.arm_length, v.thrust_factor, v.drag_factor)
    return float(mu), np.array(tau, dtype=float).ravel()


def test_torques_39_are_r_cross_f_of_the_documented_layout(rng):
    for _ in range(20):
        omega = rng.uniform(100, 500, 4)
        mu, tau = _model(omega)
        want_mu, want_tau = _wrench(omega, SPIN_FROM_39)
        assert mu == pytest.approx(want_mu, rel=1e-12)
        np.testing.assert_allclose(tau, want_tau, rtol=1e-12, atol=1e-15)


def test_printed_spin_directions_contradict_39(rng):
    """With rotors 1 and 4 spinning the same way (the text) the yaw torque is not (39)'s."""
    omega = np.array([300.0, 310.0, 320.0, 330.0])
    _, tau = _model(omega)
    _, text = _wrench(omega, SPIN_FROM_TEXT)
    assert abs(text[2] - tau[2]) > 1e-3 * abs(tau[2]) + 1e-9
