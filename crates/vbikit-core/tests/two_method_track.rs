//! Two methods on one discretely supported track (rail beam elements on pads, sleeper
//! masses, ballast): the convolution recurrence with the track's FE Green's functions
//! (`track.rail = discrete_track` through `PreparedModel`) against the fully coupled direct
//! run, the same finite track as a `Structure` (`DiscreteTrackFe`) carried by
//! `NewmarkCarrier` in the coupled Newmark step. Same quarter car (wheelset on a linear
//! contact spring under a sprung mass), same time step and scheme, 20 and 60 m/s, smooth
//! rail and a short dip.
//!
//! The runs differ in what each method approximates:
//! - the recurrence tabulates the track's response to a load fixed at `positions_per_bay`
//!   points of a bay (Newmark with 4 substeps a step, product integration) and interpolates
//!   linearly in the load position between them; the direct run moves the load continuously
//!   through the rail element's Hermite shape functions;
//! - the recurrence's track is its provider's finite model (60 sleepers, the load in the
//!   middle bay), the direct run's a longer one.
//!
//! Both start with the vehicle in its static equilibrium on a rigid rail and take their own
//! start-up: the direct run's track is undeformed at `t = 0` (the wheel load arrives
//! suddenly), the recurrence's is in its steady state under the moving static load. Both
//! start 1 s of travel before the compared window (the slowest mode, the sprung mass on its
//! suspension at 5 Hz and 32 % damping, decays by e^-10 in that time), and the direct run's
//! vehicle starts 45 sleepers in from the rail end so that the ends (free rail over the end
//! sleeper) are 27 m or more from the wheel: what the sudden start sends to an end and back
//! is damped out by the pads and the ballast before the window.

use serde_json::json;
use vbikit_core::coupling::kinematics::Kinematics;
use vbikit_core::coupling::step::{Contact, CoupledStep};
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::integrate::Newmark;
use vbikit_core::simulation::{SimulationSpec, Speed};
use vbikit_core::structure::discrete_track_fe::{DiscreteTrackFe, DiscreteTrackParams};
use vbikit_core::structure::{NewmarkCarrier, Structure};
use vbikit_core::vehicle::{NewmarkVehicle, VehicleSpec};
use vbikit_core::PreparedModel;

/// A ballasted track, per rail: UIC60 rail, 0.6 m sleeper spacing, pad 120 MN/m, half a
/// sleeper 150 kg, ballast 50 MN/m (typical values of the railway literature; any consistent
/// set serves a comparison of two methods on the same model).
fn track(elements_per_bay: usize, positions_per_bay: usize, n_sleepers: usize) -> DiscreteTrackParams {
    DiscreteTrackParams {
        bending_stiffness: 6.4e6,
        mass_per_length: 60.3,
        pad_stiffness: 1.2e8,
        pad_damping: 5e4,
        sleeper_spacing: 0.6,
        sleeper_mass: 150.0,
        ballast_stiffness: 5e7,
        ballast_damping: 8e4,
        n_sleepers,
        elements_per_bay,
        positions_per_bay,
    }
}

fn vehicle() -> serde_json::Value {
    json!({"type": "quarter_car_2", "sprung_mass": 4000.0, "unsprung_mass": 800.0, "suspension_stiffness": 4e6,
           "suspension_damping": 8e4, "tyre_stiffness": 1.4e9})
}

/// Sleepers of the recurrence's provider model.
const PROVIDER_SLEEPERS: usize = 60;
/// Start-up time excluded from the comparison [s].
const START_UP: f64 = 1.0;
/// Sleepers between the direct run's rail end and the wheel's start.
const LEAD_SLEEPERS: usize = 45;

fn dip(start: f64) -> serde_json::Value {
    json!({"type": "bump", "start": start, "length": 0.5, "height": -5e-4})
}

/// The provider spec of the track.
fn rail_spec(p: DiscreteTrackParams) -> serde_json::Value {
    json!({"type": "discrete_track", "bending_stiffness": p.bending_stiffness, "mass_per_length": p.mass_per_length,
           "pad_stiffness": p.pad_stiffness, "pad_damping": p.pad_damping, "sleeper_spacing": p.sleeper_spacing,
           "sleeper_mass": p.sleeper_mass, "ballast_stiffness": p.ballast_stiffness, "ballast_damping": p.ballast_damping,
           "n_sleepers": p.n_sleepers, "elements_per_bay": p.elements_per_bay, "positions_per_bay": p.positions_per_bay})
}

/// Contact force history of the recurrence run (wheel from x = 0).
fn recurrence(p: DiscreteTrackParams, v: f64, profile: serde_json::Value, dt: f64, duration: f64) -> (Vec<f64>, f64) {
    let spec = json!({
        "profiles": [profile],
        "vehicles": [{"vehicle": vehicle(), "speed": {"type": "constant", "value": v}, "approach_length": 0.0}],
        "scheme": {"type": "newmark", "gamma": 0.5, "beta": 0.25},
        "time_step": dt, "duration": duration,
        "track": {"rail": rail_spec(p), "kernel_duration": 0.2, "distance_step": 0.025}
    });
    let spec: SimulationSpec = serde_json::from_value(spec).expect("spec parses");
    let res = PreparedModel::new(&spec).expect("recurrence model").run(None, &mut |_, _| true).expect("recurrence run");
    (res.contact_force, res.static_wheel_load[0])
}

/// Contact force history of the direct coupled FE run: the wheel from `x_a` on the finite
/// track (a whole number of sleepers in, so the wheel meets the sleepers as in the
/// recurrence run), the profile shifted by `x_a`.
fn direct(p: DiscreteTrackParams, v: f64, profile: serde_json::Value, dt: f64, duration: f64) -> Vec<f64> {
    let x_a = LEAD_SLEEPERS as f64 * p.sleeper_spacing;
    let travel = v * duration;
    let n_sleepers = 2 * LEAD_SLEEPERS + (travel / p.sleeper_spacing).ceil() as usize;
    let fe = DiscreteTrackFe::new(DiscreteTrackParams { n_sleepers, ..p }, "track").unwrap();
    let newmark = Newmark::new(0.5, 0.25, dt, "scheme").unwrap();
    let factored = fe.factor(1.0, newmark.c_coef(), newmark.k_coef()).unwrap();
    let carrier = NewmarkCarrier::new(&fe, factored, newmark, 1);

    let shifted: ProfileSpec = serde_json::from_value(match profile.get("start") {
        Some(s) => {
            let mut q = profile.clone();
            q["start"] = json!(s.as_f64().unwrap() + x_a);
            q
        }
        None => profile.clone(),
    })
    .unwrap();
    let profiles = vec![Profile::from_spec(&shifted, "profiles[0]").unwrap()];
    let veh: VehicleSpec = serde_json::from_value(vehicle()).unwrap();
    let veh = veh.build("vehicle").unwrap();
    let loads = veh.static_wheel_loads().unwrap();
    let w = &veh.wheels[0];
    let contact = Contact {
        vehicle: 0,
        dof: w.dof,
        tyre_stiffness: w.tyre_stiffness,
        tyre_damping: w.tyre_damping,
        contact_mass: w.contact_mass,
        static_load: loads[0],
        x_offset: w.x_offset,
        y: 0.0,
        profile: 0,
    };
    let kin = Kinematics::new(&Speed::Constant { value: v }, 0.0, 1, x_a - w.x_offset, "vehicles[0]").unwrap();
    // At rest in static equilibrium on the (rigid, flat at the start) rail: z = 0, P = W.
    let z0 = vec![0.0; veh.n_dof()];
    let side = NewmarkVehicle::from_vehicle(&veh, &loads, &z0, newmark, "vehicle").unwrap();
    let mut step = CoupledStep::new(Some(carrier), &profiles, vec![kin], vec![side], vec![contact], &loads, dt).unwrap();
    let n_steps = (duration / dt).round() as usize;
    let mut out = Vec::with_capacity(n_steps + 1);
    out.push(step.wheels[0].contact_force);
    for _ in 0..n_steps {
        step.step().unwrap();
        out.push(step.wheels[0].contact_force);
    }
    out
}

/// Largest |P_recurrence - P_direct| after the start-up, relative to the static load.
fn worst_difference(p: DiscreteTrackParams, v: f64, profile: serde_json::Value, dt: f64, duration: f64) -> (f64, f64) {
    let (a, w) = recurrence(p, v, profile.clone(), dt, duration);
    let b = direct(p, v, profile, dt, duration);
    let k0 = (START_UP / dt).round() as usize;
    let worst = a[k0..].iter().zip(&b[k0..]).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / w;
    let swing = a[k0..].iter().map(|x| (x - w).abs()).fold(0.0, f64::max) / w;
    (worst, swing)
}

/// One comparison: the worst difference after the start-up, printed.
fn case(v: f64, dip_profile: bool, dt: f64, per_bay: usize) -> f64 {
    let duration = START_UP + 0.02 + 2.0 / v;
    let (name, profile) = if dip_profile { ("dip", dip(v * (START_UP + 0.01))) } else { ("smooth", json!({"type": "smooth"})) };
    let (worst, swing) = worst_difference(track(per_bay, per_bay, PROVIDER_SLEEPERS), v, profile, dt, duration);
    println!(
        "v = {v} m/s, {name}: dt = {dt:e} s, {per_bay} elements and positions a bay: max |P_rec - P_FE| / W = {worst:.3e} (max |P - W| / W = {swing:.3e})"
    );
    worst
}

/// The bound, with the provider's default family (4 elements and 4 load positions a
/// bay) at dt = 1e-4 s: within 1 % of the static load at every step after the start-up.
/// Measured: 20 m/s 1.1e-3 (smooth) and 1.3e-3 (dip), 60 m/s 2.5e-3 and 4.3e-3; the dip
/// swings the force by 38 % and 94 % of the static load.
#[test]
fn recurrence_and_direct_fe_agree_within_one_percent() {
    for &v in &[20.0, 60.0] {
        for dip_profile in [false, true] {
            let worst = case(v, dip_profile, 1e-4, 4);
            assert!(worst < 1e-2, "v = {v}, dip {dip_profile}: {worst:e} of the static load");
        }
    }
}

/// The residual at 20 m/s on a smooth rail is the interpolation over the load position (the
/// time step does not change it: 1.0e-3 at dt = 2e-4 s, 1.1e-3 at 5e-5 s): it falls by about
/// 5 each time the elements and load positions a bay are doubled (measured 1.1e-3, 2.2e-4,
/// 4.4e-5). With the provider's own linear interpolation between positions it was 3.1e-3 at
/// 4 a bay and fell only by 1.9 (a kink at each position rings the wheel on its contact
/// spring; `track/periodic.rs`).
#[test]
fn difference_shrinks_with_the_positions_per_bay() {
    let d: Vec<f64> = [4, 8, 16].iter().map(|&n| case(20.0, false, 1e-4, n)).collect();
    assert!(d[1] < d[0] / 3.0 && d[2] < d[1] / 3.0, "{d:?}");
}

/// The residual at 60 m/s over the dip (8 ms long at that speed: it rings the wheel on its
/// contact spring) is the time discretisation: with 8 elements and positions a bay it falls
/// as dt is halved (measured 6.9e-3 at dt = 2e-4 s, 2.4e-3 at 1e-4 s, 1.1e-3 at 5e-5 s;
/// with 16 a bay 6.5e-3, 2.2e-3, 1.0e-3: the load position no longer matters at this size).
/// Both methods are second order on their own; their difference falls somewhat more slowly,
/// as the recurrence's track is integrated by its own Newmark run (4 substeps a step) and
/// product integration, the direct run's in the coupled step.
#[test]
fn difference_shrinks_with_the_time_step() {
    let d: Vec<f64> = [2e-4, 1e-4, 5e-5].iter().map(|&dt| case(60.0, true, dt, 8)).collect();
    assert!(d[1] < d[0] / 1.8 && d[2] < d[1] / 1.6, "{d:?}");
}

/// The periodic recurrence's two history engines give the same run.
#[test]
fn fast_and_direct_engines_agree_on_the_periodic_track() {
    let p = track(4, 4, PROVIDER_SLEEPERS);
    let run = |engine: &str| {
        let spec = json!({
            "profiles": [dip(3.0)],
            "vehicles": [{"vehicle": vehicle(), "speed": {"type": "constant", "value": 20.0}, "approach_length": 0.0}],
            "scheme": {"type": "newmark", "gamma": 0.5, "beta": 0.25},
            "time_step": 1e-4, "duration": 0.25,
            "track": {"rail": rail_spec(p), "kernel_duration": 0.2, "distance_step": 0.025, "engine": engine}
        });
        let spec: SimulationSpec = serde_json::from_value(spec).unwrap();
        PreparedModel::new(&spec).unwrap().run(None, &mut |_, _| true).unwrap()
    };
    let (a, b) = (run("fast"), run("direct"));
    let w = a.static_wheel_load[0];
    let err = a.contact_force.iter().zip(&b.contact_force).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(err <= 1e-10 * w, "fast vs direct: {err:e} N");
    assert!(a.deflection_under_wheel.iter().zip(&b.deflection_under_wheel).all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(1e-6)));
}
