"""``Bridge(structure_step=...)``: the spectral structure step (all modal coordinates of the FE
deck) against the banded one on the README's main job, and the option's refusals (the rule is
the core's: ``bridge.structure_step``)."""

import numpy as np
import pytest

import vbikit as vb
from conftest import half_car_10t


def sim(beam, step="auto", **outputs):
    return vb.Simulation(vb.Bridge(beam, structure_step=step), [vb.VehicleRun(half_car_10t(), speed=10.0)],
                         time_step=1e-3, outputs=vb.Outputs(**outputs))


def test_spectral_equals_banded_on_the_main_job(seed000_beam):
    banded, spectral = (vb.simulate(sim(seed000_beam, s)) for s in ("banded", "spectral"))
    # The same Newmark recurrence in two bases: round-off only (the core's
    # tests/spectral_step.rs compares every array; accelerations there hold to the banded
    # path's own round-off floor, 2e-8 of the peak on this undamped deck).
    for name in ("displacement", "velocity", "bending_moment", "contact_force", "deflection_under_wheel"):
        a, b = getattr(banded, name), getattr(spectral, name)
        assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(a)), name
    np.testing.assert_allclose(spectral.acceleration, banded.acceleration, rtol=0,
                               atol=1e-7 * np.max(np.abs(banded.acceleration)))
    # The README's numbers.
    assert round(-spectral.displacement.min() * 1e3, 3) == 13.271
    assert np.allclose(np.round(spectral.peak_contact_force / 1e3, 2), 49.08)


def test_auto_is_the_default_and_json_keeps_its_form(seed000_beam):
    d = vb.to_spec(sim(seed000_beam))
    assert "structure_step" not in d["bridge"]
    d = vb.to_spec(sim(seed000_beam, "banded"))
    assert d["bridge"]["structure_step"] == "banded"
    assert vb.from_spec(d) == sim(seed000_beam, "banded")


def test_refusals_name_the_field(seed000_beam):
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(sim(seed000_beam, "fast"))
    assert "structure_step" in e.value.field
    with pytest.raises(vb.ConfigError) as e:
        vb.Bridge(seed000_beam, structure_step=3)
    assert "structure_step" in e.value.field
    # Energy outputs are recorded from physical coordinates: the banded step only.
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(sim(seed000_beam, "spectral", energy=True))
    assert e.value.field == "bridge.structure_step" and "energy" in str(e.value)
    assert vb.simulate(sim(seed000_beam, "auto", energy=True)).energy.size > 0
