//! Criterion benchmarks of the coupled vehicle–bridge step.
//!
//! - `half_car_100m_vbi`: the main job (the README's first command) end to end through `vbikit_core::simulate` (half car, 9000 kg body,
//!   v = 10 m/s, on the 100 m simply supported beam of 20 Hermitian elements, dt = 1e-3 s,
//!   front axle entering at x = 0, until the rear axle leaves: 10 350 steps). Includes
//!   validation, assembly, the one factorisation, and recording.
//! - `per_step_simulate/{20,200,2000,20000}`: the same car and beam (L = 100 m) with more
//!   elements, a short run of `N_STEPS` steps via `simulate` (approach_length = 0, duration
//!   N_STEPS dt): throughput = steps, so criterion prints steps/s; the time per step is
//!   time / N_STEPS and includes the amortised set-up (assembly + one sparse factorisation).
//!   During these 0.2 s the front axle is on the deck, the rear one is still approaching.
//! - `per_step_stepper/{20,200,2000,20000}`: `CoupledStepper::step` alone, both axles on the
//!   deck (the car's CG starts at 30 m), set-up excluded (`iter_batched`): the pure cost of
//!   one coupled step, which by design is O(n_b n_c), i.e. linear in the bridge size.
//!
//! - `shape_length/{4,6,12}`: the stepper alone on a modal bridge of 4, 6 or 12 modes (the
//!   carrier's fixed-length kernels of that shape length: 6 is a bending-torsion element's),
//!   both axles on the deck, so a longer shape costs what its arithmetic costs, not a fall
//!   back to a slow generic path; `shape_length/fe_bending_4` and `fe_torsion_6`: the same on
//!   the 200-element FE beam without and with a twist DOF per node (1.5 times the DOFs).
//! - `traffic/{1,10,40}`: `simulate` of 2 s with one car on the deck and the others off it,
//!   half waiting to enter, half driving on the approach road 500 m away: a step costs what
//!   the wheels on the deck cost, plus a small block solve per moving vehicle.
//!
//! Run: `cargo bench -p vbikit-benches --bench coupled` (a few minutes on 2 cores).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, SamplingMode, Throughput};

use vbikit_core::coupling::kinematics::Kinematics;
use vbikit_core::coupling::step::{Contact, CoupledStep};
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::integrate::Newmark;
use vbikit_core::simulation::{BridgeSpec, OutputSpec, Scheme, SimulationSpec, Speed, StructureForm, VehicleRunSpec};
use vbikit_core::structure::fe::FeBeam;
use vbikit_core::structure::{BeamSpec, ModalBeam, NewmarkCarrier, Structure};
use vbikit_core::vehicle::{NewmarkVehicle, Vehicle, VehicleSpec};

const DT: f64 = 1e-3;
const SPEED: f64 = 10.0;
const N_STEPS: usize = 200;
const SIZES: [usize; 4] = [20, 200, 2000, 20000];

/// The 10 t half car of the main job (pitch inertia m_s d1 d2, tyre damping 0).
fn half_car() -> VehicleSpec {
    vbikit_core::vehicle::library::lecture_half_car()
}

/// The main job's beam (EI = 156e9 N m^2, rho A = 3000 kg/m, L = 100 m, pinned ends, undamped).
fn beam(n_el: usize) -> BeamSpec {
    BeamSpec::uniform_spans(&[100.0], n_el, 156e9, 3000.0)
}

fn spec(n_el: usize, duration: Option<f64>) -> SimulationSpec {
    SimulationSpec {
        bridge: Some(BridgeSpec { beam: beam(n_el), form: StructureForm::Fe, convective_terms: true, structure_step: Default::default() }),
        profiles: vec![ProfileSpec::Smooth],
        vehicles: vec![VehicleRunSpec {
            vehicle: half_car(),
            speed: Speed::Constant { value: SPEED },
            entry_time: 0.0,
            direction: 1,
            approach_length: 0.0,
            lateral_position: 0.0,
            wheel_profiles: None,
        }],
        scheme: Scheme::Newmark { gamma: 0.5, beta: 0.25 },
        time_step: DT,
        duration,
        outputs: OutputSpec::default(),
        memory_limit: None,
        solver: Default::default(),
        track: None,
    }
}

fn main_job(c: &mut Criterion) {
    let s = spec(20, None);
    let r = vbikit_core::simulate(&s, &mut |_, _| true).expect("main job run");
    let n_steps = r.n_steps;
    let mut g = c.benchmark_group("half_car_100m_vbi");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Elements(n_steps as u64));
    g.bench_function("half_car_20el_end_to_end", |b| b.iter(|| vbikit_core::simulate(black_box(&s), &mut |_, _| true).unwrap()));
    g.finish();
}

fn per_step_simulate(c: &mut Criterion) {
    let mut g = c.benchmark_group("per_step_simulate");
    g.sample_size(10).sampling_mode(SamplingMode::Flat).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(N_STEPS as u64));
    for &n_el in &SIZES {
        let s = spec(n_el, Some(N_STEPS as f64 * DT));
        g.bench_function(format!("{n_el}"), |b| b.iter(|| vbikit_core::simulate(black_box(&s), &mut |_, _| true).unwrap()));
    }
    g.finish();
}

/// The car's parts as `simulate` resolves them, for a stepper with the CG at `x_cg`.
/// (No direct nalgebra dependency: the matrices are the built vehicle's own.)
struct StepperParts {
    kin: Kinematics,
    contacts: Vec<Contact>,
    vehicle: Vehicle,
}

fn stepper_parts(x_cg: f64) -> StepperParts {
    let v = half_car().build("bench").unwrap();
    let loads = v.static_wheel_loads().unwrap();
    let contacts = v
        .wheels
        .iter()
        .zip(&loads)
        .map(|(w, &l)| Contact {
            vehicle: 0,
            dof: w.dof,
            tyre_stiffness: w.tyre_stiffness,
            tyre_damping: w.tyre_damping,
            contact_mass: w.contact_mass,
            static_load: l,
            x_offset: w.x_offset,
            y: 0.0,
            profile: 0,
        })
        .collect();
    let kin = Kinematics::new(&Speed::Constant { value: SPEED }, 0.0, 1, x_cg, "bench").unwrap();
    StepperParts { kin, contacts, vehicle: v }
}

/// The car on `structure` at its static equilibrium on the smooth road (z0 = 0, P = W).
fn stepper<'a>(
    structure: &'a dyn Structure,
    profiles: &'a [Profile],
    parts: &StepperParts,
    params: Newmark,
) -> CoupledStep<'a, NewmarkCarrier<'a>, NewmarkVehicle> {
    let loads: Vec<f64> = parts.contacts.iter().map(|c| c.static_load).collect();
    let side = NewmarkVehicle::from_vehicle(&parts.vehicle, &loads, &vec![0.0; parts.vehicle.n_dof()], params, "bench").unwrap();
    let carrier = NewmarkCarrier::new(structure, structure.factor(1.0, params.c_coef(), params.k_coef()).unwrap(), params, loads.len());
    CoupledStep::new(Some(carrier), profiles, vec![parts.kin.clone()], vec![side], parts.contacts.clone(), &loads, DT).unwrap()
}

/// `N_STEPS` steps; the structure's first coordinate, so the work is not optimised away.
fn run_steps(mut st: CoupledStep<'_, NewmarkCarrier<'_>, NewmarkVehicle>) -> f64 {
    for _ in 0..N_STEPS {
        st.step().unwrap();
    }
    black_box(st.carrier().unwrap().displacement()[0])
}

fn per_step_stepper(c: &mut Criterion) {
    let mut g = c.benchmark_group("per_step_stepper");
    g.sample_size(10).sampling_mode(SamplingMode::Flat).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(N_STEPS as u64));
    let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
    let params = Newmark::new(0.5, 0.25, DT, "scheme").unwrap();
    let parts = stepper_parts(30.0);
    for &n_el in &SIZES {
        let fe = FeBeam::new(&beam(n_el), "bridge.beam").unwrap();
        g.bench_function(format!("{n_el}"), |b| b.iter_batched(|| stepper(&fe, &profiles, &parts, params), run_steps, BatchSize::LargeInput));
    }
    g.finish();
}

fn shape_length(c: &mut Criterion) {
    let mut g = c.benchmark_group("shape_length");
    g.sample_size(10).sampling_mode(SamplingMode::Flat).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(N_STEPS as u64));
    let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
    let params = Newmark::new(0.5, 0.25, DT, "scheme").unwrap();
    let parts = stepper_parts(30.0);
    let fe = FeBeam::new(&beam(200), "bridge.beam").unwrap();
    for n_modes in [4, 6, 12] {
        let modal = ModalBeam::new(&fe, n_modes, "bridge.form").unwrap();
        g.bench_function(format!("{n_modes}"), |b| b.iter_batched(|| stepper(&modal, &profiles, &parts, params), run_steps, BatchSize::LargeInput));
    }
    // The FE beams themselves: bending (4 entries) and bending-torsion (6), 200 elements.
    let torsion = FeBeam::new(&beam(200).with_uniform_torsion(1.24e10, 1.87e5), "bridge.beam").unwrap();
    g.bench_function("fe_bending_4", |b| b.iter_batched(|| stepper(&fe, &profiles, &parts, params), run_steps, BatchSize::LargeInput));
    g.bench_function("fe_torsion_6", |b| b.iter_batched(|| stepper(&torsion, &profiles, &parts, params), run_steps, BatchSize::LargeInput));
    g.finish();
}

fn traffic(c: &mut Criterion) {
    let mut g = c.benchmark_group("traffic");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    for n in [1usize, 10, 40] {
        let mut s = spec(20, Some(2.0));
        let waiting = s.vehicles[0].clone();
        for k in 1..n {
            let off_deck = if k % 2 == 0 {
                VehicleRunSpec { entry_time: 10.0 + k as f64, approach_length: 5.0, ..waiting.clone() }
            } else {
                VehicleRunSpec { approach_length: 500.0 + k as f64, ..waiting.clone() }
            };
            s.vehicles.push(off_deck);
        }
        g.throughput(Throughput::Elements(2000));
        g.bench_function(format!("{n}"), |b| b.iter(|| vbikit_core::simulate(black_box(&s), &mut |_, _| true).unwrap()));
    }
    g.finish();
}

/// The structure step on small decks: banded against spectral, prepared once (the run only),
/// on the main job's deck (40 free DOFs, the auto threshold) and a 10-element one (20 DOFs).
fn structure_step(c: &mut Criterion) {
    use vbikit_core::structure::StructureStep;
    let mut g = c.benchmark_group("structure_step");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for n_el in [10, 20] {
        for (name, step) in [("banded", StructureStep::Banded), ("spectral", StructureStep::Spectral)] {
            let mut s = spec(n_el, None);
            s.bridge.as_mut().unwrap().structure_step = step;
            let model = vbikit_core::prepare(&s).expect("prepare");
            g.throughput(Throughput::Elements(model.run(None, &mut |_, _| true).unwrap().n_steps as u64));
            g.bench_function(format!("{name}_{n_el}el"), |b| b.iter(|| model.run(None, &mut |_, _| true).unwrap()));
        }
    }
    g.finish();
}

criterion_group!(benches, main_job, per_step_simulate, per_step_stepper, shape_length, traffic, structure_step);
criterion_main!(benches);
