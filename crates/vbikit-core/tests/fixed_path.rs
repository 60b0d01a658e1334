//! The coupled step's fixed-size path and its sleeping cars, each against the general step
//! that does neither, through whole runs (`simulate` and its recorder): every array of the
//! result table bit for bit.
//!
//! - The fixed-size path (one linear vehicle awake with 2 to 4 wheels, `coupling/step_fixed.rs`)
//!   against the general path (`general_path_only`): the main job (the README's default case),
//!   a four-wheel full car on an ISO road, a car that waits, enters and leaves unasked, and
//!   runs where the rule refuses the path (a nonlinear Hertz wheel, several vehicles on the
//!   deck at once), where the two must agree trivially and the rule is checked directly.
//! - Sleeping (a parked car nobody asked for is not located before it could reach the deck
//!   or rough road) against locating every parked car every step (`no_sleeping`): traffic
//!   with cars waking, crossing, retiring and sleeping throughout, histories and reductions.

use vbikit_core::coupling::kinematics::Kinematics;
use vbikit_core::coupling::step::{general_path_only, no_sleeping, Contact, CoupledStep, FIXED_MAX_WHEELS};
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::integrate::Newmark;
use vbikit_core::observe::{NamedArray, Values};
use vbikit_core::simulate;
use vbikit_core::simulation::{SimulationSpec, Speed, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::library::{energy_harvesting_full_car, lecture_half_car};
use vbikit_core::vehicle::{NewmarkVehicle, WheelBase};

mod support;

fn data(name: &str) -> SimulationSpec {
    let path = format!("{}/tests/data/checkpoint/{name}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The README's main job: the lecture's 10 t half car at 10 m/s over the 100 m simply
/// supported beam of 20 elements, dt = 1 ms, the default duration (10 350 steps).
fn main_job() -> SimulationSpec {
    let car = VehicleRunSpec::at_speed(lecture_half_car(), 10.0);
    SimulationSpec { profiles: vec![ProfileSpec::Smooth], ..SimulationSpec::new(Some(support::lecture_bridge(20)), vec![car], 1e-3) }
}

/// Every array of the result table, values as bits (NaN equal to itself).
fn table(spec: &SimulationSpec) -> Vec<(String, Vec<usize>, Vec<u64>)> {
    let r = simulate(spec, &mut |_, _| true).unwrap();
    r.into_table().into_iter().map(bits).collect()
}

fn bits(a: NamedArray) -> (String, Vec<usize>, Vec<u64>) {
    let v = match a.values {
        Values::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
        Values::Bool(v) => v.iter().map(|&x| x as u64).collect(),
        Values::Index(v) => v.iter().map(|&x| x as u64).collect(),
        Values::Text(v) => v.iter().map(|s| s.len() as u64).collect(),
    };
    (a.name, a.shape, v)
}

fn assert_same(what: &str, a: &[(String, Vec<usize>, Vec<u64>)], b: &[(String, Vec<usize>, Vec<u64>)]) {
    assert_eq!(a.len(), b.len(), "{what}: table sizes");
    for (x, y) in a.iter().zip(b) {
        assert_eq!((&x.0, &x.1), (&y.0, &y.1), "{what}: array names and shapes");
        assert!(x.2 == y.2, "{what}: {} differs", x.0);
    }
}

fn fixed_equals_general(what: &str, spec: &SimulationSpec) {
    let fixed = table(spec);
    let general = general_path_only(|| table(spec));
    assert_same(what, &fixed, &general);
}

#[test]
fn the_main_job_is_the_same_on_both_paths() {
    let spec = main_job();
    fixed_equals_general("main job", &spec);
    // Not vacuous: the main job's peak midspan deflection (README: 13.271 mm).
    let r = simulate(&spec, &mut |_, _| true).unwrap();
    let peak = r.displacement.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((peak - 13.271e-3).abs() < 0.5e-6, "peak {peak:e}");
}

#[test]
fn a_four_wheel_car_on_a_rough_road_is_the_same_on_both_paths() {
    let mut spec = main_job();
    spec.vehicles[0].vehicle = energy_harvesting_full_car();
    spec.profiles = vec![ProfileSpec::Bump { start: 30.0, length: 1.0, height: 0.02 }];
    spec.duration = Some(4.0);
    fixed_equals_general("full car", &spec);
}

#[test]
fn a_car_that_waits_enters_and_leaves_unasked_is_the_same_on_both_paths() {
    // Parked (waiting, then on the smooth approach: the general path), on the deck (fixed),
    // retired after it leaves (nobody asked for it: the general path again).
    let mut spec = main_job();
    spec.vehicles[0].entry_time = 0.3;
    spec.vehicles[0].approach_length = 4.0;
    spec.vehicles[0].speed = Speed::Constant { value: 40.0 };
    spec.duration = Some(3.5);
    spec.outputs.vehicles = Some(vbikit_core::simulation::Selection::List(vec![]));
    fixed_equals_general("unasked car", &spec);
    // And sleeping on the approach against located there.
    assert_same("unasked car, sleeping", &table(&spec), &no_sleeping(|| table(&spec)));
}

#[test]
fn runs_the_rule_refuses_are_the_same_on_both_paths() {
    fixed_equals_general("Hertz wheel", &data("hertz_on_bridge"));
    fixed_equals_general("three vehicles", &data("vehicles_entry_times"));
}

#[test]
fn the_rule_takes_the_fixed_path_for_a_few_linear_wheels_only() {
    use vbikit_core::coupling::hertz::ContactLaw;
    use vbikit_core::structure::{FeBeam, NewmarkCarrier, Structure};
    let fe = FeBeam::new(&BeamSpec::uniform_spans(&[20.0], 4, 1e9, 1000.0), "bridge").unwrap();
    let p = Newmark::new(0.5, 0.25, 1e-3, "scheme").unwrap();
    let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
    // Vehicles of 1, 2, 4 and 5 wheels (moving forces: no DOFs).
    let counts = [1usize, 2, 4, 5];
    let (mut contacts, mut sides, mut kin) = (vec![], vec![], vec![]);
    for (i, &n) in counts.iter().enumerate() {
        let mut bases = vec![];
        for k in 0..n {
            contacts.push(Contact {
                vehicle: i,
                dof: None,
                tyre_stiffness: 0.0,
                tyre_damping: 0.0,
                contact_mass: 0.0,
                static_load: 1e4,
                x_offset: -(k as f64),
                y: 0.0,
                profile: 0,
            });
            bases.push(WheelBase { dof: None, stiffness: 0.0, damping: 0.0, static_load: 1e4 });
        }
        let z = nalgebra::DMatrix::zeros(0, 0);
        sides.push(NewmarkVehicle::new(&z, &z, &z, bases, &[], p, "v").unwrap());
        kin.push(Kinematics::new(&Speed::Constant { value: 10.0 }, 0.0, 1, 0.0, "v").unwrap());
    }
    let loads = vec![1e4; contacts.len()];
    let carrier = NewmarkCarrier::new(&fe, fe.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, contacts.len());
    let st = CoupledStep::new(Some(carrier), &profiles, kin, sides, contacts, &loads, p.dt).unwrap();
    assert_eq!(FIXED_MAX_WHEELS, 4);
    assert_eq!(st.fixed_path_wheels(), &[0, 2, 4, 0]);
    // Without `general_path_only`'s override the same set-up on this thread again takes it.
    let refused = general_path_only(|| {
        let carrier = NewmarkCarrier::new(&fe, fe.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, 2);
        let c = |k: f64| Contact {
            vehicle: 0,
            dof: Some(0),
            tyre_stiffness: 1e6,
            tyre_damping: 0.0,
            contact_mass: 0.0,
            static_load: 1e4,
            x_offset: k,
            y: 0.0,
            profile: 0,
        };
        let m = nalgebra::DMatrix::from_element(1, 1, 1e3);
        let (k0, c0) = (nalgebra::DMatrix::zeros(1, 1), nalgebra::DMatrix::zeros(1, 1));
        let b = WheelBase { dof: Some(0), stiffness: 1e6, damping: 0.0, static_load: 1e4 };
        let v = NewmarkVehicle::new(&m, &c0, &k0, vec![b, b], &[0.0], p, "v").unwrap();
        let kin = vec![Kinematics::new(&Speed::Constant { value: 10.0 }, 0.0, 1, 0.0, "v").unwrap()];
        CoupledStep::new(Some(carrier), &profiles, kin, vec![v], vec![c(0.0), c(-1.0)], &[1e4; 2], p.dt).unwrap().fixed_path_wheels().to_vec()
    });
    assert_eq!(refused, vec![0]);
    // A Hertz wheel: refused.
    let carrier = NewmarkCarrier::new(&fe, fe.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, 2);
    let c = |k: f64| Contact {
        vehicle: 0,
        dof: Some(0),
        tyre_stiffness: 1e6,
        tyre_damping: 0.0,
        contact_mass: 0.0,
        static_load: 1e4,
        x_offset: k,
        y: 0.0,
        profile: 0,
    };
    let m = nalgebra::DMatrix::from_element(1, 1, 1e3);
    let z1 = nalgebra::DMatrix::zeros(1, 1);
    let b = WheelBase { dof: Some(0), stiffness: 1.0, damping: 0.0, static_load: 1e4 };
    let v = NewmarkVehicle::new(&m, &z1, &z1, vec![b, b], &[0.0], p, "v").unwrap();
    let kin = vec![Kinematics::new(&Speed::Constant { value: 10.0 }, 0.0, 1, 0.0, "v").unwrap()];
    let st = CoupledStep::new(Some(carrier), &profiles, kin, vec![v], vec![c(0.0), c(-1.0)], &[1e4; 2], p.dt).unwrap();
    assert_eq!(st.fixed_path_wheels(), &[2]);
    let st = st.with_contact_laws(&[ContactLaw::Hertz { coefficient: 1e11 }, ContactLaw::Linear]).unwrap();
    assert_eq!(st.fixed_path_wheels(), &[0]);
}

#[test]
fn traffic_with_sleeping_cars_equals_locating_them_every_step() {
    // Five cars, the first asked for: one wakes, crosses with it and retires, one wakes
    // before the bump's road and the deck, two sleep throughout (waiting; far away).
    let spec = data("traffic_sleeping");
    assert_same("traffic, histories", &table(&spec), &no_sleeping(|| table(&spec)));
    let mut reduced = spec.clone();
    reduced.outputs.histories = false.into();
    assert_same("traffic, reductions", &table(&reduced), &no_sleeping(|| table(&reduced)));
    // Every car asked for: none sleeps, the same run as located.
    let mut all = spec.clone();
    all.outputs.vehicles = None;
    assert_same("traffic, every car asked", &table(&all), &no_sleeping(|| table(&all)));
    // And the fixed path (the first car alone awake) against the general one.
    fixed_equals_general("traffic", &spec);
}
