"""Continuous bridges (issue 11 item 2): the summary, DAF and plot report each requested
position (default: the middle of every span) and the deck's overall peak with where it
occurred; never a DAF of nan without saying why."""

import numpy as np
import pytest

import vbikit as vb
from vbikit import cases
from vbikit.cli import report

EI, RHO_A = 156e9, 3000.0


@pytest.fixture(scope="module")
def two_spans():
    beam = vb.Beam.uniform([40.0, 40.0], 16, EI, RHO_A)
    return vb.Bridge(beam)


def run(bridge, **kw):
    return vb.simulate(vb.Simulation(bridge, [vb.VehicleRun(cases.half_car_10t(), 10.0)], 1e-3, **kw))


def test_default_positions_are_the_middle_of_every_span(two_spans):
    res = run(two_spans)
    assert res.output_positions.tolist() == [20.0, 60.0]
    assert np.all(np.isfinite(res.daf_displacement)) and np.all(res.daf_displacement > 1.0)
    # The deck's peak is a nodal value of the run, at least the reported positions' peaks.
    peak = np.max(np.abs(res.displacement))
    assert abs(res.deck_peak_displacement) >= peak and 0.0 < res.deck_peak_x < 80.0
    assert 0.0 < res.deck_peak_time <= res.time[-1]
    # Closed form: a load P at midspan of one span l of a two-span continuous beam deflects
    # it by 23 P l^3 / (1536 EI). The half car's two axle loads W sit 1.75 m either side of
    # x = 20 m at the quasi-static peak, about 1 % below 2 W at midspan.
    w_axle = res.static_wheel_load[0]
    approx = 2 * w_axle * 23 * 40.0 ** 3 / (1536 * EI)
    assert np.max(np.abs(res.static_displacement[:, 0])) == pytest.approx(approx, rel=0.02)
    text = report(res)
    assert "peak deflection at x = 20 m" in text and "peak deflection at x = 60 m" in text
    assert "midspan" not in text and "nan" not in text


def test_each_requested_position_is_reported_and_a_nan_daf_says_why(two_spans):
    res = run(two_spans, outputs=vb.Outputs(positions=[20.0, 40.0, 60.0]))
    assert np.isnan(res.daf_displacement[1])  # over the interior support
    text = report(res)
    for x in ("20", "40", "60"):
        assert f"DAF (displacement at x = {x} m)" in text
    assert "nan" not in text.lower()
    assert "n/a (the quasi-static response is zero there" in text
    summary = res.summary()
    assert summary.count("deck at x = ") == 3 and "deck peak:" in summary and "nan" not in summary.lower()


def test_plot_positions(two_spans, tmp_path):
    res = run(two_spans, outputs=vb.Outputs(positions=[20.0, 40.0, 60.0]))
    fig = res.plot(tmp_path / "all.png")
    deck = fig.axes[-1]
    assert "x = 20, 40, 60 m" in deck.get_title()
    fig = res.plot(tmp_path / "two.png", positions=[19.0, 61.0])
    deck = fig.axes[-1]
    labels = [ln.get_label() for ln in deck.get_lines()]
    assert "x = 20 m" in labels and "x = 60 m" in labels and "x = 40 m" not in labels
    assert any(lab.startswith("deck peak") for lab in labels)


def test_a_single_span_still_reports_midspan():
    res = vb.simulate(cases.half_car_100m_bridge())
    assert res.output_positions.tolist() == [50.0]
    text = report(res)
    assert text.splitlines()[0] == "peak midspan deflection: 13.271 mm"
    assert "DAF (midspan displacement): 1.015" in text and "peak deck deflection" not in text
    assert res.deck_peak_x == 50.0


def test_deck_peak_survives_npz(tmp_path, two_spans):
    res = run(two_spans)
    res.to_npz(tmp_path / "r.npz")
    back = vb.Result.from_npz(tmp_path / "r.npz")
    assert (back.deck_peak_displacement, back.deck_peak_x, back.deck_peak_time) == \
        (res.deck_peak_displacement, res.deck_peak_x, res.deck_peak_time)
