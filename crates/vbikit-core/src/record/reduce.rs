//! Reductions of a result from its full histories (solvers with their own recorder: the
//! semi-analytical solver, the track's reference path), giving the same numbers as the
//! recorder's online reducers, and the table rows of one reducer group.

use super::POSITION_QUANTITIES;
use crate::observe::{Extremes, NamedArray};
use crate::simulation::SimulationResult;
use crate::stats::daf::dynamic_amplification;

/// The reductions and the DAF of a result whose histories hold every step (a solver with its
/// own recorder, e.g. the semi-analytical one): the same numbers the online reducers give.
pub(crate) fn reduce_histories(o: &mut SimulationResult) {
    let n_t = o.time.len();
    let feed = |h: &[f64], n: usize| {
        let mut e = Extremes::new(n);
        if n > 0 {
            for (row, t) in h.chunks_exact(n).zip(&o.time) {
                for (c, &x) in row.iter().enumerate() {
                    e.update(c, *t, x);
                }
                e.end_step();
            }
        }
        e
    };
    let n_w = o.wheel_vehicle.len();
    let n_p = o.output_positions.len();
    let mut red = Vec::new();
    push_extremes(&mut red, "contact_force", "wheel", "N", &feed(&o.contact_force, n_w));
    let mut pe = Vec::new();
    if n_p > 0 {
        for (name, unit) in POSITION_QUANTITIES {
            let h = match name {
                "displacement" => &o.displacement,
                "velocity" => &o.velocity,
                "acceleration" => &o.acceleration,
                "bending_moment" => &o.bending_moment,
                "static_displacement" => &o.static_displacement,
                _ => &o.static_bending_moment,
            };
            let e = feed(h, if h.len() == n_t * n_p { n_p } else { 0 });
            push_extremes(&mut red, name, "position", unit, &e);
            pe.push(e);
        }
        o.daf_displacement = dynamic_amplification(&pe[0].peak_abs(), &pe[4].peak_abs());
        o.daf_bending_moment = dynamic_amplification(&pe[3].peak_abs(), &pe[5].peak_abs());
    }
    if n_p > 0 && !o.twist.is_empty() && o.twist.len() == n_t * n_p {
        push_extremes(&mut red, "twist", "position", "rad", &feed(&o.twist, n_p));
    }
    for (i, v) in o.vehicles.iter().enumerate() {
        let n = v.dof_names.len();
        for (q, h) in [("displacement", &v.displacement), ("velocity", &v.velocity), ("acceleration", &v.acceleration)] {
            push_extremes(&mut red, &format!("vehicles[{i}].{q}"), "dof", "", &feed(h, n));
        }
    }
    o.reductions = red;
}

/// `name.max`, `.min`, `.peak`, `.peak_time`, `.rms` of one group of channels.
pub(super) fn push_extremes(out: &mut Vec<NamedArray>, name: &str, dim: &'static str, unit: &str, e: &Extremes) {
    let n = e.n_channels();
    for (suffix, unit, values) in
        [("max", unit, e.max.clone()), ("min", unit, e.min.clone()), ("peak", unit, e.peak()), ("peak_time", "s", e.peak_time()), ("rms", unit, e.rms())]
    {
        out.push(NamedArray::f64(format!("{name}.{suffix}"), &[dim], unit, values, &[n]));
    }
}
