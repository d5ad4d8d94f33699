"""Fig. 12's numbers in README.md and ERRATA.md are what `python -m quadsym.experiments.section8` prints.

The command flies the printed PID on the paper's steps between the goal points (scenario
`waypoints_step`) as well as on quadsym's cubic segments (`waypoints`); the test flies the same part
(`--only fig12`, the same functions without the figure files) and reads the numbers back from the text.
"""

import re

import pytest

from quadsym import preset
from quadsym.experiments import section8
from quadsym.sim.trajectories import scenario_trajectory


@pytest.fixture(scope="module")
def fig12():
    rows = section8.run_experiments(preset("ardrone2"), only="fig12")
    return {(r["scenario"], r["law"]): r for r in rows}, section8.experiments_markdown(rows, "ardrone2")


def _table(text, after):
    """The rows of the first Markdown table after the line containing ``after``: law -> cells."""
    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if after in line)
    rows, seen = {}, False
    for line in lines[start + 1:]:
        if line.startswith("|"):
            seen = True
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows[cells[0]] = cells[1:]
        elif seen:
            break
    return rows


def test_fig12_figures_are_the_commands_output(fig12, repo):
    """README's key-figure row and ERRATA's Sec. 8.2 quote the step overshoots the command prints."""
    by, text = fig12
    step = _table(text, "As the paper flew them")
    printed, derived = step["pid-as-printed"][0], step["pid"][0]
    assert printed == f"{by[('waypoints_step', 'pid-as-printed')]['overshoot_m']:.3f}"
    readme = (repo / "README.md").read_text()
    row = next(line for line in readme.splitlines() if "way-point step (the paper's Fig. 12" in line)
    assert f"| {derived} m / {printed} m (`python -m quadsym.experiments.section8 --only fig12`) |" in row
    assert f"the PID as printed overshoots by {printed} m, the derived one by {derived} m" in readme
    errata = (repo / "ERRATA.md").read_text()
    section = errata[errata.index("Eq. Sec. 8.2 (claim)"):]
    section = section[:section.index("\n## ")]
    assert f"{printed} m simulated (`python -m quadsym.experiments.section8 --only fig12`: {printed} m, against " \
           f"{derived} m for the derived PID and {step['backstepping'][0]} m for backstepping" in section
    segment = _table(text, "Along cubic segments of (52) instead")
    assert f"overshoot {segment['pid-as-printed'][0]} m alike" in section
    assert f"along quadsym's cubic segments both by {segment['pid-as-printed'][0]} m" in readme


def test_fig12_step_and_segment_tables_agree_with_the_text(fig12):
    """The steps are the paper's (2.83 m, jumps); on them the printed PID overshoots, on segments it is the derived PID.

    The regression: the Fig. 12 table used to show only the segment mission, where 'pid-as-printed' is
    0.010 m, under a text saying the printed PID overshoots every goal-point step by 1.004 m."""
    by, text = fig12
    points = scenario_trajectory("waypoints_step").points
    assert [tuple(p) for p in points] == [(0, 0, 0.75), (-1, -1, 0.75), (1, 1, 0.75)]  # Sec. 8.2's goal points
    assert "the largest 2.83 m" in text and f"{8 ** 0.5:.2f}" == "2.83"
    step, segment = by["waypoints_step", "pid-as-printed"], by["waypoints", "pid-as-printed"]
    assert step["overshoot_m"] > 10 * by["waypoints_step", "pid"]["overshoot_m"]  # the reference jumps
    assert segment["overshoot_m"] == pytest.approx(by["waypoints", "pid"]["overshoot_m"], abs=1e-4)  # one law
    shown = re.findall(r"\| pid-as-printed \| ([0-9.]+) \|", text)
    assert shown == [f"{step['overshoot_m']:.3f}", f"{segment['overshoot_m']:.3f}"]
    assert f"{step['overshoot_m']:.3f} m simulated (Fig. 12" in text
    assert f"both overshoot {segment['overshoot_m']:.3f} m there, against {step['overshoot_m']:.3f} m" in text


def test_only_rejects_an_unknown_part(capsys, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        section8.main(["--only", "fig14", "--out", str(tmp_path / "out")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--only" in err[0] and "fig12" in err[0]
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match="only"):
        section8.run_experiments(preset("ardrone2"), only="fig14")


def test_a_partial_run_does_not_overwrite_the_comparison(capsys, tmp_path):
    """`--only` writes experiments.json/md with its part alone: never over a full run's without --force."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "experiments.md").write_text("a full run\n")
    assert section8.main(["--only", "fig12", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "experiments.md" in err[0] and "--force" in err[0]
    assert sorted(p.name for p in out.iterdir()) == ["experiments.md"]
    assert (out / "experiments.md").read_text() == "a full run\n"
