//! Ride comfort after the energy-harvesting suspension paper: its 7-DOF full car ([`crate::vehicle::library::FullCar`]) on
//! its random road, in the time domain (exact discrete stepping) and the frequency domain
//! (`|H(j w)|^2` times the road PSD), with ISO 2631-1 Wk weighting and damper power.
//!
//! Road (the energy-harvesting suspension paper, its shaping filter): `q' = -2 pi f0 q + 2 pi sqrt(G0 v) w(t)` per wheel
//! path, `w` unit white noise (`E[w(t) w(t+s)] = delta(s)`), so `q` is stationary with variance
//! `pi G0 v / f0` [m^2] and one-sided PSD `G_q(f) = 2 G0 v / (f^2 + f0^2)` [m^2/Hz]. The rear
//! wheels see the front wheels' path delayed by `(a + b) / v`. The left and right paths are
//! driven by noises with correlation `sqrt(coherence)`, so their coherence is `coherence` at
//! every frequency (0: independent paths, 1: identical).
//!
//! The energy-harvesting suspension paper's outputs, in this crate's signs: body vertical acceleration [m/s^2], roll and
//! pitch angular acceleration [rad/s^2] (pitch nose up, the paper's theta is nose down),
//! suspension dynamic deflection `x_w - x_b` at each corner [m] (paper's x1..x4, compression
//! positive), dynamic wheel load over static load `k_t (q - x_w) / W` [-], and the damper
//! relative velocity `v_b - v_w` [m/s]. Corners in the order front left, front right, rear
//! left, rear right (the paper's 1, 2, 4, 3). Controllable damper forces `u` act as in the paper:
//! `-u` on the body corner, `+u` on the wheel.
//!
//! Undamped natural frequencies of the energy-harvesting suspension paper's car (Table 1, tyres on a rigid road; computed
//! by `tests/ride.rs`): 1.7076, 1.8764, 2.2157 Hz (body bounce/pitch/roll, coupled),
//! 8.8818, 8.9156 Hz (rear wheel hop, m_r = 68.8 kg) and 14.5284, 14.5426 Hz (front wheel hop,
//! m_f = 25.35 kg).
//!
//! Note on the road level: the paper's formula as printed has no reference spatial frequency
//! n0, so G0 = 6e-6 m^3 at 20 km/h gives a road of r.m.s. sqrt(pi G0 v / f0) = 42 mm and an
//! ISO-weighted body acceleration of about 1.1 m/s^2 ("uncomfortable"). With the common
//! `2 pi n0 sqrt(G0 v)` form (n0 = 0.1 m^-1) pass `road_roughness = G0 n0^2`.

use nalgebra::{Complex, DMatrix, DVector};
use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

pub use super::ride_road::RideRoad;
use super::{frequency_response, iso2631, Discrete, Hold, OutputRow, SecondOrder, StateSpace};
use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::vehicle::library::{energy_harvesting_full_car, FullCar};
use crate::vehicle::{Vehicle, VehicleSpec};

const TAU: f64 = 2.0 * std::f64::consts::PI;
pub const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

fn energy_harvesting_car() -> FullCar {
    match energy_harvesting_full_car() {
        VehicleSpec::FullCar(c) => c,
        _ => unreachable!(),
    }
}
fn d_speed() -> f64 {
    20.0 / 3.6
}
fn d_g0() -> f64 {
    6e-6
}
fn d_f0() -> f64 {
    0.06
}
fn d_duration() -> f64 {
    60.0
}
fn d_dt() -> f64 {
    1e-3
}

/// Damper control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Controller {
    /// u = 0: the passive dampers alone (the energy-harvesting suspension paper's baseline).
    #[default]
    Passive,
    /// Skyhook: `u = gain * v_body_corner` [N s/m], i.e. a force `-gain v` on the body as if
    /// damped to the sky. `semi_active` (default true) keeps only the dissipative part
    /// (`u (v_b - v_w) >= 0`, else `u = 0`), as a variable damper can; otherwise it is the
    /// ideal active (linear) skyhook.
    Skyhook {
        gain: f64,
        #[serde(default = "yes")]
        semi_active: bool,
    },
}
fn yes() -> bool {
    true
}

/// A ride-comfort study (defaults: the energy-harvesting suspension paper's car, road and speed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RideSpec {
    #[serde(default = "energy_harvesting_car")]
    pub vehicle: FullCar,
    /// Speed v [m/s], default 20 km/h.
    #[serde(default = "d_speed")]
    pub speed: f64,
    /// Road roughness coefficient G0 [m^3], default 6e-6 (the energy-harvesting suspension paper).
    #[serde(default = "d_g0")]
    pub road_roughness: f64,
    /// Shaping-filter cut-off f0 [Hz], default 0.06.
    #[serde(default = "d_f0")]
    pub cutoff_frequency: f64,
    /// Left/right coherence in [0, 1], default 0 (independent paths).
    #[serde(default)]
    pub coherence: f64,
    /// Duration [s] of a time-domain run, default 60.
    #[serde(default = "d_duration")]
    pub duration: f64,
    /// Time step [s], default 1e-3.
    #[serde(default = "d_dt")]
    pub time_step: f64,
    /// RNG seed (Pcg64Mcg) of the road.
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub controller: Controller,
    /// The road: the energy-harvesting suspension paper's filtered noise (default) or an ISO 8608 road
    /// ([`super::ride_road`]).
    #[serde(default)]
    pub road: RideRoad,
}

impl Default for RideSpec {
    fn default() -> Self {
        RideSpec {
            vehicle: energy_harvesting_car(),
            speed: d_speed(),
            road_roughness: d_g0(),
            cutoff_frequency: d_f0(),
            coherence: 0.0,
            duration: d_duration(),
            time_step: d_dt(),
            seed: 0,
            controller: Controller::Passive,
            road: RideRoad::FilteredWhiteNoise,
        }
    }
}

/// The car's linear model with the energy-harvesting suspension paper's inputs and outputs.
#[derive(Debug, Clone)]
pub struct RideModel {
    pub vehicle: Vehicle,
    pub model: SecondOrder,
    /// Inputs `[q_fl, q_fr, q_rl, q_rr, u_fl, u_fr, u_rl, u_rr]`.
    pub ss: StateSpace,
    pub static_loads: Vec<f64>,
    /// Suspension relative-displacement rows `a_j` (`a_j . q = x_b - x_w` at corner j).
    pub corners: Vec<DVector<f64>>,
    pub damping: Vec<f64>,
    pub delay: f64,
    /// Output index of each group.
    pub n_out: usize,
}

/// Output index helpers.
pub const BODY_ACC: usize = 0;
pub const DEFLECTION: usize = 3;
pub const WHEEL_LOAD: usize = 7;
pub const DAMPER_VELOCITY: usize = 11;
pub const BODY_VELOCITY: usize = 15;

impl RideSpec {
    fn validate(&self) -> Result<()> {
        require_positive("speed", self.speed)?;
        require_non_negative("road_roughness", self.road_roughness)?;
        require_positive("cutoff_frequency", self.cutoff_frequency)?;
        if !(0.0..=1.0).contains(&self.coherence) {
            return Err(CoreError::config("coherence", self.coherence, "must be in [0, 1]"));
        }
        require_positive("duration", self.duration)?;
        require_positive("time_step", self.time_step)?;
        if let Controller::Skyhook { gain, .. } = self.controller {
            require_non_negative("controller.gain", gain)?;
        }
        self.road.iso()?;
        if self.vehicle.front_tyre_damping != 0.0 || self.vehicle.rear_tyre_damping != 0.0 {
            return Err(CoreError::config(
                "vehicle.front_tyre_damping",
                self.vehicle.front_tyre_damping,
                "the ride study follows the energy-harvesting suspension paper's model: tyres without damping",
            ));
        }
        Ok(())
    }

    /// Build the car and its state space.
    pub fn model(&self) -> Result<RideModel> {
        self.validate()?;
        let v = VehicleSpec::FullCar(self.vehicle.clone()).build("vehicle")?;
        let n = v.n_dof();
        let loads = v.static_wheel_loads()?;
        let (mut b0, b1) = (DMatrix::zeros(n, 8), DMatrix::zeros(n, 8));
        let mut corners = Vec::new();
        for (j, w) in v.wheels.iter().enumerate() {
            let d = w.dof.expect("full car wheels sit on unsprung DOFs");
            b0[(d, j)] = w.tyre_stiffness;
            let mut a = DVector::zeros(n);
            a[0] = 1.0;
            a[1] = w.y_offset;
            a[2] = w.x_offset;
            a[d] = -1.0;
            b0.set_column(4 + j, &(-&a));
            corners.push(a);
        }
        let names: Vec<String> = CORNERS.iter().map(|c| format!("q_{c}")).chain(CORNERS.iter().map(|c| format!("u_{c}"))).collect();
        let model = SecondOrder {
            dof_names: v.dof_names.clone(),
            input_names: names,
            mass: v.mass.clone(),
            damping: v.damping_on_ground(),
            stiffness: v.stiffness_on_ground(),
            b0,
            b1,
        };
        let mut outs = Vec::new();
        for (i, name) in ["body_acceleration", "roll_acceleration", "pitch_acceleration"].iter().enumerate() {
            let mut o = OutputRow::zeros(*name, n, 8);
            o.acc[i] = 1.0;
            outs.push(o);
        }
        for (j, c) in CORNERS.iter().enumerate() {
            let mut o = OutputRow::zeros(format!("deflection_{c}"), n, 8);
            o.disp = -&corners[j];
            outs.push(o);
        }
        for (j, c) in CORNERS.iter().enumerate() {
            let w = &v.wheels[j];
            let mut o = OutputRow::zeros(format!("wheel_load_{c}"), n, 8);
            o.disp[w.dof.unwrap()] = -w.tyre_stiffness / loads[j];
            o.input[j] = w.tyre_stiffness / loads[j];
            outs.push(o);
        }
        for (j, c) in CORNERS.iter().enumerate() {
            let mut o = OutputRow::zeros(format!("damper_velocity_{c}"), n, 8);
            o.vel = corners[j].clone();
            outs.push(o);
        }
        for (j, c) in CORNERS.iter().enumerate() {
            let mut o = OutputRow::zeros(format!("body_velocity_{c}"), n, 8);
            o.vel = corners[j].clone();
            o.vel[v.wheels[j].dof.unwrap()] = 0.0;
            outs.push(o);
        }
        let ss = model.state_space(&outs)?;
        let damping =
            v.wheels.iter().map(|w| if w.x_offset > 0.0 { self.vehicle.front_suspension_damping } else { self.vehicle.rear_suspension_damping }).collect();
        let delay = (self.vehicle.front_distance + self.vehicle.rear_distance) / self.speed;
        Ok(RideModel { vehicle: v, model, ss, static_loads: loads, corners, damping, delay, n_out: outs.len() })
    }

    /// One-sided road PSD `G_q(f) = 2 G0 v / (f^2 + f0^2)` [m^2/Hz] of one wheel path
    /// (the energy-harvesting suspension paper's road).
    pub fn road_psd(&self, f: f64) -> f64 {
        2.0 * self.road_roughness * self.speed / (f * f + self.cutoff_frequency * self.cutoff_frequency)
    }

    /// `(G_q(f), c)` of the configured road: one wheel path's PSD [m^2/Hz] and the left/right
    /// cross-spectrum factor (`S_LR = c G_q`; the energy-harvesting suspension paper: `c = sqrt(coherence)`).
    pub fn road_psd_pair(&self, f: f64) -> Result<(f64, f64)> {
        Ok(match self.road.iso()? {
            None => (self.road_psd(f), self.coherence.sqrt()),
            Some(r) => r.psd(self.speed, f),
        })
    }
}

/// Statistics of one ride (time or frequency domain).
#[derive(Debug, Clone, Default)]
pub struct RideStats {
    pub output_names: Vec<String>,
    /// RMS of each output (units as the output).
    pub rms: Vec<f64>,
    /// Peak |value| (time domain only; empty in the frequency domain).
    pub peak: Vec<f64>,
    /// ISO 2631-1 Wk-weighted RMS body vertical acceleration [m/s^2] and its comfort label.
    pub weighted_rms: f64,
    pub comfort: String,
    /// Mean power dissipated in each damper [W] (what an energy-harvesting damper could recover).
    pub damper_power: Vec<f64>,
}

/// A time-domain run.
#[derive(Debug, Clone, Default)]
pub struct RideRun {
    pub stats: RideStats,
    pub time: Vec<f64>,
    /// Outputs row-major `n_t x p`.
    pub outputs: Vec<f64>,
    /// Road under each wheel, row-major `n_t x 4`.
    pub road: Vec<f64>,
    /// Damper forces u, row-major `n_t x 4`.
    pub control: Vec<f64>,
    /// Energy balance [J]: work of the road on the tyres, change of stored energy, energy
    /// dissipated in the dampers (passive part plus `u` work).
    pub energy_input: f64,
    pub energy_change: f64,
    pub energy_dissipated: f64,
}

/// The energy-harvesting suspension paper's road on both paths at `t_k = k dt` (front), rear delayed, `n_t x 4`.
fn road(spec: &RideSpec, delay: f64, n_t: usize) -> Vec<f64> {
    let dt = spec.time_step;
    let a = TAU * spec.cutoff_frequency;
    let sigma = (std::f64::consts::PI * spec.road_roughness * spec.speed / spec.cutoff_frequency).sqrt();
    // Exact discretisation of the Ornstein–Uhlenbeck process (not Euler): the sampled road
    // has the stationary variance and correlation e^{-a |t|} at any dt.
    let phi = (-a * dt).exp();
    let kick = sigma * (1.0 - phi * phi).sqrt();
    let rho = spec.coherence.sqrt();
    let n_pre = (delay / dt).ceil() as usize + 1;
    let total = n_pre + n_t;
    let mut rng = Pcg64Mcg::seed_from_u64(spec.seed);
    // Box–Muller on the generator's 53-bit uniforms (keeps rand_distr out of the tree).
    let mut normal = move || {
        let u1 = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    };
    let mut pair = || {
        let (n1, n2) = (normal(), normal());
        (n1, rho * n1 + (1.0 - rho * rho).sqrt() * n2)
    };
    let mut left = vec![0.0; total];
    let mut right = vec![0.0; total];
    let (l0, r0) = pair();
    left[0] = sigma * l0;
    right[0] = sigma * r0;
    for k in 1..total {
        let (nl, nr) = pair();
        left[k] = phi * left[k - 1] + kick * nl;
        right[k] = phi * right[k - 1] + kick * nr;
    }
    // Path value at time t (front wheel at sample n_pre + k), linear between samples.
    let at = |p: &[f64], t: f64| {
        let s = t / dt + n_pre as f64;
        let i = (s.floor() as usize).min(total - 2);
        let w = s - i as f64;
        p[i] * (1.0 - w) + p[i + 1] * w
    };
    let mut out = vec![0.0; n_t * 4];
    for k in 0..n_t {
        let t = k as f64 * dt;
        out[k * 4] = left[n_pre + k];
        out[k * 4 + 1] = right[n_pre + k];
        out[k * 4 + 2] = at(&left, t - delay);
        out[k * 4 + 3] = at(&right, t - delay);
    }
    out
}

/// Trapezoid-rule mean over equally spaced samples.
fn trap_mean(v: impl Iterator<Item = f64>, n: usize) -> f64 {
    let mut s = 0.0;
    for (k, x) in v.enumerate() {
        s += if k == 0 || k + 1 == n { 0.5 * x } else { x };
    }
    s / (n - 1) as f64
}

/// Time-domain ride: exact FOH stepping for the (piecewise-linear) road, ZOH for the damper
/// forces, which are computed from the state at each step (so skyhook lags one step).
pub fn ride_time_domain(spec: &RideSpec, record: bool) -> Result<RideRun> {
    let rm = spec.model()?;
    let dt = spec.time_step;
    let n_t = (spec.duration / dt).round() as usize + 1;
    if n_t < 3 {
        return Err(CoreError::config("duration", spec.duration, "must span at least 2 time steps"));
    }
    let q = match spec.road.iso()? {
        None => road(spec, rm.delay, n_t),
        Some(r) => r.paths(spec.speed, spec.vehicle.front_distance + spec.vehicle.rear_distance, dt, n_t),
    };
    let disc = Discrete::new(&rm.ss, dt, Hold::Foh)?;
    let ns = rm.ss.n_states();
    let nd = rm.model.n_dof();
    let p = rm.n_out;
    let g0r = disc.g0.columns(0, 4).into_owned();
    let g1r = disc.g1.columns(0, 4).into_owned();
    let gu = disc.gamma1.columns(4, 4).into_owned();
    let mut x = DVector::zeros(ns);
    let mut xn = DVector::zeros(ns);
    let mut u = DVector::zeros(8);
    let mut y = DVector::zeros(p);
    let mut outputs = vec![0.0; n_t * p];
    let mut control = vec![0.0; n_t * 4];
    let v = &rm.vehicle;
    let k_susp = &v.stiffness;
    let energy = |x: &DVector<f64>, qk: &[f64]| {
        let (z, zd) = (x.rows(0, nd), x.rows(nd, nd));
        let mut e = 0.5 * (zd.transpose() * &v.mass * zd)[(0, 0)] + 0.5 * (z.transpose() * k_susp * z)[(0, 0)];
        for (j, w) in v.wheels.iter().enumerate() {
            e += 0.5 * w.tyre_stiffness * (z[w.dof.unwrap()] - qk[j]).powi(2);
        }
        e
    };
    let tyre_force = |x: &DVector<f64>, qk: &[f64], j: usize| {
        let w = &v.wheels[j];
        w.tyre_stiffness * (qk[j] - x[w.dof.unwrap()])
    };
    let e0 = energy(&x, &q[0..4]);
    let (mut w_in, mut diss) = (0.0, 0.0);
    let mut p_prev = 0.0;
    for k in 0..n_t {
        let qk = &q[k * 4..k * 4 + 4];
        // Damper forces from the current state.
        for j in 0..4 {
            let uj = match spec.controller {
                Controller::Passive => 0.0,
                Controller::Skyhook { gain, semi_active } => {
                    let vb = (0..nd).filter(|&i| i < 3).map(|i| rm.corners[j][i] * x[nd + i]).sum::<f64>();
                    let rel = rm.corners[j].dot(&x.rows(nd, nd));
                    if semi_active && vb * rel <= 0.0 {
                        0.0
                    } else {
                        gain * vb
                    }
                }
            };
            u[4 + j] = uj;
            control[k * 4 + j] = uj;
        }
        for j in 0..4 {
            u[j] = qk[j];
        }
        y.gemv(1.0, &disc.c, &x, 0.0);
        y.gemv(1.0, &disc.d, &u, 1.0);
        outputs[k * p..(k + 1) * p].copy_from_slice(y.as_slice());
        let p_now: f64 = (0..4).map(|j| (rm.damping[j] * y[DAMPER_VELOCITY + j] + u[4 + j]) * y[DAMPER_VELOCITY + j]).sum();
        if k > 0 {
            diss += 0.5 * (p_prev + p_now) * dt;
        }
        p_prev = p_now;
        if k + 1 < n_t {
            let q1 = &q[(k + 1) * 4..(k + 2) * 4];
            xn.gemv(1.0, &disc.phi, &x, 0.0);
            xn.gemv(1.0, &g0r, &DVector::from_column_slice(qk), 1.0);
            xn.gemv(1.0, &g1r, &DVector::from_column_slice(q1), 1.0);
            xn.gemv(1.0, &gu, &u.rows(4, 4), 1.0);
            // Road work: the road end of each tyre moves at the constant (q1-q0)/dt over the
            // step while the tyre force varies smoothly (trapezoid).
            for j in 0..4 {
                w_in += 0.5 * (tyre_force(&x, qk, j) + tyre_force(&xn, q1, j)) * (q1[j] - qk[j]);
            }
            std::mem::swap(&mut x, &mut xn);
            if !x.iter().all(|s| s.is_finite()) {
                return Err(CoreError::Solver { step: k + 1, time: (k + 1) as f64 * dt, message: "non-finite state".into() });
            }
        }
    }
    let e1 = energy(&x, &q[(n_t - 1) * 4..]);
    // Wk-weighted body acceleration: filter the history exactly (FOH, linear between samples).
    let wk = Discrete::new(&iso2631::wk_state_space(), dt, Hold::Foh)?;
    let acc: Vec<f64> = (0..n_t).map(|k| outputs[k * p + BODY_ACC]).collect();
    let (aw, _) = wk.simulate(&[0.0; 8], &acc)?;
    let weighted_rms = trap_mean(aw.iter().map(|a| a * a), n_t).sqrt();
    let rms = (0..p).map(|i| trap_mean((0..n_t).map(|k| outputs[k * p + i].powi(2)), n_t).sqrt()).collect();
    let peak = (0..p).map(|i| (0..n_t).map(|k| outputs[k * p + i].abs()).fold(0.0, f64::max)).collect();
    let damper_power = (0..4)
        .map(|j| {
            trap_mean((0..n_t).map(|k| (rm.damping[j] * outputs[k * p + DAMPER_VELOCITY + j] + control[k * 4 + j]) * outputs[k * p + DAMPER_VELOCITY + j]), n_t)
        })
        .collect();
    let stats =
        RideStats { output_names: rm.ss.output_names.clone(), rms, peak, weighted_rms, comfort: iso2631::comfort_label(weighted_rms).into(), damper_power };
    let mut run = RideRun { stats, energy_input: w_in, energy_change: e1 - e0, energy_dissipated: diss, ..Default::default() };
    if record {
        run.time = (0..n_t).map(|k| k as f64 * dt).collect();
        run.outputs = outputs;
        run.road = q;
        run.control = control;
    }
    Ok(run)
}

/// Response PSDs (one-sided, [unit^2/Hz], row-major `n_f x p`) and the statistics that follow
/// by trapezoid integration over `freqs` [Hz] (ascending; cover the response band, e.g.
/// 1e-3..100 Hz log-spaced). Passive or linear (active) skyhook only: the semi-active clip is
/// not linear.
pub fn ride_frequency_domain(spec: &RideSpec, freqs: &[f64]) -> Result<(Vec<f64>, RideStats)> {
    let rm = spec.model()?;
    if freqs.len() < 2 || freqs.windows(2).any(|w| !(w[1] > w[0])) || freqs[0] < 0.0 {
        return Err(CoreError::config("frequencies", freqs.len(), "need >= 2 ascending frequencies >= 0"));
    }
    let nd = rm.model.n_dof();
    let mut ss = rm.ss.clone();
    let gain = match spec.controller {
        Controller::Passive => 0.0,
        Controller::Skyhook { gain, semi_active: false } => gain,
        Controller::Skyhook { semi_active: true, .. } => {
            return Err(CoreError::config("controller.semi_active", true, "the frequency-domain path is linear: use semi_active = false or the time domain"));
        }
    };
    if gain > 0.0 {
        // Close the loop u = G x with G the body-corner velocity rows times gain.
        let mut g = DMatrix::zeros(4, ss.n_states());
        for j in 0..4 {
            for i in 0..3 {
                g[(j, nd + i)] = gain * rm.corners[j][i];
            }
        }
        let bu = ss.b.columns(4, 4).into_owned();
        let du = ss.d.columns(4, 4).into_owned();
        ss.a += &bu * &g;
        ss.c += &du * &g;
    }
    let sub = ss.select(&[0, 1, 2, 3], &(0..rm.n_out).collect::<Vec<_>>())?;
    let h = frequency_response(&sub, freqs);
    let p = rm.n_out;
    let iso = spec.road.iso()?;
    let mut psd = vec![0.0; freqs.len() * p];
    // Cross PSD of damper velocity and body velocity per corner (for the u work).
    let mut cross = vec![0.0; freqs.len() * 4];
    for (k, (&f, hk)) in freqs.iter().zip(&h).enumerate() {
        let e = Complex::from_polar(1.0, -TAU * f * rm.delay);
        // u = T [L; R]: front wheels see the paths, rear wheels the delayed paths.
        let one = Complex::new(1.0, 0.0);
        let zero = Complex::new(0.0, 0.0);
        let t = DMatrix::from_row_slice(4, 2, &[one, zero, zero, one, e, zero, zero, e]);
        let (g, rho) = match &iso {
            None => (spec.road_psd(f), spec.coherence.sqrt()),
            Some(r) => r.psd(spec.speed, f),
        };
        let s_lr = DMatrix::from_row_slice(2, 2, &[Complex::new(g, 0.0), Complex::new(g * rho, 0.0), Complex::new(g * rho, 0.0), Complex::new(g, 0.0)]);
        let ht = hk * t;
        let syy = &ht * s_lr * ht.adjoint();
        for i in 0..p {
            psd[k * p + i] = syy[(i, i)].re;
        }
        for j in 0..4 {
            cross[k * 4 + j] = syy[(BODY_VELOCITY + j, DAMPER_VELOCITY + j)].re;
        }
    }
    let integrate = |g: &dyn Fn(usize) -> f64| -> f64 { (1..freqs.len()).map(|k| 0.5 * (g(k) + g(k - 1)) * (freqs[k] - freqs[k - 1])).sum() };
    let rms = (0..p).map(|i| integrate(&|k| psd[k * p + i]).sqrt()).collect();
    let weighted_rms = integrate(&|k| psd[k * p + BODY_ACC] * iso2631::wk(freqs[k]).norm_sqr()).sqrt();
    let damper_power = (0..4).map(|j| rm.damping[j] * integrate(&|k| psd[k * p + DAMPER_VELOCITY + j]) + gain * integrate(&|k| cross[k * 4 + j])).collect();
    let stats = RideStats {
        output_names: rm.ss.output_names.clone(),
        rms,
        peak: vec![],
        weighted_rms,
        comfort: iso2631::comfort_label(weighted_rms).into(),
        damper_power,
    };
    Ok((psd, stats))
}

/// `n` log-spaced frequencies [Hz] from `f_lo` to `f_hi`.
pub fn log_frequencies(f_lo: f64, f_hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| f_lo * (f_hi / f_lo).powf(i as f64 / (n - 1) as f64)).collect()
}
