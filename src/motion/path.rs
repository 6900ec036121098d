//! Continuous collision certification of joint-space paths: straight segments,
//! polylines (with an allowance for a blended path that leaves the polyline) and timed
//! trajectories, all on the lever-arm step bound.
//!
//! ## The step bound
//! A joint-space segment `q(s) = a + (b − a)·s`, `s ∈ [0, 1]`, is checked at
//! `s_k = k/N`, `k = 0…N`. Between two checks joint `i` turns by `|Δᵢ|/N`. A point at
//! distance `ρ` from joint `i`'s axis moves by at most `ρ·|δqᵢ|` under that rotation
//! (arc ≥ chord), and the displacements of the joints add, so no point of any link
//! moves by more than `Σᵢ rᵢ·|Δᵢ|/N`, where the **lever arm** `rᵢ` bounds the distance
//! from joint `i`'s axis to any point of a link it moves:
//! `rᵢ = max over links in DH frames f ≥ i of (Σ_{k=i}^{f} (|a_k| + |d_k|) + extent)`,
//! the DH offsets bounding the distance from the joint's origin to the link's frame
//! origin and `extent` (`LinkPrimitive::extent_from_origin_m`) the link's surface beyond
//! it, tool included ([`lever_arms_m`], [`cartesian_bound_m`]).
//! `N = ⌈Σᵢ rᵢ·|Δᵢ| / step_m⌉`, so every point moves by at most `h ≤ step_m` between two
//! checks.
//!
//! The same bound holds for the relative motion of two links (only the joints between
//! them move one relative to the other). Every point of the path lies within `h/2` of
//! motion from the nearer of its two checks (the bound is proportional to `|s − s_k|`),
//! so a pair whose clearance is at least `max(threshold, h/2)` at every check cannot
//! touch anywhere along the path: a certificate for the continuous path, not only for
//! the samples ([`certify_segment`], [`certify_polyline`]).
//!
//! ## A path that leaves the polyline (blends)
//! A blended multi-waypoint trajectory cuts the corners of its polyline. If for every
//! time `t` there is a point `p` of the polyline with `|qᵢ(t) − pᵢ| ≤ δᵢ` for every joint
//! (the same `p` for all joints), then moving from `p` to `q(t)` one joint after the
//! other moves no robot point by more than `D = Σᵢ rᵢ·δᵢ` (the bound above, applied to
//! the joint change `q(t) − p`). So the trajectory is certified by certifying the
//! polyline with every required clearance raised by `D`:
//! `max(threshold, h/2) + D` at every check ([`certify_polyline_within`]). For a
//! parabolic blend of half-width `τ` at a corner whose adjacent segments have joint
//! velocities `v⁻` and `v⁺`, the deviation from the corner's polyline is at most
//! `τ·|v⁺ᵢ − v⁻ᵢ|/4` per joint; the profile gives the δ, this module does not assume one.
//!
//! ## A timed trajectory
//! For any trajectory `q(t)`, `t ∈ [0, T]`, whose joint speeds stay below `vᵢ`, two
//! samples `Δt` apart move no point by more than `Σᵢ rᵢ·vᵢ·Δt`. Sampling at
//! `N = ⌈T·Σᵢ rᵢ·vᵢ / step_m⌉ + 1` equal steps gives the same certificate as above for the
//! trajectory itself, blends and all, with no assumption on its shape
//! ([`certify_timed`]). It costs more checks than the polyline (the speed bound is the
//! peak, not the speed at each instant).
//!
//! ## What the results hold
//! [`SegmentCheck`] holds numbers and typed pairs ([`CellPair`], [`LinkPair`]) with
//! where along the path they occur ([`PathAt`]); [`SegmentCheck::describe`] words them.
//! [`segment_free`] is the boolean for planners: [`CollisionModel::in_collision_within`]
//! at every check with early exit, in bisection order (the endpoints, then the middle,
//! then the quarters…) so that a blocked segment is usually refused after a few checks;
//! it allocates nothing.
//!
//! The static base column's contacts with the cell are part of every check's contacts
//! (as in [`CollisionModel::report`]), but not of the minimum clearance, which the
//! layout check reports once ([`CollisionModel::base_clearance`]).

use crate::collision::{
    AlongNeed, CellPair, CollisionModel, CollisionReport, LinkPair, PathMemo, Scratch,
};
use crate::math::Joints;

/// Lever arms `rᵢ` (m) of the six joints, see the module docs.
pub fn lever_arms_m(col: &CollisionModel) -> [f64; 6] {
    let mut out = [0.0f64; 6];
    for link in col.link_lever_arms_m() {
        for (r, l) in out.iter_mut().zip(link) {
            *r = r.max(*l);
        }
    }
    out
}

/// Bound (m) on how far any point of the robot moves for the joint change `delta`.
pub fn cartesian_bound_m(lever_m: &[f64; 6], delta_rad: &Joints) -> f64 {
    (0..6).map(|i| lever_m[i] * delta_rad[i].abs()).sum()
}

/// Number of intervals `N ≥ 1` the segment `a → b` is cut into so that no robot point
/// moves more than `step_m` between two checks (there are `N + 1` checks).
pub fn segment_intervals(lever_m: &[f64; 6], a: &Joints, b: &Joints, step_m: f64) -> usize {
    let d: Joints = std::array::from_fn(|i| b[i] - a[i]);
    let total_m = cartesian_bound_m(lever_m, &d);
    ((total_m / step_m).ceil() as usize).max(1)
}

/// The point `a + (b − a)·s` of a joint-space segment.
#[inline]
pub fn lerp(a: &Joints, b: &Joints, s: f64) -> Joints {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s)
}

/// Check `k` of `n` on the segment `a → b`: exactly `a` for `k = 0` and exactly `b` for
/// `k = n` (no rounding), so a waypoint is the same configuration in both segments it
/// ends, and every certifier and planner samples the same configurations.
#[inline]
pub fn segment_sample(a: &Joints, b: &Joints, k: usize, n: usize) -> Joints {
    if k == 0 {
        *a
    } else if k >= n {
        *b
    } else {
        lerp(a, b, k as f64 / n as f64)
    }
}

/// What a bounded boolean segment test found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Every check is clear of the margin.
    Free,
    /// Some check is within the margin.
    Blocked,
    /// The check budget ran out before the answer was known.
    OutOfChecks,
}

/// The bisection-order boolean test behind [`segment_free`], with a check counter:
/// `used` is incremented per configuration tested and the test gives up when it reaches
/// `limit`. With `skip_start` the configuration `a` is taken as known to be free.
pub(crate) fn segment_verdict(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    a: &Joints,
    b: &Joints,
    margin_m: f64,
    step_m: f64,
    skip_start: bool,
    used: &mut usize,
    limit: usize,
    scratch: &mut Scratch,
) -> Verdict {
    let n = segment_intervals(lever_m, a, b, step_m);
    let mut test = |k: usize, used: &mut usize| -> Option<Verdict> {
        if *used >= limit {
            return Some(Verdict::OutOfChecks);
        }
        *used += 1;
        let q = segment_sample(a, b, k, n);
        col.in_collision_within(&q, margin_m, scratch)
            .then_some(Verdict::Blocked)
    };
    // The goal end first (the start is usually a tree node already known free), then
    // level by level: odd multiples of `stride`, halving `stride` down to 1. Every
    // k in 1..n has exactly one level (its largest power-of-two divisor).
    if let Some(v) = test(n, used) {
        return v;
    }
    if !skip_start && let Some(v) = test(0, used) {
        return v;
    }
    let mut stride = n.next_power_of_two();
    while stride > 1 {
        stride /= 2;
        let mut k = stride;
        while k < n {
            if let Some(v) = test(k, used) {
                return v;
            }
            k += 2 * stride;
        }
    }
    Verdict::Free
}

/// `true` when every check of the segment `a → b` (rad), cut so that no robot point
/// moves more than `step_m` between checks, has every pair's clearance above `margin_m`
/// (cell and self pairs alike, [`CollisionModel::in_collision_within`]). With
/// `margin_m ≥ max(threshold, step_m/2)` a free segment passes [`certify_segment`] with
/// that threshold. Allocation-free; exits at the first blocked check.
pub fn segment_free(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    a: &Joints,
    b: &Joints,
    margin_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> bool {
    let mut used = 0;
    segment_verdict(
        col,
        lever_m,
        a,
        b,
        margin_m,
        step_m,
        false,
        &mut used,
        usize::MAX,
        scratch,
    ) == Verdict::Free
}

/// Where along a certified path something occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathAt {
    /// On segment `index` (0-based) of a polyline, at fraction `s ∈ [0, 1]` of it.
    Segment {
        /// The segment (0 for a single segment).
        index: usize,
        /// Fraction along it.
        s: f64,
    },
    /// At time `t_s` of a timed trajectory.
    Time {
        /// Time from the trajectory's start (s).
        t_s: f64,
    },
}

impl std::fmt::Display for PathAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Segment { index: 0, s } => write!(f, "at {:.0} % of the move", 100.0 * s),
            Self::Segment { index, s } => {
                write!(f, "at {:.0} % of segment {}", 100.0 * s, index + 1)
            }
            Self::Time { t_s } => write!(f, "at t = {t_s:.3} s"),
        }
    }
}

/// A pair that touches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactPair {
    /// A robot link and a cell body.
    Cell(CellPair),
    /// Two non-adjacent links.
    Links(LinkPair),
}

/// A measured pair and where along the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located<P> {
    /// The pair with its clearance.
    pub pair: P,
    /// Where.
    pub at: PathAt,
}

/// The certificate of a segment, polyline or timed trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentCheck {
    /// Configurations checked.
    pub checks: usize,
    /// Bound on the motion of any robot point between two checks (m), the largest over
    /// the segments.
    pub step_bound_m: f64,
    /// Allowance for leaving the checked path, `D = Σ rᵢ·δᵢ` (m); 0 for the path itself.
    pub deviation_m: f64,
    /// Robot–cell clearance every check needs: `max(threshold, h/2) + D` (m).
    pub required_clearance_m: f64,
    /// Self-clearance every check needs: `max(self threshold, h/2) + D` (m).
    pub required_self_clearance_m: f64,
    /// Smallest robot–cell clearance over the checks, `None` for a cell with no bodies.
    pub min_clearance: Option<Located<CellPair>>,
    /// Smallest self-clearance over the checks.
    pub min_self_clearance: Option<Located<LinkPair>>,
    /// The first contact along the path.
    pub first_contact: Option<Located<ContactPair>>,
    /// Cell bodies (indices into [`CollisionModel::bodies`], sorted, unique) that touch
    /// the robot or are the nearest body under the required clearance at some check.
    pub blocking: Vec<usize>,
    /// Some check has two links touching or under the required self-clearance.
    pub self_blocked: bool,
}

impl SegmentCheck {
    fn new(step_bound_m: f64, deviation_m: f64, clearance_m: f64, self_clearance_m: f64) -> Self {
        let half = 0.5 * step_bound_m;
        Self {
            checks: 0,
            step_bound_m,
            deviation_m,
            required_clearance_m: clearance_m.max(half) + deviation_m,
            required_self_clearance_m: self_clearance_m.max(half) + deviation_m,
            min_clearance: None,
            min_self_clearance: None,
            first_contact: None,
            blocking: Vec::new(),
            self_blocked: false,
        }
    }

    /// `true` when no check touches and every clearance meets its requirement: the
    /// continuous path (or, with an allowance, anything within it) is collision-free.
    pub fn passes(&self) -> bool {
        self.first_contact.is_none()
            && self
                .min_clearance
                .is_none_or(|c| c.pair.clearance_m >= self.required_clearance_m)
            && self
                .min_self_clearance
                .is_none_or(|c| c.pair.clearance_m >= self.required_self_clearance_m)
    }

    /// Checks one configuration and files what it finds. `joint_travel_rad` bounds each
    /// joint's total turn since the path's first check; the pairs that cannot
    /// change the certificate (clear of both the requirement and the smallest clearance
    /// found so far by more than that motion) are not measured again
    /// ([`CollisionModel::report_along`]), which leaves every field the same as
    /// measuring all of them.
    fn check(
        &mut self,
        col: &CollisionModel,
        q: &Joints,
        at: PathAt,
        joint_travel_rad: &Joints,
        memo: &mut PathMemo,
        scratch: &mut Scratch,
    ) {
        self.checks += 1;
        // A pair at or above both the requirement and the minimum so far can neither
        // be blocking at this check nor become the new (strictly smaller) minimum.
        let below = |req: f64, min: Option<f64>| min.map_or(f64::INFINITY, |m| m.max(req));
        let need = AlongNeed {
            cell_below_m: below(
                self.required_clearance_m,
                self.min_clearance.map(|c| c.pair.clearance_m),
            ),
            self_below_m: below(
                self.required_self_clearance_m,
                self.min_self_clearance.map(|c| c.pair.clearance_m),
            ),
        };
        let rep = col.report_along(q, joint_travel_rad, need, memo, scratch);
        self.file(&rep, at);
    }

    /// Files one check's report (one more check): a new smallest clearance, a body
    /// under the requirement or touching, the first contact.
    fn file(&mut self, rep: &CollisionReport, at: PathAt) {
        if let Some(p) = rep.min_clearance {
            if self
                .min_clearance
                .is_none_or(|c| p.clearance_m < c.pair.clearance_m)
            {
                self.min_clearance = Some(Located { pair: p, at });
            }
            if p.clearance_m < self.required_clearance_m {
                self.blocking.push(p.body);
            }
        }
        if let Some(p) = rep.min_self_clearance {
            if self
                .min_self_clearance
                .is_none_or(|c| p.clearance_m < c.pair.clearance_m)
            {
                self.min_self_clearance = Some(Located { pair: p, at });
            }
            if p.clearance_m < self.required_self_clearance_m {
                self.self_blocked = true;
            }
        }
        self.blocking
            .extend(rep.cell_contacts.iter().map(|c| c.body));
        if self.first_contact.is_none() {
            let pair = rep
                .cell_contacts
                .first()
                .map(|c| ContactPair::Cell(*c))
                .or_else(|| rep.self_contacts.first().map(|p| ContactPair::Links(*p)));
            self.first_contact = pair.map(|pair| Located { pair, at });
        }
        // Keep the list short as it grows (most checks add the same few bodies).
        if self.blocking.len() > 64 {
            self.tidy();
        }
    }

    fn tidy(&mut self) {
        self.blocking.sort_unstable();
        self.blocking.dedup();
    }

    /// Two certificates of one motion (parts of it, or two models of it) as one, which
    /// passes exactly when both pass: the checks add up, and each minimum is the one
    /// nearer its own requirement, with that requirement.
    pub fn and(mut self, other: SegmentCheck) -> SegmentCheck {
        self.checks += other.checks;
        self.step_bound_m = self.step_bound_m.max(other.step_bound_m);
        self.deviation_m = self.deviation_m.max(other.deviation_m);
        let spare = |c: f64, req: f64| c - req;
        if let Some(o) = other.min_clearance {
            let theirs = spare(o.pair.clearance_m, other.required_clearance_m);
            if self
                .min_clearance
                .is_none_or(|m| theirs < spare(m.pair.clearance_m, self.required_clearance_m))
            {
                self.min_clearance = Some(o);
                self.required_clearance_m = other.required_clearance_m;
            }
        }
        if let Some(o) = other.min_self_clearance {
            let theirs = spare(o.pair.clearance_m, other.required_self_clearance_m);
            if self
                .min_self_clearance
                .is_none_or(|m| theirs < spare(m.pair.clearance_m, self.required_self_clearance_m))
            {
                self.min_self_clearance = Some(o);
                self.required_self_clearance_m = other.required_self_clearance_m;
            }
        }
        if self.first_contact.is_none() {
            self.first_contact = other.first_contact;
        }
        self.blocking.extend(other.blocking);
        self.self_blocked |= other.self_blocked;
        self.tidy();
        self
    }

    /// The certificate with its times moved by `dt_s`: for a timed check that started
    /// `dt_s` into the trajectory.
    pub fn delayed(mut self, dt_s: f64) -> SegmentCheck {
        let shift = |at: &mut PathAt| {
            if let PathAt::Time { t_s } = at {
                *t_s += dt_s;
            }
        };
        if let Some(c) = &mut self.min_clearance {
            shift(&mut c.at);
        }
        if let Some(c) = &mut self.min_self_clearance {
            shift(&mut c.at);
        }
        if let Some(c) = &mut self.first_contact {
            shift(&mut c.at);
        }
        self
    }

    /// One line for a report: the first contact, else the binding clearance shortfall,
    /// else "collision-free" with the margins and the check density.
    pub fn describe(&self, col: &CollisionModel) -> String {
        let cell = |p: &CellPair| col.describe(p);
        let links = |p: &LinkPair| format!("{} – {}, clearance {:.4} m", p.a, p.b, p.clearance_m);
        if let Some(c) = &self.first_contact {
            let what = match &c.pair {
                ContactPair::Cell(p) => cell(p),
                ContactPair::Links(p) => format!("{} hits {}", p.a, p.b),
            };
            return format!("collision: {what} {}", c.at);
        }
        if let Some(c) = &self.min_clearance
            && c.pair.clearance_m < self.required_clearance_m
        {
            return format!(
                "clearance {:.4} m < {:.4} m required: {} {}",
                c.pair.clearance_m,
                self.required_clearance_m,
                cell(&c.pair),
                c.at
            );
        }
        if let Some(c) = &self.min_self_clearance
            && c.pair.clearance_m < self.required_self_clearance_m
        {
            return format!(
                "self-clearance {:.4} m < {:.4} m required: {} {}",
                c.pair.clearance_m,
                self.required_self_clearance_m,
                links(&c.pair),
                c.at
            );
        }
        let min = self
            .min_clearance
            .map_or(f64::INFINITY, |c| c.pair.clearance_m);
        format!(
            "collision-free, clearance ≥ {min:.3} m; {} checks ≤ {:.4} m apart",
            self.checks, self.step_bound_m
        )
    }
}

/// What a certificate asks of every check (m): robot–cell clearance and
/// self-clearance, each at least `h/2`, with checks at most `step_m` of motion apart
/// (module docs, "the step bound").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckSpec {
    /// Required robot–cell clearance (m).
    pub clearance_m: f64,
    /// Required self-clearance (m).
    pub self_clearance_m: f64,
    /// Largest motion of any robot point between two checks (m).
    pub step_m: f64,
}

impl CheckSpec {
    /// The cell's `[thresholds]`: `clearance`, `self_clearance`, `path_check_step`.
    pub fn of_cell(t: &crate::model::Thresholds) -> Self {
        Self {
            clearance_m: t.clearance_m,
            self_clearance_m: t.self_clearance_m,
            step_m: t.path_check_step_m,
        }
    }
}

/// Certifies the straight joint-space segment `a → b` (rad): checks cut by `step_m`
/// (module docs), every pair measured ([`CollisionModel::report`]); passes when every
/// check has robot–cell clearance ≥ `max(clearance_m, h/2)` and self-clearance
/// ≥ `max(self_clearance_m, h/2)`.
pub fn certify_segment(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    a: &Joints,
    b: &Joints,
    clearance_m: f64,
    self_clearance_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> SegmentCheck {
    certify_polyline(
        col,
        lever_m,
        &[*a, *b],
        clearance_m,
        self_clearance_m,
        step_m,
        scratch,
    )
}

/// [`certify_segment`] over the segments of a polyline (`waypoints`, at least one): each
/// segment cut by `step_m`, the shared waypoints checked once.
pub fn certify_polyline(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    waypoints: &[Joints],
    clearance_m: f64,
    self_clearance_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> SegmentCheck {
    certify_polyline_within(
        col,
        lever_m,
        waypoints,
        &[0.0; 6],
        clearance_m,
        self_clearance_m,
        step_m,
        scratch,
    )
}

/// [`certify_polyline`] for a path that stays within `deviation_rad` (per joint) of the
/// polyline: every requirement is raised by `D = Σ rᵢ·δᵢ` (module docs, "blends").
pub fn certify_polyline_within(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    waypoints: &[Joints],
    deviation_rad: &Joints,
    clearance_m: f64,
    self_clearance_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> SegmentCheck {
    let spec = CheckSpec {
        clearance_m,
        self_clearance_m,
        step_m,
    };
    Certifier::new(col, lever_m, spec, false).polyline(waypoints, deviation_rad, scratch)
}

/// [`certify_polyline_within`] that stops at the first check that fails the
/// certificate: `None` then (the caller wants a verdict, and re-runs the full
/// certificate if it needs the failing one), else the full certificate.
pub(crate) fn certify_polyline_within_or_fail(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    waypoints: &[Joints],
    deviation_rad: &Joints,
    spec: CheckSpec,
    scratch: &mut Scratch,
) -> Option<SegmentCheck> {
    let c = Certifier::new(col, lever_m, spec, true).polyline(waypoints, deviation_rad, scratch);
    c.passes().then_some(c)
}

/// Certifies a timed trajectory `q_at(t)`, `t ∈ [0, duration_s]`, whose joint speeds
/// never exceed `speed_bound_rad_s` (module docs, "a timed trajectory"): equal time steps
/// with `Σ rᵢ·vᵢ·Δt ≤ step_m`, the same requirements as [`certify_segment`].
pub fn certify_timed(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    q_at: impl FnMut(f64) -> Joints,
    duration_s: f64,
    speed_bound_rad_s: &Joints,
    clearance_m: f64,
    self_clearance_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> SegmentCheck {
    let spec = CheckSpec {
        clearance_m,
        self_clearance_m,
        step_m,
    };
    Certifier::new(col, lever_m, spec, false).timed(q_at, duration_s, speed_bound_rad_s, scratch)
}

/// [`certify_timed`] that stops at the first check that fails the certificate
/// (`None`), as [`certify_polyline_within_or_fail`].
pub(crate) fn certify_timed_or_fail(
    col: &CollisionModel,
    lever_m: &[f64; 6],
    q_at: impl FnMut(f64) -> Joints,
    duration_s: f64,
    speed_bound_rad_s: &Joints,
    spec: CheckSpec,
    scratch: &mut Scratch,
) -> Option<SegmentCheck> {
    let c = Certifier::new(col, lever_m, spec, true).timed(
        q_at,
        duration_s,
        speed_bound_rad_s,
        scratch,
    );
    c.passes().then_some(c)
}

/// One certification: the model and its lever arms, what each check must meet, and
/// whether to stop at the first check that fails (a verdict) or measure the whole path.
struct Certifier<'a> {
    col: &'a CollisionModel,
    lever_m: &'a [f64; 6],
    spec: CheckSpec,
    stop_at_fail: bool,
}

impl<'a> Certifier<'a> {
    fn new(
        col: &'a CollisionModel,
        lever_m: &'a [f64; 6],
        spec: CheckSpec,
        stop_at_fail: bool,
    ) -> Self {
        Self {
            col,
            lever_m,
            spec,
            stop_at_fail,
        }
    }

    fn polyline(
        &self,
        waypoints: &[Joints],
        deviation_rad: &Joints,
        scratch: &mut Scratch,
    ) -> SegmentCheck {
        let (col, lever_m, step_m) = (self.col, self.lever_m, self.spec.step_m);
        let stop_at_fail = self.stop_at_fail;
        let intervals: Vec<(usize, f64)> = waypoints
            .windows(2)
            .map(|w| {
                let n = segment_intervals(lever_m, &w[0], &w[1], step_m);
                let d: Joints = std::array::from_fn(|i| w[1][i] - w[0][i]);
                (n, cartesian_bound_m(lever_m, &d) / n as f64)
            })
            .collect();
        let h = intervals.iter().map(|x| x.1).fold(0.0, f64::max);
        let dev: Joints = std::array::from_fn(|i| deviation_rad[i].abs());
        let mut out = SegmentCheck::new(
            h,
            cartesian_bound_m(lever_m, &dev),
            self.spec.clearance_m,
            self.spec.self_clearance_m,
        );
        let mut memo = PathMemo::default();
        let mut travel_rad = [0.0; 6];
        if let Some(q0) = waypoints.first() {
            let at = PathAt::Segment { index: 0, s: 0.0 };
            out.check(col, q0, at, &travel_rad, &mut memo, scratch);
            if stop_at_fail && !out.passes() {
                return out;
            }
        }
        for (index, (w, &(n, _))) in waypoints.windows(2).zip(&intervals).enumerate() {
            let step_rad: Joints = std::array::from_fn(|i| (w[1][i] - w[0][i]).abs() / n as f64);
            for k in 1..=n {
                let s = k as f64 / n as f64;
                for (t, d) in travel_rad.iter_mut().zip(&step_rad) {
                    *t += d;
                }
                out.check(
                    col,
                    &segment_sample(&w[0], &w[1], k, n),
                    PathAt::Segment { index, s },
                    &travel_rad,
                    &mut memo,
                    scratch,
                );
                if stop_at_fail && !out.passes() {
                    return out;
                }
            }
        }
        out.tidy();
        out
    }

    fn timed(
        &self,
        mut q_at: impl FnMut(f64) -> Joints,
        duration_s: f64,
        speed_bound_rad_s: &Joints,
        scratch: &mut Scratch,
    ) -> SegmentCheck {
        let speed_m_s = cartesian_bound_m(self.lever_m, speed_bound_rad_s);
        let duration_s = duration_s.max(0.0);
        let n = ((duration_s * speed_m_s / self.spec.step_m).ceil() as usize).max(1);
        let dt_s = duration_s / n as f64;
        let h_m = speed_m_s * dt_s;
        let mut out =
            SegmentCheck::new(h_m, 0.0, self.spec.clearance_m, self.spec.self_clearance_m);
        let mut memo = PathMemo::default();
        for k in 0..=n {
            let t_s = if k == n { duration_s } else { k as f64 * dt_s };
            let at = PathAt::Time { t_s };
            // No joint turns faster than its bound: at most vᵢ·t since the start.
            let travel_rad: Joints = std::array::from_fn(|i| speed_bound_rad_s[i].abs() * t_s);
            out.check(self.col, &q_at(t_s), at, &travel_rad, &mut memo, scratch);
            if self.stop_at_fail && !out.passes() {
                return out;
            }
        }
        out.tidy();
        out
    }
}

/// Joint-space length of a polyline: the sum of the Euclidean norms of its steps (rad).
pub fn joint_length_rad(waypoints: &[Joints]) -> f64 {
    waypoints
        .windows(2)
        .map(|w| {
            (0..6)
                .map(|i| (w[1][i] - w[0][i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::link_frames;
    use rand::{Rng, SeedableRng};

    #[test]
    fn lever_arm_bound_covers_the_motion_of_every_frame_and_the_tcp() {
        let cell = crate::spec::default_cell();
        let col = CollisionModel::new(&cell).unwrap();
        let lever = lever_arms_m(&col);
        let tcp = cell.tool.flange_from_tcp.translation.vector;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut tightest: f64 = 0.0;
        for _ in 0..2000 {
            let q: Joints = std::array::from_fn(|_| rng.random_range(-3.2..3.2));
            let dq: Joints = std::array::from_fn(|_| rng.random_range(-0.02..0.02));
            let q2: Joints = std::array::from_fn(|i| q[i] + dq[i]);
            let (f1, f2) = (link_frames(&cell.robot, &q), link_frames(&cell.robot, &q2));
            let bound = cartesian_bound_m(&lever, &dq);
            for k in 0..7 {
                let d = (f1[k].translation.vector - f2[k].translation.vector).norm();
                assert!(d <= bound + 1e-12, "frame {k}: {d} > {bound}");
                tightest = tightest.max(d / bound);
            }
            let d = ((f1[6] * nalgebra::Point3::from(tcp)) - (f2[6] * nalgebra::Point3::from(tcp)))
                .norm();
            assert!(d <= bound + 1e-12, "tcp: {d} > {bound}");
            tightest = tightest.max(d / bound);
        }
        // A bound, not a wild over-estimate.
        assert!(tightest > 0.3, "{tightest}");
    }

    /// The certificate measuring every pair at every check ([`CollisionModel::report`]):
    /// what `SegmentCheck::check` computed before it skipped pairs, filed the same way.
    fn certify_every_pair(
        col: &CollisionModel,
        lever: &[f64; 6],
        waypoints: &[Joints],
        clearance_m: f64,
        step_m: f64,
        scratch: &mut Scratch,
    ) -> SegmentCheck {
        let h = waypoints
            .windows(2)
            .map(|w| {
                let n = segment_intervals(lever, &w[0], &w[1], step_m);
                let d: Joints = std::array::from_fn(|i| w[1][i] - w[0][i]);
                cartesian_bound_m(lever, &d) / n as f64
            })
            .fold(0.0, f64::max);
        let mut out = SegmentCheck::new(h, 0.0, clearance_m, clearance_m);
        let mut qs = vec![(waypoints[0], PathAt::Segment { index: 0, s: 0.0 })];
        for (index, w) in waypoints.windows(2).enumerate() {
            let n = segment_intervals(lever, &w[0], &w[1], step_m);
            for k in 1..=n {
                let s = k as f64 / n as f64;
                qs.push((
                    segment_sample(&w[0], &w[1], k, n),
                    PathAt::Segment { index, s },
                ));
            }
        }
        let bodies = col.bodies();
        for (q, at) in qs {
            out.checks += 1;
            // Paths leave out the pairs no configuration changes (the layout checks
            // them): the reference does too, the base column's contacts kept.
            let mut rep = col.report(&q, scratch);
            rep.cell_contacts.retain(|c| {
                c.link == crate::collision::LinkId::Base
                    || !col.pair_is_constant(c.link, &bodies[c.body])
            });
            rep.min_clearance =
                col.min_clearance_where(&q, scratch, |l, b| !col.pair_is_constant(l, b));
            rep.in_collision = !rep.cell_contacts.is_empty() || !rep.self_contacts.is_empty();
            out.file(&rep, at);
        }
        out.tidy();
        out
    }

    /// The certificate with every clearance rounded to the nanometre.
    fn to_nm(c: &SegmentCheck) -> SegmentCheck {
        let nm = |x: &mut f64| *x = (*x * 1e9).round() / 1e9;
        let mut c = c.clone();
        if let Some(l) = &mut c.min_clearance {
            nm(&mut l.pair.clearance_m);
        }
        if let Some(l) = &mut c.min_self_clearance {
            nm(&mut l.pair.clearance_m);
        }
        if let Some(l) = &mut c.first_contact {
            match &mut l.pair {
                ContactPair::Cell(p) => nm(&mut p.clearance_m),
                ContactPair::Links(p) => nm(&mut p.clearance_m),
            }
        }
        c
    }

    #[test]
    fn skipping_pairs_gives_the_certificate_of_measuring_every_pair() {
        // Random polylines through the default cell and the guard-wall cell (contacts,
        // near misses, self-collisions among them): the certificate with the memo is
        // the one that measures every pair at every check, field for field.
        let mut cells = vec![crate::spec::default_cell()];
        let wall = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/motion/guard_wall.toml");
        cells.push(crate::spec::load_cell_file(&wall).unwrap());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut passed, mut failed, mut skipped, mut all) = (0, 0, 0usize, 0usize);
        for cell in &cells {
            let col = CollisionModel::new(cell).unwrap();
            let lever = lever_arms_m(&col);
            let mut scratch = Scratch::default();
            let home = cell.targets.home;
            for _ in 0..60 {
                let n = rng.random_range(2..5);
                let w: Vec<Joints> = (0..n)
                    .map(|_| std::array::from_fn(|i| home[i] + rng.random_range(-1.2..1.2)))
                    .collect();
                let clearance_m = rng.random_range(0.0..0.08);
                let fast = certify_polyline(
                    &col,
                    &lever,
                    &w,
                    clearance_m,
                    clearance_m,
                    0.01,
                    &mut scratch,
                );
                let full = certify_every_pair(&col, &lever, &w, clearance_m, 0.01, &mut scratch);
                // GJK started from the last axis and from parry's start agree to far
                // below a nanometre, not to the last bit.
                assert_eq!(to_nm(&fast), to_nm(&full));
                if fast.passes() {
                    passed += 1;
                } else {
                    failed += 1;
                }
                let pairs =
                    col.self_pairs().count() + (crate::collision::N_LINKS - 1) * col.bodies().len();
                all += 21 * pairs;
                let mut memo = PathMemo::default();
                let need = AlongNeed {
                    cell_below_m: clearance_m,
                    self_below_m: clearance_m,
                };
                let mut t = [0.0; 6];
                for k in 0..=20 {
                    let q = segment_sample(&w[0], &w[1], k, 20);
                    for (ti, (a, b)) in t.iter_mut().zip(w[0].iter().zip(&w[1])) {
                        *ti = (b - a).abs() * k as f64 / 20.0;
                    }
                    let _ = col.report_along(&q, &t, need, &mut memo, &mut scratch);
                }
                skipped += memo.measured();
            }
        }
        // Both verdicts occur, and along a 20-step segment the memo measures a
        // fraction of the pairs.
        assert!(passed > 5 && failed > 5, "{passed} passed, {failed} failed");
        assert!(skipped > 0 && skipped < all, "{skipped} of {all}");
    }

    #[test]
    fn bisection_order_visits_every_check_exactly_once() {
        // Count the checks of a free segment in an empty-ish cell: N + 1 (or N when the
        // start is skipped), for many N.
        let cell = crate::spec::default_cell();
        let col = CollisionModel::new(&cell).unwrap();
        let lever = lever_arms_m(&col);
        let mut scratch = Scratch::default();
        let a = cell.targets.home;
        for k in 1..40 {
            let b: Joints =
                std::array::from_fn(|i| a[i] + if i == 0 { 0.01 * k as f64 } else { 0.0 });
            let n = segment_intervals(&lever, &a, &b, 0.01);
            let mut verdict = |skip_start: bool, limit: usize| {
                let mut used = 0;
                let v = segment_verdict(
                    &col,
                    &lever,
                    &a,
                    &b,
                    0.0,
                    0.01,
                    skip_start,
                    &mut used,
                    limit,
                    &mut scratch,
                );
                (v, used)
            };
            assert_eq!(verdict(false, usize::MAX), (Verdict::Free, n + 1), "k {k}");
            assert_eq!(verdict(true, usize::MAX).1, n);
            // A budget stops it exactly.
            assert_eq!(verdict(false, 1), (Verdict::OutOfChecks, 1));
        }
    }
}
