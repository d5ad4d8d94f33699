"""Write ``report.md`` for ``make demo`` from what the demo put in the output directory.

    python -m quadsym.report.demo_report --out out [--vehicle NAME | --design FILE ...]
"""

import json
from pathlib import Path

from quadsym.common.escape import markdown_code

__all__ = ["write_report"]


def write_report(gains, out):
    """Write the figures and ``report.md`` for ``gains`` into the directory ``out``.

    Parameters
    ----------
    gains : DesignGains
        The design and its gains.
    out : str or os.PathLike
        Output directory (created if missing). Reads ``roots.json`` there if
        ``python -m quadsym.verify.roots`` wrote one.

    Returns
    -------
    pathlib.Path
        The report written.
    """
    from quadsym.common.markdown import table
    from quadsym.outputs.gains_text import gains_table
    from quadsym.outputs.plots import outer_loop_response_plot
    from quadsym.linear.response import outer_loop_responses

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    responses = outer_loop_responses(gains)
    outer_loop_response_plot(gains, responses, out / "response.png")
    lines = [
        f"# quadsym demo: design {markdown_code(gains.design.name)}",
        "",
        *_summary(gains, out),
        "## Gains",
        "",
        "```",
        gains_table(gains),
        "```",
        "",
        "Machine-readable: [gains.json](gains.json).",
        "",
    ]
    roots_file = out / "roots.json"
    if roots_file.exists():
        roots = json.loads(roots_file.read_text())
        lines += ["## Root locations", ""]
        lines += table(["claim", "value", "bound", "result"],
                       [(c["name"], f"{c['value']:.3g}", f"{c['bound']:g}", "pass" if c["passed"] else "FAIL")
                        for c in roots["claims"]])
        lines += ["", f"Overall: **{'pass' if roots['passed'] else 'FAIL'}** ([roots.json](roots.json)).", "",
                  "![pole map](poles.png)", ""]
    lines += [
        "## Outer-loop response (perfect attitude loop)",
        "",
        "The guarantee is about the error dynamics: with the integrator started at -e(0)/lambda the",
        "error decays with the designed poles only. A raw reference step without feed-forward also",
        "excites the PID's zeros: overshoot per axis "
        + ", ".join(f"{a} {100 * r['overshoot_m']:.1f} %" for a, r in responses.items()) + ".",
        "",
        "![responses](response.png)",
        "",
        *_certificate_section(out),
        *_experiments_section(out),
        *_export_section(gains, out),
        *_faults_section(out),
        "## Errata",
        "",
        "Where the implementation departs from the printed paper, each entry with the test that shows it: "
        + ("[ERRATA.md](ERRATA.md)." if (out / "ERRATA.md").exists() else "ERRATA.md in the repository."),
        "",
    ]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


def _summary(gains, out):
    """One screen at the top: what was checked and how it came out, each line linking to its section."""
    x = gains.axes["x"]
    lines = ["## Summary", "",
             f"- **Gains (x)**: P = {x.p:.4g}, I = {x.i:.4g}, D = {x.d:.4g}; closed-loop roots where the design puts "
             f"them (s = -{x.lam:.3g} and -{x.damping_ratio * x.natural_frequency:.3g} ± "
             f"{x.natural_frequency * (1 - x.damping_ratio**2) ** 0.5:.3g}j). [Gains](#gains)"]
    cert = out / "certificate" / "certificate.json"
    if cert.exists():
        c = json.loads(cert.read_text())
        failed = [k["name"] for k in c["claims"] if not k["passed"]]
        lines.append(f"- **Certificate**: {'PASS' if c['passed'] else 'FAIL'}, {len(c['claims']) - len(failed)} of "
                     f"{len(c['claims'])} claims hold. [Verification certificate](#verification-certificate)")
    paper = out / "paper" / "experiments.json"
    if paper.exists():
        rows = {(r["scenario"], r["law"]): r for r in json.loads(paper.read_text())}
        if ("figure8", "pid") in rows and ("figure8", "backstepping") in rows:
            lines.append(f"- **Section 8, figure-8 Err%**: PID {rows[('figure8', 'pid')]['err_percent']:.2f}, "
                         f"backstepping {rows[('figure8', 'backstepping')]['err_percent']:.2f} "
                         f"(paper, flown: {rows[('figure8', 'pid')]['paper_err_percent']}). "
                         "[Section 8 in simulation](#section-8-in-simulation)")
    sil = out / "controller" / "sil_figure8.csv"
    if sil.exists():
        lines.append("- **C export**: compiled with the strict flags and flown in the loop. "
                     "[Exported C controller](#exported-c-controller)")
    faults = out / "faults" / "faults.json"
    if faults.exists():
        cases = json.loads(faults.read_text())
        held = sum(c["passed"] for c in cases.values())
        lines.append(f"- **Faults**: {held} of {len(cases)} promises hold. [Faults](#faults)")
    errata = out / "ERRATA.md"
    if errata.exists():
        import re

        count = len(re.findall(r"^## \d+\.", errata.read_text(), flags=re.M))
        lines.append(f"- **Errata**: {count} places where the paper's printed equations are wrong, each derived "
                     "and tested ([ERRATA.md](ERRATA.md)).")
    return lines + [""]


def _export_section(gains, out):
    """The exported C controller and its SIL flight compared with the Python simulation."""
    import numpy as np

    directory = out / "controller"
    flight = directory / "sil_figure8.csv"
    if not flight.exists():
        return []
    from quadsym.sim.closed_loop import LoopConfig
    from quadsym.sim.plant import hover_state
    from quadsym.sim.run_loop import initial_loop_state, previous_reference, run_loop

    refs = np.loadtxt(directory / "reference_figure8.csv", delimiter=",", skiprows=1)
    sil = np.loadtxt(flight, delimiter=",", skiprows=1)
    cfg = LoopConfig(gains.design, "pid")
    x0 = hover_state(gains.design.vehicle, tuple(refs[0, 0:3]))
    s0 = initial_loop_state(cfg, x0, np.zeros(3))
    s0[28:31] = previous_reference(refs[0], 1.0 / cfg.rate)  # the SIL resets with the whole first sample
    states, _ = run_loop(cfg, s0, refs)
    difference = float(np.max(np.abs(sil[:, 1:] - states[:, :16])))
    files = sorted(p.name for p in directory.iterdir() if p.suffix in (".c", ".h", ".md", ".txt") or p.name == "Makefile")
    return [
        "## Exported C controller",
        "",
        "`quadsym export-c` wrote a static, malloc-free C99 library (PID law, double precision) with its",
        "SIL executable; `make` built it with `-std=c99 -Wall -Wextra -Wpedantic -Werror` and the SIL flew the",
        f"figure-8: its trajectory differs from the Python simulation by at most {difference:.3g} (SI units).",
        "",
        "Files: " + ", ".join(f"[{name}](controller/{name})" for name in files) + ".",
        "SIL flight: [sil_figure8.csv](controller/sil_figure8.csv).",
        "",
    ]


def _certificate_section(out):
    """Summary of the certificate ``quadsym verify --out out/certificate`` wrote, if any."""
    path = out / "certificate" / "certificate.json"
    if not path.exists():
        return []
    cert = json.loads(path.read_text())
    m = cert["margins"]
    failed = [c["name"] for c in cert["claims"] if not c["passed"]]
    lines = [
        "## Verification certificate",
        "",
        f"**{'PASS' if cert['passed'] else 'FAIL'}**: {len(cert['claims'])} claims"
        + (f", failing: {'; '.join(failed)}" if failed else ", all hold") + ".",
        f"Margins: attitude lag up to {m['attitude_lag_s']:.3f} s, controller rate at least {m['min_rate_hz']:.1f} Hz, "
        f"mass error {m['mass_error_pct']:.1f} %.",
        "Full record: [certificate.md](certificate/certificate.md), [certificate.json](certificate/certificate.json).",
        "",
        "![poles](certificate/poles.png)",
        "![Lyapunov](certificate/lyapunov.png)",
        "![step](certificate/step.png)",
        "",
    ]
    return lines


def _experiments_section(out):
    """The Section-8 comparison, if ``python -m quadsym.experiments.section8`` wrote it under out/paper."""
    md = out / "paper" / "experiments.md"
    if not md.exists():
        return []
    body = md.read_text().splitlines()[1:]  # drop its title
    lines = ["## Section 8 in simulation", ""] + [line.replace("## ", "### ") for line in body]
    lines += ["", "Figures (like Figs. 8-13):", ""]
    for png in sorted((out / "paper").glob("*_path3d.png")):
        stem = png.name[: -len("_path3d.png")]
        lines.append(f"- {stem}: [3-D path](paper/{png.name}), [x, y, z](paper/{stem}_xyz.png), "
                     f"[CSV](paper/{stem}.csv)")
    figure8 = out / "paper" / "figure8_pid_path3d.png"
    if figure8.exists():
        lines += ["", "![figure-8, PID](paper/figure8_pid_path3d.png)", "![square, PID](paper/square_pid_path3d.png)"]
    return lines + [""]


def _faults_section(out):
    """The fault cases, if ``python -m quadsym.experiments.fault_cases`` wrote them under out/faults."""
    record = out / "faults" / "faults.json"
    if not record.exists():
        return []
    from quadsym.experiments.fault_cases import fault_markdown

    cases = json.loads(record.read_text())
    failed = [c["title"] for c in cases.values() if not c["passed"]]
    lines = ["## Faults", "",
             "The figure-8 mission flown with one thing wrong each time, next to the nominal flight. Each",
             "promise comes from a closed form or a physical law (`quadsym.experiments.fault_cases`, checked by",
             "`tests/test_faults.py`): " + ("all hold." if not failed else f"**failing: {'; '.join(failed)}**."), ""]
    return lines + fault_markdown(cases, "faults/")


def main(argv=None):
    """Command-line entry: write the report of a design into --out.

    ``argv``: the command line without the program (default ``sys.argv[1:]``); returns the exit
    code (0, or 2 on bad input)."""
    from quadsym.design.options import DesignParser
    from quadsym.design.gains import design_gains

    parser = DesignParser(prog="python -m quadsym.report.demo_report", description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", default="out", help="output directory (default out)")
    args, design = parser.parse_design(argv)
    if design is None:
        return 2
    gains = design_gains(design)
    print(write_report(gains, args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
