"""`quadsym gains`: output, JSON schema, and bad input (exit 2, one line on stderr)."""

import json
import math
import subprocess
import sys

import pytest


def run(exe, *args, env=None):
    return subprocess.run([exe, *args], capture_output=True, text=True, env=env, timeout=120)


def _designed(wn, zeta, lam):
    wd = wn * math.sqrt(1 - zeta**2)
    return sorted([(-lam, 0.0), (-zeta * wn, wd), (-zeta * wn, -wd)])


def test_table(quadsym_exe):
    out = run(quadsym_exe, "gains", "--mass", "0.42", "--wn", "1.26", "--zeta", "0.60", "--lam", "1.0")
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    lines = out.stdout.splitlines()
    assert lines[0].startswith("design ardrone2: m = 0.42 kg")
    header = lines[1].split()
    assert header[:9] == ["axis", "wn", "zeta", "lam", "Kr", "Ki", "P", "I", "D"]
    row = lines[2].split()
    assert row[0] == "x"
    kr, ki = 2 * 0.42 * 0.6 * 1.26, 0.42 * 1.26**2
    assert float(row[4]) == pytest.approx(kr, abs=1e-4) and float(row[5]) == pytest.approx(ki, abs=1e-4)
    assert "-1.0000" in lines[2] and "-0.7560±1.0080j" in lines[2]


def test_json_schema_and_roots(quadsym_exe):
    out = run(quadsym_exe, "gains", "--mass", "0.42", "--wn", "1.26,1.22,1.0", "--zeta", "0.60,0.59,0.7",
              "--lam", "1.0", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"vehicle", "axes"}
    assert data["vehicle"]["mass"] == 0.42
    for axis, (wn, zeta) in zip("xyz", [(1.26, 0.60), (1.22, 0.59), (1.0, 0.7)]):
        a = data["axes"][axis]
        assert set(a) == {"wn", "zeta", "lam", "Kr", "Ki", "P", "I", "D", "roots"}
        assert (a["wn"], a["zeta"], a["lam"]) == (wn, zeta, 1.0)
        got = sorted(tuple(r) for r in a["roots"])
        for (gr, gi), (wr, wi) in zip(got, _designed(wn, zeta, 1.0)):
            assert gr == pytest.approx(wr, abs=1e-9) and gi == pytest.approx(wi, abs=1e-9)


def test_vehicle_design_file_and_gravity(quadsym_exe, tmp_path):
    cf = json.loads(run(quadsym_exe, "gains", "--vehicle", "crazyflie", "--json").stdout)
    assert cf["vehicle"]["name"] == "crazyflie"
    moon = json.loads(run(quadsym_exe, "gains", "--vehicle", "crazyflie", "--g", "1.62", "--json").stdout)
    # P = (wn^2 + 2 zeta wn lam)/g: scales as 1/g
    assert moon["axes"]["x"]["P"] == pytest.approx(cf["axes"]["x"]["P"] * cf["vehicle"]["g"] / 1.62, rel=1e-12)
    path = tmp_path / "d.toml"
    path.write_text('preset = "crazyflie"\n[design]\nwn = 3.0\n')
    from_file = json.loads(run(quadsym_exe, "gains", "--design", str(path), "--json").stdout)
    assert from_file["axes"]["y"]["wn"] == 3.0 and from_file["axes"]["y"]["Ki"] == pytest.approx(0.027 * 9.0)


BAD = [
    (["gains", "--wn", "0"], "wn"),
    (["gains", "--wn", "-1.2"], "wn"),
    (["gains", "--zeta", "nan"], "--zeta"),
    (["gains", "--lam", "inf"], "--lam"),
    (["gains", "--lam", "-inf"], "--lam"),
    (["gains", "--mass", "1e400"], "--mass"),
    (["gains", "--mass", "0"], "mass"),
    (["gains", "--mass", "heavy"], "--mass"),
    (["gains", "--g", "-9.8"], "g "),
    (["gains", "--wn", "1.0,2.0"], "--wn"),
    (["gains", "--zeta", "0.5,0.5,0.5,0.5"], "--zeta"),
    (["gains", "--wn", "1,,2"], "--wn"),
    (["gains", "--vehicle", "ardrone3"], "vehicle"),
    (["gains", "--design", "/nonexistent/design.toml"], "does not exist"),
    (["gains", "--vehicle", "crazyflie", "--design", "x.toml"], "not allowed with"),
    (["gains", "--bogus"], "unrecognized"),
    (["gains", "--mass"], "expected one argument"),
    (["frobnicate"], "invalid choice"),
    ([], "required"),
]


@pytest.mark.parametrize("argv, names", BAD, ids=[" ".join(a) or "no-args" for a, _ in BAD])
def test_bad_input_exits_2_with_one_line(quadsym_exe, argv, names):
    out = run(quadsym_exe, *argv)
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr
    assert names in lines[0]
    assert lines[0].startswith("quadsym")


@pytest.mark.parametrize("text, names", [
    ('preset = "ardrone2"\n[vehicle]\nmas = 0.5\n', "mas"),
    ('preset = "ardrone2"\n[vehicle\n', "TOML"),
    ('preset = "ardrone2"\n[design]\nzeta = 0\n', "zeta"),
])
def test_bad_design_file(quadsym_exe, tmp_path, text, names):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = run(quadsym_exe, "gains", "--design", str(path))
    assert out.returncode == 2 and len(out.stderr.splitlines()) == 1 and names in out.stderr


def test_gains_path_imports_no_heavy_module(clean_env, tmp_path):
    """The gains command must start fast: no sympy, control, matplotlib (nor casadi) on its path."""
    code = (
        "import sys, io, contextlib\n"
        "from quadsym.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['gains', '--json']) == 0\n"
        "print(sorted(m for m in ('sympy', 'control', 'matplotlib', 'casadi', 'scipy') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean_env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_help_exits_0(quadsym_exe):
    out = run(quadsym_exe, "gains", "--help")
    assert out.returncode == 0 and "--wn" in out.stdout


def test_missing_c_compiler_is_one_line(quadsym_exe, clean_env, tmp_path):
    """Without `cc` on the PATH, `--backend c` says so in one line (exit 2), no traceback; the Python backend
    still flies (CasADi's virtual machine)."""
    env = dict(clean_env, PATH=str(tmp_path))  # no compiler here
    argv = [quadsym_exe, "simulate", "--scenario", "hover", "--duration", "10"]
    done = subprocess.run(argv + ["--backend", "c"], capture_output=True, text=True, env=env)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1 and "C compiler" in done.stderr and "Traceback" not in done.stderr
    done = subprocess.run(argv + ["--json"], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr


def test_version_is_the_installed_distributions(quadsym_exe, clean_env):
    """``quadsym --version``: the version the package metadata (pyproject.toml) gives, exit 0."""
    import importlib.metadata
    import subprocess

    proc = subprocess.run([quadsym_exe, "--version"], capture_output=True, text=True, timeout=60, env=clean_env)
    assert proc.returncode == 0 and proc.stdout.strip() == f"quadsym {importlib.metadata.version('quadsym')}"


def test_human_output_has_no_python_literals(quadsym_exe, clean_env):
    """No ``None``/``True``/``False`` in what a person reads (the values missing say ``n/a``)."""
    import subprocess

    proc = subprocess.run([quadsym_exe, "simulate", "--scenario", "waypoints", "--duration", "10"], capture_output=True,
                          text=True, timeout=300, env=clean_env)
    assert proc.returncode == 0, proc.stderr
    words = set(proc.stdout.split())
    assert not words & {"None", "True", "False"}, proc.stdout
