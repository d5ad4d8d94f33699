"""Output folders and files are created with the user's umask, like mkdir and open (not owner-only)."""

import os
import stat

import pytest

from quadsym.cli.main import main


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    try:
        yield
    finally:
        os.umask(old)


def _modes(root):
    out = {}
    for path in [root, *root.rglob("*")]:
        out[path.relative_to(root).as_posix() or "."] = stat.S_IMODE(path.stat().st_mode)
    return out


def _check(root, executables=()):
    for name, mode in _modes(root).items():
        path = root / name
        if path.is_dir() or name in executables:
            assert mode == 0o755, f"{name}: {oct(mode)}"
        else:
            assert mode == 0o644, f"{name}: {oct(mode)}"


def test_staging_directory_takes_the_umask(tmp_path, umask_022):
    from quadsym.common.files import staging_directory

    assert stat.S_IMODE(staging_directory(tmp_path).stat().st_mode) == 0o755
    os.umask(0o077)
    assert stat.S_IMODE(staging_directory(tmp_path).stat().st_mode) == 0o700


def test_export_folder_is_not_owner_only(tmp_path, umask_022, capsys):
    out = tmp_path / "controller"
    assert main(["export-c", "--out", str(out)]) == 0
    _check(out)


def test_simulate_folder_is_not_owner_only(tmp_path, umask_022, capsys):
    out = tmp_path / "flight"
    assert main(["simulate", "--scenario", "hover", "--duration", "10", "--out", str(out)]) == 0
    _check(out)
