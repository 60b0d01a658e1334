//! The spec constructors (`SimulationSpec::new`, `VehicleRunSpec::at_speed`, `BridgeSpec::fe`)
//! are the specs a user gets by writing only the required fields in JSON: every other field at
//! its serde default, so the constructors hold no default of their own.

use vbikit_core::simulation::{BridgeSpec, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::library::lecture_half_car;

#[test]
fn constructors_equal_the_specs_json_with_only_the_required_fields_gives() {
    let beam = BeamSpec::uniform_spans(&[30.0, 40.0], 6, 2.0e10, 1.2e4);
    let vehicle = lecture_half_car();
    let json = serde_json::json!({
        "bridge": {"beam": beam},
        "vehicles": [{"vehicle": vehicle, "speed": {"type": "constant", "value": 12.5}}],
        "time_step": 2e-3,
    });
    let from_json: SimulationSpec = serde_json::from_value(json).unwrap();
    let built = SimulationSpec::new(Some(BridgeSpec::fe(beam)), vec![VehicleRunSpec::at_speed(vehicle.clone(), 12.5)], 2e-3);
    assert_eq!(built, from_json);
    // A rigid road: no bridge.
    let json = serde_json::json!({"vehicles": [{"vehicle": vehicle, "speed": {"type": "constant", "value": 3.0}}], "time_step": 1e-3});
    let from_json: SimulationSpec = serde_json::from_value(json).unwrap();
    assert_eq!(SimulationSpec::new(None, vec![VehicleRunSpec::at_speed(vehicle, 3.0)], 1e-3), from_json);
}
