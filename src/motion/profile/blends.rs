//! Linear segments with parabolic blends along a polyline ([`Blends`]).

use crate::math::Joints;

use super::{JointSample, MotionLimits};

/// LSPB timing of `n + 1` waypoints: `theta_s[k]` the time the polyline passes
/// waypoint `k` (its blend's middle), `blend_s[k]` the blend's duration, `vel[k]` the
/// velocity on segment `k` (`n` of them).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Blends {
    pub(super) theta_s: Vec<f64>,
    pub(super) blend_s: Vec<f64>,
    pub(super) vel: Vec<Joints>,
    pub(super) duration_s: f64,
    pub(super) limits: MotionLimits,
}

impl Blends {
    pub(super) fn vel_in(&self, k: usize) -> Joints {
        if k == 0 { [0.0; 6] } else { self.vel[k - 1] }
    }

    pub(super) fn vel_out(&self, k: usize) -> Joints {
        self.vel.get(k).copied().unwrap_or([0.0; 6])
    }

    /// Blend durations for segment durations `d_s` (per waypoint, full acceleration on
    /// the joint that needs it most).
    pub(super) fn blends_for(
        waypoints: &[Joints],
        d_s: &[f64],
        limits: &MotionLimits,
    ) -> (Vec<Joints>, Vec<f64>) {
        let n = d_s.len();
        let vel: Vec<Joints> = (0..n)
            .map(|k| std::array::from_fn(|i| (waypoints[k + 1][i] - waypoints[k][i]) / d_s[k]))
            .collect();
        let blend_s = (0..=n)
            .map(|k| {
                let vin = if k == 0 { [0.0; 6] } else { vel[k - 1] };
                let vout = if k == n { [0.0; 6] } else { vel[k] };
                (0..6).fold(0.0f64, |m, i| {
                    m.max((vout[i] - vin[i]).abs() / limits.accel_rad_s2[i])
                })
            })
            .collect();
        (vel, blend_s)
    }

    /// `blend_k/2 + blend_{k+1}/2 − D_k` per segment (≤ 0 when the blends fit).
    pub(super) fn overlap(d_s: &[f64], blend_s: &[f64], k: usize) -> f64 {
        0.5 * (blend_s[k] + blend_s[k + 1]) - d_s[k]
    }

    /// Lengthens overlapping segments one at a time, neighbours fixed: the overlap → −∞
    /// as `D_k` → ∞ (blends stay bounded), so a bisection finds a fit. `true` if any
    /// segment changed.
    pub(super) fn fix_overlaps(
        waypoints: &[Joints],
        d_s: &mut [f64],
        limits: &MotionLimits,
    ) -> bool {
        let mut changed = false;
        for k in 0..d_s.len() {
            let (_, b) = Self::blends_for(waypoints, d_s, limits);
            if Self::overlap(d_s, &b, k) <= 0.0 {
                continue;
            }
            changed = true;
            let mut lo = d_s[k];
            let mut hi = d_s[k];
            let fits = |d_s: &mut [f64], d: f64| {
                d_s[k] = d;
                let (_, b) = Self::blends_for(waypoints, d_s, limits);
                Self::overlap(d_s, &b, k) <= 0.0
            };
            while !fits(d_s, hi) {
                lo = hi;
                hi *= 2.0;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if fits(d_s, mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            d_s[k] = hi;
        }
        changed
    }

    /// `max_i dev_{k,i} / tol_i` at interior waypoint `k`.
    pub(super) fn deviation_ratio(vel: &[Joints], blend_s: &[f64], k: usize, tol: &Joints) -> f64 {
        (0..6).fold(0.0f64, |m, i| {
            m.max((vel[k][i] - vel[k - 1][i]).abs() * blend_s[k] / 8.0 / tol[i])
        })
    }

    /// Slows the two segments at each corner that cuts deeper than `tol`: scaling both
    /// by `λ` scales the corner's `Δv` and blend by `1/λ`, its deviation by `1/λ²`.
    pub(super) fn fix_deviations(
        waypoints: &[Joints],
        d_s: &mut [f64],
        limits: &MotionLimits,
        tol: &Joints,
    ) -> bool {
        let mut changed = false;
        for k in 1..d_s.len() {
            let (vel, b) = Self::blends_for(waypoints, d_s, limits);
            let r = Self::deviation_ratio(&vel, &b, k, tol);
            if r > 1.0 {
                let lambda = r.sqrt() * (1.0 + 1e-12);
                d_s[k - 1] *= lambda;
                d_s[k] *= lambda;
                changed = true;
            }
        }
        changed
    }

    pub(super) fn new(waypoints: &[Joints], limits: &MotionLimits, tol: Option<&Joints>) -> Self {
        let n = waypoints.len() - 1;
        // Start every segment at the speed limit of its slowest joint.
        let mut d_s: Vec<f64> = (0..n)
            .map(|k| {
                (0..6).fold(0.0f64, |m, i| {
                    m.max((waypoints[k + 1][i] - waypoints[k][i]).abs() / limits.speed_rad_s[i])
                })
            })
            .collect();
        let zero = d_s.iter().all(|&d| d <= 0.0);
        for d in &mut d_s {
            // A repeated waypoint: a tiny segment, no motion on it.
            *d = d.max(1e-9);
        }
        if !zero {
            for _sweep in 0..50 {
                let mut changed = Self::fix_overlaps(waypoints, &mut d_s, limits);
                if let Some(tol) = tol {
                    changed |= Self::fix_deviations(waypoints, &mut d_s, limits, tol);
                }
                if !changed {
                    break;
                }
            }
            // Whatever still does not fit: scaling every D by λ scales every blend and
            // Δv by 1/λ, so the overlap ratio (blend_k + blend_{k+1}) / (2 D_k) and the
            // deviation ratio both scale by 1/λ²: λ = √(worst ratio) makes all fit.
            let (vel, b) = Self::blends_for(waypoints, &d_s, limits);
            let mut worst = (0..n).fold(1.0f64, |m, k| m.max(0.5 * (b[k] + b[k + 1]) / d_s[k]));
            if let Some(tol) = tol {
                for k in 1..n {
                    worst = worst.max(Self::deviation_ratio(&vel, &b, k, tol));
                }
            }
            if worst > 1.0 {
                let lambda = worst.sqrt() * (1.0 + 1e-12);
                for d in &mut d_s {
                    *d *= lambda;
                }
            }
        }
        let (vel, mut blend_s) = Self::blends_for(waypoints, &d_s, limits);
        if zero {
            blend_s.iter_mut().for_each(|b| *b = 0.0);
        }
        let mut theta_s = Vec::with_capacity(n + 1);
        let mut t = 0.5 * blend_s[0];
        theta_s.push(t);
        for d in &d_s {
            t += d;
            theta_s.push(t);
        }
        let duration_s = if zero { 0.0 } else { t + 0.5 * blend_s[n] };
        Self {
            theta_s,
            blend_s,
            vel,
            duration_s,
            limits: *limits,
        }
    }

    #[inline]
    pub(super) fn sample(&self, waypoints: &[Joints], t: f64) -> JointSample {
        let n = self.vel.len();
        // Last waypoint whose polyline time is ≤ t.
        let k = self
            .theta_s
            .partition_point(|&th| th <= t)
            .saturating_sub(1)
            .min(n);
        let mut out = JointSample::at_rest(waypoints[k]);
        // In the blend of waypoint k, of waypoint k+1, or on segment k.
        let in_blend = |b: usize| (t - self.theta_s[b]).abs() < 0.5 * self.blend_s[b];
        let blend = if in_blend(k) {
            Some(k)
        } else if k < n && in_blend(k + 1) {
            Some(k + 1)
        } else {
            None
        };
        match blend {
            Some(b) => {
                let (vin, vout) = (self.vel_in(b), self.vel_out(b));
                let tb = self.blend_s[b];
                let u = t - self.theta_s[b] + 0.5 * tb; // time into the blend
                for i in 0..6 {
                    let a = (vout[i] - vin[i]) / tb;
                    out.q[i] = waypoints[b][i] - 0.5 * vin[i] * tb + vin[i] * u + 0.5 * a * u * u;
                    out.qd[i] = vin[i] + a * u;
                    out.qdd[i] = a;
                }
            }
            None => {
                let v = self.vel_out(k);
                for i in 0..6 {
                    out.q[i] = waypoints[k][i] + v[i] * (t - self.theta_s[k]);
                    out.qd[i] = v[i];
                }
            }
        }
        out
    }

    pub(super) fn max_deviation_rad(&self) -> Joints {
        let n = self.vel.len();
        let mut out = [0.0f64; 6];
        for k in 1..n {
            for i in 0..6 {
                let dv = (self.vel[k][i] - self.vel[k - 1][i]).abs();
                out[i] = out[i].max(dv * self.blend_s[k] / 8.0);
            }
        }
        out
    }

    pub(super) fn peak_ratios(&self) -> (f64, f64) {
        let l = &self.limits;
        let mut v: f64 = 0.0;
        let mut a: f64 = 0.0;
        for k in 0..=self.vel.len() {
            let (vin, vout) = (self.vel_in(k), self.vel_out(k));
            for i in 0..6 {
                v = v.max(vout[i].abs() / l.speed_rad_s[i]);
                if self.blend_s[k] > 0.0 {
                    a = a.max((vout[i] - vin[i]).abs() / self.blend_s[k] / l.accel_rad_s2[i]);
                }
            }
        }
        (v, a)
    }
}
