//! The time parametrisation of a joint-space polyline ([`PathTrajectory`]).

use crate::math::Joints;

use super::blends::Blends;
use super::overlaps::Overlaps;
use super::{JointSample, MotionLimits, ProfileError, PtpMove, Synchronisation};

/// A time parametrisation of a joint-space polyline (see the module docs): blended
/// (does not stop at interior waypoints), a single [`PtpMove`] for two waypoints, or
/// one [`PtpMove`] per segment ([`PathTrajectory::with_stops`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PathTrajectory {
    waypoints: Vec<Joints>,
    timing: PathTiming,
}

#[derive(Clone, Debug, PartialEq)]
enum PathTiming {
    /// Linear segments with parabolic blends.
    Blended(Blends),
    /// One move per segment, `starts_s[k]` its start time.
    Stops {
        moves: Vec<PtpMove>,
        starts_s: Vec<f64>,
        duration_s: f64,
    },
    /// One move per segment, each started before the previous one ends: the joint
    /// displacements of the overlapping moves add ([`PathTrajectory::overlapped`]).
    Overlapped(Overlaps),
}

impl PathTrajectory {
    /// A timing of the polyline `waypoints` (at least two) within `limits` that does not
    /// stop at the interior waypoints: linear segments with parabolic blends, unless
    /// stopping at every waypoint is faster, or `limits` has jerk limits (blends are
    /// acceleration-limited), in which case it is [`Self::with_stops`]. Two waypoints
    /// give exactly the [`PtpMove`]. The corners are cut by up to
    /// [`Self::max_deviation_rad`]; [`Self::with_tolerance`] bounds that.
    pub fn new(waypoints: &[Joints], limits: &MotionLimits) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        let stops = Self::with_stops(waypoints, limits)?;
        if waypoints.len() == 2 || limits.jerk_rad_s3.is_some() {
            return Ok(stops);
        }
        let blended = Self {
            waypoints: waypoints.to_vec(),
            timing: PathTiming::Blended(Blends::new(waypoints, limits, None)),
        };
        Ok(if blended.duration_s() < stops.duration_s() {
            blended
        } else {
            stops
        })
    }

    /// The blended timing (linear segments with parabolic blends) even when stopping
    /// would be faster; jerk limits are ignored.
    pub fn blended(waypoints: &[Joints], limits: &MotionLimits) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        Ok(Self {
            waypoints: waypoints.to_vec(),
            timing: PathTiming::Blended(Blends::new(waypoints, limits, None)),
        })
    }

    /// Like [`Self::new`], with every interior blend cutting its corner by at most
    /// `tol_rad[i]` on joint `i` ([`Self::max_deviation_rad`] ≤ `tol_rad`): the two
    /// segments at a corner that would cut deeper are slowed (the corner's deviation
    /// falls with the square of their speed). Tolerances must be positive and finite.
    pub fn with_tolerance(
        waypoints: &[Joints],
        limits: &MotionLimits,
        tol_rad: &Joints,
    ) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        for (joint, &value) in tol_rad.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(ProfileError::BadLimit {
                    joint,
                    quantity: "deviation",
                    value,
                });
            }
        }
        // Stops with time-synchronised moves, or with straight ones where those bend
        // more than `tol_rad`.
        let mut stops = Self::stops_synced(waypoints, limits, Synchronisation::Phase);
        let dev = stops.max_deviation_rad();
        if (0..6).any(|i| dev[i] > tol_rad[i]) {
            stops = Self::stops_synced(waypoints, limits, Synchronisation::Straight);
        }
        if waypoints.len() == 2 || limits.jerk_rad_s3.is_some() {
            return Ok(stops);
        }
        let blended = Self {
            waypoints: waypoints.to_vec(),
            timing: PathTiming::Blended(Blends::new(waypoints, limits, Some(tol_rad))),
        };
        Ok(if blended.duration_s() < stops.duration_s() {
            blended
        } else {
            stops
        })
    }

    /// The fallback: one time-optimal [`PtpMove`] per segment, at rest at every waypoint.
    pub fn with_stops(waypoints: &[Joints], limits: &MotionLimits) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        Ok(Self::stops_synced(
            waypoints,
            limits,
            Synchronisation::Phase,
        ))
    }

    /// [`Self::with_stops`] with every segment a straight line in joint space
    /// ([`Synchronisation::Straight`]): the trajectory never leaves the polyline.
    pub fn with_straight_stops(
        waypoints: &[Joints],
        limits: &MotionLimits,
    ) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        Ok(Self::stops_synced(
            waypoints,
            limits,
            Synchronisation::Straight,
        ))
    }

    /// `true` for a path at rest at every waypoint whose segments are all straight
    /// lines in joint space: it never leaves its polyline.
    pub fn is_straight_stops(&self) -> bool {
        matches!(&self.timing, PathTiming::Stops { moves, .. } if moves.iter().all(PtpMove::is_straight))
    }

    /// Point-to-point moves through `waypoints` (at least two), each started before the
    /// previous one has ended, so the arm passes the interior waypoints without
    /// stopping (blending by superposition: during the overlap the two moves' joint
    /// displacements add). At interior waypoint `k` the overlap is the largest
    /// `τₖ ≤ cap_s[k − 1]` (and ≤ either move's duration) for which the sum stays within
    /// every joint's speed, acceleration and (when given) jerk limit, checked exactly on
    /// the profiles' pieces; 0 when no overlap fits (the arm stops there). The overlaps
    /// are chosen one waypoint after the other; two overlaps never share a move's time
    /// (`τₖ + τₖ₊₁ ≤` the duration of move `k`). `cap_s` has one entry per interior
    /// waypoint (missing entries: no cap).
    ///
    /// The trajectory leaves the polyline only within the overlaps
    /// ([`Self::max_deviation_rad`]); the moves themselves are [`PtpMove::new`].
    pub fn overlapped(
        waypoints: &[Joints],
        limits: &MotionLimits,
        cap_s: &[f64],
    ) -> Result<Self, ProfileError> {
        Self::check(waypoints, limits)?;
        let moves: Vec<PtpMove> = waypoints
            .windows(2)
            .map(|w| PtpMove::new(w[0], w[1], limits))
            .collect();
        let n = moves.len();
        let mut overlap_s = vec![0.0; n.saturating_sub(1)];
        for k in 1..n {
            let used = if k >= 2 { overlap_s[k - 2] } else { 0.0 };
            let hi = cap_s
                .get(k - 1)
                .copied()
                .unwrap_or(f64::INFINITY)
                .min(moves[k - 1].duration_s() - used)
                .min(moves[k].duration_s())
                .max(0.0);
            let fits = |tau: f64, overlap_s: &mut Vec<f64>| {
                overlap_s[k - 1] = tau;
                let o = Overlaps::new(moves.clone(), overlap_s.clone());
                let (a, b) = (o.starts_s[k], o.starts_s[k] + tau);
                let (v, acc, j) = o.peaks(limits, a, b);
                const TOL: f64 = 1e-9;
                v <= 1.0 + TOL && acc <= 1.0 + TOL && j <= 1.0 + TOL
            };
            if hi <= 0.0 || fits(hi, &mut overlap_s) {
                overlap_s[k - 1] = hi;
                continue;
            }
            // The largest fitting overlap: a scan down from the cap (the peaks are not
            // monotone in τ in general), then a bisection above the first that fits.
            const SCAN: usize = 32;
            let mut lo = 0.0;
            let mut bad = hi;
            for step in 1..SCAN {
                let tau = hi * (1.0 - step as f64 / SCAN as f64);
                if fits(tau, &mut overlap_s) {
                    lo = tau;
                    break;
                }
                bad = tau;
            }
            if lo > 0.0 {
                for _ in 0..30 {
                    let mid = 0.5 * (lo + bad);
                    if fits(mid, &mut overlap_s) {
                        lo = mid;
                    } else {
                        bad = mid;
                    }
                }
            }
            overlap_s[k - 1] = lo;
        }
        Ok(Self {
            waypoints: waypoints.to_vec(),
            timing: PathTiming::Overlapped(Overlaps::new(moves, overlap_s)),
        })
    }

    /// The overlap (s) at each interior waypoint of an [`Self::overlapped`] path (empty
    /// for other timings).
    pub fn overlaps_s(&self) -> &[f64] {
        match &self.timing {
            PathTiming::Overlapped(o) => &o.overlap_s,
            _ => &[],
        }
    }

    /// Peak `|qddd| / jerk limit` over the overlaps of an [`Self::overlapped`] path
    /// and its moves (`None` without jerk limits or for other timings).
    pub fn peak_jerk_ratio(&self) -> Option<f64> {
        let PathTiming::Overlapped(o) = &self.timing else {
            return None;
        };
        let l = o.moves.first()?.limits();
        l.jerk_rad_s3?;
        let own = o
            .moves
            .iter()
            .filter_map(PtpMove::peak_jerk_ratio)
            .fold(0.0f64, f64::max);
        Some(own.max(o.overlap_peaks(l).2))
    }

    fn stops_synced(waypoints: &[Joints], limits: &MotionLimits, sync: Synchronisation) -> Self {
        let moves: Vec<PtpMove> = waypoints
            .windows(2)
            .map(|w| PtpMove::with_sync(w[0], w[1], limits, sync))
            .collect();
        let mut starts_s = Vec::with_capacity(moves.len());
        let mut t = 0.0;
        for m in &moves {
            starts_s.push(t);
            t += m.duration_s();
        }
        Self {
            waypoints: waypoints.to_vec(),
            timing: PathTiming::Stops {
                moves,
                starts_s,
                duration_s: t,
            },
        }
    }

    fn check(waypoints: &[Joints], limits: &MotionLimits) -> Result<(), ProfileError> {
        limits.validate()?;
        if waypoints.len() < 2 {
            return Err(ProfileError::TooFewWaypoints(waypoints.len()));
        }
        for (waypoint, w) in waypoints.iter().enumerate() {
            for (joint, &value) in w.iter().enumerate() {
                if !value.is_finite() {
                    return Err(ProfileError::BadWaypoint {
                        waypoint,
                        joint,
                        value,
                    });
                }
            }
        }
        Ok(())
    }

    /// The waypoints, first = start, last = goal.
    pub fn waypoints(&self) -> &[Joints] {
        &self.waypoints
    }

    /// First waypoint.
    pub fn start(&self) -> Joints {
        self.waypoints[0]
    }

    /// Last waypoint.
    pub fn goal(&self) -> Joints {
        self.waypoints[self.waypoints.len() - 1]
    }

    /// `true` when the arm does not stop at the interior waypoints.
    pub fn is_blended(&self) -> bool {
        match &self.timing {
            PathTiming::Blended(_) => true,
            PathTiming::Overlapped(o) => o.overlap_s.iter().all(|t| *t > 0.0),
            PathTiming::Stops { .. } => false,
        }
    }

    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        match &self.timing {
            PathTiming::Blended(b) => b.duration_s,
            PathTiming::Stops { duration_s, .. } => *duration_s,
            PathTiming::Overlapped(o) => o.duration_s,
        }
    }

    /// The state at `t_s` after the start, clamped: exactly the first waypoint before,
    /// exactly the last after. Allocation-free.
    pub fn sample(&self, t_s: f64) -> JointSample {
        if t_s <= 0.0 {
            return JointSample::at_rest(self.start());
        }
        if t_s >= self.duration_s() {
            return JointSample::at_rest(self.goal());
        }
        match &self.timing {
            PathTiming::Blended(b) => b.sample(&self.waypoints, t_s),
            PathTiming::Stops {
                moves, starts_s, ..
            } => {
                let k = starts_s.partition_point(|&s| s <= t_s).saturating_sub(1);
                moves[k].sample(t_s - starts_s[k])
            }
            PathTiming::Overlapped(o) => o.sample(t_s),
        }
    }

    /// Per joint, an upper bound (rad) on how far the trajectory leaves the polyline
    /// through the waypoints: at every time `t` there is a point `p` of the polyline
    /// with `|qᵢ(t) − pᵢ| ≤ bound[i]` for every joint at once. Blended: the largest
    /// `|Δv_{k,i}|·tb_k/8` over the interior blends (exact: reached at a blend's
    /// middle); with stops: the largest [`PtpMove::max_deviation_rad`] of the segments
    /// (zero when every segment is straight).
    pub fn max_deviation_rad(&self) -> Joints {
        match &self.timing {
            PathTiming::Blended(b) => b.max_deviation_rad(),
            PathTiming::Stops { moves, .. } => moves.iter().fold([0.0; 6], |mut acc, m| {
                let d = m.max_deviation_rad();
                for i in 0..6 {
                    acc[i] = acc[i].max(d[i]);
                }
                acc
            }),
            PathTiming::Overlapped(o) => o.max_deviation_rad(),
        }
    }

    /// Peak `|qd| / speed limit` and `|qdd| / acceleration limit` over the joints and
    /// the whole path, from the closed-form pieces (both ≤ 1).
    pub fn peak_ratios(&self) -> (f64, f64) {
        match &self.timing {
            PathTiming::Blended(b) => b.peak_ratios(),
            PathTiming::Stops { moves, .. } => moves.iter().fold((0.0, 0.0), |acc, m| {
                let (v, a) = m.peak_ratios();
                (acc.0.max(v), acc.1.max(a))
            }),
            PathTiming::Overlapped(o) => {
                let own = o.moves.iter().fold((0.0f64, 0.0f64), |acc, m| {
                    let (v, a) = m.peak_ratios();
                    (acc.0.max(v), acc.1.max(a))
                });
                let (v, a, _) = o.overlap_peaks(o.moves[0].limits());
                (own.0.max(v), own.1.max(a))
            }
        }
    }
}
