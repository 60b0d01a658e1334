//! Benchmarks live in `benches/benches/` and fixed-work drivers in `benches/examples/`; this
//! crate builds them and holds the cases they share.

use vbikit_core::simulation::{BridgeSpec, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::library::lecture_half_car;

/// The lecture's crossing, the README's main job: the 10 t half car at 10 m/s over the 100 m
/// simply supported bridge (EI = 156 GN m^2, rho A = 3000 kg/m) in `n_el` FE elements,
/// dt = 1 ms, every other field at its default (no profile given: a smooth deck; Newmark
/// average acceleration; the default duration, until the car has left the deck).
pub fn lecture_crossing(n_el: usize) -> SimulationSpec {
    let bridge = BridgeSpec::fe(BeamSpec::uniform_spans(&[100.0], n_el, 156e9, 3000.0));
    SimulationSpec::new(Some(bridge), vec![VehicleRunSpec::at_speed(lecture_half_car(), 10.0)], 1e-3)
}
