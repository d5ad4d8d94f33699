"""Figures a person can read: insets clear of the axes' labels, equal curves still visible, one unit per axis."""

import pytest

from quadsym import preset


def test_pole_map_insets_leave_room_for_their_tick_labels(certificate, saved, tmp_path):
    from quadsym.verify.certificate_plots import pole_plot

    pole_plot(certificate, tmp_path / "poles.png")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = saved[-1]
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    pairs = [(ax, inset) for ax in fig.axes for inset in ax.child_axes]
    assert len(pairs) == 2
    for parent, inset in pairs:
        # the inset with its tick labels lies inside its parent's drawing area, over none of the parent's labels
        outer = inset.get_tightbbox(renderer)
        area = parent.get_window_extent()
        assert outer.x0 >= area.x0 and outer.y0 >= area.y0, (outer, area)


def test_step_plot_gives_each_axis_its_panel(certificate, saved, tmp_path):
    from quadsym.verify.certificate_plots import step_plot

    step_plot(certificate, tmp_path / "step.png")
    axes = saved[-1].axes
    assert [ax.get_ylabel() for ax in axes] == ["x error (m)", "y error (m)", "z error (m)"]


def test_equal_designs_draw_distinguishable_curves(saved, tmp_path):
    from quadsym import design_gains
    from quadsym.linear.response import outer_loop_responses
    from quadsym.outputs.plots import outer_loop_response_plot

    gains = design_gains(preset("ardrone2"))  # x and z share wn, zeta: their curves coincide
    outer_loop_response_plot(gains, outer_loop_responses(gains), tmp_path / "r.png")
    for ax in saved[-1].axes:
        styles = {(line.get_linestyle(), line.get_linewidth()) for line in ax.get_lines()[:3]}
        assert len(styles) == 3


def test_outage_figure_keeps_metres_and_speed_apart(saved, tmp_path):
    from quadsym.experiments.fault_cases import run_fault_case
    from quadsym.outputs.fault_plots import fault_plot

    fault_plot(run_fault_case(preset("ardrone2"), "position_outage"), tmp_path / "outage.png")
    labels = [ax.get_ylabel() for ax in saved[-1].axes]
    assert "z (m)" in labels and "horizontal speed (m/s)" in labels
    assert not any("(m)" in label and "m/s" in label for label in labels)
