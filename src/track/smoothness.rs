//! How smooth a run's commands were: what a real base's motor drivers see. A speed
//! command that reverses its acceleration every step (bang-bang between two limits)
//! or a turn rate that jumps within one step is one a base rejects or shakes on, even
//! when the path it follows is safe.

use serde::{Deserialize, Serialize};

use crate::geom::wrap_angle;

/// An acceleration below this counts as holding the speed, m/s²: reversals are counted
/// between accelerations above it, so float noise on a held speed is not a reversal.
pub const REVERSAL_THRESHOLD: f64 = 0.05;

/// Command smoothness of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Smoothness {
    /// Run time covered, seconds.
    pub duration: f64,
    /// Sign changes of the speed's acceleration (between accelerations of magnitude
    /// above [`REVERSAL_THRESHOLD`]).
    pub accel_reversals: usize,
    /// Largest |Δ acceleration| / dt of the speed, m/s³.
    pub peak_jerk: f64,
    /// Largest |Δ turn rate| / dt, rad/s².
    pub peak_angular_accel: f64,
}

impl Smoothness {
    /// Acceleration reversals per second of run time.
    pub fn reversals_per_second(&self) -> f64 {
        if self.duration > 0.0 {
            self.accel_reversals as f64 / self.duration
        } else {
            0.0
        }
    }
}

/// Measures `[t, x, y, θ]` poses and `(vx, vy)` velocities of one run, one per step of
/// `dt` (a [`super::kinematic::Prediction`]'s or a physics run's trajectory and
/// telemetry): the speed is |v|, the turn rate the wrapped heading change per step.
pub fn measure(poses: &[[f64; 4]], velocities: &[(f64, f64)], dt: f64) -> Smoothness {
    let speeds: Vec<f64> = velocities.iter().map(|v| v.0.hypot(v.1)).collect();
    let accels: Vec<f64> = speeds.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
    let mut last_sign = 0.0f64;
    let mut accel_reversals = 0;
    for a in accels.iter().filter(|a| a.abs() > REVERSAL_THRESHOLD) {
        let sign = a.signum();
        if last_sign != 0.0 && sign != last_sign {
            accel_reversals += 1;
        }
        last_sign = sign;
    }
    let peak_jerk = accels
        .windows(2)
        .map(|w| (w[1] - w[0]).abs() / dt)
        .fold(0.0, f64::max);
    let rates: Vec<f64> = poses
        .windows(2)
        .map(|w| wrap_angle(w[1][3] - w[0][3]) / dt)
        .collect();
    let peak_angular_accel = rates
        .windows(2)
        .map(|w| (w[1] - w[0]).abs() / dt)
        .fold(0.0, f64::max);
    Smoothness {
        duration: poses.last().map_or(0.0, |p| p[0]) - poses.first().map_or(0.0, |p| p[0]),
        accel_reversals,
        peak_jerk,
        peak_angular_accel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bang_bang_speed_reverses_every_step_and_a_ramp_never() {
        let dt = 0.01;
        let poses: Vec<[f64; 4]> = (0..101).map(|k| [k as f64 * dt, 0.0, 0.0, 0.0]).collect();
        let bang: Vec<(f64, f64)> = (0..101)
            .map(|k| (0.3 + if k % 2 == 0 { 0.0 } else { 0.01 }, 0.0))
            .collect();
        let m = measure(&poses, &bang, dt);
        assert_eq!(m.accel_reversals, 99);
        // ±1 m/s² alternating: a jerk of 2 / dt.
        assert!((m.peak_jerk - 200.0).abs() < 1e-6, "{}", m.peak_jerk);
        let ramp: Vec<(f64, f64)> = (0..101).map(|k| (0.0, k as f64 * 0.005)).collect();
        let m = measure(&poses, &ramp, dt);
        assert_eq!(m.accel_reversals, 0);
        assert!(m.peak_jerk < 1e-9);
        assert!((m.reversals_per_second()).abs() < 1e-12);
    }

    #[test]
    fn the_turn_rate_comes_from_the_wrapped_heading() {
        let dt = 0.01;
        // Turning at 1 rad/s across ±π, then stopping at once: 100 rad/s².
        let mut poses: Vec<[f64; 4]> = (0..10)
            .map(|k| [k as f64 * dt, 0.0, 0.0, wrap_angle(3.1 + k as f64 * 0.01)])
            .collect();
        let last = poses[9][3];
        poses.push([0.1, 0.0, 0.0, last]);
        let v = vec![(0.0, 0.0); poses.len()];
        let m = measure(&poses, &v, dt);
        assert!(
            (m.peak_angular_accel - 100.0).abs() < 1e-6,
            "{}",
            m.peak_angular_accel
        );
    }
}
