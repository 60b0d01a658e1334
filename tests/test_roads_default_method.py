"""The default synthesis of the random roads (issue 11 item 12): the harmonic sum evaluated
once on a grid and splined, the same realisation as the exact sum evaluated at every step
("harmonic_exact", kept as an option), to the cubic spline's error.

Error budget of the default grid (16 points per shortest wavelength 1/n_max, h k <= 2 pi/16):
a cubic spline through samples of cos(k x) reproduces it in the interior to about
(h k)^4 / 384 = 6.2e-5 of the amplitude in r and (h k)^3 / 24 = 2.5e-3 in r' at n_max,
falling as n^4 and n^3 below: these bounds, relative to sigma_r and sigma_r', are the interior
tolerances. Within a few grid intervals of the road's ends the not-a-knot end condition is
less accurate (the error there is O(h^4) in r and O(h^3) in r' with larger constants; measured
0.5x and 2.9x the interior bounds at most): 10x the interior bounds there.
"""

import numpy as np
import pytest

pytest.importorskip("vbikit._core")

import vbikit as vb  # noqa: E402

BASE = dict(class_="C", length=200.0, x_start=-10.0, seed=7)


def test_default_is_the_gridded_harmonic_sum_of_the_same_realisation():
    fast, exact = vb.Iso8608(**BASE), vb.Iso8608(**BASE, method="harmonic_exact")
    assert fast.method == "harmonic" and fast.spacing is None
    x = np.linspace(-10.0, 190.0, 200001)
    r_f, dr_f, _ = vb.evaluate_profile(fast, x)
    r_e, dr_e, _ = vb.evaluate_profile(exact, x)
    err_r = np.abs(r_f - r_e) / np.std(r_e)
    err_dr = np.abs(dr_f - dr_e) / np.std(dr_e)
    inner = (x > -9.9) & (x < 189.9)       # ~4 grid intervals (0.022 m) and more from the ends
    hk = 2 * np.pi / 16
    bound_r, bound_dr = hk ** 4 / 384, hk ** 3 / 24
    print(f"default grid vs exact sum: interior max {err_r[inner].max():.2e} sigma_r (bound {bound_r:.1e}), "
          f"{err_dr[inner].max():.2e} sigma_r' (bound {bound_dr:.1e}); ends {err_r.max():.2e}, {err_dr.max():.2e}; "
          f"rms {np.sqrt(np.mean(err_r ** 2)):.1e}, {np.sqrt(np.mean(err_dr ** 2)):.1e}")
    assert err_r[inner].max() < bound_r and err_dr[inner].max() < bound_dr
    assert err_r.max() < 10 * bound_r and err_dr.max() < 10 * bound_dr


def test_default_grid_ends_exactly_at_the_end_of_the_road():
    road = vb.Iso8608(**BASE)
    r_end = vb.evaluate_profile(road, np.array([190.0]))[0]
    r_end_exact = vb.evaluate_profile(vb.Iso8608(**BASE, method="harmonic_exact"), np.array([190.0]))[0]
    assert abs(r_end[0] - r_end_exact[0]) < 1e-4 * 1e-2  # (sigma_r of class C ~ 1e-2 m)


def test_a_crossing_on_the_default_road_matches_the_exact_sum():
    """A 2-DOF quarter car (one axle of the 10 t half car) over 180 m of class C road:
    sprung and unsprung responses and the tyre force agree to 1e-3 of their ranges (the
    input differs by the spline's error only)."""
    car = vb.QuarterCar2Dof(4500.0, 500.0, 4500.0, 2000.0, 60000.0)

    def run(road):
        return vb.simulate(vb.Simulation(None, [vb.VehicleRun(car, 10.0)], 1e-3, profiles=[road], duration=18.0))

    a, b = run(vb.Iso8608(**BASE)), run(vb.Iso8608(**BASE, method="harmonic_exact"))
    for get in (lambda r: r.vehicles[0].displacement, lambda r: r.contact_force):
        x, y = get(a), get(b)
        rel = np.max(np.abs(x - y)) / np.ptp(y)
        print(f"crossing difference {rel:.2e} of the range")
        assert rel < 1e-3


@pytest.mark.parametrize("kw,field", [
    (dict(method="harmonic_exact", spacing=0.05), "spacing"),
    (dict(method="fft"), "spacing"),
    (dict(method="exact"), "method"),
])
def test_method_rules(kw, field):
    with pytest.raises(vb.ConfigError) as e:
        vb.Iso8608(**BASE, **kw)
    assert e.value.field == field


def test_core_refuses_a_spacing_with_the_exact_sum_too():
    from vbikit import _core
    import json
    spec = {"type": "iso8608", "class": "C", "length": 100.0, "spacing": 0.05, "method": "harmonic_exact"}
    with pytest.raises(vb.ConfigError, match="spacing"):
        _core.evaluate_profile(json.dumps(spec), np.zeros(1))


def test_deck_roughness_with_a_parabolic_mean_needs_no_spacing_any_more_and_takes_the_exact_sum():
    deck = vb.DeckRoughness(s_omega0=16e-6, h0=0.01, length=20.0, seed=2)
    r = vb.evaluate_profile(deck, np.array([10.0]))[0]
    assert np.isfinite(r).all()
    # The exact harmonic sum keeps the mean beside it (the semi-analytical solver integrates
    # its harmonics in closed form): the same deck as the sampled one, to the spline's error.
    x = np.linspace(0.5, 19.5, 39)
    exact = vb.evaluate_profile(vb.DeckRoughness(s_omega0=16e-6, h0=0.01, length=20.0, seed=2, method="harmonic_exact"), x)
    sampled = vb.evaluate_profile(deck, x)
    plain = vb.evaluate_profile(vb.DeckRoughness(s_omega0=16e-6, length=20.0, seed=2, method="harmonic_exact"), x)
    assert np.abs(exact[0] - plain[0] - 4 * 0.01 / 400 * x * (20 - x)).max() < 1e-15
    assert np.abs(exact[0] - sampled[0]).max() < 1e-4 * np.abs(exact[0]).max()
