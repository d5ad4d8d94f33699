"""Hostile input, every command and the public API (issue 7.1).

CLI: every row runs the installed ``quadsym`` in a directory of its own and
expects exit code 2, nothing on stdout, exactly one line on stderr, no
traceback, the line naming what is wrong (each row lists the substrings it
must hold: the option, the TOML key, the file), and nothing written: the
directory's tree, bytes included, is the same before and after (so existing
files in a non-empty output directory are untouched).

All CLI rows are run up front by one module fixture, in parallel threads
(each row is its own subprocess), and each row is then a test of its own.

API: the public functions with the same kinds of bad values raise a
:class:`quadsym.QuadsymError` (a ``ValueError``) whose one-line message names
the parameter, and write nothing; unknown keyword arguments raise
``TypeError``. Rows marked xfail are bugs in files this test's owner does not
own, each named in its reason; they fail loudly (strict) once fixed.
"""

import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from quadsym import (AxisDesign, Design, QuadsymError, Vehicle, default_lam, design_from_mapping, design_gains,
                     designed_roots, integrator_initial_condition, load_design, pid_function, preset,
                     tracker_parameters)
from quadsym.common.files import write_staged as _write_staged
from quadsym.cli.main import main

IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0
ROOT_SKIP = "root ignores file permissions"


# --- the CLI table ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Cli:
    """One hostile command line.

    ``files``: (path, content) made in the row's directory first; content str
    or bytes for a file, None for a directory. ``modes``: (path, mode) applied
    after. ``cwd``: where the command runs, inside the row's directory.
    """

    id: str
    argv: tuple
    names: tuple
    files: tuple = ()
    modes: tuple = ()
    cwd: str = "."

    @property
    def needs_permissions(self):
        return bool(self.modes)


def cli(id, *argv, names, files=(), modes=(), cwd="."):
    return pytest.param(Cli(id, tuple(argv), tuple(names), tuple(files), tuple(modes), cwd), id=id)


#: Options every command takes (the design) and each command's own numeric options.
DESIGN_OPTIONS = ("--mass", "--g", "--wn", "--zeta", "--lam")
NUMERIC_OPTIONS = {
    "gains": DESIGN_OPTIONS,
    "simulate": DESIGN_OPTIONS + ("--rate", "--duration", "--noise", "--drop-rate", "--seed"),
    "verify": DESIGN_OPTIONS + ("--rate", "--attitude-lag"),
    "export-c": DESIGN_OPTIONS + ("--rate",),
}
#: Arguments each row of a command gets: export-c needs --out; verify skips its flights, in case a row ever passes.
BASE = {"gains": (), "simulate": (), "verify": ("--no-flights",), "export-c": ("--out", "ctrl")}
BAD_NUMBERS = (("zero", "0"), ("negative", "-1"), ("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"),
               ("1e400", "1e400"), ("text", "abc"), ("empty", ""))
#: Where 0 is a valid value.
ZERO_ALLOWED = {"--noise", "--drop-rate", "--seed", "--attitude-lag"}
#: What an error about the option names, where simulate() checks the range (noise_std, drop_rate).
RANGE_NAMES = {"--noise": "noise", "--drop-rate": "drop"}
#: The design options go through one function (cli.design_from_args) in every command: gains takes
#: every bad number, the other commands three each, so that between them they take every one too.
_ROTATION = {"simulate": (0, 3, 6), "verify": (1, 4, 7), "export-c": (2, 5, 0)}


def _bad_numbers(command, option, k):
    if command == "gains" or option not in DESIGN_OPTIONS:
        return BAD_NUMBERS
    return [BAD_NUMBERS[(i + k) % len(BAD_NUMBERS)] for i in _ROTATION[command]]


CLI_CASES = []
for _cmd, _options in NUMERIC_OPTIONS.items():
    for _k, _option in enumerate(_options):
        for _label, _value in _bad_numbers(_cmd, _option, _k):
            if _value == "0" and _option in ZERO_ALLOWED:
                continue
            CLI_CASES.append(cli(f"{_cmd} {_option} {_label}", _cmd, f"{_option}={_value}", *BASE[_cmd],
                                 names=[RANGE_NAMES.get(_option, _option)]))
    for _option in ("--wn", "--zeta", "--lam") if _cmd == "gains" else ("--wn",):
        for _label, _value in (("2 values", "1,2"), ("4 values", "1,2,3,4"), ("empty value", "1,,2")):
            CLI_CASES.append(cli(f"{_cmd} {_option} {_label}", _cmd, f"{_option}={_value}", *BASE[_cmd],
                                 names=[_option]))
    CLI_CASES += [
        cli(f"{_cmd} unknown option", _cmd, "--bogus", *BASE[_cmd], names=["unrecognized", "--bogus"]),
        cli(f"{_cmd} option without value", _cmd, *BASE[_cmd], "--mass", names=["--mass", "expected one argument"]),
        cli(f"{_cmd} unknown vehicle", _cmd, "--vehicle=ardrone3", *BASE[_cmd], names=["vehicle", "ardrone3"]),
        cli(f"{_cmd} empty vehicle", _cmd, "--vehicle=", *BASE[_cmd], names=["vehicle", "''"]),
        cli(f"{_cmd} missing design file", _cmd, "--design", "nope.toml", *BASE[_cmd],
            names=["nope.toml", "does not exist"]),
        cli(f"{_cmd} malformed design file", _cmd, "--design", "d.toml", *BASE[_cmd],
            files=[("d.toml", 'preset = "ardrone2"\n[vehicle\n')], names=["d.toml", "not valid TOML"]),
        cli(f"{_cmd} mistyped design key", _cmd, "--design", "d.toml", *BASE[_cmd],
            files=[("d.toml", 'preset = "ardrone2"\n[vehicle]\nmas = 0.4\n')], names=["d.toml", "mas"]),
    ]

CLI_CASES += [
    # argparse's own errors, one line each
    cli("no command", names=["COMMAND"]),
    cli("unknown command", "frobnicate", names=["frobnicate"]),
    cli("mistyped command", "gain", "--wn", "1", names=["gain"]),
    cli("option before command", "--wn", "1", names=["invalid choice"]),
    cli("gains stray argument", "gains", "extra", names=["unrecognized", "extra"]),
    cli("gains --wn space-separated values", "gains", "--wn", "1", "2", names=["unrecognized", "2"]),
    cli("gains --vehicle and --design", "gains", "--vehicle", "crazyflie", "--design", "d.toml",
        names=["--design", "--vehicle"]),
    cli("gains empty --design", "gains", "--design=", names=["design file", "empty"]),
    cli("gains 100 kB --mass", "gains", "--mass=" + "9" * 50_000 + "x" * 50_000, names=["--mass", "..."]),
    cli("simulate --scenario", "simulate", "--scenario=bogus", names=["--scenario", "bogus"]),
    cli("simulate --controller", "simulate", "--controller=lqr", names=["--controller", "lqr"]),
    cli("simulate --mixer", "simulate", "--mixer=cubic", names=["--mixer", "cubic"]),
    cli("simulate --backend", "simulate", "--backend=rust", names=["--backend", "rust"]),
    cli("simulate --seed fraction", "simulate", "--seed=1.5", names=["--seed", "1.5"]),
    cli("simulate --duration before the path", "simulate", "--duration=5", names=["--duration"]),
    cli("simulate --duration huge", "simulate", "--duration=1e300", names=["--duration"]),
    cli("simulate --drop-rate 1", "simulate", "--drop-rate=1", names=["drop_rate"]),
    cli("simulate --backend c with noise", "simulate", "--backend=c", "--noise=0.01", names=["backend"]),
    cli("export-c --law", "export-c", "--law=lqr", "--out", "ctrl", names=["--law", "lqr"]),
    cli("export-c --precision", "export-c", "--precision=half", "--out", "ctrl", names=["--precision", "half"]),
    cli("export-c without --out", "export-c", names=["--out"]),
]
for _cmd in ("simulate", "verify", "export-c"):
    _out = BASE[_cmd][1:] if _cmd == "export-c" else ()
    _flags = ("--no-flights",) if _cmd == "verify" else ()
    CLI_CASES += [
        cli(f"{_cmd} --rate not a divisor", _cmd, "--rate=7", *BASE[_cmd], names=["--rate"]),
        cli(f"{_cmd} --rate tiny", _cmd, "--rate=1e-300", *BASE[_cmd], names=["--rate"]),
        # output directories: nothing may be written, existing files stay byte-identical
        cli(f"{_cmd} --out empty", _cmd, *_flags, "--out=", names=["--out"]),
        cli(f"{_cmd} --out is a file", _cmd, *_flags, "--out", "out", files=[("out", "my notes\n")],
            names=["--out", "not a directory"]),
        cli(f"{_cmd} --out under a file", _cmd, *_flags, "--out", "f/sub", files=[("f", "my notes\n")],
            names=["--out", "not a directory"]),
        cli(f"{_cmd} --out unwritable", _cmd, *_flags, "--out", "ro/sub" if _cmd == "export-c" else "ro",
            files=[("ro", None)], modes=[("ro", 0o500)], names=["--out", "permission denied"]),
    ]
CLI_CASES += [
    cli("simulate --out holds the flight", "simulate", "--scenario=hover", "--out", "out",
        files=[("out/hover_pid.csv", "my flight\n"), ("out/notes.txt", "mine\n")],
        names=["--out", "hover_pid.csv", "--force"]),
    cli("verify --out holds a certificate", "verify", "--no-flights", "--out", "out",
        files=[("out/certificate.json", "{}\n")], names=["--out", "certificate.json", "--force"]),
    cli("export-c --out holds an export file", "export-c", "--out", "out",
        files=[("out/quadsym_controller.c", "int main(void);\n"), ("out/main.c", "mine\n")],
        names=["--out", "quadsym_controller.c", "--force"]),
    # issue #23: --force replaces only quadsym's own files, never one it did not write
    cli("export-c --force over a file quadsym did not write", "export-c", "--out", "out", "--force",
        files=[("out/quadsym_controller.c", "int main(void);\n")],
        names=["--out", "quadsym_controller.c", "not written by quadsym"]),
    cli("verify --force over a file quadsym did not write", "verify", "--no-flights", "--out", "out", "--force",
        files=[("out/certificate.json", "{}\n")], names=["--out", "certificate.json", "not written by quadsym"]),
    cli("export-c --out current directory", "export-c", "--out", ".", cwd="work",
        files=[("work", None)], names=["--out", "current directory"]),
    cli("export-c --out current directory --force", "export-c", "--out", ".", "--force", cwd="work",
        files=[("work/keep.txt", "mine\n")], names=["--out", "current directory"]),
    cli("export-c --out parent --force", "export-c", "--out", "..", "--force", cwd="work",
        files=[("work/keep.txt", "mine\n")], names=["--out", "current directory"]),
    cli("gains design file unreadable", "gains", "--design", "d.toml", files=[("d.toml", 'preset = "ardrone2"\n')],
        modes=[("d.toml", 0o000)], names=["d.toml", "cannot be read"]),
]

#: Design files: (id, TOML text or bytes, substrings of the error besides the file name).
TOML_CASES = [
    # the file itself
    ("not UTF-8", b"\xff\xfe = 1\n", ["cannot be read"]),
    ("duplicate key", 'preset = "ardrone2"\npreset = "crazyflie"\n', ["not valid TOML"]),
    ("deeply nested", "a = " + "[" * 5000 + "]" * 5000 + "\n", ["not valid TOML"]),
    ("5000-digit integer", 'preset = "ardrone2"\n[vehicle]\nmass = ' + "9" * 5000 + "\n", ["not valid TOML"]),
    ("larger than 1 MiB", 'preset = "ardrone2"\n' + "#" * (1 << 20) + "\n", ["larger than"]),
    # unknown or mistyped keys, at each level
    ("top-level key", 'preset = "ardrone2"\nwn = 1.0\n', ["unknown key", "'wn'"]),
    ("mistyped table", 'preset = "ardrone2"\n[vehicel]\nmass = 0.4\n', ["unknown key", "vehicel"]),
    ("table not in the format", 'preset = "ardrone2"\n[rotors]\nwn = 8\n', ["unknown key", "rotors"]),
    ("mistyped vehicle key", 'preset = "ardrone2"\n[vehicle]\nmas = 0.4\n', ["unknown key", "mas"]),
    ("vehicle gravity not g", 'preset = "ardrone2"\n[vehicle]\ngravity = 9.8\n', ["unknown key", "gravity"]),
    ("vehicle name key", 'preset = "ardrone2"\n[vehicle]\nname = "x"\n', ["unknown key", "name"]),
    ("mistyped design key", 'preset = "ardrone2"\n[design]\nomega = 1.0\n', ["unknown key", "omega"]),
    # wrong types
    ("mass string", 'preset = "ardrone2"\n[vehicle]\nmass = "0.4"\n', ["mass", "'0.4'"]),
    ("mass bool", 'preset = "ardrone2"\n[vehicle]\nmass = true\n', ["mass", "True"]),
    ("mass array", 'preset = "ardrone2"\n[vehicle]\nmass = [0.4]\n', ["mass"]),
    ("mass table", 'preset = "ardrone2"\n[vehicle.mass]\nkg = 0.4\n', ["mass"]),
    ("inertia 2 values", 'preset = "ardrone2"\n[vehicle]\ninertia = [2e-3, 3e-3]\n', ["inertia"]),
    ("inertia string", 'preset = "ardrone2"\n[vehicle]\ninertia = "abc"\n', ["inertia"]),
    ("inertia number", 'preset = "ardrone2"\n[vehicle]\ninertia = 2e-3\n', ["inertia"]),
    ("inertia strings", 'preset = "ardrone2"\n[vehicle]\ninertia = ["a", "b", "c"]\n', ["inertia[0]"]),
    ("wn string", 'preset = "ardrone2"\n[design]\nwn = "fast"\n', ["wn", "fast"]),
    ("wn bool", 'preset = "ardrone2"\n[design]\nwn = false\n', ["wn", "False"]),
    ("wn date", 'preset = "ardrone2"\n[design]\nwn = 1979-05-27\n', ["wn"]),
    ("wn 2 values", 'preset = "ardrone2"\n[design]\nwn = [1.0, 2.0]\n', ["design.wn", "list of 3"]),
    ("wn 4 values", 'preset = "ardrone2"\n[design]\nwn = [1.0, 2.0, 3.0, 4.0]\n', ["design.wn", "list of 3"]),
    ("wn nested list", 'preset = "ardrone2"\n[design]\nwn = [[1.0], 1.0, 1.0]\n', ["wn"]),
    ("zeta table", 'preset = "ardrone2"\n[design]\nzeta = {x = 0.6}\n', ["zeta"]),
    ("name number", 'preset = "ardrone2"\nname = 3\n', ["name"]),
    ("name empty", 'preset = "ardrone2"\nname = ""\n', ["name"]),
    ("preset number", "preset = 3\n", ["preset"]),
    ("preset unknown", 'preset = "ardrone3"\n', ["preset", "ardrone3"]),
    ("vehicle not a table", 'preset = "ardrone2"\nvehicle = 3\n', ["vehicle must be a table"]),
    ("design array of tables", 'preset = "ardrone2"\n[[design]]\nwn = 1.0\n', ["design must be a table"]),
    # out-of-range values
    ("mass zero", 'preset = "ardrone2"\n[vehicle]\nmass = 0\n', ["mass"]),
    ("mass negative", 'preset = "ardrone2"\n[vehicle]\nmass = -0.4\n', ["mass"]),
    ("mass nan", 'preset = "ardrone2"\n[vehicle]\nmass = nan\n', ["mass"]),
    ("mass inf", 'preset = "ardrone2"\n[vehicle]\nmass = inf\n', ["mass"]),
    ("mass -inf", 'preset = "ardrone2"\n[vehicle]\nmass = -inf\n', ["mass"]),
    ("mass 1e400", 'preset = "ardrone2"\n[vehicle]\nmass = 1e400\n', ["mass"]),
    ("mass 400-digit integer", 'preset = "ardrone2"\n[vehicle]\nmass = ' + "9" * 400 + "\n", ["mass"]),
    ("g zero", 'preset = "ardrone2"\n[vehicle]\ng = 0.0\n', ["g must"]),
    ("inertia not a rigid body", 'preset = "ardrone2"\n[vehicle]\ninertia = [1e-3, 1e-3, 5e-3]\n', ["inertia"]),
    ("max_rotor_speed negative", 'preset = "ardrone2"\n[vehicle]\nmax_rotor_speed = -1.0\n', ["max_rotor_speed"]),
    ("motor_time_constant negative", 'preset = "ardrone2"\n[vehicle]\nmotor_time_constant = -0.01\n',
     ["motor_time_constant"]),
    ("motor_time_constant nan", 'preset = "ardrone2"\n[vehicle]\nmotor_time_constant = nan\n',
     ["motor_time_constant"]),
    ("zeta negative", 'preset = "ardrone2"\n[design]\nzeta = -0.5\n', ["zeta"]),
    ("lam inf on z", 'preset = "ardrone2"\n[design]\nlam = [1.0, 1.0, inf]\n', ["lam (z axis)"]),
    # missing keys without a preset
    ("empty file", "", ["missing key", "vehicle."]),
    ("no preset, no design table",
     "[vehicle]\nmass = 1.2\narm_length = 0.25\nthrust_factor = 1.2e-5\ndrag_factor = 2.5e-7\n"
     "inertia = [0.011, 0.012, 0.02]\n", ["missing key", "design.wn"]),
]
CLI_CASES += [cli(f"design file {name}", "gains", "--design", "d.toml", files=[("d.toml", text)],
                  names=["d.toml", *names]) for name, text, names in TOML_CASES]
CLI_CASES += [
    cli("design file wn overflowing the gains", "gains", "--design", "d.toml",
        files=[("d.toml", 'preset = "ardrone2"\n[design]\nwn = 1e200\n')], names=["wn (x axis)", "1e+200", "within"]),
    cli("design file is a directory", "gains", "--design", "d.toml", files=[("d.toml", None)],
        names=["d.toml", "directory"]),
    cli("design file is a device", "gains", "--design", os.devnull, names=[os.devnull, "not a regular file"]),
]


def _tree(root):
    """Every path under ``root`` with its kind and, for files, its bytes."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames:
            out[os.path.relpath(os.path.join(dirpath, name), root)] = "dir"
        for name in filenames:
            path = os.path.join(dirpath, name)
            try:
                out[os.path.relpath(path, root)] = Path(path).read_bytes()
            except PermissionError:
                out[os.path.relpath(path, root)] = "unreadable"
    return out


def _run_cli(case, root, exe, env):
    root.mkdir()
    for rel, content in case.files:
        path = root / rel
        if content is None:
            path.mkdir(parents=True)
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
    for rel, mode in case.modes:
        os.chmod(root / rel, mode)
    try:
        before = _tree(root)
        proc = subprocess.run([exe, *case.argv], cwd=root / case.cwd, capture_output=True, text=True, env=env,
                              timeout=300, stdin=subprocess.DEVNULL)
        after = _tree(root)
    finally:
        for rel, _ in case.modes:  # let pytest clean the directory up
            os.chmod(root / rel, 0o700)
    return proc, before, after


@pytest.fixture(scope="module")
def cli_outcomes(request, tmp_path_factory, quadsym_exe):
    """Run every selected CLI row once, in parallel; ``{id: (CompletedProcess, tree before, tree after)}``."""
    selected = [item.callspec.params["case"] for item in request.session.items
                if hasattr(item, "callspec") and isinstance(item.callspec.params.get("case"), Cli)]
    cases = [c for c in dict.fromkeys(selected) if not (c.needs_permissions and IS_ROOT)]
    base = tmp_path_factory.mktemp("hostile_cli")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["MPLBACKEND"] = "Agg"
    with ThreadPoolExecutor(max_workers=2 * (os.cpu_count() or 2)) as pool:
        futures = {c.id: pool.submit(_run_cli, c, base / f"case{k:03d}", quadsym_exe, env)
                   for k, c in enumerate(cases)}
        return {key: future.result() for key, future in futures.items()}


def test_cli_table_is_unique():
    ids = [p.id for p in CLI_CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("case", CLI_CASES)
def test_cli_rejects(case, cli_outcomes):
    if case.needs_permissions and IS_ROOT:
        pytest.skip(ROOT_SKIP)
    proc, before, after = cli_outcomes[case.id]
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), proc.stderr
    line = lines[0]
    assert line.startswith("quadsym") and ": error: " in line, line
    assert len(line) < 1000, line[:2000]
    for name in case.names:
        assert name in line, (name, line)
    assert after == before, "something was written or changed"


# --- in-process CLI checks that need no subprocess --------------------------------------------

@pytest.mark.parametrize("argv", [
    ["simulate", "--scenario", "hover", "--out", "{ro}"],
    ["verify", "--no-flights", "--out", "{ro}"],
    ["export-c", "--out", "{ro}/ctrl"],
], ids=["simulate", "verify", "export-c"])
def test_unwritable_out_even_as_root(argv, tmp_path, monkeypatch, capsys):
    """The permission check itself, with os.access made to deny (root's os.access never does)."""
    ro = tmp_path / "ro"
    ro.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p) == ro else real_access(p, mode, **kw))
    code = main([a.replace("{ro}", str(ro)) for a in argv])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and "--out" in err[0] and "permission denied" in err[0], err
    assert list(ro.iterdir()) == []


def _failing_writer(directory):
    directory.mkdir(parents=True)
    (directory / "part.csv").write_text("half a flight\n")
    raise OSError(28, "No space left on device")


@pytest.mark.parametrize("target", ["existing", "new/deep"])
def test_failed_write_leaves_nothing(tmp_path, target):
    out = tmp_path / target
    if target == "existing":
        out.mkdir()
        (out / "mine.txt").write_text("keep me\n")
    before = _tree(tmp_path)
    with pytest.raises(OSError):
        _write_staged(out, False, _failing_writer)
    assert _tree(tmp_path) == before


@pytest.mark.parametrize("command", ["simulate", "verify"])
def test_cli_write_failure_is_one_line_and_leaves_nothing(command, tmp_path, monkeypatch, capsys):
    """A write that fails half-way (disk full) leaves no partial output and ends as exit 2, one line."""
    import quadsym.outputs.flight_files
    import quadsym.sim.scenario_metrics
    import quadsym.missions.mission
    import quadsym.verify.certificate as certificate

    def fail(result, directory, *args, **kwargs):
        _failing_writer(Path(directory))

    monkeypatch.setattr(quadsym.missions.mission, "simulate", lambda *a, **k: __import__("types").SimpleNamespace(config=None))
    monkeypatch.setattr(quadsym.sim.scenario_metrics, "scenario_metrics", lambda *a, **k: {})
    monkeypatch.setattr(quadsym.outputs.flight_files, "write_flight", fail)
    monkeypatch.setattr(quadsym.outputs.flight_files, "flight_provenance", lambda *a, **k: {})
    monkeypatch.setattr(certificate, "certify", lambda *a, **k: object())
    monkeypatch.setattr(certificate, "write_certificate", fail)
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("keep me\n")
    before = _tree(tmp_path)
    code = main([command, "--out", str(out)])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and "No space left" in err[0], err
    assert _tree(tmp_path) == before


# --- the API table ------------------------------------------------------------------------------

GOOD_VEHICLE = dict(name="t", mass=0.5, arm_length=0.2, thrust_factor=1e-5, drag_factor=2e-7,
                    inertia=(3e-3, 3e-3, 5e-3))
#: Bad numbers for a parameter that must be a finite number > 0.
BAD_POSITIVE = (("zero", 0), ("negative", -1.0), ("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf),
                ("1e400", float("1e400")), ("text", "abc"), ("empty", ""), ("None", None), ("bool", True),
                ("list", [1.0]), ("int beyond float", 10**400), ("int beyond str", 10**5000))


def _write(directory, name, content):
    path = directory / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return path


def _simulate(**kwargs):
    from quadsym.missions.mission import simulate

    return simulate(preset("ardrone2"), **kwargs)


def _loop_config(*args, **kwargs):
    from quadsym.sim.closed_loop import LoopConfig

    return LoopConfig(*args, **kwargs)


def _export(tmp, out="ctrl", **kwargs):
    from quadsym.export.c_export import export_c

    return export_c(preset("ardrone2"), tmp / out, **kwargs)


def _certify(*args, **kwargs):
    from quadsym.verify.certificate import certify

    return certify(*args, **kwargs)


def _nonempty_export(tmp):
    (tmp / "ctrl").mkdir()
    _write(tmp / "ctrl", "quadsym_controller.c", "int main(void);\n")
    return _export(tmp, "ctrl")


def _write_flight_into_file(tmp):
    from quadsym.outputs.flight_files import write_flight

    return write_flight(None, _write(tmp, "out", "mine\n"), "hover", "pid")


def _write_certificate_into_file(tmp):
    from quadsym.verify.certificate import write_certificate

    return write_certificate(None, _write(tmp, "out", "mine\n"))


def api(id, call, names, xfail=None):
    marks = [pytest.mark.xfail(strict=True, reason=xfail)] if xfail else []
    return pytest.param(call, tuple(names), id=id, marks=marks)


API_CASES = []
for _field, _name in (("mass", "mass"), ("arm_length", "arm_length"), ("thrust_factor", "thrust_factor"),
                      ("drag_factor", "drag_factor"), ("gravity", "g"), ("max_rotor_speed", "max_rotor_speed")):
    for _label, _value in BAD_POSITIVE:
        if _field == "max_rotor_speed" and _value is None:
            continue  # None: the default
        API_CASES.append(api(f"Vehicle {_field} {_label}",
                             lambda tmp, f=_field, v=_value: Vehicle(**{**GOOD_VEHICLE, f: v}), [_name]))
for _field, _name in (("natural_frequency", "wn"), ("damping_ratio", "zeta"), ("lam", "lam")):
    for _label, _value in BAD_POSITIVE:
        if _field == "lam" and _value is None:
            continue  # None: the default
        API_CASES.append(api(f"AxisDesign {_field} {_label}",
                             lambda tmp, f=_field, v=_value: AxisDesign(**{"natural_frequency": 1.0,
                                                                            "damping_ratio": 0.7, f: v}), [_name]))
for _label, _value in (("negative", -0.01), ("nan", math.nan), ("inf", math.inf), ("text", "abc"), ("bool", True),
                       ("None", None), ("int beyond float", 10**400)):
    API_CASES.append(api(f"Vehicle motor_time_constant {_label}",
                         lambda tmp, v=_value: Vehicle(**GOOD_VEHICLE, motor_time_constant=v),
                         ["motor_time_constant"]))
API_CASES += [
    api("Vehicle name empty", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "name": ""}), ["name"]),
    api("Vehicle name None", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "name": None}), ["name"]),
    api("Vehicle inertia 2 values", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "inertia": (1e-3, 1e-3)}), ["inertia"]),
    api("Vehicle inertia 4 values", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "inertia": (1e-3,) * 4}), ["inertia"]),
    api("Vehicle inertia text", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "inertia": "abc"}), ["inertia"]),
    api("Vehicle inertia nan", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "inertia": (1e-3, math.nan, 1e-3)}),
        ["inertia[1]"]),
    api("Vehicle inertia not rigid", lambda tmp: Vehicle(**{**GOOD_VEHICLE, "inertia": (1e-3, 1e-3, 5e-3)}),
        ["inertia"]),
    api("Design vehicle text", lambda tmp: Design("abc", *preset().axes.values()), ["vehicle"]),
    api("Design axis None", lambda tmp: Design(preset().vehicle, preset().x, None, preset().z), ["design.y"]),
    api("Design attitude 2 axes", lambda tmp: Design(preset().vehicle, *preset().axes.values(),
                                                     attitude=preset().attitude[:2]), ["attitude"]),
    api("with_overrides wn 2 values", lambda tmp: preset().with_overrides(wn=[1.0, 2.0]), ["wn"]),
    api("with_overrides wn 4 values", lambda tmp: preset().with_overrides(wn=[1.0] * 4), ["wn"]),
    api("with_overrides wn bool", lambda tmp: preset().with_overrides(wn=True), ["wn"]),  # one number is allowed (issue #12)
    api("with_overrides zeta text", lambda tmp: preset().with_overrides(zeta="abc"), ["zeta"]),
    api("with_overrides lam zero", lambda tmp: preset().with_overrides(lam=[1.0, 0.0, 1.0]), ["lam (y axis)"]),
    api("with_overrides mass zero", lambda tmp: preset().with_overrides(mass=0.0), ["mass"]),
    api("with_overrides gravity nan", lambda tmp: preset().with_overrides(gravity=math.nan), ["g "]),
    api("preset unknown", lambda tmp: preset("ardrone3"), ["vehicle", "ardrone3"]),
    api("preset empty", lambda tmp: preset(""), ["vehicle"]),
    api("preset None", lambda tmp: preset(None), ["vehicle"]),
    api("preset list", lambda tmp: preset(["ardrone2"]), ["vehicle"]),
    api("load_design missing", lambda tmp: load_design(tmp / "nope.toml"), ["nope.toml", "does not exist"]),
    api("load_design directory", lambda tmp: load_design(tmp), ["hostile", "directory"]),
    api("load_design empty name", lambda tmp: load_design(""), ["design file", "empty"]),
    api("load_design None", lambda tmp: load_design(None), ["design file", "NoneType"]),
    api("load_design number", lambda tmp: load_design(3), ["design file", "int"]),
    api("load_design NUL in name", lambda tmp: load_design(str(tmp / "a\0b")), ["design file", "cannot be read"]),
    api("load_design device", lambda tmp: load_design(os.devnull), [os.devnull, "not a regular file"]),
    *[api(f"load_design {name}", lambda tmp, text=text: load_design(_write(tmp, "d.toml", text)),
          ["d.toml", *names]) for name, text, names in TOML_CASES],
    api("design_from_mapping list", lambda tmp: design_from_mapping([]), ["top level must be a table"]),
    api("design_from_mapping mistyped table", lambda tmp: design_from_mapping({"vehicel": {}}), ["vehicel"]),
    api("design_from_mapping mistyped key",
        lambda tmp: design_from_mapping({"preset": "ardrone2", "vehicle": {"mas": 0.4}}), ["mas"]),
    api("design_from_mapping wn 2 values",
        lambda tmp: design_from_mapping({"preset": "ardrone2", "design": {"wn": [1.0, 2.0]}}), ["design.wn"]),
    api("design_gains text", lambda tmp: design_gains("ardrone2"), ["design"]),
    api("design_gains None", lambda tmp: design_gains(None), ["design"]),
    api("design_gains overflowing", lambda tmp: design_gains(preset().with_overrides(wn=[1e200] * 3)),
        ["design (x axis)", "wn=1e+200"]),
    api("design_gains g underflowing", lambda tmp: design_gains(preset().with_overrides(gravity=1e-310)),
        ["design (x axis)", "g=1e-310"]),
    api("default_lam wn zero", lambda tmp: default_lam(0.0, 0.7), ["wn"]),
    api("default_lam zeta nan", lambda tmp: default_lam(1.0, math.nan), ["zeta"]),
    api("default_lam zeta text", lambda tmp: default_lam(1.0, "abc"), ["zeta"]),
    api("designed_roots zeta negative", lambda tmp: designed_roots(1.0, -2.0, 1.0), ["zeta"]),
    api("designed_roots lam zero", lambda tmp: designed_roots(1.0, 0.7, 0.0), ["lam"]),
    api("designed_roots wn inf", lambda tmp: designed_roots(math.inf, 0.7, 1.0), ["wn"]),
    api("tracker_parameters law", lambda tmp: tracker_parameters(preset(), law="lqr"), ["law", "lqr"]),
    api("tracker_parameters fz_min_ratio zero", lambda tmp: tracker_parameters(preset(), fz_min_ratio=0),
        ["fz_min_ratio"]),
    api("tracker_parameters fz_min_ratio nan", lambda tmp: tracker_parameters(preset(), fz_min_ratio=math.nan),
        ["fz_min_ratio"]),
    api("tracker_parameters design text", lambda tmp: tracker_parameters("ardrone2"), ["design"]),
    api("pid_function altitude", lambda tmp: pid_function("bogus"), ["altitude", "bogus"]),
    api("integrator_initial_condition lam zero", lambda tmp: integrator_initial_condition([1, 2, 3], [0, 1, 1]),
        ["lam"]),
    api("integrator_initial_condition 2 values", lambda tmp: integrator_initial_condition([1, 2, 3], [1, 1]),
        ["lam"]),
    api("LoopConfig controller", lambda tmp: _loop_config(preset(), "lqr"), ["controller", "lqr"]),
    api("LoopConfig mixer", lambda tmp: _loop_config(preset(), mixer="cubic"), ["mixer"]),
    api("LoopConfig rate zero", lambda tmp: _loop_config(preset(), rate=0), ["rate"]),
    api("LoopConfig rate not a divisor", lambda tmp: _loop_config(preset(), rate=7), ["rate"]),
    api("LoopConfig rate nan", lambda tmp: _loop_config(preset(), rate=math.nan), ["rate"]),
    api("LoopConfig inner_rate 100", lambda tmp: _loop_config(preset(), inner_rate=100.0), ["inner_rate"]),
    api("LoopConfig tilt_limit 2 rad", lambda tmp: _loop_config(preset(), tilt_limit=2.0), ["tilt_limit"]),
    api("LoopConfig tilt_limit text", lambda tmp: _loop_config(preset(), tilt_limit="abc"), ["tilt_limit"]),
    api("LoopConfig reference_jumps", lambda tmp: _loop_config(preset(), reference_jumps="x"), ["reference_jumps"]),
    api("LoopConfig heavy vehicle", lambda tmp: _loop_config(preset().with_overrides(mass=10.0)),
        ["max_rotor_speed"]),
    api("LoopConfig design text", lambda tmp: _loop_config("ardrone2"), ["design"]),
    api("simulate scenario", lambda tmp: _simulate(scenario="bogus"), ["scenario", "bogus"]),
    api("simulate controller", lambda tmp: _simulate(controller="lqr"), ["controller"]),
    api("simulate rate zero", lambda tmp: _simulate(rate=0.0), ["rate"]),
    api("simulate duration zero", lambda tmp: _simulate(duration=0.0), ["duration"]),
    api("simulate duration nan", lambda tmp: _simulate(duration=math.nan), ["duration"]),
    api("simulate noise_std negative", lambda tmp: _simulate(noise_std=-1.0), ["noise_std"]),
    api("simulate noise_std inf", lambda tmp: _simulate(noise_std=math.inf), ["noise_std"]),
    api("simulate drop_rate 1", lambda tmp: _simulate(drop_rate=1.0), ["drop_rate"]),
    api("simulate drop_rate nan", lambda tmp: _simulate(drop_rate=math.nan), ["drop_rate"]),
    api("simulate chunk zero", lambda tmp: _simulate(chunk=0.0), ["chunk"]),
    api("simulate backend", lambda tmp: _simulate(backend="rust"), ["backend"]),
    api("simulate backend c with noise", lambda tmp: _simulate(backend="c", noise_std=0.01), ["backend"]),
    api("simulate seed negative", lambda tmp: _simulate(seed=-1), ["seed"]),
    api("simulate noise_std text", lambda tmp: _simulate(noise_std="abc"), ["noise_std"]),
    api("simulate drop_rate None", lambda tmp: _simulate(drop_rate=None), ["drop_rate"]),
    api("simulate duration huge", lambda tmp: _simulate(duration=1e300), ["duration"]),
    api("export_c law", lambda tmp: _export(tmp, law="lqr"), ["law", "lqr"]),
    api("export_c precision", lambda tmp: _export(tmp, precision="half"), ["precision", "half"]),
    api("export_c rate zero", lambda tmp: _export(tmp, rate=0.0), ["rate"]),
    api("export_c rate not a divisor", lambda tmp: _export(tmp, rate=7.0), ["rate"]),
    api("export_c out is a file", lambda tmp: _export(tmp, _write(tmp, "ctrl", "mine\n").name),
        ["out", "not a directory"]),
    api("export_c out holds an export file", _nonempty_export, ["out", "quadsym_controller.c", "--force"]),
    api("certify rate zero", lambda tmp: _certify(preset(), rate=0.0, fly=False), ["rate"]),
    api("certify rate text", lambda tmp: _certify(preset(), rate="abc", fly=False), ["rate"]),
    api("certify attitude_lag negative", lambda tmp: _certify(preset(), attitude_lag=-0.1, fly=False),
        ["attitude_lag"]),
    api("certify attitude_lag nan", lambda tmp: _certify(preset(), attitude_lag=math.nan, fly=False),
        ["attitude_lag"]),
    api("certify attitude_lag text", lambda tmp: _certify(preset(), attitude_lag="abc", fly=False),
        ["attitude_lag"]),
    api("certify design text", lambda tmp: _certify("ardrone2", fly=False), ["design"]),
    api("write_flight out is a file", _write_flight_into_file, ["out"]),
    api("write_certificate out is a file", _write_certificate_into_file, ["out"]),
]


@pytest.fixture
def hostile_dir(tmp_path):
    directory = tmp_path / "hostile"
    directory.mkdir()
    return directory


def test_api_table_is_unique():
    ids = [p.id for p in API_CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("call, names", API_CASES)
def test_api_rejects(call, names, hostile_dir, monkeypatch):
    monkeypatch.chdir(hostile_dir)
    before = _tree(hostile_dir)
    with pytest.raises(QuadsymError) as info:
        call(hostile_dir)
    assert isinstance(info.value, ValueError)
    message = str(info.value)
    assert message.strip() and "\n" not in message.strip(), message
    assert len(message) < 1000, message
    for name in names:
        assert name in message, (name, message)
    after = _tree(hostile_dir)
    made = {k for k in after if k not in before}
    assert {Path(k).parts[0] for k in made} <= {"d.toml", "ctrl", "out"}, made  # only what the row itself made
    assert {k: v for k, v in after.items() if k in before} == before


UNKNOWN_KEYWORDS = [
    pytest.param(lambda tmp: Vehicle(**GOOD_VEHICLE, weight=1.0), id="Vehicle"),
    pytest.param(lambda tmp: AxisDesign(1.0, 0.7, omega=2.0), id="AxisDesign"),
    pytest.param(lambda tmp: Design(preset().vehicle, *preset().axes.values(), yaw=None), id="Design"),
    pytest.param(lambda tmp: preset().with_overrides(omega=[1.0] * 3), id="with_overrides"),
    pytest.param(lambda tmp: preset("ardrone2", mass=1.0), id="preset"),
    pytest.param(lambda tmp: load_design(tmp / "d.toml", strict=False), id="load_design"),
    pytest.param(lambda tmp: design_from_mapping({}, strict=False), id="design_from_mapping"),
    pytest.param(lambda tmp: design_gains(preset(), rate=100.0), id="design_gains"),
    pytest.param(lambda tmp: tracker_parameters(preset(), gains=None), id="tracker_parameters"),
    pytest.param(lambda tmp: _loop_config(preset(), speed=1.0), id="LoopConfig"),
    pytest.param(lambda tmp: _simulate(scenaro="hover"), id="simulate"),
    pytest.param(lambda tmp: _export(tmp, force_overwrite=True), id="export_c"),
    pytest.param(lambda tmp: _certify(preset(), flights=False), id="certify"),
]


@pytest.mark.parametrize("call", UNKNOWN_KEYWORDS)
def test_api_unknown_keyword_is_type_error(call, hostile_dir):
    with pytest.raises(TypeError):
        call(hostile_dir)
    assert list(hostile_dir.iterdir()) == []


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-q"]))


@pytest.mark.parametrize("module", ["quadsym.experiments.section8", "quadsym.experiments.fault_cases", "quadsym.report.demo_report",
                                    "quadsym.verify.roots", "quadsym.derivations.errata"])
@pytest.mark.parametrize("argv, name", [(["--bogus"], "--bogus"), (["--wn", "nan"], "--wn"),
                                        (["--vehicle", "nosuch"], "nosuch")])
def test_module_entry_points_fail_in_one_line(module, argv, name, tmp_path, clean_env):
    import sys

    if module == "quadsym.derivations.errata" and argv[0] != "--bogus":
        pytest.skip("the errata record takes no design options")
    done = subprocess.run([sys.executable, "-m", module, *argv, "--out", str(tmp_path / "o")], capture_output=True,
                          text=True, env=clean_env, cwd=tmp_path, timeout=300)
    lines = done.stderr.splitlines()
    assert done.returncode == 2 and len(lines) == 1 and name in lines[0] and "Traceback" not in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []
