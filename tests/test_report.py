"""`make demo` end to end into a temporary directory: every step runs, and the report links only what exists."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from quadsym import design_gains, preset
from quadsym.experiments.section8 import PAPER
from quadsym.experiments.fault_cases import FAULT_CASES


@pytest.fixture(scope="module")
def demo(repo, tmp_path_factory):
    if shutil.which("make") is None or shutil.which("cc") is None:
        pytest.skip("make and a C compiler are needed for the demo")
    root = tmp_path_factory.mktemp("demo")
    out = root / "out"
    stamp = root / "installed"
    stamp.touch()  # newer than pyproject.toml: the demo uses this interpreter's installation as it is
    env = {k: v for k, v in __import__("os").environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(["make", "--no-print-directory", "demo", f"OUT={out}", f"STAMP={stamp}", f"DEMO_STAMP={stamp}",
                           f"BIN={Path(sys.executable).parent}"], cwd=repo, capture_output=True, text=True,
                          env=env, timeout=1500)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return out


def _links(text):
    return re.findall(r"\]\(([^)\s]+)\)", text)


def test_report_links_resolve(demo):
    text = (demo / "report.md").read_text()
    links = [link for link in _links(text) if not link.startswith(("http://", "https://", "#"))]
    assert len(links) > 30
    missing = [link for link in links if not (demo / link).exists()]
    assert not missing, missing


def test_report_gathers_every_part(demo):
    text = (demo / "report.md").read_text()
    for heading in ("## Gains", "## Root locations", "## Verification certificate", "## Section 8 in simulation",
                    "## Exported C controller", "## Faults", "## Errata"):
        assert heading in text, heading
    gains = design_gains(preset("ardrone2"))
    assert f"{gains.x.p:.4f}" in text and f"{gains.y.d:.4f}" in text  # the gains table
    assert f"{PAPER[('figure8', 'pid')]}" in text  # Table 1 beside the paper's numbers
    assert "**PASS**" in text and "FAIL" not in text
    for name in FAULT_CASES:
        assert f"(faults/{name}.png)" in text
    for image in re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", text):
        assert (demo / image).read_bytes()[:4] == b"\x89PNG", image


def test_report_shows_the_sil_flight_equal_to_python(demo):
    text = (demo / "report.md").read_text()
    match = re.search(r"differs from the Python simulation by at most ([0-9.e+-]+)", text)
    assert match and float(match.group(1)) <= 1e-9


def test_report_opens_with_a_one_screen_summary(demo):
    text = (demo / "report.md").read_text()
    headings = re.findall(r"^## (.+)$", text, flags=re.M)
    assert headings[0] == "Summary"
    summary = text.split("## Summary", 1)[1].split("\n## ", 1)[0].strip().splitlines()
    assert 5 <= len(summary) <= 15  # one screen
    assert any("Certificate**: PASS" in line for line in summary)
    slugs = {re.sub(r"[^a-z0-9 -]", "", h.lower()).replace(" ", "-") for h in headings}
    for anchor in re.findall(r"\]\(#([^)]+)\)", "\n".join(summary)):
        assert anchor in slugs, anchor
