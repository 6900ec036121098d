//! Overlapped point-to-point moves along a polyline ([`Overlaps`]).

use crate::math::Joints;

use super::{JointSample, MotionLimits, PtpMove};

/// Overlapped point-to-point moves: move `k` starts at `starts_s[k]`,
/// `overlap_s[k − 1]` before move `k − 1` ends (`overlap_s` has one entry per interior
/// waypoint).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Overlaps {
    pub(super) moves: Vec<PtpMove>,
    pub(super) starts_s: Vec<f64>,
    pub(super) overlap_s: Vec<f64>,
    pub(super) duration_s: f64,
}

impl Overlaps {
    pub(super) fn new(moves: Vec<PtpMove>, overlap_s: Vec<f64>) -> Self {
        let mut starts_s = Vec::with_capacity(moves.len());
        let mut t = 0.0;
        for (k, m) in moves.iter().enumerate() {
            if k > 0 {
                t -= overlap_s[k - 1];
            }
            starts_s.push(t);
            t += m.duration_s();
        }
        Self {
            moves,
            starts_s,
            overlap_s,
            duration_s: t,
        }
    }

    /// `q(t) = w₀ + Σₖ (mₖ(t − startₖ) − wₖ)`: each move adds its displacement (a move
    /// not yet started adds nothing, a finished one its whole segment).
    #[inline]
    pub(super) fn sample(&self, t_s: f64) -> JointSample {
        let mut out = JointSample::at_rest(self.moves[0].start());
        for (m, &s) in self.moves.iter().zip(&self.starts_s) {
            if t_s <= s {
                break;
            }
            let x = m.sample(t_s - s);
            let w = m.start();
            for i in 0..6 {
                out.q[i] += x.q[i] - w[i];
                out.qd[i] += x.qd[i];
                out.qdd[i] += x.qdd[i];
            }
        }
        out
    }

    /// Times within `[a, b]` where some move changes phase on some joint (the profile
    /// pieces: constant jerk, so piecewise-linear acceleration), `a` and `b` included,
    /// sorted.
    pub(super) fn breakpoints(&self, a: f64, b: f64) -> Vec<f64> {
        let mut out = vec![a, b];
        for (m, &s) in self.moves.iter().zip(&self.starts_s) {
            for ax in &m.axes {
                let t1 = 2.0 * ax.tj + ax.ta;
                let total = ax.duration();
                for t in [
                    0.0,
                    ax.tj,
                    ax.tj + ax.ta,
                    t1,
                    t1 + ax.tv,
                    total - ax.tj - ax.ta,
                    total - ax.tj,
                    total,
                    m.duration_s(),
                ] {
                    let t = s + t;
                    if t > a && t < b {
                        out.push(t);
                    }
                }
            }
        }
        out.sort_unstable_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// Peak `|qd|/V`, `|qdd|/A` and `|qddd|/J` (0 without jerk limits) over `[a, b]`,
    /// exact to rounding: on each piece between breakpoints the jerk is constant, the
    /// acceleration linear (its extremes at the piece's ends) and the speed quadratic
    /// (its extremes at the ends or where the acceleration crosses zero).
    pub(super) fn peaks(&self, limits: &MotionLimits, a: f64, b: f64) -> (f64, f64, f64) {
        let cuts = self.breakpoints(a, b);
        let (mut pv, mut pa, mut pj) = (0.0f64, 0.0f64, 0.0f64);
        for w in cuts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            let len = t1 - t0;
            if len <= 1e-12 {
                continue;
            }
            // Just inside the piece: the one-sided values at its ends.
            let eps = 1e-7 * len;
            let (x0, x1) = (self.sample(t0 + eps), self.sample(t1 - eps));
            for i in 0..6 {
                let (v, acc) = (limits.speed_rad_s[i], limits.accel_rad_s2[i]);
                pv = pv.max(x0.qd[i].abs() / v).max(x1.qd[i].abs() / v);
                pa = pa.max(x0.qdd[i].abs() / acc).max(x1.qdd[i].abs() / acc);
                let jerk = (x1.qdd[i] - x0.qdd[i]) / (len - 2.0 * eps);
                if let Some(jl) = &limits.jerk_rad_s3 {
                    pj = pj.max(jerk.abs() / jl[i]);
                }
                // The speed's extreme inside the piece, where qdd = 0.
                if x0.qdd[i] * x1.qdd[i] < 0.0 {
                    let u = x0.qdd[i] / (x0.qdd[i] - x1.qdd[i]);
                    let tm = t0 + eps + u * (len - 2.0 * eps);
                    pv = pv.max(self.sample(tm).qd[i].abs() / v);
                }
            }
        }
        (pv, pa, pj)
    }

    /// Peaks over the overlap windows only (outside them one move runs alone, within
    /// its limits).
    pub(super) fn overlap_peaks(&self, limits: &MotionLimits) -> (f64, f64, f64) {
        let mut out = (0.0f64, 0.0f64, 0.0f64);
        for k in 1..self.moves.len() {
            let (a, b) = (self.starts_s[k], self.starts_s[k] + self.overlap_s[k - 1]);
            if b > a {
                let p = self.peaks(limits, a, b);
                out = (out.0.max(p.0), out.1.max(p.1), out.2.max(p.2));
            }
        }
        out
    }

    pub(super) fn max_deviation_rad(&self) -> Joints {
        let mut out = [0.0f64; 6];
        for m in &self.moves {
            let d = m.max_deviation_rad();
            for i in 0..6 {
                out[i] = out[i].max(d[i]);
            }
        }
        // Within the overlap at waypoint k, q − w_k is the unfinished part of move
        // k − 1 plus the started part of move k; each joint of each move is monotone,
        // so both are largest at the window's ends.
        for k in 1..self.moves.len() {
            let tau = self.overlap_s[k - 1];
            if tau <= 0.0 {
                continue;
            }
            let (prev, next) = (&self.moves[k - 1], &self.moves[k]);
            let w = next.start();
            let left = prev.sample(prev.duration_s() - tau).q;
            let right = next.sample(tau).q;
            for i in 0..6 {
                out[i] = out[i].max((w[i] - left[i]).abs() + (right[i] - w[i]).abs());
            }
        }
        out
    }
}
