//! The 3-4-5 quintic point-to-point move ([`QuinticMove`]) and its closed-form peaks.

use crate::math::Joints;

use super::{JointSample, LimitKind, MotionLimits};

/// Peak of `ds/dτ` for the 3-4-5 polynomial.
pub const PEAK_VEL_FACTOR: f64 = 15.0 / 8.0;
/// Peak of `d²s/dτ²` for the 3-4-5 polynomial: `10/√3`.
pub const PEAK_ACC_FACTOR: f64 = 5.773_502_691_896_258;
/// Peak of `|d³s/dτ³|` for the 3-4-5 polynomial (at τ = 0 and τ = 1).
pub const PEAK_JERK_FACTOR: f64 = 60.0;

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

    /// The fastest move within `limits`, the jerk limit included when there is one
    /// (`T ≥ (60·|Δ|/J)^⅓`).
    pub fn within(start: Joints, goal: Joints, limits: &MotionLimits) -> Self {
        let mut m = Self::timed(start, goal, &limits.speed_rad_s, &limits.accel_rad_s2, 0.0);
        if let Some(j) = &limits.jerk_rad_s3 {
            for i in 0..6 {
                let d = (goal[i] - start[i]).abs();
                m.duration_s = m.duration_s.max((PEAK_JERK_FACTOR * d / j[i]).cbrt());
            }
        }
        m
    }

    /// The state at time `t_s` after the start (clamped to the move).
    pub fn sample(&self, t_s: f64) -> JointSample {
        let (s, ds, dds) = quintic_345(t_s / self.duration_s);
        let inv_t = 1.0 / self.duration_s;
        let mut out = JointSample::at_rest([0.0; 6]);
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

    /// The joint and the limit that set the duration (the largest of the per-joint
    /// lower bounds `15/8·d/V`, `√(10/√3·d/A)`, `(60·d/J)^⅓`).
    pub fn limiting(&self, limits: &MotionLimits) -> (usize, LimitKind) {
        let mut best = (0.0, 0, LimitKind::Speed);
        for i in 0..6 {
            let d = (self.goal[i] - self.start[i]).abs();
            let mut cands = [
                (
                    PEAK_VEL_FACTOR * d / limits.speed_rad_s[i],
                    LimitKind::Speed,
                ),
                (
                    (PEAK_ACC_FACTOR * d / limits.accel_rad_s2[i]).sqrt(),
                    LimitKind::Acceleration,
                ),
                (0.0, LimitKind::Jerk),
            ];
            if let Some(j) = &limits.jerk_rad_s3 {
                cands[2].0 = (PEAK_JERK_FACTOR * d / j[i]).cbrt();
            }
            for (t, kind) in cands {
                if t > best.0 {
                    best = (t, i, kind);
                }
            }
        }
        (best.1, best.2)
    }
}
