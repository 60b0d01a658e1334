"""vbikit: vehicles crossing bridges, a fast Rust core behind a small Python front.

Configure a run with validated, frozen objects (SI units), run it, look at the arrays::

    import vbikit as vb
    bridge = vb.Bridge(vb.Beam.uniform([100.0], 20, flexural_rigidity=156e9, mass_per_length=3000.0))
    car = vb.HalfCar(9000, 1.75, 1.75, 500, 500, 4500, 4500, 2000, 2000, 60000, 60000)
    sim = vb.Simulation(bridge, [vb.VehicleRun(car, speed=10.0)], time_step=1e-3)
    res = vb.simulate(sim)
    res.midspan_displacement, res.peak_contact_force, res.plot("vbi.png")

or ``vb.simulate(vb.load_case("examples/half_car_100m_bridge.toml"))``. Conventions:
displacements upward positive [m], contact forces compression positive [N], bending moment
EI w'' [N m], x along the deck from 0 to L [m].

Invalid input raises :class:`ConfigError` (a ValueError naming the field path, the value and
the rule) before any computation; a numerical failure raises :class:`SolverError`. Importing
vbikit does not need the compiled core: only running does.
"""

from .batch import run_batch
from .case import load_case, save_case
from .errors import ConfigError, SolverError
from .profiles import Bump, Ramp, Sampled, Smooth, Step, Sum, load_profile
from .roads import (ContactPatch, DeckRoughness, DippedJoint, FilteredWhiteNoise, Iso8608, RailIrregularity,
                    WheelIrregularity, fit_iso8608_class, plot_psd, welch_coherence, welch_csd, welch_psd)
from .results import Result, VehicleResponse
from .simulation import CentralDifference, Newmark, Outputs, SemiAnalytical, Simulation, SpeedHistory, Torsion, VehicleRun
from .ensemble import Statistics
from .solve import Model, evaluate_profile, modal_analysis, newmark_beta, prepare, simulate, static_deflection, vehicle_model
from .spec import from_spec, to_json, to_spec
from .track import Receiver, Track, plot_receivers
from .receiver_field import plot_particle_velocity, receiver_vibration
from .validation import default_memory_limit, validate, validate_ride
from .structure import (FE, Beam, Bridge, Fixed, Modal, Pinned, Rayleigh, RayleighCoefficients,
                        RotationalSpring, VerticalSpring)
from .vehicles import (FlexibleTruck, FullCar, GenericVehicle, HalfCar, MovingForce, MovingMass, QuarterCar1Dof,
                       QuarterCar2Dof, RigidTruck, Wheel)
from .rail import Wagon
from .train import Train
from .lumped import LumpedSystem, drive_chain
from .ride import PASSIVE, RideStudy, comfort, ride_frequency_domain, ride_time_domain, skyhook
from .drive_by import DriveBy, drive_by
from .animation import Animation, animate
from .sweep import sweep
from . import cases
from . import vibration

__version__ = "0.1.0"

__all__ = [
    # lumped systems and ride comfort
    "LumpedSystem", "drive_chain", "RideStudy", "ride_time_domain", "ride_frequency_domain", "comfort",
    "skyhook", "PASSIVE",
    # errors
    "ConfigError", "SolverError",
    # structure
    "Beam", "Bridge", "FE", "Modal", "Pinned", "Fixed", "VerticalSpring", "RotationalSpring",
    "Rayleigh", "RayleighCoefficients",
    # vehicles
    "Wheel", "GenericVehicle", "MovingForce", "MovingMass", "QuarterCar1Dof", "QuarterCar2Dof",
    "HalfCar", "FullCar", "RigidTruck", "FlexibleTruck",
    # rail vehicles
    "Wagon", "Train",
    # profiles
    "Smooth", "Sampled", "Ramp", "Step", "Bump", "Sum", "load_profile",
    "Iso8608", "RailIrregularity", "DeckRoughness", "FilteredWhiteNoise", "WheelIrregularity", "ContactPatch",
    "DippedJoint", "fit_iso8608_class", "welch_psd", "welch_csd", "welch_coherence", "plot_psd",
    # the run
    "VehicleRun", "SpeedHistory", "Newmark", "CentralDifference", "Outputs", "Simulation", "SemiAnalytical", "Torsion",
    "load_case", "save_case", "to_spec", "to_json", "from_spec",
    # running
    "simulate", "prepare", "Model", "Statistics", "validate", "validate_ride", "default_memory_limit", "run_batch", "Result",
    "VehicleResponse",
    "modal_analysis", "static_deflection", "newmark_beta", "vehicle_model", "evaluate_profile",
    "cases", "vibration",
    # animation and drive-by monitoring
    "animate", "Animation", "drive_by", "DriveBy",
    # tracks (Green's-function carrier, free-field receivers)
    "Track", "Receiver", "plot_receivers", "plot_particle_velocity", "receiver_vibration",
    # parameter studies
    "sweep",
]

# Former names, kept as deprecated aliases (a DeprecationWarning on use; same objects).
_DEPRECATED = {"QuarterCar1": ("QuarterCar1Dof", QuarterCar1Dof), "QuarterCar2": ("QuarterCar2Dof", QuarterCar2Dof),
               "Seed001Deck": ("DeckRoughness", DeckRoughness)}


def __getattr__(name: str):
    from ._deprecated import resolve
    return resolve(__name__, name, _DEPRECATED)
