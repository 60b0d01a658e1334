"""The semi-analytical solver through the public API: the same case both ways (the paper's
validation bridge and vehicle at dt = 0.005 s), torsion, the schema, refusals."""

import dataclasses

import numpy as np
import pytest

import vbikit as vb


def validation_case(solver, dt=0.005):
    # Section 4.1 as printed (EI = 2.48e12 N m^2 gives an 84.7 Hz bridge, likely a misprint);
    # damping and speed are not printed: 2% and 15 m/s (assumed).
    beam = vb.Beam.uniform([16.764], 40, 2.48e12, 1.08e4, damping=vb.Rayleigh((1, 2), (0.02, 0.02)))
    truck = vb.FlexibleTruck.builtin("validation_two_axle")
    return vb.Simulation(vb.Bridge(beam, vb.Modal(6)), [vb.VehicleRun(truck, speed=15.0, approach_length=1.0)],
                         time_step=dt, duration=1.5, solver=solver)


def test_semi_analytical_equals_newmark_on_the_validation_case():
    n = vb.simulate(validation_case("newmark"))
    s = vb.simulate(validation_case("semi_analytical"))
    pn, ps = np.abs(n.midspan_displacement).max(), np.abs(s.midspan_displacement).max()
    print(f"validation case, dt = 0.005 s: peak midspan Newmark {pn:.6e} m, semi-analytical {ps:.6e} m "
          f"({100 * abs(ps - pn) / pn:.3f}%)")
    assert abs(ps - pn) < 0.005 * pn
    assert s.vehicles[0].dof_names == n.vehicles[0].dof_names
    assert s.contact_force.shape == n.contact_force.shape


def test_torsion_on_an_eccentric_path_is_the_bridges():
    # The torsion is the bridge's (GJ as printed in section 4.2, I_b = m b^2/12 with the 8.6 m
    # deck, assumed): both solvers read it; a girder line at y = -2 m is an output point.
    beam = vb.Beam.uniform([20.0], 40, 3.7e10, 11150.0, damping=vb.Rayleigh((1, 2), (0.02, 0.02)),
                           torsional_stiffness=1.695e10, polar_mass_per_length=11150.0 * 8.6 ** 2 / 12.0)
    truck = vb.FlexibleTruck.builtin("tata_3516c")

    def run(e, solver, dt=2e-3):
        return vb.simulate(vb.Simulation(vb.Bridge(beam, vb.Modal(4, torsion_modes=3)),
                                         [vb.VehicleRun(truck, speed=60 / 3.6, lateral_position=e)],
                                         outputs=vb.Outputs(positions=[10.0, 5.0], lateral_positions=[0.0, -2.0]),
                                         time_step=dt, duration=2.0, solver=solver))
    centre, off = run(0.0, "semi_analytical"), run(1.5, "semi_analytical")
    a, b = np.abs(centre.deflection_under_wheel).max(), np.abs(off.deflection_under_wheel).max()
    print(f"TATA at 60 km/h: peak deflection under the wheels centred {a:.4e} m, 1.5 m off the centre line {b:.4e} m")
    assert b > a
    assert np.abs(centre.twist).max() < 1e-9 * np.abs(off.twist).max()
    n, s = run(1.5, "newmark", 2.5e-4), run(1.5, "semi_analytical", 2.5e-4)
    for name, x, y in (("girder line", n.displacement[:, 1], s.displacement[:, 1]), ("twist", n.twist[:, 0], s.twist[:, 0])):
        d = np.abs(x - y).max() / np.abs(x).max()
        print(f"1.5 m off the centre line, dt = 2.5e-4 s: {name} Newmark vs semi-analytical {d:.2e} of peak")
        assert d < 2e-3


def test_the_torsion_alias_is_deprecated_and_refused_beside_the_bridges():
    beam = vb.Beam.uniform([16.764], 20, 2.48e12, 1.08e4, torsional_stiffness=2.48e12, polar_mass_per_length=1.87e5)
    with pytest.warns(DeprecationWarning, match="give the torsion on the bridge"):
        solver = vb.SemiAnalytical(vb.Torsion(2.48e12, 1.87e5, 2))
    sim = vb.Simulation(vb.Bridge(beam, vb.Modal(4)), [vb.VehicleRun(vb.FlexibleTruck.builtin("validation_two_axle"), speed=15.0)],
                        time_step=0.005, solver=solver)
    with pytest.raises(vb.ConfigError, match=r"^solver\.torsion = .*give the torsion once"):
        vb.simulate(sim)


def test_a_harmonic_road_in_closed_form_and_sampled():
    beam = vb.Beam.uniform([20.0], 20, 3.7e10, 11150.0, damping=vb.Rayleigh((1, 2), (0.02, 0.02)))
    truck = vb.FlexibleTruck.builtin("tata_3516c")
    road = vb.Iso8608(length=80.0, class_="C", n_min=0.3, n_max=2.83, n_harmonics=200, method="harmonic_exact",
                      x_start=-20.0, seed=7)

    def run(solver, dt):
        return vb.simulate(vb.Simulation(vb.Bridge(beam, vb.Modal(4)), [vb.VehicleRun(truck, speed=60 / 3.6, approach_length=8.0)],
                                         profiles=[road], time_step=dt, duration=2.4, solver=solver))
    ref = run("newmark", 2.4 / 96000)
    peak = np.abs(ref.midspan_displacement).max()
    errs = {}
    for r in ("closed_form", "first_order_hold"):
        res = run(vb.SemiAnalytical(roughness_integrals=r), 0.01)
        errs[r] = np.abs(res.midspan_displacement - ref.midspan_displacement[::400]).max() / peak
    print(f"dt = 0.01 s on the short waves of a class C road: midspan error closed form {100 * errs['closed_form']:.3f}%, "
          f"first-order hold {100 * errs['first_order_hold']:.3f}% of peak")
    assert errs["closed_form"] < 1e-3 < errs["first_order_hold"]


def test_solver_in_the_schema_and_refusals():
    sim = validation_case(vb.SemiAnalytical(roughness_integrals="first_order_hold"))
    d = vb.to_spec(sim)
    assert d["solver"]["type"] == "semi_analytical" and d["solver"]["roughness_integrals"] == "first_order_hold"
    assert vb.from_spec(d) == sim
    with pytest.warns(DeprecationWarning):
        old = validation_case(vb.SemiAnalytical(vb.Torsion(2.48e12, 1.87e5, 2)))
    assert vb.to_spec(old)["solver"]["torsion"]["n_modes"] == 2
    with pytest.raises(vb.ConfigError, match=r"^roughness_integrals = "):
        vb.SemiAnalytical(roughness_integrals="exact")
    assert vb.from_spec({**d, "solver": "semi_analytical"}).solver == vb.SemiAnalytical()
    with pytest.raises(vb.ConfigError, match=r"^solver = "):
        validation_case("runge_kutta")
    fe = vb.Simulation(vb.Bridge(vb.Beam.uniform([16.764], 10, 2.48e12, 1.08e4)),
                       [vb.VehicleRun(vb.FlexibleTruck.builtin("validation_two_axle"), speed=15.0)],
                       time_step=0.005, solver="semi_analytical")
    with pytest.raises(vb.ConfigError, match=r"^bridge\.form = 'fe': the semi-analytical"):
        vb.simulate(fe)
    mass = vb.Simulation(vb.Bridge(vb.Beam.uniform([16.764], 10, 2.48e12, 1.08e4), vb.Modal(3)),
                         [vb.VehicleRun(vb.MovingMass(1e4), speed=15.0)], time_step=0.005, solver="semi_analytical")
    with pytest.raises(vb.ConfigError, match=r"contact_mass"):
        vb.simulate(mass)


def test_histories_by_name_are_for_the_newmark_loop():
    sim = validation_case(vb.SemiAnalytical())
    sim = dataclasses.replace(sim, outputs=vb.Outputs(histories=["displacement"]))
    with pytest.raises(vb.ConfigError) as e:
        vb.validate(sim)
    assert e.value.field == "outputs.histories" and "Newmark" in e.value.rule
