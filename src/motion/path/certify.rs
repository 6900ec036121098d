//! Certifying segments, polylines and timed trajectories on the step bound.

use crate::collision::{CollisionModel, PathMemo, Scratch};
use crate::math::Joints;

use super::{PathAt, SegmentCheck, cartesian_bound_m, segment_intervals, segment_sample};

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
