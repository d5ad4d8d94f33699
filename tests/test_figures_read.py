"""Figures people read (issue 24, point 8): each axis its own line style, legends off the data, the Bode
plot's GM/PM markers where python-control's margins are, identify's fit with a zoomed window, the campaign's
panels saying what happened. Checked on the matplotlib Figure objects the code saves."""

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg



def legend_clear_of_every_axes(fig):
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends, "no legend"
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), (legend, ax.get_title())


def curves(ax):
    """The data lines of an axes (not the margin markers, not the reference lines)."""
    return [line for line in ax.get_lines() if line.get_gid() is None and len(line.get_xdata()) > 10]


def test_bode_draws_each_axis_in_its_own_style_with_the_legend_off_the_curves(certificate, saved, tmp_path):
    from quadsym.verify.certificate_plots import bode_plot

    bode_plot(certificate, tmp_path / "bode.png")
    fig = saved[-1]
    for ax in fig.axes:
        styles = [line.get_linestyle() for line in curves(ax)]
        assert len(styles) == 3 and len(set(styles)) == 3, styles
    legend_clear_of_every_axes(fig)


def test_bode_marks_the_margins_where_python_control_finds_them(certificate, saved, tmp_path):
    """The markers are placed from the plotted curve; the margins they must show come from
    quadsym.linear.loops (which agrees with python-control's margin, tests/test_loops.py)."""
    from quadsym.verify.certificate_plots import bode_plot

    bode_plot(certificate, tmp_path / "bode.png")
    mag_ax, phase_ax = saved[-1].axes
    for axis, m in certificate.margins["axes"].items():
        gm = [line for line in mag_ax.get_lines() if line.get_gid() == f"gm-{axis}"]
        shown = sorted(-line.get_ydata()[0] for line in gm)  # the bar from |L| up (or down) to 0 dB
        expected = sorted(v for v in (m["gain_margin_db"], m["gain_reduction_margin_db"]) if np.isfinite(v))
        assert shown == pytest.approx(expected, abs=0.1), (axis, shown, expected)
        if np.isfinite(m["phase_crossover_rad_s"]):
            assert any(line.get_xdata()[0] == pytest.approx(m["phase_crossover_rad_s"], rel=0.01) for line in gm)
        (pm,) = [line for line in phase_ax.get_lines() if line.get_gid() == f"pm-{axis}"]
        assert pm.get_xdata()[0] == m["crossover_rad_s"]
        assert pm.get_ydata()[1] + 180 == pytest.approx(m["phase_margin_deg"], abs=0.2)


def test_lyapunov_axes_have_their_own_styles_and_the_legend_is_off_the_curves(certificate, saved, tmp_path):
    from quadsym.verify.certificate_plots import lyapunov_plot

    lyapunov_plot(certificate, tmp_path / "lyapunov.png")
    fig = saved[-1]
    (ax,) = fig.axes
    styles = [line.get_linestyle() for line in curves(ax) if "error dynamics" in line.get_label()]
    assert len(styles) == 3 and len(set(styles)) == 3, styles
    legend_clear_of_every_axes(fig)


@pytest.fixture(scope="module")
def identified_from_file(tmp_path_factory):
    from quadsym.identify import synthetic
    from quadsym.identify.command import identify

    truth = {"roll": {"wn": 18.0, "zeta": 0.6, "delay_s": 0.03, "gain": 0.95},
             "pitch": {"wn": 25.0, "zeta": 0.8, "delay_s": 0.02, "gain": 1.02}}
    log, _ = synthetic.synthetic_flight(truth, flight_s=40.0, seed=5)
    path = synthetic.write_plain_csv(log, tmp_path_factory.mktemp("fit") / "plain.csv")
    return identify([path], window_s=20.0)


def test_the_fit_figure_has_a_zoomed_window_beside_the_whole_flight(identified_from_file, saved, tmp_path):
    from quadsym.identify.command import ZOOM_S, _fit_figure, zoom_window

    result = identified_from_file
    _fit_figure(result, "roll", tmp_path / "fit.png")
    fig = saved[-1]
    whole, zoom = fig.axes[0], fig.axes[1]
    used = result.details["roll"]["used"]
    flight = (min(float(s.t[0]) for s in used), max(float(s.t[-1]) for s in used))
    assert whole.get_xlim()[0] <= flight[0] and whole.get_xlim()[1] >= flight[1]  # the whole flight
    t0, t1 = zoom.get_xlim()
    assert 0.5 * ZOOM_S <= t1 - t0 <= ZOOM_S + 2 * result.dt  # a window of seconds, not the flight
    assert (t1 - t0) < 0.5 * (flight[1] - flight[0])
    # the zoom shows where the setpoint moves most: no window of its length moves more
    k, z0, z1 = zoom_window(result, "roll")
    s = used[k]
    inside = (s.t >= z0) & (s.t <= z1)
    best = np.std(s.setpoints["roll"][inside])
    n = int(inside.sum())
    others = [np.std(seg.setpoints["roll"][i:i + n]) for seg in used for i in range(0, seg.t.size - n, n // 2)]
    assert best >= 0.95 * max(others)
    shaded = [p for p in whole.patches if p.get_label() == "zoomed"]
    assert shaded, "the zoomed stretch is marked on the whole flight"
    for ax in (whole, zoom):
        assert {line.get_label() for line in ax.get_lines()} >= {"setpoint", "measured", "model"}
    legend_clear_of_every_axes(fig)


def test_the_identified_bode_styles_each_axis_and_keeps_the_legend_off(identified_from_file, saved, tmp_path):
    from quadsym.identify.command import _bode_figure

    _bode_figure(identified_from_file, tmp_path / "bode.png")
    fig = saved[-1]
    for ax in fig.axes:
        styles = [line.get_linestyle() for line in curves(ax)]
        assert len(styles) == 2 and len(set(styles)) == 2, styles
    legend_clear_of_every_axes(fig)


def fake_campaign(failures):
    """A campaign result to draw: four flights, ``failures`` of them failed (the drawing only)."""
    from quadsym.campaign.run import CampaignResult

    records = [{"flight": k, "seed": 100 + k, "err_percent": 1.0 + k, "rms_error_m": 0.01 * k,
                "max_error_m": 0.02 * (k + 1), "max_tilt_rad": 0.1, "landing_error_m": 0.01,
                "failed": k < failures, "failure": "flip" if k < failures else "none"} for k in range(4)]
    kinds = {"flip": failures} if failures else {}
    summary = {"flights": 4, "failures": kinds, "success_rate": 1 - failures / 4, "clopper_pearson": (0.4, 1.0)}
    spec = SimpleNamespace(scenario="hover", controller="casadi")
    t = np.linspace(0, 1, 50)
    path = np.column_stack([np.cos(t), np.sin(t), t])
    worst = {3: SimpleNamespace(position=path, desired_position=path * 1.01)}
    return CampaignResult(spec, records, summary, worst)


def test_failures_by_kind_says_no_failures_in_words(saved, tmp_path):
    from quadsym.campaign.plots import histogram_plot

    histogram_plot(fake_campaign(0), tmp_path / "h.png")
    panel = saved[-1].axes[-1]
    assert panel.get_title() == "failures by kind"
    assert any(text.get_text().startswith("no failures") for text in panel.texts)
    assert not panel.patches  # no empty bar chart
    histogram_plot(fake_campaign(2), tmp_path / "h2.png")
    panel = saved[-1].axes[-1]
    assert [p.get_height() for p in panel.patches] == [2] and not panel.texts


def test_worst_paths_say_succeeded_not_none(saved, tmp_path):
    from quadsym.campaign.plots import worst_paths_plot

    worst_paths_plot(fake_campaign(0), tmp_path / "w.png")
    labels = [text.get_text() for text in saved[-1].axes[0].get_legend().get_texts()]
    assert labels == ["flight 3 (seed 103): succeeded, max error 0.08 m"]
    assert not any("none" in label for label in labels)
