//! 3-4-5 quintic point-to-point moves in joint space, timed to the joint limits.
//!
//! `s(τ) = 6τ⁵ − 15τ⁴ + 10τ³`, `τ = t / T ∈ [0, 1]`, `q(t) = q₀ + Δ·s(τ)`: zero velocity
//! and acceleration at both ends. Peak speed is `15/8 · Δ / T` (at τ = ½), peak
//! acceleration `10/√3 · Δ / T²` (at τ = ½ ∓ √3/6). [`QuinticMove::timed`] picks the
//! shortest `T` for which the slowest joint respects both its speed and its
//! acceleration limit; every joint shares that `T`, so they start and stop together.

use crate::math::Joints;

/// Peak of `ds/dτ` for the 3-4-5 polynomial.
pub const PEAK_VEL_FACTOR: f64 = 15.0 / 8.0;
/// Peak of `d²s/dτ²` for the 3-4-5 polynomial: `10/√3`.
pub const PEAK_ACC_FACTOR: f64 = 5.773_502_691_896_258;

/// `s(τ)`, `ds/dτ`, `d²s/dτ²` of the 3-4-5 polynomial, τ clamped to [0, 1].
#[inline]
pub fn quintic_345(tau: f64) -> (f64, f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    let t3 = t2 * t;
    let s = t3 * (10.0 + t * (-15.0 + 6.0 * t));
    let ds = 30.0 * t2 * (1.0 - t) * (1.0 - t);
    let dds = 60.0 * t * (1.0 + t * (-3.0 + 2.0 * t));
    (s, ds, dds)
}

/// Shortest duration (s) for a joint-space move of `delta_rad` under the per-joint speed
/// and acceleration limits, never less than `min_duration_s`.
pub fn min_duration_s(
    delta_rad: &Joints,
    speed_rad_s: &Joints,
    accel_rad_s2: &Joints,
    min_duration_s: f64,
) -> f64 {
    let mut t = min_duration_s;
    for i in 0..6 {
        let d = delta_rad[i].abs();
        let t_vel = PEAK_VEL_FACTOR * d / speed_rad_s[i];
        let t_acc = (PEAK_ACC_FACTOR * d / accel_rad_s2[i]).sqrt();
        t = t.max(t_vel).max(t_acc);
    }
    t
}

/// One quintic move from `start` to `goal` in `duration_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuinticMove {
    /// Start configuration (rad).
    pub start: Joints,
    /// Goal configuration (rad).
    pub goal: Joints,
    /// Duration (s), > 0.
    pub duration_s: f64,
}

/// A sample of a move: position, velocity and acceleration per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample {
    /// Position (rad).
    pub q: Joints,
    /// Velocity (rad/s).
    pub qd: Joints,
    /// Acceleration (rad/s²).
    pub qdd: Joints,
}

impl QuinticMove {
    /// The fastest move within the limits (and at least `floor_s` long).
    pub fn timed(
        start: Joints,
        goal: Joints,
        speed_rad_s: &Joints,
        accel_rad_s2: &Joints,
        floor_s: f64,
    ) -> Self {
        let delta: Joints = std::array::from_fn(|i| goal[i] - start[i]);
        let duration_s =
            min_duration_s(&delta, speed_rad_s, accel_rad_s2, floor_s).max(f64::MIN_POSITIVE);
        Self {
            start,
            goal,
            duration_s,
        }
    }

    /// The state at time `t_s` after the start (clamped to the move).
    pub fn sample(&self, t_s: f64) -> JointSample {
        let (s, ds, dds) = quintic_345(t_s / self.duration_s);
        let inv_t = 1.0 / self.duration_s;
        let mut out = JointSample {
            q: [0.0; 6],
            qd: [0.0; 6],
            qdd: [0.0; 6],
        };
        for i in 0..6 {
            let d = self.goal[i] - self.start[i];
            out.q[i] = self.start[i] + d * s;
            out.qd[i] = d * ds * inv_t;
            out.qdd[i] = d * dds * inv_t * inv_t;
        }
        out
    }

    /// Largest `|velocity| / limit` and `|acceleration| / limit` over the joints, from
    /// the closed-form peaks: both are ≤ 1 for a move built by [`QuinticMove::timed`].
    pub fn peak_ratios(&self, speed_rad_s: &Joints, accel_rad_s2: &Joints) -> (f64, f64) {
        let t = self.duration_s;
        let mut v: f64 = 0.0;
        let mut a: f64 = 0.0;
        for i in 0..6 {
            let d = (self.goal[i] - self.start[i]).abs();
            v = v.max(PEAK_VEL_FACTOR * d / t / speed_rad_s[i]);
            a = a.max(PEAK_ACC_FACTOR * d / (t * t) / accel_rad_s2[i]);
        }
        (v, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEED: Joints = [2.094, 2.094, 3.2, 3.2, 3.2, 3.2];
    const ACCEL: Joints = [4.0; 6];

    #[test]
    fn polynomial_has_zero_end_velocity_and_acceleration() {
        let (s0, v0, a0) = quintic_345(0.0);
        let (s1, v1, a1) = quintic_345(1.0);
        assert_eq!((s0, v0, a0), (0.0, 0.0, 0.0));
        assert!((s1 - 1.0).abs() < 1e-15 && v1.abs() < 1e-15 && a1.abs() < 1e-12);
        let (sh, vh, _) = quintic_345(0.5);
        assert!((sh - 0.5).abs() < 1e-15);
        assert!((vh - PEAK_VEL_FACTOR).abs() < 1e-15);
        let tau_a = 0.5 - 3f64.sqrt() / 6.0;
        let (_, _, ah) = quintic_345(tau_a);
        assert!((ah - PEAK_ACC_FACTOR).abs() < 1e-12, "{ah}");
    }

    #[test]
    fn numeric_peaks_match_the_closed_form_and_respect_limits() {
        // The base joint swings π (speed-limited), the wrist 0.2 rad.
        let m = QuinticMove::timed(
            [0.0; 6],
            [std::f64::consts::PI, 0.3, -0.4, 0.0, 0.0, 0.2],
            &SPEED,
            &ACCEL,
            0.1,
        );
        let (rv, ra) = m.peak_ratios(&SPEED, &ACCEL);
        assert!((rv - 1.0).abs() < 1e-12 || (ra - 1.0).abs() < 1e-12);
        assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12);
        let n = 20_000;
        let (mut vmax, mut amax) = ([0.0f64; 6], [0.0f64; 6]);
        for k in 0..=n {
            let s = m.sample(m.duration_s * k as f64 / n as f64);
            for i in 0..6 {
                vmax[i] = vmax[i].max(s.qd[i].abs());
                amax[i] = amax[i].max(s.qdd[i].abs());
            }
        }
        for i in 0..6 {
            assert!(
                vmax[i] <= SPEED[i] * (1.0 + 1e-9),
                "joint {i} v {}",
                vmax[i]
            );
            assert!(
                amax[i] <= ACCEL[i] * (1.0 + 1e-6),
                "joint {i} a {}",
                amax[i]
            );
        }
        // Slowest joint: π at 2.094 rad/s → T = 15/8·π/2.094.
        assert!((m.duration_s - PEAK_VEL_FACTOR * std::f64::consts::PI / 2.094).abs() < 1e-12);
        assert!((vmax[0] - 2.094).abs() < 1e-6);
        let end = m.sample(m.duration_s);
        assert_eq!(end.q, m.goal);
    }

    #[test]
    fn short_moves_are_acceleration_limited() {
        let m = QuinticMove::timed(
            [0.0; 6],
            [0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
            &SPEED,
            &ACCEL,
            0.0,
        );
        let expect = (PEAK_ACC_FACTOR * 0.1 / 4.0f64).sqrt();
        assert!((m.duration_s - expect).abs() < 1e-12);
        let (_, ra) = m.peak_ratios(&SPEED, &ACCEL);
        assert!((ra - 1.0).abs() < 1e-12);
    }
}
