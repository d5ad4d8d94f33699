"""Property-based tests (hypothesis): gains, closed-loop poles, validation, inverse kinematics, limits.

Issue 7.4. For any valid design the poles the gains give are the designed
ones, checked three independent ways:

- the library's P, I, D closed around the plant they are defined for
  (g/s^2: angle -> position with a perfect attitude loop, small angles),
  with python-control's ``feedback``;
- the backstepping gains K_r, K_i in the law (11) around the point mass
  1/(m s^2), also with python-control, and the sliding dynamics (14);
- the laws as flown (``pid_function``, ``backstepping_function``) closed
  around the nonlinear model (5)-(6), linearised by CasADi at hover for any
  yaw; no small-angle algebra of the test's own.

The designed poles are computed here from wn, zeta, lam alone, never from
``quadsym.design.gains``. The inverse kinematics (17)-(19) are checked through the
forward map F = f R(eta)^T e_3, written here from elementary rotations
(3-2-1: R^T = Rz(psi) Ry(theta) Rx(phi)) and also taken from the library's
model (6).

Domains. The parameter classes accept every finite positive number; the
properties are drawn over wide but physical ranges (wn, zeta in [0.01, 100],
lam in [0.001, 1000], m in [0.001, 1000] kg, g in [0.1, 100] m/s^2,
forces up to 1e6 N) where double precision can resolve the claims. Beyond
them only the default lambda is checked
(``test_default_lambda_is_positive_and_exact_for_any_valid_zeta``).
"""

import itertools
import math
from functools import lru_cache

import control as ct
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from quadsym import (AxisDesign, Design, ParameterError, Vehicle, backstepping_function, default_lam,
                     design_gains, model_functions, pid_function, preset)
from quadsym.laws import equations as eq
from quadsym.laws.backend import casadi_ops
from quadsym.sim.closed_loop import LoopConfig
from quadsym.export.functions import STATUS_BITS, export_functions, outer_vector

EPS = np.finfo(float).eps
FAST = settings(max_examples=200, deadline=None)
CHEAP = settings(max_examples=500, deadline=None)

# --- strategies -------------------------------------------------------------------------------

WN = st.floats(1e-2, 1e2)
#: damping ratio, with the critical and nearly critical values (repeated roots) drawn often
ZETA = st.one_of(st.floats(1e-2, 1e2), st.sampled_from([1.0, 1.0 - 1e-9, 1.0 + 1e-9, 1.0 - 1e-4, 1.0 + 1e-4]))
#: None: the default lambda (for zeta = 1 it makes the three roots coincide)
LAM = st.one_of(st.none(), st.floats(1e-3, 1e3))
MASS = st.floats(1e-3, 1e3)
GRAVITY = st.floats(0.1, 100.0)
THRUST_FACTOR = 1e-5
VEHICLE = dict(name="prop", arm_length=0.2, thrust_factor=THRUST_FACTOR, drag_factor=2e-7,
               inertia=(3e-3, 3e-3, 5e-3))


def _vehicle(mass, gravity):
    return Vehicle(mass=mass, gravity=gravity, **VEHICLE)


@st.composite
def designs(draw):
    """A valid Design: random vehicle mass and g, and an independent (wn, zeta, lam) per axis."""
    vehicle = _vehicle(draw(MASS), draw(GRAVITY))
    axes = {a: AxisDesign(draw(WN), draw(ZETA), draw(LAM), axis=a) for a in "xyz"}
    return Design(vehicle, **axes)


def _uniform_design(wn, zeta, lam, mass=0.5, gravity=9.81):
    axis = {a: AxisDesign(wn, zeta, lam, axis=a) for a in "xyz"}
    return Design(_vehicle(mass, gravity), **axis)


#: hand-picked hard cases: triple root (zeta = 1, default lam), double root, nearly double,
#: widely separated scales
HARD_DESIGNS = [
    _uniform_design(2.0, 1.0, None),
    _uniform_design(2.0, 1.0, 0.5),
    _uniform_design(1.0, 1.0 + 1e-9, 1.0),
    _uniform_design(1e-2, 0.3, 1e3, mass=1e3),
    _uniform_design(1e2, 1e2, None, mass=1e-3),
]


def _examples(*designs_):
    def wrap(fn):
        for d in designs_:
            fn = example(design=d)(fn)
        return fn

    return wrap


# --- the design's claim, computed here ----------------------------------------------------------

def _designed_roots(wn, zeta, lam):
    """-lam and the roots of s^2 + 2 zeta wn s + wn^2 (without cancellation for zeta > 1)."""
    if zeta < 1.0:
        wd = wn * math.sqrt((1.0 - zeta) * (1.0 + zeta))
        pair = [complex(-zeta * wn, wd), complex(-zeta * wn, -wd)]
    else:
        fast = -wn * (zeta + math.sqrt((zeta - 1.0) * (zeta + 1.0)))
        pair = [complex(fast), complex(wn * wn / fast)]  # product of the roots is wn^2
    return [complex(-lam)] + pair


def _designed_polynomial(wn, zeta, lam):
    """(s + lam)(s^2 + 2 zeta wn s + wn^2), highest power first."""
    return np.polymul([1.0, lam], [1.0, 2.0 * zeta * wn, wn * wn])


def _assert_roots(got, want, what=""):
    """Every designed root is matched by a computed one (best pairing), to rounding.

    The tolerance is 1e-9 of the largest root, widened where designed roots
    (nearly) coincide: a root of multiplicity k moves by ~eps^(1/k) under
    rounding, first order ~eps (scale / separation)^2; capped at 5 eps^(1/3).
    """
    got = [complex(z) for z in np.ravel(got)]
    assert len(got) == len(want), (what, got, want)
    scale = max(abs(z) for z in want)
    tol = []
    for k, r in enumerate(want):
        separation = min(abs(r - q) for j, q in enumerate(want) if j != k) / scale
        widened = 30 * EPS / separation**2 if separation > 0 else math.inf
        tol.append(scale * max(1e-9, min(widened, 5 * EPS ** (1 / 3))))
    best = min(itertools.permutations(got), key=lambda p: max(abs(a - b) / t for a, b, t in zip(p, want, tol)))
    errors = [abs(a - b) for a, b in zip(best, want)]
    assert all(e <= t for e, t in zip(errors, tol)), (what, best, want, errors, tol)


def _assert_polynomial(got, want, what="", rtol=1e-12, atol=0.0):
    got = np.real_if_close(np.asarray(got, dtype=complex) / got[0])
    assert np.all(np.abs(got - want) <= rtol * np.abs(want) + atol), (what, got, want)


# --- 1. gains -> designed poles ----------------------------------------------------------------

@FAST
@given(design=designs())
@_examples(*HARD_DESIGNS)
def test_pid_gains_put_the_outer_loop_at_the_designed_poles(design):
    """C(s) = P + I/s + D s around g/s^2: closed-loop poles -lam, -zeta wn +- wn sqrt(zeta^2 - 1).

    Units (gains.py): P, I, D are angle per metre (z: thrust per m g), so the
    plant is g/s^2 (x'' = g theta near hover, z'' = g (mu/(m g) - 1)); they do
    not depend on m.
    """
    g = design.vehicle.gravity
    for axis, k in design_gains(design).axes.items():
        ax = design.axes[axis]
        controller = ct.tf([k.d, k.p, k.i], [1.0, 0.0])
        plant = ct.tf([g], [1.0, 0.0, 0.0])
        loop = ct.feedback(controller * plant, 1)
        _assert_polynomial(loop.den[0][0], _designed_polynomial(ax.natural_frequency, ax.damping_ratio, ax.lam), axis)
        want = _designed_roots(ax.natural_frequency, ax.damping_ratio, ax.lam)
        _assert_roots(loop.poles(), want, axis)
        _assert_roots(k.roots, want, f"{axis}: AxisGains.roots")
        assert max(z.real for z in loop.poles()) < 0


@FAST
@given(design=designs())
@_examples(*HARD_DESIGNS)
def test_backstepping_gains_put_the_exact_loop_at_the_designed_poles(design):
    """K_r, K_i in (11) around the point mass 1/(m s^2), and the sliding dynamics (14).

    With r = e' + lam e and rho = int r, (11) minus the feed-forward is
    F = m lam r - m lam^2 e + K_r r + K_i rho, i.e. on E(s):
    C(s) = m lam s + (K_r + K_i/s)(s + lam).
    """
    m = design.vehicle.mass
    for axis, k in design_gains(design).axes.items():
        ax = design.axes[axis]
        wn, zeta, lam = ax.natural_frequency, ax.damping_ratio, ax.lam
        want = _designed_roots(wn, zeta, lam)
        pi_part = ct.tf([k.kr, k.ki], [1.0, 0.0]) * ct.tf([1.0, lam], [1.0])
        controller = ct.tf([m * lam, 0.0], [1.0]) + pi_part
        loop = ct.feedback(controller * ct.tf([1.0], [m, 0.0, 0.0]), 1)
        _assert_polynomial(loop.den[0][0], _designed_polynomial(wn, zeta, lam), axis)
        _assert_roots(loop.poles(), want, axis)
        # (14): m r'' + K_r r' + K_i r = 0 has the designed pair
        _assert_roots(np.roots([m, k.kr, k.ki]), want[1:], f"{axis}: (14)")


@lru_cache(maxsize=None)
def _flown_linearisations():
    """Jacobians at hover of the error dynamics the flown laws give with the nonlinear model (5)-(6).

    State z = (integral, e, e_dot), 9 entries; perfect attitude (eta = eta_d,
    thrust = mu_d); the model is not linearised by hand.
    """
    import casadi as ca

    force_model = model_functions().earth_translational
    z = ca.SX.sym("z", 9)
    integral, e, e_dot = z[0:3], z[3:6], z[6:9]
    psi, m, g = ca.SX.sym("psi"), ca.SX.sym("m"), ca.SX.sym("g")
    zero = ca.SX.zeros(3)
    gains = {name: ca.SX.sym(name, 3) for name in ("p", "i", "d", "lam", "kr", "ki")}
    fz_min = ca.SX.sym("fz_min")

    pid = pid_function("pid")(xi=zero, xi_dot=zero, xi_d=e, xi_dot_d=e_dot, xi_ddot_d=zero, sigma=integral,
                              psi=psi, m=m, g=g, p=gains["p"], i=gains["i"], d=gains["d"])
    acc = force_model(ca.vertcat(pid["phi_d"], pid["theta_d"], psi), pid["mu_d"], m, g)
    flow = ca.vertcat(pid["sigma_dot"], e_dot, -acc)  # e'' = xi_d'' - xi'' with xi_d'' = 0
    pid_fn = ca.Function("pid_lin", [psi, m, g, gains["p"], gains["i"], gains["d"]],
                         [ca.substitute(ca.jacobian(flow, z), z, ca.DM.zeros(9))])

    bs = backstepping_function()(xi=zero, xi_dot=zero, xi_d=e, xi_dot_d=e_dot, xi_ddot_d=zero, rho=integral,
                                 psi_d=psi, m=m, g=g, lam=gains["lam"], kr=gains["kr"], ki=gains["ki"],
                                 fz_min=fz_min)
    acc = force_model(ca.vertcat(bs["phi_d"], bs["theta_d"], psi), bs["mu_d"], m, g)
    flow = ca.vertcat(bs["rho_dot"], e_dot, -acc)
    bs_fn = ca.Function("bs_lin", [psi, m, g, gains["lam"], gains["kr"], gains["ki"], fz_min],
                        [ca.substitute(ca.jacobian(flow, z), z, ca.DM.zeros(9))])
    return pid_fn, bs_fn


def _characteristic_polynomial(a):
    """det(sI - A) of a 3x3 matrix from trace, principal minors and determinant."""
    minors = sum(a[i, i] * a[j, j] - a[i, j] * a[j, i] for i, j in ((0, 1), (0, 2), (1, 2)))
    return np.array([1.0, -np.trace(a), minors, -np.linalg.det(a)])


@FAST
@given(design=designs(), psi=st.floats(-4 * math.pi, 4 * math.pi), controller=st.sampled_from(["pid", "backstepping"]))
@example(design=HARD_DESIGNS[0], psi=0.0, controller="pid")
@example(design=HARD_DESIGNS[0], psi=2.5, controller="backstepping")
@example(design=HARD_DESIGNS[2], psi=-1.0, controller="pid")
@example(design=HARD_DESIGNS[3], psi=1.0, controller="backstepping")
def test_flown_laws_linearised_at_hover_have_the_designed_poles(design, psi, controller):
    """The laws as flown, around the nonlinear model at hover and any yaw: decoupled axes, designed poles."""
    pid_fn, bs_fn = _flown_linearisations()
    gains = design_gains(design)
    v = design.vehicle
    if controller == "pid":
        a = np.array(pid_fn(psi, v.mass, v.gravity, gains.vector("p"), gains.vector("i"), gains.vector("d")))
    else:
        a = np.array(bs_fn(psi, v.mass, v.gravity, gains.vector("lam"), gains.vector("kr"), gains.vector("ki"),
                           0.1 * v.mass * v.gravity))
    for k, axis in enumerate("xyz"):
        ax = design.axes[axis]
        rows = [k, 3 + k, 6 + k]
        others = [j for j in range(9) if j not in rows]
        block = a[np.ix_(rows, rows)]
        # yaw rotates x into y in the attitude, never in the closed loop
        assert np.abs(a[np.ix_(rows, others)]).max() <= 1e-12 * np.abs(a).max(), (axis, a)
        want = _designed_roots(ax.natural_frequency, ax.damping_ratio, ax.lam)
        # (11) as written, m lam r - m lam^2 e, cancels m lam^2 in the s coefficient: rounding ~eps lam^2
        atol = np.array([0.0, 0.0, 16 * EPS * ax.lam**2, 0.0]) if controller == "backstepping" else 0.0
        _assert_polynomial(_characteristic_polynomial(block),
                           _designed_polynomial(ax.natural_frequency, ax.damping_ratio, ax.lam), axis,
                           rtol=1e-12, atol=atol)
        _assert_roots(np.linalg.eigvals(block), want, axis)


@CHEAP
@given(wn=st.floats(1e-2, 1e2), zeta=st.floats(1e-2, 1e2))
@example(wn=1.0, zeta=1.0)
def test_default_lambda_sits_at_the_slowest_designed_pole(wn, zeta):
    """default_lam: zeta wn under the complex pair; wn (zeta - sqrt(zeta^2 - 1)) for zeta >= 1."""
    slowest = min(abs(z.real) for z in _designed_roots(wn, zeta, 1.0)[1:])
    lam = AxisDesign(wn, zeta).lam
    assert lam > 0
    assert lam == pytest.approx(slowest, rel=1e-13)
    assert default_lam(wn, zeta) == lam


@CHEAP
@given(wn=st.floats(1e-100, 1e100), zeta=st.floats(1e-100, 1e150))
@example(wn=1.0, zeta=1e8)  # wn (zeta - sqrt(zeta^2 - 1)) in floats: 0.0, an invalid lam
@example(wn=1.0, zeta=1e6)
def test_default_lambda_is_positive_and_exact_for_any_valid_zeta(wn, zeta):
    """Over the whole range the parameters accept: lam > 0 and equal to the slowest pole to rounding.

    The reference is the printed form wn (zeta - sqrt(zeta^2 - 1)) in mpmath
    with enough digits (40 + 2 log10 zeta) to survive its cancellation.
    """
    import mpmath

    lam = AxisDesign(wn, zeta).lam
    assert lam > 0 and math.isfinite(lam)
    with mpmath.workdps(40 + 2 * max(0, math.ceil(math.log10(zeta)))):
        w, z = mpmath.mpf(wn), mpmath.mpf(zeta)
        want = float(w * z if zeta < 1 else w * (z - mpmath.sqrt(z * z - 1)))
    assert lam == pytest.approx(want, rel=1e-13)


@CHEAP
@given(wn=WN, zeta=ZETA, lam=LAM, m1=MASS, m2=MASS, gravity=GRAVITY)
def test_pid_gains_are_mass_free_and_backstepping_gains_scale_with_mass(wn, zeta, lam, m1, m2, gravity):
    """P, I, D are normalised by m g (mass-free); K_r, K_i are proportional to m."""
    a = design_gains(_uniform_design(wn, zeta, lam, m1, gravity)).x
    b = design_gains(_uniform_design(wn, zeta, lam, m2, gravity)).x
    for name in ("p", "i", "d"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-13)
    assert b.kr / m2 == pytest.approx(a.kr / m1, rel=1e-13)
    assert b.ki / m2 == pytest.approx(a.ki / m1, rel=1e-13)


# --- 2. validation -----------------------------------------------------------------------------

#: numbers no parameter may take: <= 0 (with -0.0 and -inf), NaN, +inf
BAD = st.one_of(st.floats(max_value=0.0, allow_nan=False), st.just(math.nan), st.just(math.inf),
                st.just(-math.inf), st.just(-0.0))


def _assert_names(info, parameter):
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, ParameterError)
    assert err.parameter == parameter and str(err).startswith(parameter), (err.parameter, str(err))
    assert "finite number > 0" in str(err)


@CHEAP
@given(field=st.sampled_from(["natural_frequency", "damping_ratio", "lam"]), bad=BAD, wn=WN, zeta=ZETA,
       lam=st.floats(1e-3, 1e3), axis=st.sampled_from(["x", "y", "z", "roll"]))
def test_bad_axis_design_is_a_value_error_naming_the_parameter(field, bad, wn, zeta, lam, axis):
    kwargs = dict(natural_frequency=wn, damping_ratio=zeta, lam=lam)
    kwargs[field] = bad
    with pytest.raises(ParameterError) as info:
        AxisDesign(**kwargs, axis=axis)
    short = {"natural_frequency": "wn", "damping_ratio": "zeta", "lam": "lam"}[field]
    _assert_names(info, f"{short} ({axis} axis)")


@CHEAP
@given(field=st.sampled_from(["mass", "gravity"]), bad=BAD, mass=MASS, gravity=GRAVITY,
       via=st.sampled_from(["vehicle", "override"]))
def test_bad_mass_or_gravity_is_a_value_error_naming_the_parameter(field, bad, mass, gravity, via):
    values = {"mass": mass, "gravity": gravity, field: bad}
    with pytest.raises(ParameterError) as info:
        if via == "vehicle":
            _vehicle(values["mass"], values["gravity"])
        else:
            preset("ardrone2").with_overrides(**values)
    _assert_names(info, "mass" if field == "mass" else "g")


@CHEAP
@given(which=st.sampled_from(["wn", "zeta", "lam"]), index=st.integers(0, 2), bad=BAD)
def test_bad_override_is_rejected_before_any_gain_is_computed(which, index, bad):
    values = [1.0, 1.0, 1.0]
    values[index] = bad
    with pytest.raises(ParameterError) as info:
        design_gains(preset("crazyflie").with_overrides(**{which: values}))
    _assert_names(info, f"{which} ({'xyz'[index]} axis)")


# --- 3. inverse kinematics (17)-(19) -------------------------------------------------------------

def _thrust_direction(phi, theta, psi):
    """R(eta)^T e_3 from elementary rotations: Rz(psi) Ry(theta) Rx(phi) e_3 (body z in the Earth frame)."""
    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    return rz(psi) @ ry(theta) @ rx(phi) @ np.array([0.0, 0.0, 1.0])


@lru_cache(maxsize=None)
def _inverse_kinematics():
    """The library's (17)-(19), eq.inverse_kinematics, as a numeric CasADi Function."""
    import casadi as ca

    force, psi, fz_min = ca.SX.sym("F", 3), ca.SX.sym("psi"), ca.SX.sym("fz_min")
    outputs = eq.inverse_kinematics(casadi_ops(), force, psi, fz_min)
    return ca.Function("ik", [force, psi, fz_min], list(outputs))


def _ik(force, psi, fz_min):
    return [float(v) for v in _inverse_kinematics()(force, psi, fz_min)]


HORIZONTAL = st.floats(-1e6, 1e6)
VERTICAL = st.floats(1e-6, 1e6)
YAW = st.floats(-4 * math.pi, 4 * math.pi)


@CHEAP
@given(fx=HORIZONTAL, fy=HORIZONTAL, fz=VERTICAL, psi=YAW, floor=st.floats(0.0, 1.0))
@example(fx=1e6, fy=-1e6, fz=1e-6, psi=0.3, floor=1.0)  # nearly horizontal thrust
@example(fx=0.0, fy=0.0, fz=1.0, psi=2.0, floor=0.0)
def test_inverse_kinematics_reproduce_the_desired_force(fx, fy, fz, psi, floor):
    """f R(phi_d, theta_d, psi)^T e_3 = F_d wherever f_z >= fz_min (here fz_min = floor * f_z, f_z > 0)."""
    force = np.array([fx, fy, fz])
    phi, theta, mu, limited = _ik(force, psi, floor * fz)
    assert limited == 0
    assert mu > 0 and abs(phi) <= math.pi / 2 and abs(theta) <= math.pi / 2
    norm = np.linalg.norm(force)
    realised = mu * _thrust_direction(phi, theta, psi)
    assert np.linalg.norm(realised - force) <= 1e-13 * norm, (realised, force)
    # the library's (6) uses the same frame convention
    model = np.array(model_functions().force([phi, theta, psi], mu)).ravel()
    assert np.linalg.norm(model - realised) <= 1e-13 * norm
    assert mu == pytest.approx(norm, rel=1e-14)  # (19): R orthogonal, |F_d| = mu_d


@CHEAP
@given(ux=st.floats(-5, 5), uy=st.floats(-5, 5), fz=VERTICAL, psi=YAW)
def test_inverse_kinematics_equal_eqs_17_to_19_as_printed(ux, uy, fz, psi):
    """At tilts the printed forms resolve (|F_h| <= 7 f_z, < 82 deg): tan^-1 of (17)-(18), (19) by division."""
    fx, fy = ux * fz, uy * fz
    phi, theta, mu, _ = _ik([fx, fy, fz], psi, 0.0)
    theta_p = math.atan((fx * math.cos(psi) + fy * math.sin(psi)) / fz)  # (17)
    phi_p = math.atan(math.cos(theta_p) * (fx * math.sin(psi) - fy * math.cos(psi)) / fz)  # (18)
    mu_p = fz / (math.cos(phi_p) * math.cos(theta_p))  # (19)
    assert theta == pytest.approx(theta_p, rel=1e-13, abs=1e-15)
    assert phi == pytest.approx(phi_p, rel=1e-13, abs=1e-15)
    assert mu == pytest.approx(mu_p, rel=1e-13)


@CHEAP
@given(fx=HORIZONTAL, fy=HORIZONTAL, fz=st.floats(-1e6, 1.0), floor=st.floats(1e-3, 1e3), psi=YAW)
def test_inverse_kinematics_below_the_floor_keep_the_horizontal_force(fx, fy, fz, floor, psi):
    """f_z < fz_min (down to -1e6 N): flagged, finite, tilt < pi/2, realises (f_x, f_y, fz_min)."""
    fz = fz * floor  # at most the floor
    phi, theta, mu, limited = _ik([fx, fy, fz], psi, floor)
    assert limited == (1.0 if fz < floor else 0.0)
    assert all(math.isfinite(v) for v in (phi, theta, mu))
    assert abs(phi) < math.pi / 2 and abs(theta) < math.pi / 2 and mu > 0
    want = np.array([fx, fy, floor])
    realised = mu * _thrust_direction(phi, theta, psi)
    assert np.linalg.norm(realised - want) <= 1e-13 * np.linalg.norm(want)


def _state(bound):
    return st.lists(st.floats(-bound, bound), min_size=3, max_size=3)


@FAST
@given(design=designs(), xi=_state(10), xi_dot=_state(5), xi_d=_state(10), xi_dot_d=_state(5),
       xi_ddot_d=_state(5), rho=_state(5), psi=YAW)
def test_backstepping_law_attitude_and_thrust_realise_its_force(design, xi, xi_dot, xi_d, xi_dot_d, xi_ddot_d,
                                                                rho, psi):
    """The flown exact law: wherever its F_d has f_z >= fz_min, mu_d R(eta_d)^T e_3 = F_d; else f_z -> fz_min."""
    from quadsym import tracker_parameters

    params = tracker_parameters(design)
    out = backstepping_function()(xi=xi, xi_dot=xi_dot, xi_d=xi_d, xi_dot_d=xi_dot_d, xi_ddot_d=xi_ddot_d,
                                  rho=rho, psi_d=psi, **params)
    force = np.array(out["F_d"]).ravel()
    phi, theta, mu = (float(out[k]) for k in ("phi_d", "theta_d", "mu_d"))
    floored = force[2] < params["fz_min"]
    assert float(out["fz_limited"]) == (1.0 if floored else 0.0)
    want = force.copy()
    want[2] = max(force[2], params["fz_min"])
    realised = mu * _thrust_direction(phi, theta, psi)
    assert np.linalg.norm(realised - want) <= 1e-13 * np.linalg.norm(want)
    # (20) w_d' = mu_d/m - g cos(phi_d) cos(theta_d), as printed
    w_dot = mu / params["m"] - params["g"] * math.cos(phi) * math.cos(theta)
    assert float(out["w_d_dot"]) == pytest.approx(w_dot, rel=1e-9, abs=1e-9 * (mu / params["m"] + params["g"]))


# --- 4. limits of the outer law as exported (parametric, as in the firmware) -----------------------

@lru_cache(maxsize=None)
def _outer_function(controller):
    return export_functions(LoopConfig(preset("ardrone2"), controller))["outer"]


def _unclipped_thrust(cfg, meas, ref, integ):
    """mu_d of the law before the thrust limits (same inputs as the outer law: psi = 0)."""
    from quadsym import tracker_parameters

    law = tracker_parameters(cfg.design, cfg.controller)
    args = dict(xi=meas[0:3], xi_dot=meas[3:6], xi_d=ref[0:3], xi_dot_d=ref[3:6], xi_ddot_d=ref[6:9], **law)
    if cfg.controller == "pid":
        return float(pid_function("pid")(sigma=integ, psi=0, **args)["mu_d"])
    return float(backstepping_function()(rho=integ, psi_d=0, **args)["mu_d"])


@FAST
@given(design=designs(), controller=st.sampled_from(["pid", "backstepping"]), tilt=st.floats(1e-3, 1.5),
       meas=st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6),
       ref=st.lists(st.floats(-1e3, 1e3), min_size=9, max_size=9),
       integ=_state(1e3), prev_ref=_state(1e3), armed=st.sampled_from([0.0, 1.0]))
def test_outer_law_never_exceeds_its_tilt_and_thrust_limits(design, controller, tilt, meas, ref, integ, prev_ref,
                                                            armed):
    """Any finite measurement, reference and integrator: |phi_d|, |theta_d| <= tilt, thrust in limits.

    The limits are computed here from the design: tilt as configured, thrust
    in [0.1 m g, 4 t Omega_max^2]. Status bits and conditional integration
    agree with the clipping.
    """
    cfg = LoopConfig(design, controller, tilt_limit=tilt)
    prm = outer_vector(cfg)
    dt, psi_d = prm[24], 0.0  # the nominal period (OUTER_LAYOUT's 'period'), no yaw
    cmd, integ_next, status, flown = _outer_function(controller)(meas, ref, integ, prev_ref, armed, prm, dt, psi_d)
    cmd, integ_next, status = np.array(cmd).ravel(), np.array(integ_next).ravel(), int(float(status))
    flown = np.array(flown).ravel()
    v = design.vehicle
    m, g = v.mass, v.gravity
    thrust_min, thrust_max = 0.1 * m * g, 4 * THRUST_FACTOR * v.max_rotor_speed**2
    assert np.isfinite(cmd).all() and np.isfinite(integ_next).all()
    phi_d, theta_d, psi_d, mu_d, w_dot = cmd
    assert abs(phi_d) <= tilt and abs(theta_d) <= tilt and psi_d == 0
    assert thrust_min <= mu_d <= thrust_max
    # the setpoint envelope, from LoopConfig's defaults: outside it the previous position is flown, at rest
    r = np.array(ref)
    inside = (np.linalg.norm(r[3:6]) <= cfg.max_setpoint_speed and np.linalg.norm(r[6:9]) <= cfg.max_setpoint_accel
              and np.linalg.norm(r[0:3] - np.array(meas[0:3])) <= cfg.max_setpoint_distance)
    assert bool(status & STATUS_BITS["bad_setpoint"]) == (not inside)
    if not inside:
        r = np.concatenate([prev_ref, np.zeros(6)])
    np.testing.assert_array_equal(flown, r[0:3])
    # w_d' = mu_d/m - g cos(phi) cos(theta) of the clipped thrust: within [mu_min/m - g, mu_max/m], up to the
    # rounding of the outer law's correction w + (clipped - mu)/m, which cancels ~eps |mu|/m (mu: the law's own
    # thrust, or the tilt-compensated one, at most 1/cos(tilt)^2 times more)
    unclipped = abs(_unclipped_thrust(cfg, meas, list(r), integ)) / math.cos(tilt) ** 2
    slack = 1e-9 * (thrust_max / m + g) + 16 * EPS * unclipped / m
    assert thrust_min / m - g - slack <= w_dot <= thrust_max / m + slack
    # status: a flagged axis sits at its limit
    for k, (bit, angle) in enumerate([("tilt_x", theta_d), ("tilt_y", phi_d), ("thrust", None)]):
        held = bool(status & STATUS_BITS[bit])
        if bit == "thrust":
            assert not held or any(math.isclose(mu_d, t, rel_tol=1e-15) for t in (thrust_min, thrust_max))
        else:
            assert not held or abs(angle) == pytest.approx(tilt, rel=1e-15)
    # the integrator's force stays within what the limits allow: K_i rho, rho = e + lambda sigma for the PID
    # (while it integrates: armed and not on the ground, z <= 1 cm with the thrust at most the weight)
    if armed == 0 or (meas[2] <= 0.01 and mu_d <= m * g):
        return
    gains = design_gains(design)
    ki, lam = np.array(gains.vector("ki")), np.array(gains.vector("lam"))
    rho = integ_next if controller == "backstepping" else (r[0:3] - np.array(meas[0:3])) + lam * integ_next
    force = ki * rho
    horizontal = m * g * math.tan(tilt)
    # rho = e + lambda sigma cancels: e.g. e = 903 m against lambda sigma = -903 m leaves rounding of 903 eps,
    # which K_i multiplies; the slack is that rounding, beside the relative 1e-9
    cancelled = ki * (np.abs(r[0:3] - np.array(meas[0:3])) + np.abs(lam * integ_next))
    scale = 1e-9 * (abs(force) + horizontal + thrust_max) + 16 * EPS * cancelled
    assert np.all(np.abs(force[0:2]) <= horizontal + scale[0:2])
    assert thrust_min - m * g - scale[2] <= force[2] <= thrust_max - m * g + scale[2]
