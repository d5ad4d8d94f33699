"""The example design files load, and say what they claim: ardrone2.toml is the embedded ardrone2 design
written out; crazyflie_slow.toml changes only the design of the crazyflie preset."""

import json
import subprocess
from pathlib import Path

import pytest

from quadsym import design_gains, load_design, preset

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_example_loads_and_has_gains(path):
    gains = design_gains(load_design(path))
    assert all(max(r.real for r in g.roots) < 0 for g in gains.axes.values())


def test_ardrone2_file_equals_the_preset():
    a, b = design_gains(load_design(EXAMPLES / "ardrone2.toml")), design_gains(preset("ardrone2"))
    assert a.to_dict()["axes"] == b.to_dict()["axes"]
    fa, fb = a.design.vehicle.to_dict(), b.design.vehicle.to_dict()
    assert set(fa) == set(fb)
    for key in fa:
        assert fa[key] == pytest.approx(fb[key], rel=1e-12) if key not in ("name", "notes") else True, key


def test_crazyflie_slow_keeps_the_vehicle_and_sets_the_design():
    design = load_design(EXAMPLES / "crazyflie_slow.toml")
    ours, theirs = design.vehicle.to_dict(), preset("crazyflie").vehicle.to_dict()
    assert {k: v for k, v in ours.items() if k != "name"} == {k: v for k, v in theirs.items() if k != "name"}
    assert [ax.natural_frequency for ax in design.axes.values()] == [1.5, 1.5, 1.5]
    assert [ax.lam for ax in design.axes.values()] == [1.2, 1.2, 1.2]


def test_cli_takes_an_example(quadsym_exe, clean_env):
    done = subprocess.run([quadsym_exe, "gains", "--design", str(EXAMPLES / "crazyflie_slow.toml"), "--json"],
                          capture_output=True, text=True, env=clean_env)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["axes"]["z"]["zeta"] == 0.9
