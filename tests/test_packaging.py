"""The install maps derivations/ and verify/ under quadsym, never under bare names."""

import subprocess
import sys


def _run(code, env, cwd):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=cwd)


def test_bare_names_not_installed(clean_env, tmp_path):
    for bare in ("derivations", "verify"):
        out = _run(f"import {bare}", clean_env, tmp_path)
        assert out.returncode != 0 and "ModuleNotFoundError" in out.stderr


def test_mapped_names_import(clean_env, tmp_path):
    out = _run("import quadsym.derivations.pid, quadsym.verify.roots; print('ok')", clean_env, tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_python_m_quadsym(clean_env, tmp_path):
    out = subprocess.run([sys.executable, "-m", "quadsym", "gains", "--json"], capture_output=True, text=True,
                         env=clean_env, cwd=tmp_path)
    assert out.returncode == 0 and out.stdout.startswith("{")


def test_wheel_ships_every_template(repo, tmp_path):
    """Each export template (quadsym/export/templates/**/*.in) is package data inside the built wheel."""
    import zipfile

    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                            "-w", str(tmp_path), str(repo)], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    wheel, = tmp_path.glob("quadsym-*.whl")
    shipped = set(zipfile.ZipFile(wheel).namelist())
    folder = repo / "quadsym" / "export" / "templates"
    wanted = {str(p.relative_to(repo)) for p in folder.rglob("*.in")}
    assert wanted and wanted <= shipped, sorted(wanted - shipped)
