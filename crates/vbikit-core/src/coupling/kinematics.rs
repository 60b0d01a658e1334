//! Where a vehicle is, and how fast it goes, at time t.
//!
//! A vehicle stands still until its entry time, then travels along its direction with a
//! constant speed or a speed piecewise linear in time (so its acceleration is piecewise
//! constant and its travelled distance piecewise quadratic: integrated exactly, no time
//! stepping error in the positions).

use crate::error::{require_non_negative, CoreError, Result};
use crate::simulation::Speed;

#[derive(Debug, Clone)]
enum SpeedLaw {
    Constant(f64),
    /// Breakpoints (time since entry [s], speed [m/s], distance travelled at that time [m]).
    Table {
        t: Vec<f64>,
        v: Vec<f64>,
        s: Vec<f64>,
    },
}

/// Motion of a vehicle's reference point along x.
#[derive(Debug, Clone)]
pub struct Kinematics {
    law: SpeedLaw,
    entry_time: f64,
    /// +1 or -1.
    direction: f64,
    /// Reference point position at t <= entry_time [m].
    x_start: f64,
}

/// Position, signed velocity and signed acceleration of a vehicle's reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// x [m].
    pub x: f64,
    /// dx/dt [m/s] (negative when travelling toward -x).
    pub dx: f64,
    /// d2x/dt2 [m/s^2].
    pub ddx: f64,
}

impl Kinematics {
    /// `prefix` names the vehicle run in error messages (e.g. `vehicles[1]`).
    pub fn new(speed: &Speed, entry_time: f64, direction: i32, x_start: f64, prefix: &str) -> Result<Self> {
        require_non_negative(&format!("{prefix}.entry_time"), entry_time)?;
        if direction != 1 && direction != -1 {
            return Err(CoreError::config(format!("{prefix}.direction"), direction, "must be +1 (toward +x) or -1 (toward -x)"));
        }
        speed.validate(&format!("{prefix}.speed"))?;
        let law = match speed {
            Speed::Constant { value } => SpeedLaw::Constant(*value),
            Speed::History { time, speed } => {
                let mut s = vec![0.0; time.len()];
                for i in 1..time.len() {
                    s[i] = s[i - 1] + 0.5 * (speed[i] + speed[i - 1]) * (time[i] - time[i - 1]);
                }
                SpeedLaw::Table { t: time.clone(), v: speed.clone(), s }
            }
        };
        Ok(Kinematics { law, entry_time, direction: direction as f64, x_start })
    }

    pub fn direction(&self) -> f64 {
        self.direction
    }
    pub fn x_start(&self) -> f64 {
        self.x_start
    }

    /// Distance travelled, speed and acceleration at time tau since entry (tau >= 0).
    // The constant speed inline (every vehicle, every step); a speed table out of line.
    #[inline]
    fn travelled(&self, tau: f64) -> (f64, f64, f64) {
        match &self.law {
            SpeedLaw::Constant(v) => (v * tau, *v, 0.0),
            SpeedLaw::Table { .. } => self.travelled_on_table(tau),
        }
    }

    #[inline(never)]
    fn travelled_on_table(&self, tau: f64) -> (f64, f64, f64) {
        match &self.law {
            SpeedLaw::Constant(v) => (v * tau, *v, 0.0),
            SpeedLaw::Table { t, v, s } => {
                let n = t.len();
                if tau >= t[n - 1] {
                    return (s[n - 1] + v[n - 1] * (tau - t[n - 1]), v[n - 1], 0.0);
                }
                // Segment i: t[i] <= tau < t[i+1].
                let i = t.partition_point(|&ti| ti <= tau) - 1;
                let a = (v[i + 1] - v[i]) / (t[i + 1] - t[i]);
                let h = tau - t[i];
                (s[i] + v[i] * h + 0.5 * a * h * h, v[i] + a * h, a)
            }
        }
    }

    /// Motion of the reference point at time t [s].
    #[inline]
    pub fn motion(&self, t: f64) -> Motion {
        if t <= self.entry_time {
            return Motion { x: self.x_start, dx: 0.0, ddx: 0.0 };
        }
        let (s, v, a) = self.travelled(t - self.entry_time);
        Motion { x: self.x_start + self.direction * s, dx: self.direction * v, ddx: self.direction * a }
    }

    /// Earliest time [s] at which the reference point has travelled `distance` [m], or None if
    /// it never does (the vehicle stops first).
    pub fn time_to_travel(&self, distance: f64) -> Option<f64> {
        if distance <= 0.0 {
            return Some(self.entry_time);
        }
        let tau = match &self.law {
            SpeedLaw::Constant(v) => {
                if *v > 0.0 {
                    distance / v
                } else {
                    return None;
                }
            }
            SpeedLaw::Table { t, v, s } => {
                let n = t.len();
                if distance >= s[n - 1] {
                    if v[n - 1] > 0.0 {
                        t[n - 1] + (distance - s[n - 1]) / v[n - 1]
                    } else {
                        return None;
                    }
                } else {
                    let i = s.partition_point(|&si| si <= distance).saturating_sub(1);
                    // Solve s[i] + v h + a h^2 / 2 = distance for the smallest h >= 0.
                    let a = (v[i + 1] - v[i]) / (t[i + 1] - t[i]);
                    let d = distance - s[i];
                    let h = if a.abs() < 1e-300 {
                        d / v[i]
                    } else {
                        let disc = (v[i] * v[i] + 2.0 * a * d).max(0.0);
                        // Stable root of a/2 h^2 + v h - d = 0.
                        2.0 * d / (v[i] + disc.sqrt())
                    };
                    t[i] + h
                }
            }
        };
        Some(self.entry_time + tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_speed_positions() {
        let k = Kinematics::new(&Speed::Constant { value: 10.0 }, 1.0, 1, -5.0, "v").unwrap();
        assert_eq!(k.motion(0.5), Motion { x: -5.0, dx: 0.0, ddx: 0.0 });
        let m = k.motion(3.0);
        assert!((m.x - 15.0).abs() < 1e-12 && m.dx == 10.0);
        assert!((k.time_to_travel(20.0).unwrap() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn speed_history_integrates_exactly() {
        // Uniform acceleration 2 m/s^2 from 0 to 20 m/s over 10 s: s = t^2 (closed form).
        let k = Kinematics::new(&Speed::History { time: vec![0.0, 10.0], speed: vec![0.0, 20.0] }, 0.0, -1, 100.0, "v").unwrap();
        let m = k.motion(4.0);
        assert!((m.x - (100.0 - 16.0)).abs() < 1e-12);
        assert!((m.dx + 8.0).abs() < 1e-12 && (m.ddx + 2.0).abs() < 1e-12);
        assert!((k.time_to_travel(49.0).unwrap() - 7.0).abs() < 1e-12);
        // After the last point the speed is held: s(12) = 100 + 20 * 2.
        assert!((k.motion(12.0).x - (100.0 - 140.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_direction_is_refused() {
        let e = Kinematics::new(&Speed::Constant { value: 1.0 }, 0.0, 0, 0.0, "vehicles[2]").unwrap_err();
        assert!(e.to_string().contains("vehicles[2].direction"));
    }
}
