"""Figures are drawn without touching matplotlib's global state: a notebook's inline backend survives them."""

import matplotlib
import pytest

from quadsym import design_gains, preset
from quadsym.outputs.plots import pole_map_plot


@pytest.fixture
def other_backend():
    before = matplotlib.get_backend()
    matplotlib.use("svg")  # stands in for a notebook's inline backend
    yield "svg"
    matplotlib.use(before)


def test_plotting_keeps_the_callers_backend(other_backend, tmp_path):
    import matplotlib.pyplot as plt

    open_before = plt.get_fignums()
    path = pole_map_plot(design_gains(preset("ardrone2")), tmp_path / "poles.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert matplotlib.get_backend() == other_backend
    assert plt.get_fignums() == open_before  # no pyplot figure left open
