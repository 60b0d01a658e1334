//! A carrier's results do not depend on the contacts it does not carry: both FE carriers
//! (the banded and the spectral structure step) driven with two wheels that enter and leave
//! the deck give the same bits whether or not the run also holds contacts off the deck (a car
//! waiting, one coasting far away, one gone), which the carriers skip with one range test a
//! step. The forces are prescribed from each step's free response, so the deck's coupling
//! terms matter; the extra contacts get forces too, which must be ignored.

use std::sync::Arc;

use vbikit_core::contact::{Carrier, ContactPoint};
use vbikit_core::integrate::Newmark;
use vbikit_core::structure::{BeamSpec, FeBeam, NewmarkCarrier, SpectralCarrier, SpectralModes, Structure};

/// The two wheels on the deck (a 50 m/s axle pair 3.5 m apart, entering and leaving within
/// the run) and, when `extra`, three contacts off it at all times, interleaved.
fn points(t: f64, extra: bool) -> Vec<ContactPoint> {
    let at = |x: f64, dx: f64| ContactPoint { x, y: 0.0, dx, ddx: 0.0, stiffness: 2e6, damping: 1e4, mass: 50.0 };
    let wheels = [at(2.0 + 50.0 * t, 50.0), at(-1.5 + 50.0 * t, 50.0)];
    if !extra {
        return wheels.to_vec();
    }
    vec![at(-500.0 + 10.0 * t, 10.0), wheels[0], at(-5.0, 0.0), wheels[1], at(180.0 + 10.0 * t, 10.0)]
}

/// Per step: the carried contacts' `fc`, their `Hc` entries, their response, and the deck
/// state, all as bits.
fn run<C: Carrier>(mut carrier: C, state: impl Fn(&C) -> Vec<f64>, extra: bool, n_steps: usize, dt: f64) -> Vec<Vec<u64>> {
    let on: Vec<usize> = if extra { vec![1, 3] } else { vec![0, 1] };
    let n_c = if extra { 5 } else { 2 };
    let mut out = Vec::with_capacity(n_steps);
    for step in 1..=n_steps {
        let pts = points(step as f64 * dt, extra);
        carrier.predict(&pts);
        let (fc, hc) = (carrier.weighted_free().to_vec(), carrier.weighted_compliance().to_vec());
        let mut row = Vec::new();
        for j in 0..n_c {
            if !on.contains(&j) {
                assert!(!carrier.carries(j) && fc[j] == 0.0, "contact {j} is off the deck");
            }
        }
        let mut forces = vec![3e4; n_c];
        for (p, &j) in on.iter().enumerate() {
            let carried = carrier.carries(j);
            row.push(carried as u64);
            if carried {
                row.push(fc[j].to_bits());
                forces[j] = 4e4 + 1e3 * p as f64 + 0.5 * fc[j];
                for &i in &on {
                    if carrier.carries(i) {
                        row.push(hc[j * n_c + i].to_bits());
                    }
                }
            }
        }
        carrier.advance(&forces);
        for &j in &on {
            if carrier.carries(j) {
                let (u, s) = carrier.response_under(j);
                row.extend([u.to_bits(), s.to_bits()]);
            }
        }
        row.extend(state(&carrier).iter().map(|v| v.to_bits()));
        out.push(row);
    }
    out
}

fn deck() -> (FeBeam, Newmark) {
    let fe = FeBeam::new(&BeamSpec::uniform_spans(&[100.0], 20, 156e9, 3000.0), "bridge").unwrap();
    (fe, Newmark::new(0.5, 0.25, 1e-3, "scheme").unwrap())
}

const STEPS: usize = 2200;

#[test]
fn spectral_step_ignores_the_contacts_off_the_deck() {
    let (fe, p) = deck();
    let modes = Arc::new(SpectralModes::new(&fe, &p).unwrap());
    let state = |c: &SpectralCarrier| [c.displacement(), c.velocity(), c.acceleration()].concat();
    let alone = run(SpectralCarrier::new(&fe, modes.clone(), p, 2), state, false, STEPS, p.dt);
    let with_extra = run(SpectralCarrier::new(&fe, modes.clone(), p, 5), state, true, STEPS, p.dt);
    // The wheels entered and left: some steps carry both, some neither.
    assert!(alone.iter().any(|r| r[0] == 1 && r[1 + 1 + 2] == 1) && alone.last().unwrap()[..2] == [0, 0]);
    assert_eq!(alone, with_extra);
}

#[test]
fn banded_step_ignores_the_contacts_off_the_deck() {
    let (fe, p) = deck();
    let factor = || fe.factor(1.0, p.c_coef(), p.k_coef()).unwrap();
    let state = |c: &NewmarkCarrier| [c.displacement(), c.velocity(), c.acceleration()].concat();
    let alone = run(NewmarkCarrier::new(&fe, factor(), p, 2), state, false, STEPS, p.dt);
    let with_extra = run(NewmarkCarrier::new(&fe, factor(), p, 5), state, true, STEPS, p.dt);
    assert!(alone.last().unwrap()[..2] == [0, 0]);
    assert_eq!(alone, with_extra);
}
