"""Shared fixtures: the repository root, the installed CLI, a seeded RNG, the figures a test saves."""

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def quadsym_exe():
    """The installed ``quadsym`` console script of the interpreter running the tests."""
    exe = Path(sys.executable).with_name("quadsym")
    found = str(exe) if exe.exists() else shutil.which("quadsym")
    if not found:
        pytest.fail("the quadsym console script is not installed; run `make test`")
    return found


@pytest.fixture
def rng():
    return np.random.default_rng(20200218)


@pytest.fixture
def clean_env():
    """Environment for subprocesses: no PYTHONPATH leaking the source tree in."""
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return env


@pytest.fixture
def saved(monkeypatch):
    """The Figure objects the code under test saves, instead of only their PNGs."""
    import matplotlib.figure

    figures = []
    original = matplotlib.figure.Figure.savefig

    def keep(self, *args, **kwargs):
        figures.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    return figures


@pytest.fixture(scope="module")
def certificate():
    """The default design's certificate without flights (once per test file)."""
    from quadsym import preset
    from quadsym.verify.certificate import certify

    return certify(preset("ardrone2"), fly=False)
