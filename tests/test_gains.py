"""Gains (15), (29)-(30), (34)-(38) and the roots they put the closed loop at."""

import itertools
import math

import numpy as np
import pytest

from quadsym import AxisDesign, Design, default_lam, design_gains, designed_roots, preset, preset_names


def _random_design(rng, base="ardrone2"):
    vehicle = preset(base).vehicle
    axes = {}
    for axis in "xyz":
        wn = rng.uniform(0.2, 10)
        zeta = rng.choice([rng.uniform(0.05, 0.95), rng.uniform(1.05, 3)])
        axes[axis] = AxisDesign(wn, zeta, rng.uniform(0.1, 10), axis=axis)
    return Design(vehicle, **axes)


def test_eq15_on_the_paper_design():
    """K_r = 2 m zeta wn and K_i = m wn^2 with the paper's identified pitch/roll values."""
    g = design_gains(preset("ardrone2"))
    assert g.x.kr == pytest.approx(2 * 0.42 * 0.60 * 1.26, rel=1e-15)
    assert g.x.ki == pytest.approx(0.42 * 1.26**2, rel=1e-15)
    assert g.y.kr == pytest.approx(2 * 0.42 * 0.59 * 1.22, rel=1e-15)
    assert g.y.ki == pytest.approx(0.42 * 1.22**2, rel=1e-15)


def test_pid_gains_match_the_designed_polynomial(rng):
    """g [D, P, I] are the coefficients of (s + lam)(s^2 + 2 zeta wn s + wn^2), expanded by numpy."""
    for design in [preset(n) for n in preset_names()] + [_random_design(rng) for _ in range(30)]:
        gains = design_gains(design)
        grav = design.vehicle.gravity
        for axis, ax in design.axes.items():
            want = np.polymul([1, ax.lam], [1, 2 * ax.damping_ratio * ax.natural_frequency, ax.natural_frequency**2])
            got = [1, grav * gains.axes[axis].d, grav * gains.axes[axis].p, grav * gains.axes[axis].i]
            np.testing.assert_allclose(got, want, rtol=1e-13)


def test_roots_at_designed_locations(rng):
    """Roots of the error cubic (numpy.roots of the gains) are -lam and -zeta wn +- j wn sqrt(1-zeta^2)."""
    for design in [preset(n) for n in preset_names()] + [_random_design(rng) for _ in range(30)]:
        for axis, g in design_gains(design).axes.items():
            ax = design.axes[axis]
            wn, zeta, lam = ax.natural_frequency, ax.damping_ratio, ax.lam
            if zeta < 1:
                want = [complex(-zeta * wn, math.sqrt(1 - zeta**2) * wn), complex(-zeta * wn, -math.sqrt(1 - zeta**2) * wn)]
            else:
                want = [-zeta * wn + wn * math.sqrt(zeta**2 - 1), -zeta * wn - wn * math.sqrt(zeta**2 - 1)]
            want = [complex(-lam)] + [complex(w) for w in want]
            # distinct roots: numpy.roots is accurate to ~1e-9 relative here
            separation = min(abs(a - b) for i, a in enumerate(want) for b in want[i + 1:])
            if separation > 1e-2 * wn:
                assert _matching_distance(g.roots, want) < 1e-9 * max(wn, lam)
            assert _matching_distance(designed_roots(wn, zeta, lam), want) < 1e-12 * max(wn, lam)


def _matching_distance(got, want):
    """Largest distance between two sets of 3 roots under their best pairing."""
    return min(max(abs(a - b) for a, b in zip(perm, want)) for perm in itertools.permutations(got))


def test_default_lambda_sits_under_the_pair():
    """With the default lam the three roots share the real part -zeta wn (zeta < 1): each preset's axes, lam reset."""
    for name in preset_names():
        base = preset(name)
        design = base.with_overrides(zeta=[base.axes[a].damping_ratio for a in ("x", "y", "z")])  # lam: default
        for g in design_gains(design).axes.values():
            assert g.lam == pytest.approx(default_lam(g.natural_frequency, g.damping_ratio))
            assert all(z.real == pytest.approx(-g.damping_ratio * g.natural_frequency, rel=1e-9) for z in g.roots)
    assert default_lam(2.0, 2.0) == pytest.approx(2.0 * (2.0 - math.sqrt(3.0)))


def test_pid_gains_do_not_depend_on_mass(rng):
    """P, I, D are normalised by m g, so they are mass-free while K_r, K_i scale with m."""
    base = preset("ardrone2")
    heavy = base.with_overrides(mass=base.vehicle.mass * 3.7)
    a, b = design_gains(base), design_gains(heavy)
    for axis in "xyz":
        for name in ("p", "i", "d"):
            assert getattr(b.axes[axis], name) == pytest.approx(getattr(a.axes[axis], name), rel=1e-14)
        assert b.axes[axis].kr == pytest.approx(3.7 * a.axes[axis].kr, rel=1e-14)
        assert b.axes[axis].ki == pytest.approx(3.7 * a.axes[axis].ki, rel=1e-14)


def test_to_dict_schema():
    d = design_gains(preset("crazyflie")).to_dict()
    assert set(d) == {"vehicle", "axes"}
    assert set(d["axes"]) == {"x", "y", "z"}
    for axis in d["axes"].values():
        assert set(axis) == {"wn", "zeta", "lam", "Kr", "Ki", "P", "I", "D", "roots"}
        assert len(axis["roots"]) == 3 and all(len(r) == 2 for r in axis["roots"])


@pytest.mark.parametrize("wn", [1.26, 30.6, 120.0])
def test_gains_table_columns_never_run_together(wn):
    """A fast outer design (the paper's way on a PX4 attitude loop gives wn 30) has I in the thousands: every
    row still splits into the header's columns, and each number reads back as the gain it shows."""
    from quadsym.outputs.gains_text import gains_table

    base = preset("ardrone2")
    design = base.with_overrides(wn=wn, zeta=0.9)
    gains = design_gains(design)
    lines = gains_table(gains).splitlines()
    header = lines[1].split()[:9]
    assert header == ["axis", "wn", "zeta", "lam", "Kr", "Ki", "P", "I", "D"]
    for line, (axis, g) in zip(lines[2:5], gains.axes.items()):
        fields = line.split()
        assert fields[0] == axis
        shown = [float(f) for f in fields[1:9]]
        want = [g.natural_frequency, g.damping_ratio, g.lam, g.kr, g.ki, g.p, g.i, g.d]
        assert shown == pytest.approx(want, rel=1e-3, abs=6e-4)
