"""The certificate over an identified [inner] interval (issue 20, point 4), and one inner model from the
design file through tune and back to verify (point 1)."""

import itertools
import json
import math

import pytest

from quadsym import design_from_mapping
from quadsym.design.design_file import design_to_toml, load_design
from quadsym.verify.certificate import certify
from quadsym.verify.interval import certify_interval, interval_models

CHANNEL = {"wn": 25.0, "zeta": 0.7, "lag_s": 0.072, "delay_s": 0.0}


def _design(pitch_interval, roll_interval=None, wn=0.6):
    inner = {"model": "second-order", "pitch": {**CHANNEL, "interval": pitch_interval}, "roll": dict(CHANNEL)}
    if roll_interval:
        inner["roll"]["interval"] = roll_interval
    return design_from_mapping({"name": "interval", "preset": "crazyflie", "design": {"wn": wn, "zeta": 0.7},
                                "inner": inner})


def test_the_models_are_the_corners_of_every_channel_and_seeded_samples():
    design = _design({"wn": [20.0, 30.0], "delay_s": [0.0, 0.03]}, {"zeta": [0.5, 0.9]})
    models = interval_models(design.inner, samples=5, seed=3)
    labels = [m[0] for m in models]
    assert labels == ["nominal"] + [f"corner {k}" for k in range(1, 5)] + [f"sample {k}" for k in range(1, 6)]
    corners = [values for label, values, _ in models if label.startswith("corner")]
    # every corner of each channel's own box is visited (pitch: 2 x 2, roll: 2)
    pitch = {(c["pitch"]["wn"], c["pitch"]["delay_s"]) for c in corners}
    assert pitch == set(itertools.product((20.0, 30.0), (0.0, 0.03)))
    assert {c["roll"]["zeta"] for c in corners} == {0.5, 0.9}
    for label, values, model in models:
        assert not model.has_interval  # the models are vehicles, not intervals
        assert 20.0 <= model.pitch.natural_frequency <= 30.0 and 0.0 <= model.pitch.delay <= 0.03
        assert 0.5 <= model.roll.damping_ratio <= 0.9 and model.roll.natural_frequency == 25.0
    samples = [values for label, values, _ in models if label.startswith("sample")]
    # a Latin hypercube: each of the 5 strata of every parameter holds one sample
    for channel, key, lo, hi in (("pitch", "wn", 20.0, 30.0), ("pitch", "delay_s", 0.0, 0.03), ("roll", "zeta", 0.5, 0.9)):
        strata = sorted(int((s[channel][key] - lo) / (hi - lo) * 5) for s in samples)
        assert strata == [0, 1, 2, 3, 4], (channel, key)
    assert interval_models(design.inner, 5, 3) == models  # seeded
    assert interval_models(design.inner, 5, 4)[-1] != models[-1]
    assert len(interval_models(_design({}).inner, 5)) == 1  # no interval: the point estimate


def test_the_certificate_names_the_worst_model_per_claim():
    """A delay interval on pitch: the delay-margin claim's worst model is the longest delay, and its margin is
    the nominal's less the extra delay (an added pure delay leaves |L| and the crossover alone: DM - d)."""
    design = _design({"delay_s": [0.0, 0.05]})
    cert = certify_interval(design, fly=False, samples=1, seed=0)
    data = json.loads(json.dumps(cert.to_dict()))
    assert data["point_estimate"] is False and data["interval"]["corners"] == 2 and data["interval"]["samples"] == 1
    assert [m["label"] for m in data["interval"]["models"]] == ["nominal", "corner 1", "corner 2", "sample 1"]
    hold = next(w for w in data["interval"]["worst"] if "zero-order hold" in w["claim"])
    corner = next(m for m in data["interval"]["models"] if m["label"] == hold["model"])
    assert corner["values"] == {"pitch": {"delay_s": 0.05}}
    nominal = certify(_design({}), fly=False)
    x_margin = nominal.margins["axes"]["x"]["delay_margin_s"]
    assert x_margin < nominal.margins["axes"]["y"]["delay_margin_s"] + 1e-12  # x (pitch, same as roll) binds
    assert hold["value"] == pytest.approx(x_margin - 0.05, rel=1e-6)
    # every claim's value is the worst over the models, and passes only where it passes at every model
    assert len(data["claims"]) == len(data["interval"]["worst"]) == len(nominal.claims)
    for claim, worst in zip(data["claims"], data["interval"]["worst"]):
        assert claim["name"] == worst["claim"] and claim["passed"] == (not worst["failed_at"])


def _rhp(design, axis="x", order=6):
    """Right-half-plane roots of den_L + num_L, L = g (D s^2 + P s + I)/s x G(s)/s^2 x Pade (numpy, by hand)."""
    import control as ct
    import numpy as np

    from quadsym import design_gains

    g, grav = design_gains(design).axes[axis], design.vehicle.gravity
    channel = design.inner.channel(axis)
    num, den = channel.lag_coefficients
    pn, pd = ct.pade(channel.delay, order) if channel.delay > 0 else ([1.0], [1.0])
    num_l = np.polymul(np.polymul([grav * g.d, grav * g.p, grav * g.i], num), pn)
    den_l = np.polymul(np.polymul([1.0, 0.0, 0.0, 0.0], den), pd)
    return int(np.count_nonzero(np.roots(np.polyadd(den_l, num_l)).real > 0))


def test_an_interval_that_reaches_instability_fails_where_the_point_estimate_passes():
    """The pitch delay's interval reaches 1 s, beyond the loop's 0.74 s delay margin: certified at the point
    estimate, the certificate over the interval fails, at the long-delay corner only, with no margin there."""
    design = _design({"delay_s": [0.0, 1.0]})
    point = certify(design, fly=False)
    assert point.passed and point.to_dict()["point_estimate"] is True
    cert = certify_interval(design, fly=False, samples=0)
    assert not cert.passed
    long_delay = next(m for m in cert.interval["models"] if m["values"] == {"pitch": {"delay_s": 1.0}})
    assert _rhp(design.with_inner(interval_models(design.inner, 0)[2][2])) > 0  # that corner is unstable indeed
    hold = next(w for w in cert.interval["worst"] if "zero-order hold" in w["claim"])
    assert hold["failed_at"] == [long_delay["label"]] and math.isnan(hold["value"])
    stable = next(w for w in cert.interval["worst"] if w["claim"].startswith("complete loop (outer law"))
    assert stable["failed_at"] == [long_delay["label"]]


def test_tune_writes_the_inner_model_back_and_verify_of_its_file_is_tunes_certificate(quadsym_exe, tmp_path):
    """The chain from the command line: `tune --design d --out t` keeps [inner] (interval included) unchanged in
    t/design.toml, and `verify --design t/design.toml` states exactly the claims of tune's final certificate."""
    import subprocess

    design = _design({"wn": [22.0, 28.0]})
    path = tmp_path / "d.toml"
    path.write_text(design_to_toml(design))
    common = ["--no-flights", "--interval-samples", "0", "--json"]
    done = subprocess.run([quadsym_exe, "tune", "--design", str(path), "--missions", "circle", "--out",
                           str(tmp_path / "t"), *common], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    tuned = json.loads(done.stdout)
    assert tuned["passed"] and tuned["point_estimate"] is False and len(tuned["interval"]["models"]) == 3
    written = load_design(tmp_path / "t" / "design.toml")
    assert written.inner == design.inner and written.inner.pitch.interval == {"wn": (22.0, 28.0)}
    assert written.axes != design.axes  # tuned
    done = subprocess.run([quadsym_exe, "verify", "--design", str(tmp_path / "t" / "design.toml"), *common],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    verified = json.loads(done.stdout)
    certificate = json.loads((tmp_path / "t" / "certificate.json").read_text())
    assert verified["claims"] == certificate["claims"]
    assert verified["interval"] == certificate["interval"] and verified["inner"] == certificate["inner"]


@pytest.mark.parametrize("identified", [True, False])
def test_export_c_says_which_attitude_loop_the_c_carries(quadsym_exe, tmp_path, identified):
    import subprocess

    args = ["--design", str(tmp_path / "d.toml")] if identified else ["--vehicle", "crazyflie"]
    if identified:
        (tmp_path / "d.toml").write_text(design_to_toml(_design({"wn": [22.0, 28.0]})))
    done = subprocess.run([quadsym_exe, "export-c", *args, "--out", str(tmp_path / "c")], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    line = done.stdout.splitlines()[-1]
    assert line.startswith("attitude loop: ")
    readme = (tmp_path / "c" / "README.md").read_text()
    header = (tmp_path / "c" / "quadsym_controller.h").read_text()
    if identified:
        assert "NOT the identified second-order inner model" in line and "quadsym_outer_step_dt" in line
    else:
        assert "NOT" not in line and "certified with" in line
    assert line[len("attitude loop: "):] in readme and line[len("attitude loop: "):] in header
