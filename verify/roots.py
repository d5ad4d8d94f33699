"""Root locations: the closed loop's poles are where the design puts them.

Per axis, the roots of the sliding dynamics (14), s^2 + (K_r/m) s + K_i/m, and
of the outer-loop error cubic s^3 + gD s^2 + gP s + gI are computed
numerically from the gains and compared with the design's -lambda and
-zeta wn +- j wn sqrt(1 - zeta^2).

Run ``python -m quadsym.verify.roots [--vehicle NAME | --design FILE] [--out DIR] [--json]``.
"""

import itertools
import json
from pathlib import Path

import numpy as np

from quadsym.design.gains import design_gains, designed_pair, designed_roots

from .claims import Claim

__all__ = ["ROOT_TOLERANCE", "check_roots", "main"]

#: Largest distance between a computed and a designed root, relative to the axis' largest |root|.
ROOT_TOLERANCE = 1e-9


def _distance(got, want):
    """Largest root-to-root distance under the best pairing of two root sets."""
    got, want = list(got), list(want)
    return min(max(abs(a - b) for a, b in zip(perm, want)) for perm in itertools.permutations(got))


def check_roots(gains, tolerance=ROOT_TOLERANCE):
    """Check every axis' roots against the design.

    Parameters
    ----------
    gains : DesignGains
        Gains to check (from :func:`quadsym.design_gains`, possibly altered).
    tolerance : float, optional
        Allowed root error relative to the axis' largest root magnitude.

    Returns
    -------
    list of Claim
        Three per axis: sliding dynamics (14) roots, outer cubic roots, and
        stability (largest real part < 0).
    """
    m, g = gains.design.vehicle.mass, gains.design.vehicle.gravity
    claims = []
    for axis, ax in gains.axes.items():
        want = designed_roots(ax.natural_frequency, ax.damping_ratio, ax.lam)
        scale = max(abs(z) for z in want)
        pair = designed_pair(ax.natural_frequency, ax.damping_ratio)
        sliding = np.roots([1.0, ax.kr / m, ax.ki / m])
        cubic = np.roots([1.0, g * ax.d, g * ax.p, g * ax.i])
        e_sliding = _distance(sliding, pair) / scale
        e_cubic = _distance(cubic, want) / scale
        claims += [
            Claim(f"{axis}: roots of (14) at -zeta wn +- j wn sqrt(1-zeta^2)", e_sliding <= tolerance, e_sliding, tolerance),
            Claim(f"{axis}: roots of s^3+gDs^2+gPs+gI at -lam and the designed pair", e_cubic <= tolerance, e_cubic, tolerance),
            Claim(f"{axis}: outer loop stable (max real part, 1/s)", float(max(cubic.real)) < 0, float(max(cubic.real)), 0.0),
        ]
    return claims


def main(argv=None):
    """Check the roots of a design, print a summary, write roots.json and poles.png to --out.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (the design options of ``quadsym``, ``--out
        DIR``, ``--json``); default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 if every claim passes, 1 if one fails, 2 on a bad design.
    """
    from quadsym.design.options import DesignParser

    parser = DesignParser(prog="python -m quadsym.verify.roots", description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", help="write roots.json and poles.png here")
    parser.add_argument("--json", action="store_true", help="print the claims as JSON")
    args, design = parser.parse_design(argv)
    if design is None:
        return 2
    gains = design_gains(design)
    claims = check_roots(gains)
    passed = all(c.passed for c in claims)
    report = {"design": gains.design.name, "passed": passed, "claims": [c.to_dict() for c in claims]}
    if args.out:
        from quadsym.outputs.plots import pole_map_plot

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "roots.json").write_text(json.dumps(report, indent=2) + "\n")
        pole_map_plot(gains, out / "poles.png")
    if args.json:
        print(json.dumps(report))
    else:
        for c in claims:
            print(f"{'PASS' if c.passed else 'FAIL'}  {c.name}: {c.value:.3g} (bound {c.bound:g})")
    return 0 if passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
