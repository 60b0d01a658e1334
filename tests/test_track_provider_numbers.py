"""The track providers' numbers unchanged by their speed-ups: a quarter car over a dip on a
discretely supported track (8 positions a bay), on a two-layer rail, and on a Kelvin rail with
two half-space receivers; the contact force, the rail deflection under the wheel and the
receivers' displacement at a few steps equal, to 1e-12 relative, the numbers of the
implementation before the providers were made faster (this branch's build of that
implementation printed them; hard-coded here)."""

import numpy as np
import pytest

import vbikit as vb

DISCRETE = {"type": "discrete_track", "bending_stiffness": 6.4e6, "mass_per_length": 60.3,
            "pad_stiffness": 1.2e8, "pad_damping": 5e4, "sleeper_spacing": 0.6, "sleeper_mass": 150.0,
            "ballast_stiffness": 5e7, "ballast_damping": 8e4, "n_sleepers": 30,
            "elements_per_bay": 8, "positions_per_bay": 8}
TWO = {"type": "two_layer_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "pad_stiffness": 2e8,
       "pad_damping": 5e4, "sleeper_mass": 250.0, "ballast_stiffness": 8e7, "ballast_damping": 1.3e5}
KELVIN = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
          "foundation_stiffness": 1e8, "foundation_damping": 1e5}
HS = {"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0, "smoothing_time": 0.005}
car = vb.QuarterCar2Dof(sprung_mass=4000.0, unsprung_mass=800.0, suspension_stiffness=4e6,
                        suspension_damping=2e4, tyre_stiffness=2e9)

REFERENCE = {
 "discrete": {
  "contact_force": [
   47088.0,
   47085.916025709324,
   47066.71498367841,
   47003.22859659741,
   53350.33859596405,
   47313.75896874121,
   46592.4834875531
  ],
  "deflection": [
   -0.0004916945659866308,
   -0.0004916956079737761,
   -0.0004917086788727292,
   -0.0004908728415099243,
   -0.0005925415095707284,
   -0.0004948457380762156,
   -0.0004895973529602539
  ]
 },
 "two_layer": {
  "contact_force": [
   47088.0,
   47088.000000001986,
   47087.9999999999,
   47088.00000000014,
   53809.80896598696,
   47397.24995661706,
   46543.45955810809
  ],
  "deflection": [
   -0.0005039102462590463,
   -0.0005039102462590454,
   -0.0005039102462590462,
   -0.000503910246259045,
   -0.000611028029004084,
   -0.0005077385147309638,
   -0.0004981168074643323
  ]
 },
 "half_space": {
  "contact_force": [
   47088.0,
   47087.99999999956,
   47088.0,
   47088.00000000009,
   41042.11903798088,
   47172.57040856062,
   46540.81744005162
  ],
  "deflection": [
   -0.00033099009371075446,
   -0.0003309900937107547,
   -0.0003309900937107545,
   -0.00033099009371075473,
   -0.00029365341123702,
   -0.00033195239324125065,
   -0.00032715481834358405
  ],
  "receiver": [
   [
    -1.4791974095302512e-05,
    -6.258090233681857e-06
   ],
   [
    -1.508560397637024e-05,
    -6.279800526275774e-06
   ],
   [
    -1.5552741530899997e-05,
    -6.311786969440712e-06
   ],
   [
    -2.0636466934454132e-05,
    -6.3396690592857035e-06
   ],
   [
    -1.579602360360017e-05,
    -3.979400780748272e-06
   ]
  ]
 }
}

STEPS = [0, 1, 7, 300, 900, 1500, 2000]
RECEIVER_STEPS = [0, 50, 150, 250, 400]


def run(name):
    rail, ground = {"discrete": (DISCRETE, False), "two_layer": (TWO, False), "half_space": (KELVIN, True)}[name]
    kw = {}
    if ground:
        kw = dict(ground=HS, receivers=[vb.Receiver(3.0, 8.0), vb.Receiver(3.0, -20.0)], source_spacing=0.1,
                  ground_duration=0.3, receiver_every=5)
    track = vb.Track(rail=rail, kernel_duration=0.05, **kw)
    sim = vb.Simulation(None, [vb.VehicleRun(car, speed=20.0, approach_length=0.0)], time_step=1e-4, duration=0.2,
                        profiles=[vb.Bump(start=1.0, length=0.5, height=-5e-4)], scheme=vb.CentralDifference(), track=track)
    return vb.simulate(sim)


@pytest.mark.parametrize("name", ["discrete", "two_layer", "half_space"])
def test_provider_numbers_are_unchanged(name):
    res, ref = run(name), REFERENCE[name]
    np.testing.assert_allclose(res.contact_force[STEPS, 0], ref["contact_force"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(res.deflection_under_wheel[STEPS, 0], ref["deflection"], rtol=1e-12, atol=0)
    if "receiver" in ref:
        u = res.receiver_displacement[RECEIVER_STEPS]
        np.testing.assert_allclose(u, np.array(ref["receiver"]), rtol=1e-12, atol=1e-12 * np.abs(ref["receiver"]).max())
