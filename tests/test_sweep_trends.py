"""The trends reported by the eccentric flexible vehicle study (Lalthlamuana and Talukdar,
"Dynamic Response of Bridge Subjected to Eccentrically Moving Flexible Vehicle: A
Semianalytical Approach", 2014), sections 4.2-4.3, as our model gives them, with numbers.

Parameter sets of its section 4.2: a 20 m simply supported RC T-beam bridge (m_b = 11150 kg/m,
EI = 3.7e10 N m^2, GJ = 1.695e10 N m^2), the TATA 3516C truck (12 m Euler-Bernoulli body,
E_v I_v = 5.3e6 N m^2, 1500 kg/m) at 60 km/h on the "poor" deck (S(omega0) = 16e-6 m^3). Not
printed and chosen here: I_b = m_b b^2 / 12 with the 8.6 m lane (68721 kg m^2/m), 2 % Rayleigh
damping in the first two bending modes, 4 bending + 3 torsion modes, dt = 2 ms, the truck 1 m
off the centre line unless the study varies it, the response read at midspan on the truck's
path (y = e: the twist adds e phi to the deflection there; on the centre line it does not show).

Every number is a Monte Carlo estimate over N_SAMPLES realisations 0..N-1 of the deck (the same
ones at every grid point: common random numbers, so differences between points are much
surer than the levels). The values are deterministic (fixed seed), so each assertion states
what this sample set gives; the bounds leave room for the last digits, not for a trend to
reverse. The printed numbers are in the test output (pytest -s).
"""

import dataclasses

import numpy as np
import pytest

import vbikit as vb

xr = pytest.importorskip("xarray")

N_SAMPLES = 64
KMH60 = 60.0 / 3.6
STATS = ("ensemble_daf", "peak_mean_midspan_displacement", "peak_std_midspan_displacement")


def paper_case(e=1.0, rough=True):
    """The section 4.2 bridge and truck (see the module doc)."""
    m_b, ei, L = 11150.0, 3.7e10, 20.0
    beam = vb.Beam.uniform([L], 20, ei, m_b, damping=vb.Rayleigh((1, 2), (0.02, 0.02)),
                           torsional_stiffness=1.695e10, polar_mass_per_length=m_b * 8.6 ** 2 / 12.0)
    truck = vb.FlexibleTruck.builtin("tata_3516c")
    profiles = [vb.DeckRoughness(length=L + 40.0, x_start=-20.0, s_omega0=16e-6, seed=1)] if rough else []
    return vb.Simulation(vb.Bridge(beam, vb.Modal(4, torsion_modes=3)),
                         [vb.VehicleRun(truck, speed=KMH60, lateral_position=e, approach_length=12.0)],
                         profiles=profiles, time_step=2e-3, outputs=vb.Outputs(positions=[L / 2], lateral_positions=[e]))


def change(a, b):
    return (b - a) / a


def test_flexible_body_modes_against_the_rigid_truck():
    """Paper (4.2.3, Figs 18-19): the truck's bending modes reduce the bridge response (maximum
    mean and standard deviation of the midspan displacement); 5 modes are enough.

    Ours: the model is linear and the deck's random part has zero mean, so the ensemble mean
    response IS the smooth-deck response; on the smooth deck the body modes change the peak
    by less than 0.5 % either way (1, 7 and 9 modes raise it by 0.08-0.12 %, 3 modes lower
    it by 0.43 %), and the rough-deck sample means agree with it within their sampling error. So the maximum mean is not reduced by
    the body modes; the paper's differences in its Fig 18 are larger than the exact answer
    allows (sampling error, or a mean deck profile we do not have). The scatter is not
    monotonic in the number of modes: 1 elastic mode raises the standard deviation (+22 % at
    64 samples) and the eq 47 DAF (+12 %), 5 modes and more lower both (5: std -9 %, DAF -4 %;
    9: -13 %, -6.5 %): the paper's "flexibility reduces the response" holds for the scatter
    and the DAF of a truck with 5 or more modes, not for the mean.
    Reason: the elastic body modes (1.5 Hz and up for E_v I_v = 5.3e6) redistribute the axle
    loads at the roughness' wavelengths; whether that lowers or raises the scatter depends on
    which modes are present. "5 modes suffice": the 5-mode truck's DAF is within 2.3 % and its
    standard deviation within 4.2 % of the 9-mode truck's (7 modes: 0.3 % and 0.6 %), so 5
    modes are adequate at the few-per-cent level, 7 converged."""
    modes = [0, 1, 3, 5, 7, 9]
    rough = vb.sweep(paper_case(), {"vehicles[0].vehicle.n_modes": modes}, STATS, samples=N_SAMPLES)
    smooth = vb.sweep(paper_case(rough=False), {"vehicles[0].vehicle.n_modes": modes}, ("peak_midspan_displacement",))
    mean = rough["peak_mean_midspan_displacement"].values
    std = rough["peak_std_midspan_displacement"].values
    daf = rough["ensemble_daf"].values
    peak = smooth["peak_midspan_displacement"].values
    print(f"\nmodes {modes}: smooth deck peak {np.round(peak * 1e3, 5)} mm ({np.round(100 * (peak / peak[0] - 1), 3)} %); "
          f"rough deck max mean {np.round(mean * 1e3, 4)} mm, max std {np.round(std * 1e3, 4)} mm "
          f"({np.round(100 * (std / std[0] - 1), 1)} %), DAF {np.round(daf, 3)} ({np.round(100 * (daf / daf[0] - 1), 1)} %)")
    assert np.all(np.abs(peak / peak[0] - 1) < 0.005)
    assert peak[1] > peak[0]
    # The sample mean is the exact (smooth-deck) mean within 3 standard errors.
    assert np.all(np.abs(mean - peak) < 3 * std / np.sqrt(N_SAMPLES))
    assert std[1] > 1.1 * std[0] and daf[1] > daf[0]   # 1 mode: more scatter, larger DAF
    assert std[3] < std[0] and daf[3] < 0.97 * daf[0]  # 5 modes: less of both
    assert abs(daf[3] / daf[5] - 1) < 0.03 and abs(std[3] / std[5] - 1) < 0.05  # 5 modes against 9
    assert abs(daf[4] / daf[5] - 1) < 0.01 and abs(std[4] / std[5] - 1) < 0.01  # 7 against 9


def test_daf_against_torsional_to_flexural_rigidity():
    """Paper (4.3.1, Fig 26): the DAF falls by 23-34 % as GJ/EI rises from 0.002 to 0.01, for
    E_v I_v = 5.3e6, 6.4e7 and 8.2e10 N m^2.

    Ours: the response on the truck's path falls strongly (the maximum mean displacement by
    76-77 %, 12.5 -> 2.9 mm: the twist e phi dominates a torsionally soft deck), but the eq 47
    DAF changes by -9 %, +2 %, -9 % for the three vehicle EI (64 samples). Reason: our Y_static is
    the static response at the same point (on the path, twist included), which falls with GJ
    as the dynamic response does (9.4 -> 2.4 mm), so their ratio barely moves. The paper's
    23-34 % fall is not reproduced. Normalising the path response by the centre-line static
    response (0.71 mm, not changed by GJ) instead would make the "DAF" fall by about 68 %
    (7.2 -> 2.3), not 23-34 % either: we find no reading of its eq 47 that gives them."""
    grid = {"gj_ei_ratio": [0.002, 0.01], "vehicle_flexural_rigidity": [5.3e6, 6.4e7, 8.2e10]}
    ds = vb.sweep(paper_case(), grid, STATS, samples=N_SAMPLES)
    daf = ds["ensemble_daf"].values
    mean = ds["peak_mean_midspan_displacement"].values
    d_daf, d_mean = change(daf[0], daf[1]), change(mean[0], mean[1])
    print(f"\nGJ/EI 0.002 -> 0.01 for E_v I_v 5.3e6, 6.4e7, 8.2e10: DAF {np.round(daf[0], 3)} -> {np.round(daf[1], 3)} "
          f"({np.round(100 * d_daf, 1)} %); max mean displacement {np.round(mean[0] * 1e3, 3)} -> "
          f"{np.round(mean[1] * 1e3, 3)} mm ({np.round(100 * d_mean, 1)} %)")
    assert np.all(d_mean < -0.6)                       # the path response falls by more than 60 %
    assert np.all(np.abs(d_daf) < 0.15)                # the DAF moves by less than 15 %
    assert not np.all((d_daf <= -0.23) & (d_daf >= -0.34))  # not the paper's 23-34 % fall


def test_eccentricity_of_the_path():
    """Paper (4.2.4, Figs 24-25): 6-8 % more bridge response (mean and standard deviation of
    the midspan displacement) as the eccentricity goes from 0.5 to 1.5 m (E_v I_v = 5.3e6 N m^2,
    60 km/h).

    Ours, on the truck's path: the exact mean (the smooth-deck response, see the flexible-modes
    test) rises by 10.2 % (0.732 -> 0.807 mm), the 64-sample mean by 8.4 % (sample means are
    biased up by the max over a noisy curve), the standard deviation by 2.9 %: the rise is
    reproduced, a little larger than the paper's for the mean and about half for the scatter.
    The DAF falls slightly (the static response on the path grows with e faster than the
    dynamic increment)."""
    ds = vb.sweep(paper_case(), {"eccentricity": [0.5, 1.0, 1.5]}, STATS, samples=N_SAMPLES)
    exact = vb.sweep(paper_case(rough=False), {"eccentricity": [0.5, 1.0, 1.5]}, ("peak_midspan_displacement",))
    mean, std = ds["peak_mean_midspan_displacement"].values, ds["peak_std_midspan_displacement"].values
    smooth = exact["peak_midspan_displacement"].values
    daf = ds["ensemble_daf"].values
    print(f"\ne = 0.5, 1, 1.5 m: smooth deck {np.round(smooth * 1e3, 4)} mm ({100 * change(smooth[0], smooth[2]):.2f} %), "
          f"max mean {np.round(mean * 1e3, 4)} mm ({100 * change(mean[0], mean[2]):.2f} %), "
          f"max std {np.round(std * 1e3, 4)} mm ({100 * change(std[0], std[2]):.2f} %), DAF {np.round(daf, 3)}")
    assert np.all(np.diff(smooth) > 0) and np.all(np.diff(mean) > 0)
    assert 0.08 < change(smooth[0], smooth[2]) < 0.12
    assert 0.05 < change(mean[0], mean[2]) < 0.12
    assert 0.0 < change(std[0], std[2]) < 0.06
    assert daf[2] < daf[0]


def test_daf_against_span():
    """Paper (4.3.4, Fig 29): the DAF falls by 12-15 % as the span grows from 14 to 30 m, at
    every speed.

    Ours (sections, element count and deck realisations kept; 10, 16.7 and 25 m/s): the DAF at
    30 m is below that at 14 m by 2-9 % (64 samples: -2.1, -8.6, -1.5 %; about 4 % on
    average over the speeds, and at one speed the sign changes with the number of samples:
    within the sampling error), and it is not
    monotonic: the 20 m bridge (first bending mode 7.2 Hz) has the largest DAF of the three
    at every speed. Reason: the amplification follows how the deck's roughness wavelengths and
    the truck's axle spacing (7.6 m) tune each span's frequency, not the span alone; the
    paper's smooth 12-15 % fall is not reproduced."""
    grid = {"span": [14.0, 20.0, 30.0], "vehicles[0].speed": [10.0, KMH60, 25.0]}
    ds = vb.sweep(paper_case(), grid, ("ensemble_daf",), samples=N_SAMPLES)
    daf = ds["ensemble_daf"].values
    d = change(daf[0], daf[2])
    print(f"\nspan 14, 20, 30 m (rows) x speed 10, 16.7, 25 m/s: DAF\n{np.round(daf, 3)}\n14 -> 30 m: {np.round(100 * d, 1)} %")
    assert -0.12 < d.mean() < 0          # falls from 14 to 30 m, by less than the paper's 12 %
    assert np.all(d > -0.12)
    assert np.all(daf[1] > np.maximum(daf[0], daf[2]))  # 20 m is the largest: not monotonic


def test_daf_over_mass_and_roughness_with_speed():
    """Paper (4.3.2-4.3.3, Figs 27-28): the combined effect of a heavier vehicle and a higher
    speed raises the DAF (against the classical fall with mass); a rougher deck raises it,
    more so at speed.

    Ours (body mass 12, 18, 24 t at 10 and 25 m/s; S(omega0) = 1e-6, 4e-6, 16e-6 m^3 at 60
    km/h): a rougher deck raises the DAF monotonically (reproduced), and as the model is
    linear, DAF - 1 (nearly all of it the scatter sigma, proportional to the roughness
    amplitude sqrt(S)) doubles each time S quadruples (1.94x and 1.97x). A heavier truck lowers
    it at both speeds, as in the classical studies: the paper's rise with mass and speed
    together is not reproduced. Reason: the static response grows with the mass while the
    dynamic increment, driven by the deck's roughness through the tyres, grows less; our
    truck's suspension is the built-in TATA's at every mass, so its body frequency falls
    with the mass."""
    mass = vb.sweep(paper_case(), {"vehicle_mass": [12000.0, 18000.0, 24000.0], "vehicles[0].speed": [10.0, 25.0]},
                    ("ensemble_daf",), samples=N_SAMPLES // 2)
    rough = vb.sweep(paper_case(), {"profiles[0].s_omega0": [1e-6, 4e-6, 16e-6]}, ("ensemble_daf",), samples=N_SAMPLES // 2)
    dm, dr = mass["ensemble_daf"].values, rough["ensemble_daf"].values
    print(f"\nbody mass 12, 18, 24 t (rows) x 10, 25 m/s: DAF\n{np.round(dm, 3)}\nS(omega0) 1e-6, 4e-6, 16e-6 m^3: DAF {np.round(dr, 3)}")
    assert np.all(np.diff(dr) > 0)
    ratio = (dr[1:] - 1) / (dr[:-1] - 1)
    assert np.all((ratio > 1.8) & (ratio < 2.1)), ratio
    assert np.all(np.diff(dm, axis=0) < 0)
