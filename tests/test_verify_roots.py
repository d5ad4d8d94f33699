"""verify.roots passes good designs and rejects corrupted gains."""

import dataclasses
import json
import subprocess
import sys

import pytest

from quadsym import design_gains, preset, preset_names
from quadsym.verify.roots import check_roots


@pytest.mark.parametrize("name", preset_names())
def test_presets_pass(name):
    claims = check_roots(design_gains(preset(name)))
    assert len(claims) == 9 and all(c.passed for c in claims), [c for c in claims if not c.passed]


@pytest.mark.parametrize("gain, factor", [("p", 1.01), ("i", 0.99), ("d", 1.001), ("kr", 1.02), ("ki", 1.0001)])
def test_corrupted_gain_is_rejected(gain, factor):
    gains = design_gains(preset("ardrone2"))
    bad = dataclasses.replace(gains.x, **{gain: getattr(gains.x, gain) * factor})
    claims = check_roots(dataclasses.replace(gains, x=bad))
    assert not all(c.passed for c in claims if c.name.startswith("x:"))
    assert all(c.passed for c in claims if not c.name.startswith("x:"))


def test_unstable_gain_fails_stability():
    gains = design_gains(preset("ardrone2"))
    bad = dataclasses.replace(gains.y, d=-gains.y.d)
    claims = {c.name: c for c in check_roots(dataclasses.replace(gains, y=bad))}
    assert not claims["y: outer loop stable (max real part, 1/s)"].passed


def test_module_cli_writes_report_and_figure(tmp_path, clean_env):
    out = subprocess.run([sys.executable, "-m", "quadsym.verify.roots", "--vehicle", "crazyflie", "--out",
                          str(tmp_path), "--json"], capture_output=True, text=True, env=clean_env)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["passed"] and json.loads((tmp_path / "roots.json").read_text()) == report
    png = (tmp_path / "poles.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
