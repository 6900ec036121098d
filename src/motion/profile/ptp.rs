//! The synchronised time-optimal point-to-point move ([`PtpMove`]) and how its joints
//! are brought to one duration ([`Synchronisation`]).

use crate::math::Joints;

use super::axis::Axis;
use super::{JointSample, LimitKind, MotionLimits};

/// How the joints of a [`PtpMove`] are brought to the common duration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Synchronisation {
    /// One shared normalised profile (a straight line in joint space) when that stays
    /// within every joint's limits at the optimal duration, else [`Self::Time`].
    #[default]
    Phase,
    /// Each joint's own profile, its cruise speed lowered to last the optimal duration.
    Time,
    /// Always a straight line in joint space, at the fastest duration that allows it
    /// (≥ the optimum).
    Straight,
}

/// A synchronised time-optimal rest-to-rest point-to-point move (see the module docs):
/// every joint starts and stops together at the duration of the slowest joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PtpMove {
    start: Joints,
    goal: Joints,
    /// −1, 0 or +1 per joint.
    sign: Joints,
    pub(super) axes: [Axis; 6],
    duration_s: f64,
    limiting: (usize, LimitKind),
    straight: bool,
    limits: MotionLimits,
}

impl PtpMove {
    /// The time-optimal move with [`Synchronisation::Phase`]: straight in joint space
    /// when that costs no time, else each joint re-timed. `limits` must be valid
    /// ([`MotionLimits::validate`]).
    pub fn new(start: Joints, goal: Joints, limits: &MotionLimits) -> Self {
        Self::with_sync(start, goal, limits, Synchronisation::Phase)
    }

    /// The move with an explicit synchronisation.
    pub fn with_sync(
        start: Joints,
        goal: Joints,
        limits: &MotionLimits,
        sync: Synchronisation,
    ) -> Self {
        let mut sign = [0.0; 6];
        let mut dist = [0.0; 6];
        for i in 0..6 {
            let d = goal[i] - start[i];
            sign[i] = if d > 0.0 {
                1.0
            } else if d < 0.0 {
                -1.0
            } else {
                0.0
            };
            dist[i] = d.abs();
        }
        let jerk = |i: usize| limits.jerk_rad_s3.map(|j| j[i]);
        let mut m = Self {
            start,
            goal,
            sign,
            axes: [Axis::default(); 6],
            duration_s: 0.0,
            limiting: (0, LimitKind::Speed),
            straight: true,
            limits: *limits,
        };
        if sync == Synchronisation::Straight {
            m.straighten(&dist);
            return m;
        }
        // Minimum time per joint; the slowest sets T.
        let mut best = (-1.0, 0, LimitKind::Speed);
        let mut fastest = [Axis::default(); 6];
        for i in 0..6 {
            let (ax, kind) = Axis::min_time(
                dist[i],
                limits.speed_rad_s[i],
                limits.accel_rad_s2[i],
                jerk(i),
            );
            let t = ax.duration();
            if t > best.0 {
                best = (t, i, kind);
            }
            fastest[i] = ax;
        }
        let (t_s, k, kind) = best;
        m.duration_s = t_s.max(0.0);
        m.limiting = (k, kind);
        if m.duration_s <= 0.0 {
            return m;
        }
        let lead = fastest[k];
        if sync == Synchronisation::Phase {
            const TOL: f64 = 1e-12;
            let fits = (0..6).all(|i| {
                let r = dist[i] / lead.dist;
                r * lead.vel <= limits.speed_rad_s[i] * (1.0 + TOL)
                    && r * lead.accel <= limits.accel_rad_s2[i] * (1.0 + TOL)
                    && jerk(i).is_none_or(|j| r * lead.jerk <= j * (1.0 + TOL))
            });
            if fits {
                for i in 0..6 {
                    m.axes[i] = lead.scaled(dist[i] / lead.dist);
                }
                m.axes[k] = lead;
                return m;
            }
        }
        m.straight = false;
        for i in 0..6 {
            m.axes[i] = if i == k {
                lead
            } else {
                Axis::timed(
                    dist[i],
                    limits.speed_rad_s[i],
                    limits.accel_rad_s2[i],
                    jerk(i),
                    m.duration_s,
                )
            };
        }
        m
    }

    /// [`Synchronisation::Straight`]: the fastest profile of the normalised progress.
    fn straighten(&mut self, dist: &Joints) {
        let l = &self.limits;
        // (limit / distance, joint) minima for speed, acceleration, jerk.
        let mut v = (f64::INFINITY, 0);
        let mut a = (f64::INFINITY, 0);
        let mut j = (f64::INFINITY, 0);
        for i in 0..6 {
            if dist[i] <= 0.0 {
                continue;
            }
            let c = |lim: f64, cur: (f64, usize)| {
                if lim / dist[i] < cur.0 {
                    (lim / dist[i], i)
                } else {
                    cur
                }
            };
            v = c(l.speed_rad_s[i], v);
            a = c(l.accel_rad_s2[i], a);
            if let Some(jl) = &l.jerk_rad_s3 {
                j = c(jl[i], j);
            }
        }
        if !v.0.is_finite() {
            return; // no joint moves
        }
        let j_s = l.jerk_rad_s3.map(|_| j.0);
        let (s, kind) = Axis::min_time(1.0, v.0, a.0, j_s);
        self.duration_s = s.duration();
        let joint = match kind {
            LimitKind::Speed => v.1,
            LimitKind::Acceleration => a.1,
            LimitKind::Jerk => j.1,
        };
        self.limiting = (joint, kind);
        for i in 0..6 {
            self.axes[i] = s.scaled(dist[i]);
        }
    }

    /// Start configuration (rad).
    pub fn start(&self) -> Joints {
        self.start
    }

    /// Goal configuration (rad).
    pub fn goal(&self) -> Joints {
        self.goal
    }

    /// Duration (s); 0 for a move of zero length.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The limits the move was timed with.
    pub fn limits(&self) -> &MotionLimits {
        &self.limits
    }

    /// The slowest joint (0-based) and the limit that sets its time (see the module
    /// docs). For a move of zero length: joint 0, [`LimitKind::Speed`].
    pub fn limiting(&self) -> (usize, LimitKind) {
        self.limiting
    }

    /// `true` when the move is a straight line in joint space (all joints share one
    /// normalised profile).
    pub fn is_straight(&self) -> bool {
        self.straight
    }

    /// The state at `t_s` after the start, clamped to `[0, duration]`: exactly `start`
    /// before and exactly `goal` after. Allocation-free.
    #[inline]
    pub fn sample(&self, t_s: f64) -> JointSample {
        if t_s <= 0.0 {
            return JointSample::at_rest(self.start);
        }
        if t_s >= self.duration_s {
            return JointSample::at_rest(self.goal);
        }
        let mut out = JointSample::at_rest(self.start);
        for i in 0..6 {
            let (x, v, a) = self.axes[i].eval(t_s);
            out.q[i] = self.start[i] + self.sign[i] * x;
            out.qd[i] = self.sign[i] * v;
            out.qdd[i] = self.sign[i] * a;
        }
        out
    }

    /// Peak `|qd| / speed limit` and `|qdd| / acceleration limit` over the joints, from
    /// the closed-form peaks: both ≤ 1, and the limiting joint's binding one is 1.
    pub fn peak_ratios(&self) -> (f64, f64) {
        let mut v: f64 = 0.0;
        let mut a: f64 = 0.0;
        for i in 0..6 {
            v = v.max(self.axes[i].vel / self.limits.speed_rad_s[i]);
            a = a.max(self.axes[i].accel / self.limits.accel_rad_s2[i]);
        }
        (v, a)
    }

    /// Per joint, the peak `|qd|` (rad/s) of the move: its profile's cruise (or top)
    /// speed, at most the speed limit, lower for the joints re-timed to finish with the
    /// slowest one.
    pub fn peak_speed_rad_s(&self) -> Joints {
        std::array::from_fn(|i| self.axes[i].vel)
    }

    /// Peak `|qddd| / jerk limit` over the joints (`None` without jerk limits).
    pub fn peak_jerk_ratio(&self) -> Option<f64> {
        let j = self.limits.jerk_rad_s3?;
        Some((0..6).fold(0.0f64, |m, i| m.max(self.axes[i].jerk / j[i])))
    }

    /// Per joint, how far (rad) the move leaves the straight segment `start → goal`:
    /// at every time `t` the point `p(t) = start + s_k(t)·(goal − start)` of the
    /// segment, with `s_k` the slowest joint's normalised progress, satisfies
    /// `|qᵢ(t) − pᵢ(t)| ≤ bound[i]` for every joint at once. Zero for a straight move.
    ///
    /// Exact (to rounding): `eᵢ = dᵢ·(sᵢ − s_k)` is antisymmetric about `T/2` (both
    /// profiles are symmetric), and on each piece between the two profiles' phase
    /// changes `ṡᵢ − ṡ_k` is a polynomial of degree ≤ 2, whose roots are the candidate
    /// extrema. A few hundred nanoseconds; allocation-free.
    pub fn max_deviation_rad(&self) -> Joints {
        let mut out = [0.0; 6];
        if self.straight || self.duration_s <= 0.0 {
            return out;
        }
        let k = self.limiting.0;
        let lead = &self.axes[k];
        let half = 0.5 * self.duration_s;
        for i in 0..6 {
            let ax = &self.axes[i];
            if i == k || ax.dist <= 0.0 {
                continue;
            }
            // Phase changes of both profiles within [0, T/2].
            let mut cuts = [0.0; 8];
            let mut n = 0;
            for p in [ax, lead] {
                for t in [p.tj, p.tj + p.ta, 2.0 * p.tj + p.ta] {
                    if t > 0.0 && t < half {
                        cuts[n] = t;
                        n += 1;
                    }
                }
            }
            cuts[n] = half;
            n += 1;
            cuts[..n].sort_unstable_by(f64::total_cmp);
            let e = |t: f64| (ax.eval(t).0 / ax.dist - lead.eval(t).0 / lead.dist).abs();
            let mut worst: f64 = 0.0;
            let mut a = 0.0;
            for &b in &cuts[..n] {
                if b <= a {
                    continue;
                }
                let m = 0.5 * (a + b);
                let (_, vi, ai) = ax.eval(m);
                let (_, vk, ak) = lead.eval(m);
                let c0 = vi / ax.dist - vk / lead.dist;
                let c1 = ai / ax.dist - ak / lead.dist;
                let c2 = 0.5 * (ax.jerk_at(m) / ax.dist - lead.jerk_at(m) / lead.dist);
                // Roots of c0 + c1·τ + c2·τ² with τ = t − m.
                let mut roots = [f64::NAN; 2];
                if c2.abs() > 1e-12 * (c1.abs() + c0.abs()).max(f64::MIN_POSITIVE) {
                    let disc = c1 * c1 - 4.0 * c2 * c0;
                    if disc >= 0.0 {
                        let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
                        roots = [q / c2, if q != 0.0 { c0 / q } else { 0.0 }];
                    }
                } else if c1 != 0.0 {
                    roots[0] = -c0 / c1;
                }
                for r in roots {
                    let t = m + r;
                    if t >= a && t <= b {
                        worst = worst.max(e(t));
                    }
                }
                worst = worst.max(e(b));
                a = b;
            }
            out[i] = worst * ax.dist;
        }
        out
    }
}
