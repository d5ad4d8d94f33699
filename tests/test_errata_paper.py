"""Errata of (45) with (20), (26)-(28) and the Sec. 7.3 citation; Fig. 12's numbers from the command.

Independent checks: a finite-difference Jacobian of the rotor wrench (39)-(40) and its exact value at
the rotor speeds (43)-(45) give; the designed poles (s + lam)(s^2 + 2 zeta wn s + wn^2) and the
double integrator's free motion F t^2 / (2 m); an integration of the vertical dynamics with a mass
error; the paper's own text (skipped without it, or point QUADSYM_PAPER at it).
"""

import math
import os
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from quadsym import design_gains, preset
from quadsym.derivations import paper
from quadsym.derivations.altitude import altitude_loop, altitude_thrust
from quadsym.derivations.citations import attitude_command_equations
from quadsym.derivations.collective import collective_thrust
from quadsym.derivations.errata import ERRATA
from quadsym.laws import rotors
from quadsym.laws.mixer import linear_mixer

NUMPY_OPS = SimpleNamespace(column=lambda items: np.array([float(v) for v in items]))


def _paper_text():
    env = os.environ.get("QUADSYM_PAPER")
    folder = Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "paper"
    files = sorted(folder.glob("*.txt")) if folder.is_dir() else ([folder] if folder.is_file() else [])
    if not files:
        pytest.skip(f"the paper's text is not in {folder} (set QUADSYM_PAPER to the folder or file)")
    return files[0].read_text()


def _vehicle():
    v = preset("ardrone2").vehicle
    return v, math.sqrt(v.mass * v.gravity / (4 * v.thrust_factor))


def _thrust(v, omega):
    mu, _ = rotors.rotor_wrench(NUMPY_OPS, omega, v.arm_length, v.thrust_factor, v.drag_factor)
    return float(mu)


# ---- (45) fed with (20) -------------------------------------------------------------------------

def test_45_is_the_hover_jacobian_of_the_thrust():
    """d mu / d dO_net at hover: central differences of (40) along (43)'s collective column = 8 t Omega_h."""
    v, oh = _vehicle()
    h = 1e-3 * oh
    numeric = (_thrust(v, [oh + h] * 4) - _thrust(v, [oh - h] * 4)) / (2 * h)
    derived = collective_thrust()
    s = derived["symbols"]
    value = float(derived["jacobian"].subs({s["t"]: v.thrust_factor, s["omega_h"]: oh}))
    assert numeric == pytest.approx(value, rel=1e-9)
    assert value == pytest.approx(8 * v.thrust_factor * oh, rel=1e-12)


@pytest.mark.parametrize("tilts", [(0.0, 0.1), (0.0, 0.3), (0.3, 0.3), (math.pi / 6, math.pi / 6)],
                         ids=["pitch0.1", "pitch0.3", "both0.3", "both_pi/6"])
def test_45_with_20_misses_the_thrust_at_a_tilt(tilts):
    """(43)+(45) with (20)'s w_d_dot give m g (1 - cos phi cos theta) too much thrust, 0.25 m g at Assumption 3's pi/6.

    The excess is second order in the tilt, the linearisation's own remainder 4 t dO_net^2 fourth order:
    it is not the linearisation's error but (20)'s gravity term, which (25) does not have."""
    v, oh = _vehicle()
    m, g = v.mass, v.gravity
    phi, theta = tilts
    cc = math.cos(phi) * math.cos(theta)
    mu_d = m * g / cc  # (19) for f_z,d = m g: hold altitude at the tilt
    w_20 = mu_d / m - g * cc  # (20)
    w_25 = mu_d / m - g  # (25)
    derived = collective_thrust()
    s = derived["symbols"]
    values = {s["m"]: m, s["g"]: g, s["t"]: v.thrust_factor, s["omega_h"]: oh, s["mu_d"]: mu_d,
              s["phi"]: phi, s["theta"]: theta}

    def flown(d_net):
        omega = linear_mixer(NUMPY_OPS, oh, d_net, 0.0, 0.0, 0.0)
        return _thrust(v, omega), 4 * v.thrust_factor * d_net**2  # exact (40); the neglected square term

    thrust, remainder = flown(rotors.net_speed_increment(m, v.thrust_factor, oh, w_20))
    excess = float(derived["excess"].subs(values))
    assert excess == pytest.approx(m * g * (1 - cc), rel=1e-12)
    assert thrust - mu_d == pytest.approx(excess + remainder, rel=1e-9)
    assert remainder < excess * (1 - cc) * 2  # O(tilt^4) against O(tilt^2)
    if tilts == (math.pi / 6, math.pi / 6):
        assert excess == pytest.approx(0.25 * m * g)
    # the same (45) with (25), or the corrected increment with (20), gives mu_d up to the remainder
    for d_net in (rotors.net_speed_increment(m, v.thrust_factor, oh, w_25),
                  float(derived["corrected_increment"].subs(values).subs(derived["w"], w_20))):
        thrust, remainder = flown(d_net)
        assert thrust - mu_d == pytest.approx(remainder, rel=1e-9)
        assert remainder < excess * (1 - cc) * 2


# ---- (26)-(28) ---------------------------------------------------------------------------------

def test_printed_26_28_have_no_altitude_feedback():
    """mu_d = m g (28) does not see e_z: the loop is a free double integrator, a constant force drifts z as F t^2/(2m)."""
    loop = altitude_loop("paper")
    s = loop["symbols"]
    assert altitude_thrust("paper") == s["m"] * s["g"]
    assert loop["gradient"] == sp.zeros(1, 3)
    assert sp.expand(loop["charpoly"] - s["s"] ** 3) == 0  # every pole at 0
    assert loop["steady_state"] is None
    assert sp.simplify(loop["error"] + s["F"] * s["t"] ** 2 / (2 * s["m"])) == 0  # z - z_d = F t^2 / (2 m)


def test_quadsym_altitude_keeps_the_designed_poles():
    """(24) with f_z,d of (11), as flown: the z loop has the designed poles and holds z under a constant force."""
    loop = altitude_loop("pid")
    s = loop["symbols"]
    wn, zeta, lam = sp.symbols("omega_n zeta lambda", positive=True)
    kr, ki = 2 * s["m"] * zeta * wn, s["m"] * wn**2  # (15)
    gains = {s["P"]: (kr * lam + ki) / (s["m"] * s["g"]), s["I"]: ki * lam / (s["m"] * s["g"]),
             s["D"]: (s["m"] * lam + kr) / (s["m"] * s["g"])}  # (29)
    designed = sp.expand((s["s"] + lam) * (s["s"] ** 2 + 2 * zeta * wn * s["s"] + wn**2))
    assert sp.expand(loop["charpoly"].subs(gains) - designed) == 0
    assert loop["steady_state"][1:, :] == sp.zeros(2, 1)  # e_z and its rate return to 0
    # and with the design's own z gains the roots are the designed ones
    g = design_gains(preset("ardrone2")).z
    poly = sp.Poly(loop["charpoly"].subs({s["P"]: g.p, s["I"]: g.i, s["D"]: g.d, s["g"]: 9.80665}), s["s"])
    roots = np.sort_complex(np.roots([float(c) for c in poly.all_coeffs()]))
    assert roots == pytest.approx(np.sort_complex(np.asarray(g.roots, dtype=complex)), abs=1e-9)


def test_altitude_with_a_mass_error_simulated():
    """10 % heavier than designed, hovering at z_d: (28) sinks 4 m in 3 s, quadsym's (24) returns to z_d."""
    v = preset("ardrone2").vehicle
    gains = design_gains(preset("ardrone2")).z
    s = altitude_loop("pid")["symbols"]
    true_mass = 1.1 * v.mass
    end = {}
    for altitude in ("paper", "pid"):
        mu = sp.lambdify((s["e"], s["e_dot"], s["sigma"]), altitude_thrust(altitude).subs(
            {s["m"]: v.mass, s["g"]: v.gravity, s["P"]: gains.p, s["I"]: gains.i, s["D"]: gains.d}))

        def rhs(_, x, mu=mu):  # x = (z - z_d, z_dot, int e_z)
            e, e_dot = -x[0], -x[1]
            return [x[1], mu(e, e_dot, x[2]) / true_mass - v.gravity, e]

        end[altitude] = solve_ivp(rhs, (0.0, 30.0), [0.0, 0.0, 0.0], dense_output=True, rtol=1e-9, atol=1e-12).sol
    drop = 0.1 * v.mass * v.gravity / true_mass * 3.0**2 / 2  # free fall of the unbalanced weight, 3 s
    assert end["paper"](3.0)[0] == pytest.approx(-drop, rel=1e-6) and drop > 4.0
    assert abs(end["pid"](30.0)[0]) < 1e-3 and abs(end["pid"](3.0)[0]) < 0.5


# ---- Sec. 7.3 ----------------------------------------------------------------------------------

def test_sec73_cites_a_gain_assumption_as_the_pid():
    """The Section-4 law is the pair defining theta_d and phi_d, (37)-(38); Sec. 7.3 prints (36), (37)."""
    law = attitude_command_equations()
    assert law == {"theta_d": "(37)", "phi_d": "(38)"}
    assert set(paper.SEC73_PID_CITATION_PRINTED) != set(law.values())
    assert "(36)" not in law.values() and paper.EQUATIONS_SEC4["(36)"] == "K_i = c3 I"


def test_sec73_citation_in_the_paper_text():
    """The transcription: the sentence of Sec. 7.3, (36) as printed, and Sec. 4's own '(37) and (38)'."""
    text = re.sub(r"\s+", " ", _paper_text())
    assert "proposed control algorithms in Section 4 used" in text and "functions (36), (37) used" in text
    assert "Ki = c3 I. (36)" in text
    assert "the final PID gains in equations (37) and (38)" in text


# ---- the record ---------------------------------------------------------------------------------

def test_new_errata_are_recorded_with_their_equations():
    text = {e.equations: e for e in ERRATA}
    assert any("(45)" in k and "(20)" in k for k in text)
    assert any("(26)" in k and "(28)" in k for k in text)
    assert any("7.3" in k for k in text)
