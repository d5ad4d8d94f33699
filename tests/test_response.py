"""Outer-loop responses: the guaranteed error response is the design's, independently computed."""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import lti, step

from quadsym import design_gains, preset
from quadsym.linear.response import outer_loop_responses


@pytest.mark.parametrize("name", ["ardrone2", "crazyflie"])
def test_error_from_offset_is_the_designed_response(name):
    """e(t) equals the (rho, r, e) system of the design: rho' = r, r' = -2 zeta wn r - wn^2 rho, e' = r - lam e."""
    design = preset(name)
    responses = outer_loop_responses(design_gains(design), samples=200)
    for axis, r in responses.items():
        ax = design.axes[axis]
        wn, zeta, lam = ax.natural_frequency, ax.damping_ratio, ax.lam
        a = np.array([[0, 1, 0], [-wn**2, -2 * zeta * wn, 0], [0, 1, -lam]])
        x0 = np.array([0.0, lam * 1.0, 1.0])  # rho(0) = 0, r(0) = e_dot(0) + lam e(0), e(0) = 1
        want = np.array([(expm(a * t) @ x0)[2] for t in r["t"]])
        np.testing.assert_allclose(r["error_from_offset"], want, atol=1e-7)


def test_reference_step_overshoot_matches_scipy():
    gains = design_gains(preset("ardrone2"))
    responses = outer_loop_responses(gains, samples=4000)
    g = gains.design.vehicle.gravity
    for axis, r in responses.items():
        k = gains.axes[axis]
        _, y = step(lti([g * k.d, g * k.p, g * k.i], [1, g * k.d, g * k.p, g * k.i]), T=r["t"])
        assert r["overshoot_m"] == pytest.approx(y.max() - 1.0, abs=1e-6)
        assert r["overshoot_m"] > 0.1  # the zeros do overshoot: reported, not hidden
