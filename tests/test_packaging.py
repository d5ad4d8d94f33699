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
