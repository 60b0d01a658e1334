//! The spectral structure step (Newmark on all modal coordinates of the FE deck,
//! `structure/spectral_carrier.rs`) against the banded one (Newmark on the FE DOFs) on the
//! same runs: every array of the result table within 1e-10 of its peak, accelerations within
//! the banded path's own round-off floor.
//!
//! Why these bounds and not a discretisation tolerance: the two are the same linear recurrence
//! in two bases (`y = Phi q` diagonalises M, C = a0 M + a1 K and K), so they differ by round-off
//! only: the eigen solve's, the change of basis and the order of the sums, carried through
//! ~10^4 steps of a stable recurrence. Displacements, velocities, moments, contact forces and
//! their reductions agree to 1e-11 of their peaks and better here (1e-10 asserted). An
//! acceleration does not: on an undamped deck the trapezoidal rule keeps the round-off of every
//! step in the highest modes (no numerical damping), and their accelerations are that round-off
//! times `w_max^2`; the banded path differs from **itself** by 2.1e-8 of the peak midspan
//! acceleration between two exact rearrangements of its algebra (influence basis on and off,
//! [`floor`] below), and the spectral path lies within that (1.3e-8). So accelerations are
//! held to [`ACCELERATION_FLOOR`], five times the measured floor. With stiffness-proportional
//! damping the high modes decay and the accelerations agree to 1e-11 (the damped case). An
//! error in the step (a missing term, a wrong Newmark constant, a stale tracked value) shows
//! at 1e-4 and above.

use vbikit_core::excitation::ProfileSpec;
use vbikit_core::observe::Values;
use vbikit_core::simulation::{BridgeSpec, OutputSpec, Scheme, SimulationSpec, Speed, StructureForm, VehicleRunSpec};
use vbikit_core::structure::beam::Damping;
use vbikit_core::structure::{BeamSpec, StructureStep};
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::vehicle::{ContactLaw, VehicleSpec, Wheel};
use vbikit_core::{prepare, GRAVITY};

mod support;

fn run_spec(vehicle: VehicleSpec, speed: f64) -> VehicleRunSpec {
    VehicleRunSpec {
        vehicle,
        speed: Speed::Constant { value: speed },
        entry_time: 0.0,
        direction: 1,
        approach_length: 0.0,
        lateral_position: 0.0,
        wheel_profiles: None,
    }
}

/// The README's main job: the lecture half car at 10 m/s over the 100 m, 20-element beam.
fn main_job() -> SimulationSpec {
    SimulationSpec {
        bridge: Some(BridgeSpec {
            beam: BeamSpec::uniform_spans(&[100.0], 20, 156e9, 3000.0),
            form: StructureForm::Fe,
            convective_terms: true,
            structure_step: StructureStep::Auto,
        }),
        profiles: vec![],
        vehicles: vec![run_spec(lecture_half_car(), 10.0)],
        scheme: Scheme::default(),
        time_step: 1e-3,
        duration: None,
        outputs: OutputSpec::default(),
        memory_limit: None,
        solver: Default::default(),
        track: None,
    }
}

/// Bound on accelerations relative to their peak (see the module doc and [`floor`]).
const ACCELERATION_FLOOR: f64 = 1e-7;

/// Runs `spec` with the banded and the spectral step and compares every array of the table.
fn compare(mut spec: SimulationSpec, what: &str) {
    let mut tables = Vec::new();
    for step in [StructureStep::Banded, StructureStep::Spectral] {
        spec.bridge.as_mut().unwrap().structure_step = step;
        let model = prepare(&spec).unwrap();
        assert_eq!(model.uses_spectral_step(), step == StructureStep::Spectral, "{what}: {step:?}");
        tables.push(model.run(None, &mut |_, _| true).unwrap().into_table());
    }
    let (banded, spectral) = (&tables[0], &tables[1]);
    assert_eq!(banded.len(), spectral.len(), "{what}: table length");
    let mut worst = [(0.0f64, String::new()), (0.0f64, String::new())];
    for (b, s) in banded.iter().zip(spectral) {
        assert_eq!((&b.name, &b.shape), (&s.name, &s.shape), "{what}: array layout");
        match (&b.values, &s.values) {
            (Values::F64(x), Values::F64(y)) => {
                let peak = x.iter().fold(0.0f64, |m, v| if v.is_finite() { m.max(v.abs()) } else { m });
                for (i, (u, v)) in x.iter().zip(y).enumerate() {
                    if u.is_nan() || v.is_nan() {
                        assert!(u.is_nan() && v.is_nan(), "{what}: {}[{i}] {u} vs {v}", b.name);
                        continue;
                    }
                    let e = (u - v).abs();
                    let bound = if b.name.contains("acceleration") { ACCELERATION_FLOOR } else { 1e-10 };
                    assert!(e <= bound * peak, "{what}: {}[{i}] banded {u} spectral {v} (peak {peak})", b.name);
                    let w = &mut worst[b.name.contains("acceleration") as usize];
                    if peak > 0.0 && e / peak > w.0 {
                        *w = (e / peak, b.name.clone());
                    }
                }
            }
            (x, y) => assert_eq!(x, y, "{what}: {}", b.name),
        }
    }
    eprintln!("{what}: largest difference {:.2e} of the peak ({}); accelerations {:.2e} ({})", worst[0].0, worst[0].1, worst[1].0, worst[1].1);
}

#[test]
fn main_job_spectral_equals_banded() {
    compare(main_job(), "main job");
}

#[test]
fn damped_multi_span_deck_on_a_rough_road() {
    let mut s = main_job();
    let b = s.bridge.as_mut().unwrap();
    b.beam = BeamSpec::uniform_spans(&[30.0, 40.0, 30.0], 10, 5e10, 8000.0);
    b.beam.damping = Damping::Rayleigh { modes: [1, 3], ratios: [0.02, 0.03] };
    s.profiles = vec![support::iso_class_c_over(-20.0, 150.0, 7, 0)];
    s.vehicles = vec![VehicleRunSpec { approach_length: 5.0, ..run_spec(lecture_half_car(), 25.0) }];
    compare(s, "damped three-span deck, ISO class C road");
}

#[test]
fn two_cars_meeting_on_the_deck() {
    let mut s = main_job();
    let b = VehicleRunSpec { direction: -1, speed: Speed::Constant { value: 14.0 }, ..run_spec(lecture_half_car(), 14.0) };
    s.vehicles.push(b);
    s.duration = Some(8.0);
    compare(s, "two cars meeting");
}

#[test]
fn nonlinear_hertz_wheel() {
    // An unsprung mass on a nonlinear Hertz contact under a damped sprung mass, over a road.
    let (mu, ms, c_h): (f64, f64, f64) = (800.0, 4000.0, 8.606e10);
    let load: f64 = (mu + ms) * GRAVITY;
    let wheel = Wheel {
        x_offset: 0.0,
        y_offset: 0.0,
        dof: Some(0),
        tyre_stiffness: 1.5 * c_h.powf(2.0 / 3.0) * load.cbrt(),
        tyre_damping: 0.0,
        contact_mass: 0.0,
        applied_load: 0.0,
        contact: ContactLaw::Hertz { coefficient: c_h },
    };
    let (k, c) = (1e6, 3e4);
    let v = VehicleSpec::Generic {
        name: None,
        dof_names: None,
        mass: vec![vec![mu, 0.0], vec![0.0, ms]],
        damping: vec![vec![c, -c], vec![-c, c]],
        stiffness: vec![vec![k, -k], vec![-k, k]],
        gravity_load: vec![-mu * GRAVITY, -ms * GRAVITY],
        wheels: vec![wheel],
    };
    let mut s = main_job();
    s.bridge.as_mut().unwrap().beam = BeamSpec::uniform_spans(&[30.0], 30, 5e10, 12_000.0);
    // A smooth deck: over a rough road this wheel leaves the rail and lands again, a
    // trajectory that amplifies round-off like any chaotic one (banded runs differ from
    // themselves there too), which is no test of the step.
    s.profiles = vec![ProfileSpec::Smooth];
    s.vehicles = vec![VehicleRunSpec { approach_length: 1.0, ..run_spec(v, 20.0) }];
    s.time_step = 2e-4;
    s.duration = Some(1.7);
    compare(s, "nonlinear Hertz wheel");
}

mod floor {
    //! The round-off floor of the deck's acceleration on an undamped deck, measured on the
    //! banded path alone (influence basis on against off: two exact rearrangements of the same
    //! algebra), against the spectral path's difference from it.
    use super::*;
    use vbikit_core::coupling::kinematics::Kinematics;
    use vbikit_core::coupling::step::{Contact, CoupledStep};
    use vbikit_core::excitation::Profile;
    use vbikit_core::integrate::Newmark;
    use vbikit_core::structure::{FeBeam, NewmarkCarrier, ShapeVec, SpectralCarrier, SpectralModes, Structure};
    use vbikit_core::vehicle::{NewmarkVehicle, WheelBase};

    fn setup() -> (FeBeam, Vec<Profile>, Vec<Contact>, Newmark) {
        let fe = FeBeam::new(&BeamSpec::uniform_spans(&[100.0], 20, 156e9, 3000.0), "bridge").unwrap();
        let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
        let contacts = vec![
            Contact { vehicle: 0, dof: None, tyre_stiffness: 0.0, tyre_damping: 0.0, contact_mass: 0.0, static_load: 5e4, x_offset: 0.0, y: 0.0, profile: 0 },
            Contact { vehicle: 0, dof: None, tyre_stiffness: 0.0, tyre_damping: 0.0, contact_mass: 0.0, static_load: 4e4, x_offset: -3.5, y: 0.0, profile: 0 },
        ];
        (fe, profiles, contacts, Newmark::new(0.5, 0.25, 1e-3, "scheme").unwrap())
    }

    fn force_vehicle(contacts: &[Contact], p: Newmark) -> NewmarkVehicle {
        let base = |c: &Contact| WheelBase { dof: c.dof, stiffness: c.tyre_stiffness, damping: c.tyre_damping, static_load: c.static_load };
        let z = nalgebra::DMatrix::zeros(0, 0);
        NewmarkVehicle::new(&z, &z, &z, contacts.iter().map(base).collect(), &[], p, "vehicles[0]").unwrap()
    }

    /// Midspan acceleration every step: banded (basis on or off) or spectral.
    fn midspan_acceleration(path: u8, n_steps: usize) -> Vec<f64> {
        let (fe, profiles, contacts, p) = setup();
        let mut sh = ShapeVec::with_capacity(4);
        fe.shape_at(50.0, 0.0, &mut sh);
        let mid = (0..sh.len).find(|&k| sh.n[k] == 1.0).map(|k| sh.idx[k]).unwrap();
        let kin = vec![Kinematics::new(&Speed::Constant { value: 10.0 }, 0.0, 1, 0.0, "vehicles[0]").unwrap()];
        let initial: Vec<f64> = contacts.iter().map(|c| c.static_load).collect();
        let mut out = Vec::with_capacity(n_steps);
        if path < 2 {
            let carrier = NewmarkCarrier::new(&fe, fe.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, contacts.len());
            let v = force_vehicle(&contacts, p);
            let mut st = CoupledStep::new(Some(carrier), &profiles, kin, vec![v], contacts, &initial, p.dt).unwrap();
            st.carrier_mut().unwrap().set_influence_basis(path == 0);
            for _ in 0..n_steps {
                st.step().unwrap();
                out.push(st.carrier().unwrap().acceleration()[mid]);
            }
        } else {
            let modes = std::sync::Arc::new(SpectralModes::new(&fe, &p).unwrap());
            let carrier = SpectralCarrier::new(&fe, modes.clone(), p, contacts.len());
            let v = force_vehicle(&contacts, p);
            let mut st = CoupledStep::new(Some(carrier), &profiles, kin, vec![v], contacts, &initial, p.dt).unwrap();
            for _ in 0..n_steps {
                st.step().unwrap();
                let a = st.carrier().unwrap().acceleration();
                out.push(modes.row(mid).iter().zip(a).map(|(r, a)| r * a).sum());
            }
        }
        out
    }

    #[test]
    fn the_acceleration_differs_by_the_banded_paths_own_round_off() {
        let n = 10_350;
        let (on, off, spectral) = (midspan_acceleration(0, n), midspan_acceleration(1, n), midspan_acceleration(2, n));
        let peak = on.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / peak;
        let (floor, spectral) = (diff(&on, &off), diff(&on, &spectral));
        eprintln!("midspan acceleration, peak {peak:.3e}: banded basis on/off {floor:.2e}, banded/spectral {spectral:.2e}");
        // The floor is real (1e-10 cannot be asked of an acceleration here), the spectral
        // path is within it, and the bound of the comparisons above is above it.
        assert!(floor > 1e-9, "banded floor {floor:.2e}");
        assert!(spectral <= 2.0 * floor, "spectral {spectral:.2e} against the banded floor {floor:.2e}");
        assert!(ACCELERATION_FLOOR >= 4.0 * floor);
    }
}
